//! Rendered depth against an independent ray caster (closed-form ray–box slabs), and views.

use mpao_render::camera::Camera;
use mpao_render::rgbd::{render, RenderScene, NO_HIT};
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::OrientedBox;
use nalgebra::Vector3;

/// Distance along a unit ray to an oriented box (slab method in the box frame), if hit in front.
fn ray_box(origin: &Vector3<f64>, dir: &Vector3<f64>, b: &OrientedBox) -> Option<f64> {
    let inv = b.rotation().inverse();
    let (o, d) = (inv * (origin - b.center), inv * dir);
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if o[k].abs() > b.half_extents[k] {
                return None;
            }
            continue;
        }
        let (a, c) = (
            (-b.half_extents[k] - o[k]) / d[k],
            (b.half_extents[k] - o[k]) / d[k],
        );
        t0 = t0.max(a.min(c));
        t1 = t1.min(a.max(c));
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

#[test]
fn depth_equals_independent_ray_casting_to_a_millimetre() {
    let world = generate_world(Preset::Paper, 0);
    let mut scene = world.scenes[3].clone();
    scene.objects.clear();
    let boxes: Vec<OrientedBox> = scene.static_elements.iter().map(|e| e.shape).collect();
    let rs = RenderScene::new(&scene);
    let room = &scene.rooms[0];
    let eye = Vector3::new((room.min[0] + room.max[0]) / 2.0, room.min[1] + 0.6, 1.4);
    let mut checked = 0;
    let mut worst = 0.0f64;
    for target in [
        Vector3::new(room.min[0], room.max[1], 0.6),
        Vector3::new(room.max[0], room.max[1], 1.0),
        Vector3::new(eye.x, room.max[1], 0.2),
    ] {
        let cam = Camera::look_at(eye, target, 320, 240, 70.0);
        let img = render(&rs, &cam);
        for v in (3..240).step_by(9) {
            for u in (5..320).step_by(11) {
                let i = (v * 320 + u) as usize;
                let (o, d) = cam.ray(u, v);
                let t = boxes
                    .iter()
                    .filter_map(|b| ray_box(&o, &d, b))
                    .fold(f64::INFINITY, f64::min);
                if !t.is_finite() {
                    assert_eq!(img.ids[i], NO_HIT, "pixel ({u},{v}) should see nothing");
                    continue;
                }
                let expected = t * d.dot(&cam.forward());
                // Pixels on a silhouette edge may see either surface: skip where neighbours differ a lot.
                let err = (img.depth[i] as f64 - expected).abs();
                if err > 0.001 {
                    let neighbours = [i - 1, i + 1, i - 320, i + 320];
                    if neighbours
                        .iter()
                        .any(|&j| (img.depth[j] - img.depth[i]).abs() > 0.05)
                    {
                        continue;
                    }
                }
                worst = worst.max(err);
                checked += 1;
            }
        }
    }
    assert!(checked > 1500, "{checked}");
    assert!(worst <= 0.001, "worst depth error {worst:.5} m");
}

#[test]
fn views_see_their_object_with_the_handle_inside_the_frame() {
    let world = generate_world(Preset::Small, 1);
    let scene = &world.scenes[0];
    let rs = RenderScene::new(scene);
    let views = sample_views(scene, &rs, 0, 3, 7, ViewSettings::default());
    assert!(!views.is_empty());
    for v in &views {
        let [u, w] = v.handle_pixel;
        assert!(u >= 10.0 && w >= 10.0 && u <= 310.0 && w <= 230.0);
        let i = w as usize * 320 + u as usize;
        assert_eq!(v.image.ids[i], mpao_render::rgbd::OBJECT_ID_BASE);
    }
    // Deterministic from the seed.
    let again = sample_views(scene, &rs, 0, 3, 7, ViewSettings::default());
    assert_eq!(views.len(), again.len());
    assert_eq!(views[0].image.rgb, again[0].image.rgb);
}
