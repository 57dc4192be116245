//! The scene an object's plans meet: the other objects closed and solid, the target itself not.

use mpao_check::base::upright_boxes_overlap;
use mpao_check::{BaseBox, Candidate};
use mpao_search::search::{scene_collider, TargetScene};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::ElementKind;

/// A point on every other object's handle bar collides in the target's scene; the target's own
/// bar is free in its scene, as the gripper holds it (bars already inside static geometry, where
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
                assert_eq!(
                    target.collider.sphere_collides(&bar.center, 0.003),
                    j != i,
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
