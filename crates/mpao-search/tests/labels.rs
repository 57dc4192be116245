//! Labels: early rejection never changes a label, thread count never changes anything, the reach
//! bound holds, and datasets round-trip.

use mpao_check::SphereModel;
use mpao_robot::{panda, KinematicsData};
use mpao_search::dataset::{read_object, read_object_of, write_object, Manifest};
use mpao_search::label::{reach_bound, Reason};
use mpao_search::search::TargetScene;
use mpao_search::theta::{random_arm_pool, ThetaSet};
use mpao_world::generate::{generate_world, Preset};
use rand::{Rng, SeedableRng};

fn theta(chain: &mpao_robot::SerialChain) -> ThetaSet {
    ThetaSet {
        arms: random_arm_pool(chain, 10, 3),
        provenance: "test".into(),
        ..Default::default()
    }
}

#[test]
fn reach_bound_contains_every_tcp_position() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let (anchor, reach) = reach_bound(&chain);
    // The Panda's shoulder, and at most the sum of its link offsets beyond it.
    assert!((anchor - nalgebra::Vector3::new(0.0, 0.0, 0.333)).norm() < 1e-12);
    assert!(reach > 0.85 && reach < 1.2, "{reach}");
    let mut data = KinematicsData::new(&chain);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut farthest = 0.0f64;
    for _ in 0..20_000 {
        let q: Vec<f64> = chain
            .joints()
            .iter()
            .map(|j| rng.random_range(j.lower..=j.upper))
            .collect();
        chain.forward_kinematics(&mut data, &q);
        farthest = farthest.max((data.tip().translation.vector - anchor).norm());
    }
    assert!(farthest <= reach, "{farthest} > {reach}");
}

#[test]
fn early_rejection_and_thread_count_never_change_labels() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 2);
    let theta = theta(&chain);
    let scene = &world.scenes[0];
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut rejected = 0;
    for (index, object) in scene.objects.iter().enumerate().take(4) {
        let target = TargetScene::new(scene, index);
        let mut labeler = target.labeler(&chain, &model, &theta);
        let fast = two.install(|| labeler.label_all());
        let fast_one_thread = one.install(|| labeler.label_all());
        labeler.early_rejection = false;
        let slow = two.install(|| labeler.label_all());
        assert_eq!(fast.len(), 7040);
        for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
            assert_eq!(
                a.feasible(),
                b.feasible(),
                "{} candidate {i}: {a:?} vs {b:?}",
                object.id
            );
        }
        rejected += fast
            .iter()
            .filter(|l| l.reason == Reason::OutOfReach)
            .count();
        // Bit-identical, NaNs included, whatever the thread count.
        let bits = |v: &[mpao_search::label::CandidateLabel]| {
            v.iter()
                .map(|l| {
                    (
                        l.reason as u8,
                        l.translation_deviation.to_bits(),
                        l.rotation_deviation.to_bits(),
                    )
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&fast), bits(&fast_one_thread));
    }
    assert!(
        rejected > 1000,
        "early rejection should prune many candidates ({rejected})"
    );
}

#[test]
fn object_labels_round_trip_through_safetensors() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 2);
    let theta = theta(&chain);
    let scene = &world.scenes[1];
    let target = TargetScene::new(scene, 0);
    let object = &scene.objects[0];
    let labels = target.labeler(&chain, &model, &theta).label_all();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao-labels");
    let manifest = Manifest::new(
        "fnv1a64:0000000000000001".into(),
        theta.clone(),
        vec![object.id.clone()],
        mpao_decode::DEFAULT_SUBSTEPS,
    );
    write_object(&dir, &manifest, &object.id, &labels).unwrap();
    let back = read_object_of(&dir, &manifest, &object.id).unwrap();
    let unchecked = read_object(&mpao_search::dataset::object_path(&dir, &object.id)).unwrap();
    assert!(back
        .iter()
        .zip(&unchecked)
        .all(|(a, b)| a.reason == b.reason));
    // The same file read as another world's, another Θ's or another object's is refused.
    let other_world = Manifest {
        world_hash: "fnv1a64:0000000000000002".into(),
        ..manifest.clone()
    };
    let e = read_object_of(&dir, &other_world, &object.id)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("world_hash")
            && e.contains("0000000000000001")
            && e.contains("0000000000000002"),
        "{e}"
    );
    let mut other_theta = manifest.clone();
    other_theta.theta.arms[0][0] += 0.1;
    let e = read_object_of(&dir, &other_theta, &object.id)
        .unwrap_err()
        .to_string();
    assert!(e.contains("theta_hash"), "{e}");
    std::fs::copy(
        mpao_search::dataset::object_path(&dir, &object.id),
        mpao_search::dataset::object_path(&dir, "copied"),
    )
    .unwrap();
    let e = read_object_of(&dir, &manifest, "copied")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`object`"), "{e}");
    // Ids that would leave the directory are refused before anything is written.
    let e = write_object(&dir, &manifest, "../escape", &labels)
        .unwrap_err()
        .to_string();
    assert!(e.contains("object id"), "{e}");
    assert!(!dir.join("escape.safetensors").exists());
    assert!(!dir.join("objects/../escape.safetensors").exists());
    for (a, b) in labels.iter().zip(&back) {
        assert_eq!(a.reason, b.reason);
        assert_eq!(
            a.translation_deviation.to_bits(),
            b.translation_deviation.to_bits()
        );
    }
    std::fs::write(
        mpao_search::dataset::object_path(&dir, "broken"),
        b"not safetensors",
    )
    .unwrap();
    let err = read_object(&mpao_search::dataset::object_path(&dir, "broken")).unwrap_err();
    assert!(err.to_string().contains("broken.safetensors"), "{err}");
}

/// The query's walk down an order agrees with the labels: candidates labelled out of reach or at
/// the base placement are skipped without a try, every other one is decoded, and the first
/// feasible one is the one the labels name — at the try and position they predict.
#[test]
fn the_query_walk_skips_what_is_ruled_out_before_decoding() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 2);
    let theta = theta(&chain);
    let scene = &world.scenes[0];
    let order = mpao_search::search::fixed_order(5);
    let (mut skipped, mut found) = (0, 0);
    for index in 0..scene.objects.len().min(4) {
        let target = TargetScene::new(scene, index);
        let labeler = target.labeler(&chain, &model, &theta);
        let labels = labeler.label_all();
        for max in [1, 10, 200] {
            // The reference walk, from the labels alone.
            let (mut decoded, mut examined, mut first) = (0, 0, None);
            for &i in &order {
                if decoded >= max {
                    break;
                }
                examined += 1;
                let reason = labels[i].reason;
                if reason == Reason::OutOfReach || reason == Reason::BasePlacement {
                    skipped += 1;
                    continue;
                }
                decoded += 1;
                if labels[i].feasible() {
                    first = Some(i);
                    break;
                }
            }
            let (plan, tries) = labeler.first_feasible_decoding(&order, max);
            assert_eq!(plan.map(|(i, _)| i), first, "object {index}, max {max}");
            assert_eq!((tries.decoded, tries.examined), (decoded, examined));
            assert!(tries.decoded <= max && tries.decoded <= tries.examined);
            found += usize::from(first.is_some());
            // The same first plan as the walk that counts every candidate.
            if let Some(i) = first {
                let (all, position) = labeler.first_feasible(&order);
                assert_eq!((all.map(|(j, _)| j), position), (Some(i), examined));
            }
        }
    }
    assert!(skipped > 100, "only {skipped} candidates ruled out");
    assert!(found > 0, "no object had a feasible candidate");
}

/// With base motion, a tip reached after `t` IK targets — the base within `t` bounded steps of
/// θ0's — lies inside the grown reach sphere that `waypoint_out_of_moving_reach` tests.
#[test]
fn the_moving_reach_bound_contains_every_tip_the_bounded_base_can_carry() {
    use mpao_decode::whole_body::{self, MAX_BASE_STEP, MAX_HEADING_STEP};
    use mpao_search::label::waypoint_out_of_moving_reach;
    let arm = panda::chain(panda::TCP_LINK).unwrap();
    let body = whole_body::panda_chain(whole_body::BaseMotion::Holonomic)
        .unwrap()
        .unwrap();
    let reach = reach_bound(&arm);
    let world = generate_world(Preset::Small, 2);
    let object = &world.scenes[0].objects[0];
    let candidate = mpao_check::Candidate::facing(object, 0.3, -0.2, 0.4, panda::READY.to_vec());
    let mut data = KinematicsData::new(&body);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let substeps = 3;
    for _ in 0..5000 {
        let k = rng.random_range(0..10usize);
        let targets = (1 + k * substeps) as f64;
        let t = targets * MAX_BASE_STEP;
        let h = (targets * MAX_HEADING_STEP).min(std::f64::consts::PI);
        let mut q = vec![
            rng.random_range(-t..=t),
            rng.random_range(-t..=t),
            rng.random_range(-h..=h),
        ];
        q.extend(
            arm.joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper)),
        );
        body.forward_kinematics(&mut data, &q);
        let tip = candidate.scene_from_base() * data.tip();
        // The tip as waypoint k of ten (the others at the base's anchor, always inside).
        let anchor = candidate.scene_from_base()
            * mpao_robot::Pose::from_parts(
                nalgebra::Translation3::from(reach.0),
                nalgebra::Rotation3::identity(),
            );
        let mut waypoints = vec![anchor; 10];
        waypoints[k] = tip;
        assert!(
            !waypoint_out_of_moving_reach(&reach, &waypoints, &candidate, substeps),
            "waypoint {k} reached from base move {:?} is called out of reach",
            &q[..3]
        );
    }
}

/// With base motion too, the early rejection never changes whether a candidate is feasible, and
/// it still prunes.
#[test]
fn early_rejection_with_base_motion_never_changes_feasibility() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let body = mpao_decode::whole_body::panda_chain(mpao_decode::whole_body::BaseMotion::Holonomic)
        .unwrap()
        .unwrap();
    let world = generate_world(Preset::Small, 2);
    let theta = theta(&chain);
    let scene = &world.scenes[0];
    let (mut rejected, mut feasible) = (0, 0);
    for index in 0..2 {
        let target = TargetScene::new(scene, index);
        let mut labeler = target.labeler(&chain, &model, &theta);
        labeler.whole_body = Some(&body);
        let fast = labeler.label_all();
        labeler.early_rejection = false;
        let slow = labeler.label_all();
        for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
            assert_eq!(a.feasible(), b.feasible(), "object {index} candidate {i}");
        }
        rejected += fast
            .iter()
            .filter(|l| l.reason == Reason::OutOfReach)
            .count();
        feasible += fast.iter().filter(|l| l.feasible()).count();
    }
    assert!(rejected > 1000, "only {rejected} rejected early");
    assert!(feasible > 0, "no feasible candidate to compare");
}
