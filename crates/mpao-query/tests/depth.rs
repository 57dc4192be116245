//! A query refuses a view whose depth cannot be checked against: none at all, or none around the
//! target pixel.

use mpao_query::observation::{require_depth, TARGET_DEPTH_RADIUS};
use mpao_query::QueryError;
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_world::generate::{generate_world, Preset};

/// A rendered view of the small world's first object that has one.
fn view() -> View {
    let world = generate_world(Preset::Small, 0);
    let scene = &world.scenes[0];
    let render = RenderScene::new(scene);
    (0..scene.objects.len())
        .find_map(|i| sample_views(scene, &render, i, 1, 7, ViewSettings::default()).pop())
        .expect("the small world's first scene has a view")
}

/// Pixel distance of pixel `k` of `view` from its target pixel.
fn distance(view: &View, k: usize) -> f64 {
    let w = view.image.width as usize;
    let [u, v] = view.handle_pixel;
    ((k % w) as f64 - u).hypot((k / w) as f64 - v)
}

/// Whether depth `d` is a measurement.
fn seen(d: f32) -> bool {
    d.is_finite() && d > 0.0
}

#[test]
fn a_rendered_view_passes() {
    assert!(require_depth(&view()).is_ok());
}

#[test]
fn a_view_with_no_valid_depth_is_refused_with_its_pixel_count() {
    let mut v = view();
    let n = v.image.depth.len();
    for (k, d) in v.image.depth.iter_mut().enumerate() {
        *d = [0.0, f32::INFINITY, f32::NAN, -1.0][k % 4];
    }
    match require_depth(&v) {
        Err(e @ QueryError::NoDepth { pixels }) => {
            assert_eq!(pixels, n);
            assert!(e.to_string().contains("no valid value"), "{e}");
        }
        other => panic!("expected NoDepth, got {other:?}"),
    }
}

#[test]
fn depth_is_needed_within_the_radius_of_the_target_pixel_and_no_farther() {
    let original = view();
    let radius = TARGET_DEPTH_RADIUS * f64::from(original.image.width) / 320.0;
    let mut blank = original.clone();
    for k in 0..blank.image.depth.len() {
        if distance(&blank, k) <= radius {
            blank.image.depth[k] = 0.0;
        }
    }
    // Everything within the radius blanked, the rest of the view intact: refused, naming the pixel.
    match require_depth(&blank) {
        Err(e @ QueryError::NoDepthNearTarget { .. }) => {
            assert!(e.to_string().contains("target pixel"), "{e}")
        }
        other => panic!("expected NoDepthNearTarget, got {other:?}"),
    }
    // One seen pixel given back just inside the radius: accepted.
    let rim = (0..blank.image.depth.len())
        .filter(|&k| (radius - 1.5..=radius).contains(&distance(&blank, k)))
        .find(|&k| seen(original.image.depth[k]))
        .expect("a seen pixel near the rim");
    blank.image.depth[rim] = original.image.depth[rim];
    assert!(require_depth(&blank).is_ok());
}
