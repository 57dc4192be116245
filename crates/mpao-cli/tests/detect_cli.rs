//! `mpao detect`, `mpao detect eval` and `mpao plan --detect` end to end on the real binary, on
//! frames `mpao render` writes and on a frame given as bare files.

use std::path::{Path, PathBuf};

mod common;

use common::{mpao, ok, s, small_world, temp};

/// The `small` world of seed 0 and the id of its first test drawer.
fn world_and_drawer(dir: &Path) -> String {
    small_world("0", dir);
    first_drawer(dir, "test")["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// The scene-file entry of the first drawer of `split` in `world`.
fn first_drawer(world: &Path, split: &str) -> serde_json::Value {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(world.join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    scenes.sort();
    for scene in scenes {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(scene.join("scene.json")).unwrap())
                .unwrap();
        if json["split"] != split {
            continue;
        }
        if let Some(o) = json["objects"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["articulation"] == "prismatic")
        {
            return o.clone();
        }
    }
    panic!("no drawer in the {split} split");
}

/// Renders `object`'s first view of `world` into `frames`; its file prefix.
fn render_first_view(world: &Path, object: &str, frames: &Path) -> PathBuf {
    ok(&mpao(&[
        "render",
        "--world",
        s(world),
        "--object",
        object,
        "--views",
        "1",
        "--out",
        s(frames),
    ]));
    frames.join(format!("{object}_view0"))
}

#[test]
fn a_rendered_drawer_is_detected_lifted_and_planned_for() {
    let d = temp("rendered");
    let world = d.join("w");
    let drawer = world_and_drawer(&world);
    let frames = d.join("frames");
    let prefix = render_first_view(&world, &drawer, &frames);
    let found: serde_json::Value =
        serde_json::from_str(&ok(&mpao(&["detect", "--rgbd", s(&prefix), "--json"]))).unwrap();
    assert_eq!(found["detector"], "geometric");
    assert_eq!(found["object"]["articulation"], "prismatic", "{found}");
    assert_eq!(
        found["annotation"]["face_polygon"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
    let confidence = found["confidence"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&confidence), "{confidence}");
    // The detected object is an ordinary articulated object: `world import` reads it.
    let object_file = d.join("detected.json");
    std::fs::write(&object_file, found["object"].to_string()).unwrap();
    let scene = &drawer[..drawer.find('_').unwrap()];
    let imported = d.join("imported");
    ok(&mpao(&[
        "world",
        "import",
        "--mesh",
        s(&world.join("scenes").join(scene).join("static.obj")),
        "--objects",
        s(&object_file),
        "--out",
        s(&imported),
    ]));
    assert!(imported.join("world.json").exists());

    // Planning from the detection: the world only judges the plan.
    let plan: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        &drawer,
        "--detect",
        "geometric",
        "--json",
    ])))
    .unwrap();
    let detection = &plan["detection"];
    assert_eq!(detection["articulation"], "prismatic", "{plan}");
    assert!(
        detection["waypoint_error_m"].as_f64().unwrap() < 0.05,
        "{plan}"
    );
    assert!(
        plan["found"].is_boolean()
            && plan["full_check_feasible"].is_boolean() == plan["found"].as_bool().unwrap()
    );

    // The same frame as bare files without a marked pixel: the pixel must be given.
    let bare = d.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    let camera: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(frames.join(format!("{drawer}_view0_camera.json"))).unwrap(),
    )
    .unwrap();
    let pixel = camera["handle_pixel"].clone();
    let mut stripped = camera.clone();
    stripped.as_object_mut().unwrap().remove("handle_pixel");
    std::fs::write(bare.join("f_camera.json"), stripped.to_string()).unwrap();
    for kind in ["rgb", "depth"] {
        std::fs::copy(
            frames.join(format!("{drawer}_view0_{kind}.png")),
            bare.join(format!("f_{kind}.png")),
        )
        .unwrap();
    }
    let refused = mpao(&["detect", "--rgbd", s(&bare.join("f"))]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--pixel"));
    let at = format!("{},{}", pixel[0], pixel[1]);
    let again: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "detect",
        "--rgbd",
        s(&bare.join("f")),
        "--pixel",
        &at,
        "--json",
    ])))
    .unwrap();
    assert_eq!(again["object"], found["object"]);
    // Planning from the bare files (no ids): the target's pixels come from the detection.
    let from_files: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        &drawer,
        "--rgbd",
        s(&bare.join("f")),
        "--detect",
        "geometric",
        "--json",
    ])))
    .unwrap();
    assert_eq!(from_files["target_from_annotation"], true);
    assert_eq!(
        from_files["detection"]["articulation"], "prismatic",
        "{from_files}"
    );
    // The top-left corner of the frame sees no part; a pixel outside it is refused.
    let nothing = mpao(&["detect", "--rgbd", s(&bare.join("f")), "--pixel", "1,1"]);
    assert_eq!(nothing.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&nothing.stderr).contains("no articulated part found at (1, 1)"),
        "{}",
        String::from_utf8_lossy(&nothing.stderr)
    );
    for bad in ["5000,3", "a,b", "3"] {
        let out = mpao(&["detect", "--rgbd", s(&bare.join("f")), "--pixel", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("pixel"),
            "{bad}"
        );
    }
}

#[test]
fn detect_eval_reports_every_type_of_the_split_in_the_contract_shape() {
    let d = temp("eval");
    let world = d.join("w");
    world_and_drawer(&world);
    let report: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "detect",
        "eval",
        "--world",
        s(&world),
        "--split",
        "test",
        "--per-type",
        "2",
        "--out",
        s(&d.join("fig6")),
        "--json",
    ])))
    .unwrap();
    assert_eq!(report["detector"], "geometric");
    // Fig. 6 from detected beside known waypoints: non-decreasing in the tries, and each curve's
    // last point is the share of its targets whose plan passes the full metric.
    let curves = report["curves"].as_array().unwrap();
    let results = report["results"].as_array().unwrap();
    assert_eq!(curves.len(), 2 * report["types"].as_object().unwrap().len());
    for c in curves {
        let v: Vec<f64> = serde_json::from_value(c["success_percent"].clone()).unwrap();
        assert_eq!(v.len(), 100);
        assert!(v.windows(2).all(|w| w[0] <= w[1]), "{c}");
        let key = match c["waypoints"].as_str().unwrap() {
            "detected" => "plan",
            "known" => "known_plan",
            other => panic!("{other}"),
        };
        let of: Vec<&serde_json::Value> = results
            .iter()
            .filter(|r| r["articulation"] == c["articulation"])
            .collect();
        let solved = of
            .iter()
            .filter(|r| r[key]["full_metric_success"] == true)
            .count();
        assert!(
            (v[99] - 100.0 * solved as f64 / of.len() as f64).abs() < 1e-9,
            "{c}"
        );
    }
    assert!(d.join("fig6/fig6_detected.csv").exists());
    assert!(d.join("fig6/fig6_detected_prismatic.png").exists());
    let types = report["types"].as_object().unwrap();
    assert!(types.contains_key("prismatic"), "{report}");
    for (t, figures) in types {
        for key in [
            "objects",
            "detected",
            "median_waypoint_error_m",
            "p90_waypoint_error_m",
            "median_rotation_error_rad",
            "plan_within_0.01_m",
            "plan_within_0.05_m",
            "full_metric_success",
        ] {
            assert!(
                figures.get(key).is_some(),
                "{t}: {key} missing in {figures}"
            );
        }
        let share = figures["detected"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&share), "{t}: {share}");
        let within = |k: &str| figures[k].as_f64().unwrap();
        assert!(
            within("plan_within_0.01_m") <= within("plan_within_0.05_m") + 1e-12,
            "{t}"
        );
        assert!(
            within("full_metric_success") <= within("plan_within_0.01_m") + 1e-12,
            "{t}"
        );
    }
}

#[test]
fn a_detector_trained_for_a_few_epochs_finds_the_marked_drawer_and_plans_from_it() {
    let d = temp("learned");
    let world = d.join("w");
    world_and_drawer(&world);
    let drawer = first_drawer(&world, "train");
    let id = drawer["id"].as_str().unwrap();
    let det = d.join("det");
    let train = [
        "detect",
        "train",
        "--world",
        s(&world),
        "--out",
        s(&det),
        "--epochs",
        "40",
        "--batch-size",
        "2",
        "--learning-rate",
        "3e-3",
        "--fixed-views",
    ];
    ok(&mpao(&train));
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(det.join("detector.json")).unwrap()).unwrap();
    assert_eq!(info["format"], "mpao-detector");
    assert_eq!(info["metrics"].as_array().unwrap().len(), 40);
    let csv = std::fs::read_to_string(det.join("metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 41);
    // Run again: the checkpoint says all 40 epochs are done, so nothing retrains.
    ok(&mpao(&train));
    assert_eq!(
        std::fs::read_to_string(det.join("metrics.csv")).unwrap(),
        csv
    );
    // Another seed in the same directory is another run: refused.
    let mut other = train.to_vec();
    other.extend(["--seed", "3"]);
    let refused = mpao(&other);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("new --out"));

    // The drawer's view (the one its training saw), at its marker.
    let frames = d.join("frames");
    let prefix = render_first_view(&world, id, &frames);
    let found: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "detect",
        "--model",
        s(&det),
        "--rgbd",
        s(&prefix),
        "--json",
    ])))
    .unwrap();
    assert_eq!(found["detector"], "learned");
    assert_eq!(found["object"]["articulation"], "prismatic", "{found}");
    let at = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (ours, truth) = (
        at(&found["object"]["face"]["center"]),
        at(&drawer["face"]["center"]),
    );
    let off = ours
        .iter()
        .zip(&truth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(off < 0.05, "face centre {off:.3} m from the truth: {found}");

    let plan: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        id,
        "--detect",
        s(&det),
        "--json",
    ])))
    .unwrap();
    assert_eq!(plan["detection"]["detector"], "learned", "{plan}");
    assert!(
        plan["detection"]["waypoint_error_m"].as_f64().unwrap() < 0.05,
        "{plan}"
    );

    let report: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "detect",
        "eval",
        "--world",
        s(&world),
        "--split",
        "train",
        "--detector",
        s(&det),
        "--per-type",
        "1",
        "--no-plans",
        "--json",
    ])))
    .unwrap();
    assert_eq!(report["detector"], "learned");
    assert!(
        report["types"]["prismatic"]["detected"].as_f64().unwrap() > 0.0,
        "{report}"
    );
}

#[test]
fn a_directory_that_holds_no_detector_is_refused_naming_its_file() {
    let d = temp("not_a_detector");
    std::fs::create_dir_all(&d).unwrap();
    let out = mpao(&["detect", "--model", s(&d), "--rgbd", s(&d.join("f"))]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--model") && err.contains("detector.json"),
        "{err}"
    );
}
