//! The plan view read back with the `gltf` crate: every animated link's pose at every keyframe
//! equals FK of the densified trajectory, the part's pose equals its motion at the hand's
//! articulation, and the keyframe times follow the states.

use gltf::animation::util::ReadOutputs;
use mpao_check::task::scene_task_path;
use mpao_check::{Candidate, SphereModel};
use mpao_decode::densify::densify_joint_path;
use mpao_robot::{panda, KinematicsData, Pose};
use mpao_view::robot_shape::RobotShape;
use mpao_view::{plan_view, PlanView, PlanViewInput};
use mpao_world::generate::{generate_world, Preset};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

const TOLERANCE: f64 = 1e-6;

struct Fixture {
    view: PlanView,
    densified: Vec<Vec<f64>>,
    candidate: Candidate,
    object: mpao_world::ArticulatedObject,
}

/// A plan view of a made-up trajectory (three states from the ready pose) for the first
/// object of the small world: the round trip does not need the plan to be feasible.
fn fixture() -> Fixture {
    let world = generate_world(Preset::Small, 0);
    let scene = &world.scenes[0];
    let object = scene.objects[0].clone();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let spheres = SphereModel::panda(&chain).unwrap();
    let shape = RobotShape::panda(&chain).unwrap();
    let ready = panda::READY.to_vec();
    let p = object.handle.position - object.face.normal * -0.7;
    let candidate = Candidate::facing(&object, p.x, p.y, 0.8, ready.clone());
    let mut bent = ready.clone();
    bent[0] += 0.3;
    bent[3] += 0.25;
    let mut turned = bent.clone();
    turned[6] -= 0.4;
    let trajectory = vec![ready, bent, turned];
    let view = plan_view(&PlanViewInput {
        scene,
        index: 0,
        candidate: &candidate,
        trajectory: &trajectory,
        base_moves: false,
        chain: &chain,
        spheres: &spheres,
        shape: &shape,
        title: "round trip".into(),
        feasible: None,
    })
    .unwrap();
    let flat: Vec<f64> = trajectory.concat();
    let densified = densify_joint_path(&flat, chain.dof(), 0.01)
        .chunks(chain.dof())
        .map(<[f64]>::to_vec)
        .collect();
    Fixture {
        view,
        densified,
        candidate,
        object,
    }
}

/// The poses a node's translation and rotation channels hold, keyframe by keyframe.
fn animated_poses(
    gltf: &gltf::Gltf,
    blob: &[u8],
    node: &str,
) -> (Vec<f32>, Vec<Vector3<f64>>, Vec<UnitQuaternion<f64>>) {
    let animation = gltf.animations().next().expect("one animation");
    let (mut times, mut translations, mut rotations) = (Vec::new(), Vec::new(), Vec::new());
    for channel in animation.channels() {
        if channel.target().node().name() != Some(node) {
            continue;
        }
        let reader = channel.reader(|_| Some(blob));
        times = reader.read_inputs().unwrap().collect();
        match reader.read_outputs().unwrap() {
            ReadOutputs::Translations(t) => {
                translations = t
                    .map(|v| Vector3::new(v[0], v[1], v[2]).cast::<f64>())
                    .collect();
            }
            ReadOutputs::Rotations(r) => {
                rotations = r
                    .into_f32()
                    .map(|q| {
                        let q = Quaternion::new(q[3], q[0], q[1], q[2]).cast::<f64>();
                        UnitQuaternion::new_normalize(q)
                    })
                    .collect();
            }
            _ => panic!("only translations and rotations are animated"),
        }
    }
    (times, translations, rotations)
}

fn assert_pose(at: &str, expected: &Pose, t: &Vector3<f64>, r: &UnitQuaternion<f64>) {
    let dt = (expected.translation.vector - t).norm();
    let dr = UnitQuaternion::from_rotation_matrix(&expected.rotation).angle_to(r);
    assert!(
        dt < TOLERANCE && dr < TOLERANCE,
        "{at}: translation off by {dt:e} m, rotation by {dr:e} rad"
    );
}

#[test]
fn link_poses_at_every_keyframe_equal_fk_of_the_trajectory() {
    let f = fixture();
    let gltf = gltf::Gltf::from_slice(&f.view.glb).unwrap();
    let blob = gltf.blob.clone().unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut data = KinematicsData::new(&chain);
    let scene_from_base = f.candidate.scene_from_base();
    let links = [
        "panda_link0",
        "panda_link3",
        "panda_link5",
        "panda_link7",
        "panda_hand",
    ];
    for link in links {
        let (times, translations, rotations) = animated_poses(&gltf, &blob, link);
        assert_eq!(
            translations.len(),
            f.densified.len(),
            "{link}: one keyframe per densified state"
        );
        assert_eq!(rotations.len(), f.densified.len());
        let frame = chain.frame_index(link).unwrap();
        for (k, q) in f.densified.iter().enumerate() {
            assert!((f64::from(times[k]) - 0.02 * k as f64).abs() < 1e-5);
            chain.forward_kinematics(&mut data, q);
            let expected = scene_from_base * chain.frame_pose(&data, frame);
            assert_pose(
                &format!("{link} at keyframe {k}"),
                &expected,
                &translations[k],
                &rotations[k],
            );
        }
    }
    assert!(
        f.densified.len() > 40,
        "the fixture moves 0.4 rad per step: densified to 0.01 rad"
    );
}

#[test]
fn the_part_follows_the_hand_along_its_task_path() {
    let f = fixture();
    let gltf = gltf::Gltf::from_slice(&f.view.glb).unwrap();
    let blob = gltf.blob.clone().unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut data = KinematicsData::new(&chain);
    let task = scene_task_path(&f.object);
    let (_, translations, rotations) =
        animated_poses(&gltf, &blob, &format!("part {}", f.object.id));
    assert_eq!(translations.len(), f.densified.len());
    for (k, q) in f.densified.iter().enumerate() {
        chain.forward_kinematics(&mut data, q);
        let tip = f.candidate.scene_from_base() * data.tip();
        let s = task.deviation(&tip).parameter;
        assert_pose(
            &format!("part at keyframe {k}"),
            &f.object.part_motion(s),
            &translations[k],
            &rotations[k],
        );
        let state = &f.view.summary.states[k];
        assert!((state.articulation - s).abs() < 1e-12);
    }
}

#[test]
fn the_document_holds_the_scene_the_robot_and_the_markers() {
    let f = fixture();
    let gltf = gltf::Gltf::from_slice(&f.view.glb).unwrap();
    let names: Vec<&str> = gltf.nodes().filter_map(|n| n.name()).collect();
    for expected in [
        "scene",
        "base column",
        "waypoints and task path",
        "closest approach",
        "panda_link0",
        "panda_hand",
    ] {
        assert!(
            names.contains(&expected),
            "no node {expected:?} in {names:?}"
        );
    }
    let closest = f.view.summary.closest.as_ref().expect("a closest approach");
    let minimum = f
        .view
        .summary
        .states
        .iter()
        .map(|s| s.clearance_m)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(closest.clearance_m, minimum);
    let gap = (Vector3::from(closest.robot_point) - Vector3::from(closest.scene_point)).norm();
    assert!(
        (gap - closest.clearance_m.abs()).abs() < 1e-9,
        "the marked points are the gap apart"
    );
}
