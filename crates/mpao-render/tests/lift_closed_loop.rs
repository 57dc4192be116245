//! Closed-loop lifting: render generated scenes, derive 2D annotations from the ground truth with
//! 2 px of noise, lift them with the rendered depth, and compare with the ground truth.

use mpao_render::lift::{lift, Annotation};
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{ArticulationType, Category};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn lifted_objects_match_the_ground_truth() {
    let world = generate_world(Preset::Paper, 0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (mut center, mut normal, mut handle) = (Vec::new(), Vec::new(), Vec::new());
    let (mut axes, mut axes_right, mut failed) = (0, 0, 0);
    let mut axis_distance = Vec::new();
    for scene in world
        .scenes
        .iter()
        .filter(|s| s.split == mpao_world::Split::Test)
        .take(3)
    {
        let rs = RenderScene::new(scene);
        for (i, gt) in scene.objects.iter().enumerate() {
            let Some(view) = sample_views(scene, &rs, i, 1, 11, ViewSettings::default()).pop()
            else {
                continue;
            };
            let cam = &view.camera;
            let mut noisy = |p: &Vector3<f64>| -> Option<[f64; 2]> {
                let (u, v, _) = cam.project(p)?;
                Some([
                    u + rng.random_range(-2.0..2.0),
                    v + rng.random_range(-2.0..2.0),
                ])
            };
            let polygon: Option<Vec<[f64; 2]>> = gt.face.corners().iter().map(&mut noisy).collect();
            let Some(face_polygon) = polygon else {
                continue;
            };
            let axis = (gt.category == Category::ToiletLid).then(|| {
                let a = gt.hinge_axis().unwrap();
                let d = a.direction.normalize() * (gt.face.width / 2.0);
                [
                    noisy(&(a.point - d)).unwrap(),
                    noisy(&(a.point + d)).unwrap(),
                ]
            });
            let annotation = Annotation {
                category: gt.category,
                articulation: gt.articulation,
                hinge_side: gt.hinge_side,
                face_polygon,
                handle: noisy(&gt.handle.position).unwrap(),
                axis,
            };
            // A failed lift counts as an infinite error in every median.
            let Ok(lifted) = lift(&annotation, &view.image.depth, cam, &gt.id) else {
                failed += 1;
                center.push(f64::INFINITY);
                normal.push(f64::INFINITY);
                handle.push(f64::INFINITY);
                continue;
            };
            center.push((lifted.face.center - gt.face.center).norm());
            normal.push(
                lifted
                    .face
                    .normal
                    .dot(&gt.face.normal)
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees(),
            );
            handle.push((lifted.handle.position - gt.handle.position).norm());
            if gt.articulation != ArticulationType::Prismatic {
                axes += 1;
                // An annotation shows the face, not the hinge's pin: lifting puts the axis where the
                // category's hinges sit behind and beyond the annotated edge, as the generator
                // does, so it is compared with the true axis itself.
                let (a, b) = (lifted.hinge_axis().unwrap(), gt.hinge_axis().unwrap());
                let angle = a
                    .direction
                    .normalize()
                    .dot(&b.direction.normalize())
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees();
                let off = a.point - b.point;
                let dist =
                    (off - b.direction.normalize() * off.dot(&b.direction.normalize())).norm();
                axes_right += usize::from(angle < 5.0 && dist < 0.02);
                axis_distance.push(dist);
            }
        }
    }
    let n = center.len();
    let (c, nrm, hd) = (median(center), median(normal), median(handle));
    let axis = median(axis_distance);
    eprintln!("{n} objects lifted: median face-centre error {:.4} m, normal {:.2}°, handle {:.4} m; axes right {axes_right}/{axes}, median axis distance {axis:.4} m; {failed} failed to lift", c, nrm, hd);
    assert!(n >= 60, "{n}");
    assert!(c <= 0.01, "face centre {c}");
    assert!(nrm <= 1.0, "normal {nrm}");
    assert!(hd <= 0.01, "handle {hd}");
    // With the hinge left on the face's edge this median is 1.2 cm (the pins sit behind it).
    assert!(axis <= 0.009, "axis {axis}");
    assert!(
        axes_right as f64 >= 0.9 * axes as f64,
        "{axes_right}/{axes}"
    );
}
