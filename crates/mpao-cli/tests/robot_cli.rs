//! End-to-end: a robot that is not the Panda through the real binary — `robot import` from its
//! URDF, then `theta select`, `label`, `train` and `plan` on the `small` preset with it — and the
//! errors for mixed robots, unreadable meshes and a tip off the chain.

use std::path::{Path, PathBuf};

mod common;

use common::{full_search_ceiling, mpao, ok, s, small_world};
use nalgebra::Vector3;

fn workdir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("mpao_e2e_robot_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

fn fails_saying(args: &[&str], says: &[&str]) {
    let out = mpao(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    for s in says {
        assert!(err.contains(s), "{args:?}: {err:?} does not say {s:?}");
    }
}

/// `mpao robot import` of a shipped robot's URDF and SRDF (paths under `robots/`) into `out`:
/// the summary it prints.
fn import(urdf: &str, srdf: &str, root: &str, tip: &str, out: &Path) -> serde_json::Value {
    let (urdf, srdf) = (robots().join(urdf), robots().join(srdf));
    serde_json::from_str(&ok(&mpao(&[
        "robot",
        "import",
        "--urdf",
        s(&urdf),
        "--root",
        root,
        "--tip",
        tip,
        "--srdf",
        s(&srdf),
        "--out",
        s(out),
    ])))
    .unwrap()
}

#[test]
fn baxter_s_arm_labels_trains_and_plans_on_the_small_world() {
    let d = workdir("baxter");
    let (robot, world, labels, model) = (d.join("r"), d.join("w"), d.join("l"), d.join("m"));
    let summary = import(
        "baxter/baxter.urdf",
        "baxter/baxter.srdf",
        "right_arm_mount",
        "right_gripper",
        &robot,
    );
    assert_eq!(summary["robot"], "baxter");
    assert_eq!(summary["dof"], 7);
    // The arm's cylinders, covered to within a few millimetres.
    assert!(summary["coverage_error_m"].as_f64().unwrap() < 0.005);
    // The fingers hang off the gripper: they may touch the handle.
    let grasp: Vec<&str> = summary["grasp_links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(grasp.contains(&"r_gripper_l_finger_tip"), "{grasp:?}");
    small_world("0", &world);
    ok(&mpao(&[
        "theta",
        "select",
        "--world",
        s(&world),
        "--robot",
        s(&robot),
    ]));
    // The robot's Θ is its own file: the Panda's theta.json is not touched.
    assert!(world.join("theta-baxter.json").exists());
    assert!(!world.join("theta.json").exists());
    ok(&mpao(&[
        "label",
        "--world",
        s(&world),
        "--out",
        s(&labels),
        "--robot",
        s(&robot),
    ]));
    ok(&mpao(&[
        "train",
        "--data",
        s(&labels),
        "--out",
        s(&model),
        "--epochs",
        "1",
        "--views",
        "1",
    ]));
    let plan: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        "s003_o007",
        "--model",
        s(&model),
        "--robot",
        s(&robot),
        "--json",
    ])))
    .unwrap();
    assert_eq!(plan["found"], true);
    assert_eq!(plan["full_check_feasible"], true);
    // robot.json states no finger stroke, so the plan records no opening.
    assert!(plan["finger_opening_m"].is_null(), "{plan}");
    assert!(plan["trajectory"]
        .as_array()
        .unwrap()
        .iter()
        .all(|q| q.as_array().unwrap().len() == 7));

    // The evaluation runs every method with the robot; its curves stay under the full search's
    // ceiling, which is the robot's own labels.
    let report = d.join("e");
    let curves: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "eval",
        "--world",
        s(&world),
        "--model",
        s(&model),
        "--robot",
        s(&robot),
        "--methods",
        "mpao,random,ik-init",
        "--per-type",
        "2",
        "--max-tries",
        "10",
        "--out",
        s(&report),
        "--json",
    ])))
    .unwrap();
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("eval.json")).unwrap()).unwrap();
    let solved_by_search = full["full_search"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["feasible"] == true)
        .count();
    assert!(solved_by_search > 0);
    for c in curves.as_array().unwrap() {
        let t = c["articulation"].as_str().unwrap();
        let ceiling = full_search_ceiling(&full, t);
        let last = c["success_percent"].as_array().unwrap()[9]
            .as_f64()
            .unwrap();
        assert!(last <= ceiling + 1e-9, "{t}: {last} above {ceiling}");
    }

    // Robots are never mixed: the model and the labels name theirs and the one asked for.
    let plan_args = [
        "plan",
        "--world",
        s(&world),
        "--object",
        "s003_o007",
        "--model",
        s(&model),
    ];
    fails_saying(&plan_args, &["robot baxter", "the built-in Panda"]);
    fails_saying(
        &["label", "--world", s(&world), "--out", s(&labels)],
        &["manifest.json", "robot baxter", "the built-in Panda"],
    );
    let shipped_plan = [
        "plan",
        "--world",
        s(&world),
        "--object",
        "s003_o007",
        "--robot",
        s(&robot),
    ];
    fails_saying(&shipped_plan, &["the built-in Panda", "robot baxter"]);
}

/// Every point of a dense grid on each triangle of the UR5's collision meshes lies within the
/// coverage error `robot import` states (plus 1 mm) of a sphere of its link.
#[test]
fn the_ur5_s_stl_meshes_are_covered_to_the_stated_distance() {
    let d = workdir("ur5");
    let robot = d.join("r");
    let summary = import(
        "ur5/ur5_gripper.urdf",
        "ur5/ur5_gripper.srdf",
        "base_link",
        "tcp",
        &robot,
    );
    assert_eq!(summary["dof"], 6);
    let stated = summary["coverage_error_m"].as_f64().unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(robot.join("robot.json")).unwrap()).unwrap();
    // The UR5's links with meshes are on the chain and have no collision origin: the spheres are
    // in the mesh's own frame.
    for (link, mesh) in [
        ("shoulder_link", "shoulder.stl"),
        ("upper_arm_link", "upperarm.stl"),
        ("forearm_link", "forearm.stl"),
        ("wrist_1_link", "wrist1.stl"),
    ] {
        let spheres: Vec<(Vector3<f64>, f64)> = file["spheres"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["link"] == link)
            .unwrap()["spheres"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let v: Vec<f64> = serde_json::from_value(s.clone()).unwrap();
                (Vector3::new(v[0], v[1], v[2]), v[3])
            })
            .collect();
        let path = robots().join("ur5/meshes").join(mesh);
        let triangles =
            mpao_world::mesh_stl::read_stl(&std::fs::read(&path).unwrap(), &path).unwrap();
        let mut worst: f64 = 0.0;
        for [a, b, c] in &triangles {
            for i in 0..=8 {
                for j in 0..=8 - i {
                    let (u, v) = (i as f64 / 8.0, j as f64 / 8.0);
                    let p = a + (b - a) * u + (c - a) * v;
                    let outside = spheres
                        .iter()
                        .map(|(centre, r)| (p - centre).norm() - r)
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(outside);
                }
            }
        }
        assert!(
            worst <= stated + 0.001,
            "{link}: a point of {mesh} lies {worst} m outside its spheres (stated {stated})"
        );
    }
}

#[test]
fn unreadable_meshes_and_a_tip_off_the_chain_are_named() {
    let d = workdir("bad");
    let urdf = robots().join("ur5/ur5_gripper.urdf");
    let out = d.join("r");
    fails_saying(
        &[
            "robot",
            "import",
            "--urdf",
            s(&urdf),
            "--tip",
            "claw",
            "--out",
            s(&out),
        ],
        &["--urdf", "claw", "tool0"],
    );
    // A collision mesh that is missing, and one in COLLADA, which is not read.
    let text = std::fs::read_to_string(&urdf).unwrap();
    for (mesh, says) in [
        (
            "meshes/nowhere.stl",
            vec!["link forearm_link", "meshes/nowhere.stl", "not found"],
        ),
        (
            "meshes/forearm.dae",
            vec!["link forearm_link", "COLLADA", "tools/convert_dae.py"],
        ),
    ] {
        std::fs::create_dir_all(d.join("meshes")).unwrap();
        std::fs::write(d.join("meshes/forearm.dae"), b"<COLLADA/>").unwrap();
        for f in ["base", "shoulder", "upperarm", "wrist1", "wrist2", "wrist3"] {
            let name = format!("meshes/{f}.stl");
            std::fs::copy(robots().join("ur5").join(&name), d.join(&name)).unwrap();
        }
        let bad = d.join("bad.urdf");
        std::fs::write(&bad, text.replace("meshes/forearm.stl", mesh)).unwrap();
        fails_saying(
            &[
                "robot",
                "import",
                "--urdf",
                s(&bad),
                "--tip",
                "tcp",
                "--out",
                s(&out),
            ],
            &says,
        );
    }
    assert!(
        !out.join("robot.json").exists(),
        "nothing is written on an error"
    );
    // A plain URDF where a robot directory is needed names what would be accepted.
    fails_saying(
        &[
            "label",
            "--world",
            s(&d),
            "--out",
            s(&d.join("l")),
            "--robot",
            s(&urdf),
        ],
        &["--robot", "robot directory", "mpao robot import"],
    );
}

/// The built-in Panda written as a robot directory (`mpao robot export`) checks as the built-in
/// Panda does (that it records no robot is `mpao_check::robot`'s unit test).
#[test]
fn the_exported_panda_is_the_built_in_panda() {
    let d = workdir("panda");
    let (robot, world) = (d.join("r"), d.join("w"));
    ok(&mpao(&["robot", "export", "--out", s(&robot)]));
    assert!(robot.join("robot.json").exists() && robot.join("robot.urdf").exists());
    small_world("0", &world);
    let check = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "check",
            "--world",
            s(&world),
            "--object",
            "s003_o007",
            "--base",
            "2.33,0.82,0.5",
            "--arm=0,-0.785,0,-2.356,0,1.571,0.785",
            "--json",
        ];
        args.extend_from_slice(extra);
        let mut v: serde_json::Value = serde_json::from_str(&ok(&mpao(&args))).unwrap();
        v.as_object_mut().unwrap().remove("micros");
        v
    };
    assert_eq!(check(&["--robot", s(&robot)]), check(&[]));
}
