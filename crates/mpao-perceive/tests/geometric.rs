//! The geometric detector on rendered views of the `small` world, against the world's annotation.

use mpao_perceive::eval::waypoint_error;
use mpao_perceive::{geometric, DetectError, Frame};
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{ArticulatedObject, ArticulationType, World};

fn world() -> World {
    generate_world(Preset::Small, 0)
}

/// The first view of every object of the world that has one, with the object.
fn views(world: &World) -> Vec<(View, ArticulatedObject)> {
    let mut out = Vec::new();
    for scene in &world.scenes {
        let render = RenderScene::new(scene);
        for (i, object) in scene.objects.iter().enumerate() {
            if let Some(view) = sample_views(scene, &render, i, 1, 7, ViewSettings::default()).pop()
            {
                out.push((view, object.clone()));
            }
        }
    }
    out
}

#[test]
fn most_targets_are_found_with_their_type_and_drawers_within_centimetres() {
    let world = world();
    let views = views(&world);
    let (mut right_type, mut drawers, mut close_drawers) = (0, 0, 0);
    for (view, object) in &views {
        let Ok(d) = geometric::detect(&Frame::of_view(view), view.handle_pixel, "found") else {
            continue;
        };
        assert!((0.0..=1.0).contains(&d.confidence), "{}", d.confidence);
        right_type += usize::from(d.object.articulation == object.articulation);
        if object.articulation == ArticulationType::Prismatic {
            drawers += 1;
            let e = waypoint_error(&d.object, object);
            close_drawers += usize::from(e.translation_m < 0.05);
        }
    }
    let n = views.len();
    assert!(n >= 30, "{n} views");
    assert!(
        right_type * 10 >= n * 6,
        "the right type for only {right_type} of {n}"
    );
    assert!(
        drawers > 0 && close_drawers * 10 >= drawers * 6,
        "{close_drawers} of {drawers} drawers within 5 cm"
    );
}

#[test]
fn holes_in_the_depth_are_skipped_not_propagated() {
    let world = world();
    let (view, object) = views(&world)
        .into_iter()
        .find(|(_, o)| o.articulation == ArticulationType::Prismatic)
        .expect("a drawer");
    let clean = geometric::detect(&Frame::of_view(&view), view.handle_pixel, "a").unwrap();
    let mut frame = Frame::of_view(&view);
    // Every 7th pixel without depth, as NaN, 0 or ∞ would read.
    for (k, z) in frame.depth.iter_mut().enumerate() {
        if k % 7 == 3 {
            *z = None;
        }
    }
    let holed = geometric::detect(&frame, view.handle_pixel, "a").unwrap();
    assert_eq!(holed.object.articulation, clean.object.articulation);
    let e = waypoint_error(&holed.object, &clean.object);
    assert!(e.translation_m < 0.02, "{e:?}");
    assert!(waypoint_error(&holed.object, &object)
        .translation_m
        .is_finite());
    // A view's depth with NaN where the sensor saw nothing reads as holes.
    let mut nan_view = view.clone();
    for z in nan_view.image.depth.iter_mut().step_by(11) {
        *z = f32::NAN;
    }
    assert!(Frame::of_view(&nan_view)
        .depth
        .iter()
        .all(|z| z.is_none_or(|z| z.is_finite())));
}

#[test]
fn empty_floor_and_pixels_outside_the_image_give_clear_answers() {
    let world = world();
    let (view, _) = views(&world).into_iter().next().unwrap();
    let frame = Frame::of_view(&view);
    let (w, h) = frame.size();
    match geometric::detect(&frame, [w as f64 + 3.0, 1.0], "x") {
        Err(DetectError::PixelOutside { .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(geometric::detect(&frame, [f64::NAN, 1.0], "x").is_err());
    // No depth at all: nothing there.
    let mut blind = frame.clone();
    blind.depth.iter_mut().for_each(|z| *z = None);
    let e = geometric::detect(&blind, view.handle_pixel, "x").unwrap_err();
    assert!(
        e.to_string().starts_with("no articulated part found at"),
        "{e}"
    );
    // A wall 2 m in front of the camera, nothing standing out of it.
    let mut wall = frame.clone();
    wall.depth.iter_mut().for_each(|z| *z = Some(2.0));
    let e = geometric::detect(&wall, [w as f64 / 2.0, h as f64 / 2.0], "x").unwrap_err();
    assert!(matches!(e, DetectError::NothingFound { .. }), "{e}");
}
