//! A view written to files reads back as the same view (depth to the millimetre the PNG keeps),
//! and malformed files are refused with the file and the reason.

use mpao_render::rgbd::RenderScene;
use mpao_render::view_files::{mark_pixels_near, read_view, write_view};
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_world::error::with_causes;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::Scene;

/// A view of the first object of a `small` world, written as `v_*` into a fresh directory, and the
/// object's scene.
fn written_view(name: &str) -> (View, Scene, std::path::PathBuf) {
    let world = generate_world(Preset::Small, 1);
    let scene = world.scenes[0].clone();
    let view = sample_views(
        &scene,
        &RenderScene::new(&scene),
        0,
        1,
        0,
        ViewSettings::default(),
    )
    .pop()
    .expect("a view of the first object");
    let dir = std::env::temp_dir().join(format!("mpao_view_files_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write_view(&view, &dir, "v").unwrap();
    (view, scene, dir)
}

#[test]
fn a_written_view_reads_back() {
    let (view, scene, dir) = written_view("round_trip");
    let handle = scene.objects[0].handle.position;
    let read = read_view(&dir, "v", &handle).unwrap();
    let back = read.view;
    assert_eq!(back.camera, view.camera);
    assert_eq!(back.handle_pixel, view.handle_pixel);
    assert_eq!(back.image.ids, view.image.ids);
    // The file's RGB carries the marker; drawing it again changes nothing.
    assert_eq!(back.image.rgb, view.rgb_with_marker());
    assert_eq!(back.rgb_with_marker(), view.rgb_with_marker());
    let mut seen = 0;
    for (a, b) in back.image.depth.iter().zip(&view.image.depth) {
        if b.is_finite() && *b * 1000.0 < 65535.0 {
            assert!((a - b).abs() <= 0.0005 + 1e-6, "{a} vs {b}");
            seen += 1;
        } else {
            assert!(a.is_infinite());
        }
    }
    assert!(seen > 1000, "{seen}");
    // Without the ids file every pixel reads as nothing; the annotation then finds the target.
    std::fs::remove_file(dir.join("v_ids.png")).unwrap();
    let read = read_view(&dir, "v", &handle).unwrap();
    let mut bare = read.view;
    assert!(bare.image.ids.iter().all(|&i| i == 0));
    let target = view.image.ids
        [view.handle_pixel[1] as usize * view.image.width as usize + view.handle_pixel[0] as usize];
    let marked = mark_pixels_near(&mut bare, &scene.objects[0].closed_boxes(), 0.02, target);
    let rendered = view.image.ids.iter().filter(|&&i| i == target).count();
    let agree = bare
        .image
        .ids
        .iter()
        .zip(&view.image.ids)
        .filter(|(a, b)| **a == target && **b == target)
        .count();
    // Most of the rendered target pixels are found, and few others are taken with them.
    assert!(agree * 10 >= rendered * 8, "{agree} of {rendered}");
    assert!(
        marked * 10 <= rendered * 13,
        "{marked} marked, {rendered} rendered"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn malformed_view_files_are_refused_by_name() {
    let (_, scene, dir) = written_view("malformed");
    let handle = scene.objects[0].handle.position;
    let camera_path = dir.join("v_camera.json");
    let original = std::fs::read_to_string(&camera_path).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut json: serde_json::Value = serde_json::from_str(&original).unwrap();
        f(&mut json);
        std::fs::write(&camera_path, json.to_string()).unwrap();
        with_causes(&read_view(&dir, "v", &handle).unwrap_err())
    };
    let e = edit(&|j| j["fy"] = 0.0.into());
    assert!(e.contains("v_camera.json") && e.contains("fy"), "{e}");
    let e = edit(&|j| j["scene_from_camera"]["rotation"][0][0] = 2.0.into());
    assert!(e.contains("rotation"), "{e}");
    let e = edit(&|j| j["width"] = 100.into());
    assert!(e.contains("v_rgb.png") && e.contains("100 × 240"), "{e}");
    let e = edit(&|j| {
        j.as_object_mut().unwrap().remove("cx");
    });
    assert!(e.contains("cx"), "{e}");
    std::fs::write(&camera_path, &original).unwrap();
    // The RGB image where the depth image belongs: not 16-bit.
    std::fs::copy(dir.join("v_rgb.png"), dir.join("v_depth.png")).unwrap();
    let e = with_causes(&read_view(&dir, "v", &handle).unwrap_err());
    assert!(e.contains("v_depth.png") && e.contains("16-bit"), "{e}");
    std::fs::remove_file(dir.join("v_depth.png")).unwrap();
    let e = with_causes(&read_view(&dir, "v", &handle).unwrap_err());
    assert!(e.contains("v_depth.png"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
