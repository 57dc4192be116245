//! The scene an object's plans meet: the other objects closed and solid, the target itself not.

use mpao_check::base::upright_boxes_overlap;
use mpao_check::{BaseBox, Candidate};
use mpao_search::search::{scene_collider, TargetScene, PLAN_REACH};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::ElementKind;

/// A point on every other object's handle bar within the plans' reach collides in the target's
/// scene; the target's own bar is free in its scene, as the gripper holds it (bars already inside static geometry, where
/// the generator let an object overlap it, are left out).
#[test]
fn other_handle_bars_are_solid_and_the_targets_is_not() {
    let world = generate_world(Preset::Small, 2);
    let mut checked = 0;
    for scene in &world.scenes {
        let plain = scene_collider(scene);
        for i in 0..scene.objects.len() {
            let target = TargetScene::new(scene, i);
            for (j, other) in scene.objects.iter().enumerate() {
                let Some(bar) = other.handle_bar() else {
                    continue;
                };
                if plain.sphere_collides(&bar.center, 0.003) {
                    continue;
                }
                let handle = scene.objects[i].handle.position;
                let within_reach =
                    other.closed_boxes()[1].horizontal_distance(&handle) <= PLAN_REACH;
                assert_eq!(
                    target.collider.sphere_collides(&bar.center, 0.003),
                    j != i && within_reach,
                    "target {}, bar of {}",
                    scene.objects[i].id,
                    other.id
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "only {checked} bars checked");
}

/// A base column reaching 1 cm into a closed neighbour's panel — which stands in front of the
/// carcass — overlaps the target's scene but no static element of the plain scene.
#[test]
fn a_base_column_in_a_neighbours_panel_is_refused() {
    let worlds: Vec<_> = (2..5)
        .map(|seed| generate_world(Preset::Small, seed))
        .collect();
    let base = BaseBox::default();
    let mut checked = 0;
    for scene in worlds.iter().flat_map(|w| &w.scenes) {
        for (j, other) in scene.objects.iter().enumerate() {
            let n = other.face.normal;
            if n.z.abs() > 0.5 || other.part.depth() < 0.015 {
                continue;
            }
            let bottom = other.face.center.z - other.face.height / 2.0;
            let at = other.face.center + n * (base.length / 2.0 - 0.01);
            let candidate = Candidate {
                x: at.x,
                y: at.y,
                height: (bottom + 0.1).max(0.25),
                yaw: n.y.atan2(n.x),
                arm: vec![0.0; 7],
            };
            let column = candidate.base_box(&base);
            let overlaps = |s: &mpao_world::Scene| {
                s.static_elements
                    .iter()
                    .filter(|e| e.kind != ElementKind::Floor)
                    .any(|e| upright_boxes_overlap(&column, &e.shape))
            };
            if overlaps(scene) {
                continue; // something else stands there (a counter, a corner): not this case
            }
            let target = (j + 1) % scene.objects.len();
            if target == j {
                continue;
            }
            assert!(
                overlaps(&TargetScene::new(scene, target).scene),
                "{}'s panel does not refuse the column",
                other.id
            );
            checked += 1;
        }
    }
    assert!(checked > 10, "only {checked} panels checked");
}

/// Leaving the boxes beyond [`PLAN_REACH`] out of the target's collider changes no label: every
/// candidate of one object per articulation type of a `paper` house gets the same label as with
/// every box, and the house has boxes beyond the reach.
#[test]
fn the_reach_cut_changes_no_label() {
    let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
    let model = mpao_check::SphereModel::panda(&chain).unwrap();
    let theta = mpao_search::theta::ThetaSet {
        arms: mpao_search::theta::random_arm_pool(&chain, 10, 0),
        provenance: "test".into(),
        ..Default::default()
    };
    let world = generate_world(Preset::Paper, 0);
    let scene = &world.scenes[0];
    let mut compared = 0;
    for t in mpao_world::ArticulationType::ALL {
        let Some(index) = scene.objects.iter().position(|o| o.articulation == t) else {
            continue;
        };
        let target = TargetScene::new(scene, index);
        let every_box = scene_collider(&target.scene);
        assert!(target.collider.len() < every_box.len(), "nothing was cut");
        let object = &scene.objects[index];
        let cut = target.labeler(&chain, &model, &theta).label_all();
        let full = mpao_search::label::ObjectLabeler::new(
            &chain,
            &model,
            &every_box,
            &target.scene,
            object,
            &theta,
        )
        .label_all();
        let same = cut.iter().zip(&full).all(|(a, b)| {
            a.reason == b.reason
                && a.translation_deviation.to_bits() == b.translation_deviation.to_bits()
        });
        assert!(same, "{}: labels differ", object.id);
        compared += 1;
    }
    assert_eq!(compared, 4);
}
