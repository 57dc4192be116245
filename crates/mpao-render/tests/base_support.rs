//! The base support: columns under the horizontal surfaces a depth image shows from above, inside
//! each surface's outline, and nothing under vertical faces, undersides or narrow bars.

use mpao_check::base::upright_boxes_overlap;
use mpao_render::camera::Camera;
use mpao_render::observation::{observed_points, VOXEL};
use mpao_render::rgbd::{render, RenderScene};
use mpao_world::{ElementKind, OrientedBox, Scene, Split, StaticElement};
use nalgebra::Vector3;

/// Lower run front at x = 0.99, counter top at 0.9 m overhanging it by 2.5 cm (its edge inside a
/// 2 cm cell, as most edges are).
const RUN_FRONT: f64 = 0.99;
const COUNTER_FRONT: f64 = 0.965;
const COUNTER_TOP: f64 = 0.9;

fn scene(elements: Vec<StaticElement>) -> Scene {
    let mut static_elements = vec![StaticElement::aligned_box(
        "floor",
        ElementKind::Floor,
        [-1.0, -3.0, -0.05],
        [3.0, 3.0, 0.0],
    )];
    static_elements.extend(elements);
    Scene {
        id: "support".into(),
        split: Split::Test,
        rooms: vec![],
        static_elements,
        objects: vec![],
    }
}

fn kitchen_run() -> Scene {
    scene(vec![
        StaticElement::aligned_box(
            "run",
            ElementKind::Carcass,
            [RUN_FRONT, -0.8, 0.0],
            [1.6, 0.8, 0.86],
        ),
        StaticElement::aligned_box(
            "counter",
            ElementKind::Counter,
            [COUNTER_FRONT, -0.8, 0.86],
            [1.6, 0.8, COUNTER_TOP],
        ),
    ])
}

/// A head camera 1.5 m up looking past the counter, as at a wall cabinet's handle: it sees the
/// counter's top and the top of the run's front, not the run's lower half.
fn head_camera() -> Camera {
    Camera::look_at(
        Vector3::new(0.0, 0.0, 1.5),
        Vector3::new(1.4, 0.0, 1.3),
        320,
        240,
        70.0,
    )
}

/// The base column of a `height` m mount whose front face is at `front` (x), 0.6 m deep, 0.5 m wide.
fn column(front: f64, height: f64) -> OrientedBox {
    OrientedBox::from_min_max(
        Vector3::new(front - 0.6, -0.25, 0.0),
        Vector3::new(front, 0.25, height),
    )
}

#[test]
fn the_base_support_stands_under_a_seen_counter_inside_its_outline() {
    let scene = kitchen_run();
    let camera = head_camera();
    let image = render(&RenderScene::new(&scene), &camera);
    let points = observed_points(&image, &camera, &[], None);
    let support = points.base_support();
    assert!(!support.is_empty());
    for b in &support {
        let (lo, hi) = (b.center - b.half_extents, b.center + b.half_extents);
        // Inside the counter's footprint, from the floor layer up to the counter's top.
        assert!(lo.x >= COUNTER_FRONT - 1e-9 && hi.x <= 1.6 + 1e-9, "{b:?}");
        assert!(lo.y >= -0.8 - 1e-9 && hi.y <= 0.8 + 1e-9, "{b:?}");
        assert!((lo.z - VOXEL).abs() < 1e-9, "{b:?}");
        assert!((hi.z - COUNTER_TOP).abs() < 1e-3, "{b:?}");
    }
    // The point under the middle of the counter's seen front is held up.
    let p = Vector3::new(RUN_FRONT + 0.05, 0.0, 0.3);
    assert!(support.iter().any(|b| b.signed_distance(&p) <= 0.0));

    // A short column 3 cm into the run touches only the unseen lower half of its front: the
    // observed voxels let it stand there, the support does not.
    let hidden = column(RUN_FRONT + 0.03, 0.5);
    let voxels = points.voxels();
    assert!(
        !voxels.iter().any(|v| upright_boxes_overlap(&hidden, v)),
        "the camera sees what the column hits"
    );
    assert!(support.iter().any(|b| upright_boxes_overlap(&hidden, b)));
    // Columns 1 cm in front of the counter's edge and 1 cm under its overhang stand clear of the
    // support (the overhang does not push the base back; the cell the edge cuts is eroded).
    for front in [COUNTER_FRONT - 0.01, COUNTER_FRONT + 0.01] {
        let clear = column(front, 0.5);
        assert!(
            !support.iter().any(|b| upright_boxes_overlap(&clear, b)),
            "front at {front}"
        );
    }
}

#[test]
fn vertical_faces_undersides_and_bars_hold_nothing_up() {
    let camera = head_camera();
    let scene = scene(vec![
        // A wall seen face-on.
        StaticElement::aligned_box("wall", ElementKind::Wall, [2.5, -3.0, 0.0], [2.6, 3.0, 2.5]),
        // A shelf above the camera: the camera sees its underside.
        StaticElement::aligned_box(
            "shelf",
            ElementKind::Carcass,
            [1.6, -0.6, 1.8],
            [2.5, 0.6, 1.85],
        ),
        // A 1.5 cm bar at 0.9 m (a handle's top is one cell wide).
        StaticElement::aligned_box(
            "bar",
            ElementKind::Clutter,
            [1.2, -0.4, 0.88],
            [1.215, 0.4, 0.9],
        ),
    ]);
    let image = render(&RenderScene::new(&scene), &camera);
    let points = observed_points(&image, &camera, &[], None);
    let horizontal = points.horizontal_surface_points();
    // The bar's top is seen as horizontal; nothing of the wall (its normal is horizontal) or the
    // shelf's underside (above the camera) is.
    assert!(horizontal.iter().any(|p| (p.z - 0.9).abs() < 1e-3));
    assert!(
        horizontal.iter().all(|p| (p.z - 0.9).abs() < 1e-3),
        "{horizontal:?}"
    );
    assert!(
        points.base_support().is_empty(),
        "{:?}",
        points.base_support()
    );
}
