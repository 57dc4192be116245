//! End-to-end tests of `mpao world …` and `mpao check` on the real binary.

use std::path::Path;

use mpao_check::SphereModel;
use mpao_robot::panda;

mod common;

use common::{mpao, temp};

fn generate(preset: &str, seed: &str, dir: &Path) {
    let out = mpao(&[
        "world",
        "generate",
        "--preset",
        preset,
        "--seed",
        seed,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn paper_world_stats_print_table_one_in_the_contract_shape() {
    let dir = temp("paper");
    generate("paper", "0", &dir);
    let out = mpao(&["world", "stats", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let expect = serde_json::json!({
        "train": {"scenes": 65, "objects": 2538, "prismatic": 865, "vertical_hinge": 1325, "down_hinge": 146, "up_hinge": 202},
        "val": {"scenes": 17, "objects": 590, "prismatic": 191, "vertical_hinge": 335, "down_hinge": 40, "up_hinge": 24},
        "test": {"scenes": 15, "objects": 630, "prismatic": 211, "vertical_hinge": 332, "down_hinge": 40, "up_hinge": 47},
    });
    for (split, want) in expect.as_object().unwrap() {
        for (key, value) in want.as_object().unwrap() {
            assert_eq!(&stats["splits"][split][key], value, "{split}.{key}");
        }
    }
    let table = mpao(&["world", "stats", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("| # Scenes | 65 | 17 | 15 | 97 |"));
}

#[test]
fn show_writes_a_png_and_bad_inputs_fail_cleanly() {
    let dir = temp("show");
    generate("small", "3", &dir);
    let png = dir.join("s000.png");
    let glb = dir.join("s000.glb");
    let out = mpao(&[
        "world",
        "show",
        dir.to_str().unwrap(),
        "--scene",
        "s000",
        "--out",
        png.to_str().unwrap(),
        "--glb",
        glb.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // The scene as glTF: a node per object.
    let doc = glb_document(&std::fs::read(&glb).unwrap());
    let world = mpao_world::io::load_world(&dir).unwrap();
    for o in &world.scenes[0].objects {
        let nodes = doc["nodes"].as_array().unwrap();
        assert!(nodes.iter().any(|n| n["name"] == o.id.as_str()), "{}", o.id);
    }
    let out = mpao(&[
        "world",
        "show",
        dir.to_str().unwrap(),
        "--scene",
        "s999",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("s999"));
    // A truncated manifest: exit 2, the file named.
    let manifest = dir.join("scenes/s001/scene.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, &text[..text.len() / 3]).unwrap();
    let out = mpao(&["world", "stats", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("s001/scene.json") && err.contains("line"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let out = mpao(&[
        "world",
        "generate",
        "--preset",
        "huge",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// The JSON chunk of a glTF binary, after checking its header.
fn glb_document(glb: &[u8]) -> serde_json::Value {
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
        glb.len()
    );
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + json_len]).unwrap()
}

/// `dir` holds a plan view: a GLB whose JSON chunk names the robot's links and one animation,
/// and a page that inlines the viewer and asks for nothing over the network.
fn assert_3d_view(dir: &Path) {
    let doc = glb_document(&std::fs::read(dir.join("plan.glb")).expect("plan.glb written"));
    let names: Vec<&str> = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n["name"].as_str())
        .collect();
    assert!(
        names.contains(&"panda_link4") && names.contains(&"base column"),
        "{names:?}"
    );
    assert_eq!(doc["animations"].as_array().map(Vec::len), Some(1));
    let html = std::fs::read_to_string(dir.join("plan.html")).expect("plan.html written");
    assert!(html.contains("<model-viewer id=\"viewer\""));
    assert!(
        !html.contains("src=\"http"),
        "the page loads nothing over the network"
    );
}

#[test]
fn view_serves_the_page_on_loopback_and_refuses_a_directory_without_one() {
    use std::io::{BufRead, Read, Write};
    let dir = temp("view");
    std::fs::create_dir_all(&dir).unwrap();
    let out = mpao(&["view", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no plan.html"));
    std::fs::write(dir.join("plan.html"), "<p>the plan</p>").unwrap();
    let mut child = common::mpao_command()
        .args(["view", dir.to_str().unwrap(), "--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let address = line
        .trim()
        .strip_prefix("http://")
        .and_then(|rest| rest.strip_suffix("/plan.html"))
        .unwrap_or_else(|| panic!("not a loopback URL: {line:?}"));
    assert!(address.starts_with("127.0.0.1:"), "{address}");
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    write!(stream, "GET /plan.html HTTP/1.1\r\nHost: {address}\r\n\r\n").unwrap();
    let mut reply = String::new();
    stream.read_to_string(&mut reply).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        reply.starts_with("HTTP/1.1 200") && reply.ends_with("<p>the plan</p>"),
        "{reply}"
    );
}

#[test]
fn check_reports_a_feasible_candidate_and_explains_infeasible_ones() {
    let dir = temp("check");
    generate("small", "4", &dir);
    let world = mpao_world::io::load_world(&dir).unwrap();
    let scene = &world.scenes[0];
    let (index, object) = scene
        .objects
        .iter()
        .enumerate()
        .find(|(_, o)| o.articulation == mpao_world::ArticulationType::Prismatic)
        .unwrap();
    // Find a feasible candidate with the library's search over Θ, then ask the binary about it.
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let target = mpao_search::search::TargetScene::new(scene, index);
    let theta = mpao_search::theta::ThetaSet {
        arms: mpao_search::theta::random_arm_pool(&chain, 10, 0),
        provenance: "test".into(),
        ..Default::default()
    };
    let labeler = target.labeler(&chain, &model, &theta);
    let (found, _) = labeler.first_feasible(&mpao_search::search::fixed_order(0));
    let candidate = theta.candidate(
        object,
        found.expect("some candidate of Θ opens this drawer").0,
    );
    let base = format!("{},{},{}", candidate.x, candidate.y, candidate.height);
    let arm = candidate
        .arm
        .iter()
        .map(|v| format!("{v}"))
        .collect::<Vec<_>>()
        .join(",");
    let args = [
        "check",
        "--world",
        dir.to_str().unwrap(),
        "--object",
        &object.id,
        "--base",
        &base,
        "--arm",
        &arm,
        "--json",
    ];
    let view_dir = dir.join("check-view");
    let out = mpao(&[&args[..], &["--out", view_dir.to_str().unwrap()]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_3d_view(&view_dir);
    let out = mpao(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rec["feasible"], true, "{rec}");
    assert!(rec["max_translation_deviation_m"].as_f64().unwrap() <= 0.01);
    assert_eq!(rec["substeps"], mpao_decode::DEFAULT_SUBSTEPS as u64);
    // The base comes back as x, y, height, yaw, the form --base also takes: the same check.
    let four: Vec<String> = rec["base"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.to_string())
        .collect();
    assert_eq!(four.len(), 4);
    assert_eq!(rec["base"][3], rec["yaw"]);
    let mut again = args.to_vec();
    let joined = four.join(",");
    again[6] = &joined;
    let same: serde_json::Value = serde_json::from_slice(&mpao(&again).stdout).unwrap();
    assert_eq!(same["trajectory"], rec["trajectory"]);
    let both = mpao(&[&again[..], &["--yaw", "0.1"]].concat());
    assert_eq!(both.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&both.stderr).contains(
        "field `yaw`: the base gives the heading as its fourth number; leave out the separate yaw"
    ));
    assert_eq!(
        rec["trajectory"].as_array().unwrap().len(),
        9 * mpao_decode::DEFAULT_SUBSTEPS + 1
    );
    // Whole-body SeqIK on the same candidate: states carry the base's move first, within the
    // per-step bounds of the start; the floating arm is checked without its column.
    let moving = mpao(&[&args[..], &["--base-motion", "holonomic"]].concat());
    assert!(
        moving.status.success(),
        "{}",
        String::from_utf8_lossy(&moving.stderr)
    );
    let moving: serde_json::Value = serde_json::from_slice(&moving.stdout).unwrap();
    assert_eq!(moving["base_motion"], "holonomic");
    let first = moving["trajectory"][0].as_array().unwrap();
    assert_eq!(first.len(), 10);
    assert!(
        first[..2]
            .iter()
            .all(|v| v.as_f64().unwrap().abs() <= 0.05 + 1e-12),
        "{first:?}"
    );
    assert_eq!(moving["feasible"], true, "{moving}");
    let floating = mpao(&[&args[..], &["--base-model", "floating"]].concat());
    let floating: serde_json::Value = serde_json::from_slice(&floating.stdout).unwrap();
    assert_eq!(floating["base_model"], "floating");
    assert_eq!(floating["trajectory"][0].as_array().unwrap().len(), 7);
    // The paper's SeqIK: one state per waypoint.
    let paper = mpao(&[&args[..], &["--seqik-substeps", "1"]].concat());
    let paper: serde_json::Value = serde_json::from_slice(&paper.stdout).unwrap();
    assert_eq!(paper["substeps"], 1);
    let states = paper["trajectory"].as_array().unwrap().len();
    assert!((1..=10).contains(&states), "{states} states");
    if paper["failure"]["stage"] != "seqik" {
        assert_eq!(states, 10);
    }
    // The same arm with the base inside the cabinet: rejected at placement.
    let inside = format!(
        "{},{},0.5",
        object.face.center.x - object.face.normal.x * 0.3,
        object.face.center.y - object.face.normal.y * 0.3
    );
    let out = mpao(&[
        "check",
        "--world",
        dir.to_str().unwrap(),
        "--object",
        &object.id,
        "--base",
        &inside,
        "--arm",
        &arm,
        "--json",
    ]);
    let rec: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rec["feasible"], false);
    assert_eq!(rec["failure"]["stage"], "base_placement", "{rec}");
    // Malformed candidates.
    for (flag, value, needle) in [
        ("--arm", "1,2,3", "expected 7"),
        ("--base", "1,x,0.5", "not a number"),
        ("--base", "1,1,-0.5", "height"),
    ] {
        let mut a: Vec<&str> = vec![
            "check",
            "--world",
            dir.to_str().unwrap(),
            "--object",
            &object.id,
            "--base",
            &base,
            "--arm",
            &arm,
        ];
        let i = a.iter().position(|s| *s == flag).unwrap();
        a[i + 1] = value;
        let out = mpao(&a);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = mpao(&[
        "check",
        "--world",
        dir.to_str().unwrap(),
        "--object",
        "nope",
        "--base",
        &base,
        "--arm",
        &arm,
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn render_writes_rgb_depth_ids_and_camera() {
    let dir = temp("render");
    generate("small", "2", &dir);
    let world = mpao_world::io::load_world(&dir).unwrap();
    let out = dir.join("views");
    let render = |id: &str, n: &str| {
        mpao(&[
            "render",
            "--world",
            dir.to_str().unwrap(),
            "--object",
            id,
            "--views",
            n,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // Some fronts cannot be seen from anywhere a camera may stand (a corner, a bin in front):
    // most must be, and each seen one gets all four files.
    let ids: Vec<&str> = world.scenes[0]
        .objects
        .iter()
        .map(|o| o.id.as_str())
        .collect();
    let viewable: Vec<&str> = ids
        .iter()
        .copied()
        .filter(|id| render(id, "2").status.success())
        .collect();
    assert!(
        viewable.len() * 2 > ids.len(),
        "only {} of {} objects viewable",
        viewable.len(),
        ids.len()
    );
    let object = viewable[0];
    for suffix in ["rgb.png", "depth.png", "ids.png", "camera.json"] {
        assert!(
            out.join(format!("{object}_view0_{suffix}")).exists(),
            "{suffix}"
        );
    }
    let cam: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join(format!("{object}_view0_camera.json"))).unwrap(),
    )
    .unwrap();
    assert_eq!(cam["width"], 320);
    assert_eq!(render("nope", "1").status.code(), Some(2));
}

#[test]
fn annotate_lift_recovers_the_object_from_a_rendered_view() {
    let dir = temp("lift");
    generate("small", "2", &dir);
    let world = mpao_world::io::load_world(&dir).unwrap();
    let out = dir.join("views");
    let scene = &world.scenes[0];
    let gt = scene
        .objects
        .iter()
        .find(|o| {
            o.articulation == mpao_world::ArticulationType::Prismatic
                && mpao(&[
                    "render",
                    "--world",
                    dir.to_str().unwrap(),
                    "--object",
                    &o.id,
                    "--views",
                    "1",
                    "--out",
                    out.to_str().unwrap(),
                ])
                .status
                .success()
        })
        .expect("a viewable drawer");
    let cam_json: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join(format!("{}_view0_camera.json", gt.id))).unwrap(),
    )
    .unwrap();
    let rows: Vec<Vec<f64>> =
        serde_json::from_value(cam_json["scene_from_camera"]["rotation"].clone()).unwrap();
    let t: Vec<f64> =
        serde_json::from_value(cam_json["scene_from_camera"]["translation"].clone()).unwrap();
    let r = nalgebra::Matrix3::from_fn(|i, j| rows[i][j]);
    let f = |k: &str| cam_json[k].as_f64().unwrap();
    let project = |p: &nalgebra::Vector3<f64>| {
        let c = r.transpose() * (p - nalgebra::Vector3::new(t[0], t[1], t[2]));
        [f("fx") * c.x / c.z + f("cx"), f("fy") * c.y / c.z + f("cy")]
    };
    let annotation = serde_json::json!({
        "category": gt.category, "articulation": gt.articulation,
        "face_polygon": gt.face.corners().iter().map(project).collect::<Vec<_>>(),
        "handle": project(&gt.handle.position),
    });
    let ann_path = dir.join("annotation.json");
    std::fs::write(&ann_path, annotation.to_string()).unwrap();
    let depth = out.join(format!("{}_view0_depth.png", gt.id));
    let camera = out.join(format!("{}_view0_camera.json", gt.id));
    let o = mpao(&[
        "annotate",
        "lift",
        "--annotation",
        ann_path.to_str().unwrap(),
        "--depth",
        depth.to_str().unwrap(),
        "--camera",
        camera.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lifted: mpao_world::ArticulatedObject = serde_json::from_slice(&o.stdout).unwrap();
    // Depth is quantised to millimetres in the PNG: centimetre agreement.
    assert!(
        (lifted.face.center - gt.face.center).norm() < 0.01,
        "{:?} vs {:?}",
        lifted.face.center,
        gt.face.center
    );
    assert!((lifted.handle.position - gt.handle.position).norm() < 0.01);
    assert!(lifted.face.normal.dot(&gt.face.normal) > 0.999);
    std::fs::write(
        &ann_path,
        r#"{"category":"drawer","articulation":"prismatic","face_polygon":[[1,1]],"handle":[2,2]}"#,
    )
    .unwrap();
    let o = mpao(&[
        "annotate",
        "lift",
        "--annotation",
        ann_path.to_str().unwrap(),
        "--depth",
        depth.to_str().unwrap(),
        "--camera",
        camera.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("face_polygon"));
}

#[test]
fn an_imported_scan_runs_through_the_checks_like_the_scene_it_came_from() {
    // The "scan" is a generated scene's own mesh; its objects come back as lifted JSON.
    let dir = temp("import-src");
    generate("small", "4", &dir);
    let world = mpao_world::io::load_world(&dir).unwrap();
    let scene = &world.scenes[0];
    let objects = dir.join("objects.json");
    std::fs::write(&objects, serde_json::to_string(&scene.objects).unwrap()).unwrap();
    let imported = temp("import-out");
    let mesh = dir.join("scenes/s000/static.obj");
    let import = |extra: &[&str]| {
        let args = [
            "world",
            "import",
            "--mesh",
            mesh.to_str().unwrap(),
            "--objects",
            objects.to_str().unwrap(),
            "--out",
            imported.to_str().unwrap(),
        ];
        mpao(&[&args[..], extra].concat())
    };
    let o = import(&[]);
    // The small preset's lid (seed 4, s000_o008) opens 6° past where it meets its tank: the
    // import refuses it, naming both, unless asked to cut the range back.
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("s000_o008 (toilet_lid): its part meets static element")
            && stderr.contains("--cap-ranges"),
        "{stderr}"
    );
    let o = import(&["--cap-ranges"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("capped the range of s000_o008"));
    let scan = mpao_world::io::load_world(&imported).unwrap();
    assert_eq!(scan.scenes[0].objects.len(), scene.objects.len());
    // A candidate that opens a drawer in the generated scene opens it in the scan too.
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let (index, object) = scene
        .objects
        .iter()
        .enumerate()
        .find(|(_, o)| o.articulation == mpao_world::ArticulationType::Prismatic)
        .unwrap();
    let target = mpao_search::search::TargetScene::new(scene, index);
    let theta = mpao_search::theta::ThetaSet {
        arms: mpao_search::theta::random_arm_pool(&chain, 10, 0),
        provenance: "test".into(),
        ..Default::default()
    };
    let labeler = target.labeler(&chain, &model, &theta);
    let (found, _) = labeler.first_feasible(&mpao_search::search::fixed_order(0));
    let candidate = theta.candidate(object, found.expect("a feasible candidate").0);
    let base = format!("{},{},{}", candidate.x, candidate.y, candidate.height);
    let arm = candidate
        .arm
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let id = format!("s000_o{index:03}");
    let o = mpao(&[
        "check",
        "--world",
        imported.to_str().unwrap(),
        "--object",
        &id,
        "--base",
        &base,
        "--arm",
        &arm,
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rec: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rec["feasible"], true, "{rec}");
    // Bad meshes: an unknown extension and a truncated PLY.
    let bad = dir.join("scan.fbx");
    std::fs::write(&bad, b"Kaydara").unwrap();
    let o = mpao(&[
        "world",
        "import",
        "--mesh",
        bad.to_str().unwrap(),
        "--objects",
        objects.to_str().unwrap(),
        "--out",
        imported.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("GLB, OBJ, PLY or STL"));
    let glb = dir.join("scan.glb");
    std::fs::write(&glb, b"glTF\x02\0\0\0").unwrap();
    let o = mpao(&[
        "world",
        "import",
        "--mesh",
        glb.to_str().unwrap(),
        "--objects",
        objects.to_str().unwrap(),
        "--out",
        imported.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("scan.glb"));
    let ply = dir.join("scan.ply");
    std::fs::write(&ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n").unwrap();
    let o = mpao(&[
        "world",
        "import",
        "--mesh",
        ply.to_str().unwrap(),
        "--objects",
        objects.to_str().unwrap(),
        "--out",
        imported.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("truncated"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn rrt_baseline_reports_a_table_ii_row_per_type() {
    let dir = temp("rrt");
    generate("small", "4", &dir);
    let o = mpao(&[
        "baseline",
        "rrt",
        "--world",
        dir.to_str().unwrap(),
        "--split",
        "train",
        "--budget",
        "0.3",
        "--objects",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["rows"].as_array().unwrap().len(), 4);
    let objects = doc["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 4);
    for r in objects {
        // A plan that passes the metric must have been planned, and its deviations within 1 cm.
        if r["success"] == true {
            assert_eq!(r["planned"], true);
            assert!(r["translation_deviation"].as_f64().unwrap() <= 0.01);
        }
        assert!(r["seconds"].as_f64().unwrap() < 5.0);
    }
    let o = mpao(&[
        "baseline",
        "rrt",
        "--world",
        dir.to_str().unwrap(),
        "--budget",
        "-1",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
