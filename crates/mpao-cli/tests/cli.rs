//! End-to-end tests that drive the real `mpao` binary.

use std::process::Output;

mod common;

use common::mpao_with_stdin as mpao;

fn json_lines(out: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("stdout is JSON lines"))
        .collect()
}

mod robot_fk_ik {
    use super::*;

    #[test]
    fn fk_of_zero_config_is_the_closed_form_panda_stack() {
        let out = mpao(
            &["robot", "fk", "--link", "panda_link8"],
            "{\"q\":[0,0,0,0,0,0,0]}\n",
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rec = &json_lines(&out)[0];
        assert_eq!(rec["link"], "panda_link8");
        // At q = 0: x = a4 − a5 + a7 = 0.088, z = d1 + d3 + d5 − d_flange = 0.333 + 0.316 + 0.384 − 0.107.
        let t: Vec<f64> = rec["translation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!((t[0] - 0.088).abs() < 1e-12 && t[1].abs() < 1e-12, "{t:?}");
        assert!(
            (t[2] - (0.333 + 0.316 + 0.384 - 0.107)).abs() < 1e-12,
            "{t:?}"
        );
    }

    #[test]
    fn ik_solves_what_fk_reports_and_fk_confirms_it() {
        let fk = mpao(
            &["robot", "fk"],
            "{\"q\":[0.3,-0.5,0.2,-2.0,0.1,1.8,0.4]}\n{\"q\":[-1,0.2,0.5,-1.5,-0.3,2.5,-0.7]}\n",
        );
        let targets = String::from_utf8(fk.stdout).unwrap();
        let ik = mpao(&["robot", "ik", "--seed", "3"], &targets);
        assert!(ik.status.success());
        let solutions = json_lines(&ik);
        assert_eq!(solutions.len(), 2);
        for (sol, target) in solutions.iter().zip(targets.lines()) {
            assert_eq!(sol["converged"], true, "{sol}");
            assert!(sol["position_error_m"].as_f64().unwrap() <= 1e-5);
            assert!(sol["micros"].as_f64().unwrap() > 0.0);
            let again = mpao(&["robot", "fk"], &format!("{{\"q\":{}}}\n", sol["q"]));
            let pose = &json_lines(&again)[0];
            let want: serde_json::Value = serde_json::from_str(target).unwrap();
            for k in 0..3 {
                let d = pose["translation"][k].as_f64().unwrap()
                    - want["translation"][k].as_f64().unwrap();
                assert!(d.abs() <= 1e-5);
            }
        }
    }

    #[test]
    fn ik_with_unreachable_target_reports_null_q_and_a_reason() {
        let line = "{\"translation\":[3,0,0.5],\"rotation\":[[1,0,0],[0,1,0],[0,0,1]],\"q_seed\":[0,-0.785,0,-2.356,0,1.571,0.785]}\n";
        let out = mpao(&["robot", "ik", "--restarts", "2"], line);
        assert!(out.status.success());
        let rec = &json_lines(&out)[0];
        assert_eq!(rec["converged"], false);
        assert!(rec["q"].is_null());
        assert!(rec["failure"].is_string());
    }

    #[test]
    fn bad_lines_name_the_line_and_field_and_exit_nonzero() {
        let cases = [
            ("{\"q\":[0,0,0,0,0,0,0]}\n{\"q\":[0,0]}\n", "line 2", "`q`"),
            ("{\"q\":[0,0,0,\"a\",0,0,0]}\n", "line 1", "element 3"),
            ("not json\n", "line 1", "not valid JSON"),
            (
                "{\"x\":1}\n",
                "line 1",
                "field `x`: unknown field (known: q)",
            ),
            ("{}\n", "line 1", "missing"),
        ];
        for (input, line, field) in cases {
            let out = mpao(&["robot", "fk"], input);
            assert_eq!(out.status.code(), Some(2), "{input}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(line) && err.contains(field), "{input}: {err}");
        }
        let out = mpao(
            &["robot", "ik"],
            "{\"translation\":[0.5,0,0.5],\"rotation\":[[1,0,0],[0,1,0]]}\n",
        );
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("rotation"));
        let out = mpao(
            &["robot", "ik"],
            "{\"translation\":[500,0,0],\"rotation\":[[1,0,0],[0,1,0],[0,0,1]]}\n",
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains("metres"));
    }

    #[test]
    fn a_user_urdf_and_a_missing_one() {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao-cli");
        std::fs::create_dir_all(&dir).unwrap();
        let urdf = dir.join("arm.urdf");
        std::fs::write(&urdf, r#"<robot name="r"><link name="base"/><link name="tip"/>
            <joint name="j" type="prismatic"><parent link="base"/><child link="tip"/>
            <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#).unwrap();
        let out = mpao(
            &[
                "robot",
                "fk",
                "--robot",
                urdf.to_str().unwrap(),
                "--link",
                "tip",
            ],
            "{\"q\":[0.25]}\n",
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            json_lines(&out)[0]["translation"],
            serde_json::json!([0.25, 0.0, 1.0])
        );
        let out = mpao(&["robot", "fk", "--robot", "/nonexistent/x.urdf"], "");
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.urdf"));
    }
}

mod seqik_cli {
    use super::*;

    const DRAWER: &str = r#"{"theta0":[0,0,0,-1.9,0,3.4,0.785],
        "path":{"kind":"line","start":{"translation":[0.75,0,0.6],"rotation":[[0,0,1],[0,-1,0],[1,0,0]]},
                "direction":[-1,0,0],"length":0.3}}"#;

    #[test]
    fn drawer_problem_decodes_and_passes() {
        let out = mpao(&["seqik"], DRAWER);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rec = &json_lines(&out)[0];
        assert_eq!(rec["success"], true, "{rec}");
        // The default decodes 3 IK targets per interval: 9 · 3 + 1 states.
        assert_eq!(rec["substeps"], 3);
        assert_eq!(rec["trajectory"].as_array().unwrap().len(), 28);
        assert!(rec["densified_states"].as_u64().unwrap() > 10);
        assert!(rec["max_translation_deviation_m"].as_f64().unwrap() < 0.01);
        assert!(rec["failure"].is_null());
    }

    #[test]
    fn one_substep_is_the_papers_seqik_with_one_state_per_waypoint() {
        let plain = DRAWER.replacen("\"theta0\"", "\"substeps\":1,\"theta0\"", 1);
        let rec = &json_lines(&mpao(&["seqik"], &plain))[0];
        assert_eq!(rec["success"], true, "{rec}");
        assert_eq!(rec["substeps"], 1);
        assert_eq!(rec["trajectory"].as_array().unwrap().len(), 10);
    }

    #[test]
    fn tight_tolerance_turns_the_same_plan_into_a_path_deviation() {
        let strict = DRAWER.replacen(
            "\"theta0\"",
            "\"tolerances\":{\"path_translation\":1e-6},\"theta0\"",
            1,
        );
        let out = mpao(&["seqik"], &strict);
        let rec = &json_lines(&out)[0];
        assert_eq!(rec["success"], false);
        assert_eq!(rec["failure"]["stage"], "path_deviation", "{rec}");
    }

    /// The hand at the ready pose turns 90° about a vertical hinge 0.8 m to its left: the grasp
    /// ends 1.1 m out, beyond the Panda's reach, so only whole-body SeqIK opens it.
    #[test]
    fn a_door_beyond_the_arms_reach_opens_only_with_base_motion() {
        use mpao_robot::{panda, KinematicsData};
        let arm = panda::chain(panda::TCP_LINK).unwrap();
        let mut data = KinematicsData::new(&arm);
        arm.forward_kinematics(&mut data, &panda::READY);
        let start = data.tip();
        let t = start.translation.vector;
        let r = start.rotation.matrix();
        let rows: Vec<[f64; 3]> = (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect();
        let doc = serde_json::json!({
            "theta0": panda::READY.to_vec(),
            "path": {"kind": "arc",
                     "start": {"translation": [t.x, t.y, t.z], "rotation": rows},
                     "axis_point": [t.x, t.y + 0.8, t.z], "axis_direction": [0, 0, 1],
                     "angle": std::f64::consts::FRAC_PI_2}
        })
        .to_string();
        let fixed = &json_lines(&mpao(&["seqik"], &doc))[0];
        assert_eq!(fixed["success"], false, "{fixed}");
        assert_eq!(fixed["base_motion"], "fixed");
        let out = mpao(&["seqik", "--base-motion", "holonomic"], &doc);
        let moving = &json_lines(&out)[0];
        assert_eq!(moving["success"], true, "{moving}");
        assert_eq!(moving["base_motion"], "holonomic");
        let states = moving["trajectory"].as_array().unwrap();
        assert_eq!(states.len(), 28);
        // Each state is the base's move (x, y, heading) then the 7 joints; the base moved.
        assert!(states.iter().all(|q| q.as_array().unwrap().len() == 10));
        let last = states.last().unwrap().as_array().unwrap();
        let moved = last[0].as_f64().unwrap().hypot(last[1].as_f64().unwrap());
        assert!(moved > 0.1, "the base moved {moved} m");
        assert!(moving["max_translation_deviation_m"].as_f64().unwrap() < 0.01);
        let bad = mpao(&["seqik", "--base-motion", "sideways"], &doc);
        assert_eq!(bad.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&bad.stderr).contains("holonomic"));
    }

    #[test]
    fn malformed_problems_say_which_field() {
        for (doc, needle) in [
            (DRAWER.replace("\"length\":0.3", "\"length\":-1"), "length"),
            (DRAWER.replace("\"line\"", "\"spiral\""), "kind"),
            (
                DRAWER.replace("[0,0,0,-1.9,0,3.4,0.785]", "[0,0]"),
                "theta0",
            ),
            (DRAWER[..40].to_string(), "not valid JSON"),
            (
                DRAWER.replacen("\"theta0\"", "\"substeps\":0,\"theta0\"", 1),
                "substeps",
            ),
        ] {
            let out = mpao(&["seqik"], &doc);
            assert_eq!(out.status.code(), Some(2));
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(needle), "{needle}: {err}");
        }
    }
}

#[test]
fn demo_decodes_both_builtin_problems_searches_the_small_world_and_ranks_at_paper_scale() {
    let out_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao-demo");
    let _ = std::fs::remove_dir_all(&out_dir);
    let out = mpao(
        &[
            "demo",
            "--random-theta0",
            "20",
            "--json",
            "--out",
            out_dir.to_str().unwrap(),
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let problems = doc["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 2);
    for p in problems {
        assert_eq!(p["builtin_theta0"]["success"], true, "{p}");
        assert_eq!(p["random_theta0_tried"], 20);
    }
    // 40 objects of the paper's types and the utility room's 4 sliding panels.
    assert_eq!(doc["world"]["objects"], 44);
    let table = doc["world"]["table_ii"].as_array().unwrap();
    assert_eq!(table.len(), 5);
    assert_eq!(table[4]["articulation"], "sliding");
    assert_eq!(table[4]["objects"], 4);
    // The learning half: every object labelled, and every method's curve over each type of the
    // test split, success never above 100 % and never falling with more tries.
    let mpao = &doc["mpao"];
    assert_eq!(mpao["labelled_objects"], 44);
    let curves = mpao["curves"].as_array().unwrap();
    for method in ["mpao", "no_network", "random_order"] {
        let of: Vec<&serde_json::Value> = curves.iter().filter(|c| c["method"] == method).collect();
        assert_eq!(of.len(), 5, "{method}: a curve per type of the test split");
        for c in of {
            let s: Vec<f64> = c["success_percent"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            assert!(
                s.windows(2).all(|w| w[0] <= w[1]) && s.iter().all(|v| (0.0..=100.0).contains(v)),
                "{c}"
            );
        }
    }
    for f in [
        "eval/fig6.md",
        "eval/fig6_sliding.png",
        "plan/plan_states.png",
        "README.md",
    ] {
        assert!(out_dir.join("report").join(f).exists(), "{f}");
    }
    for f in [
        "table_ii.md",
        "table_ii.json",
        "fig5.png",
        "fig5.csv",
        "test_scene.png",
    ] {
        assert!(out_dir.join("report").join(f).exists(), "{f}");
    }
    // The paper-scale part: the shipped model ranks doors better than its ablation without the
    // network, within 1 and 10 tries, on 20 test doors.
    let paper = &doc["paper_scale"];
    assert_eq!(paper["objects"], 80);
    let at = |method: &str, k: usize| -> f64 {
        let c = paper["curves"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["method"] == method && c["articulation"] == "vertical_hinge")
            .unwrap_or_else(|| panic!("{method}: no door curve"));
        c["success_percent"][k - 1].as_f64().unwrap()
    };
    for k in [1, 10] {
        assert!(
            at("mpao", k) > at("no_network", k),
            "doors within {k}: {paper}"
        );
    }
    let door = paper["pictured_object"]
        .as_str()
        .expect("a door MPAO opened, drawn");
    assert!(door.starts_with('s'));
    for f in [
        "README.md",
        "eval/fig6.md",
        "door/plan_states.png",
        "door/ranking_heatmap.png",
    ] {
        assert!(out_dir.join("paper").join(f).exists(), "{f}");
    }
}

#[test]
fn plan_without_a_model_ranks_with_the_shipped_one_on_a_fresh_paper_world() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao-shipped-plan");
    let _ = std::fs::remove_dir_all(&dir);
    let world = dir.join("world");
    let w = world.to_str().unwrap();
    let out = mpao(
        &[
            "world", "generate", "--preset", "paper", "--seed", "0", "--out", w,
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A test-split door the demo draws; the world has no theta.json, the model brings its Θ.
    let out = mpao(
        &["plan", "--world", w, "--object", "s082_o020", "--json"],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(plan["object"], "s082_o020");
    assert_eq!(plan["full_check_feasible"], true, "{plan}");
    assert!(plan["tries"].as_u64().unwrap() >= 1);
    // The Panda's fingers open between their modelled closed width (1.8 cm) and the stroke.
    let opening = plan["finger_opening_m"].as_f64().unwrap();
    assert!((0.018..=0.08).contains(&opening), "{plan}");
    // Deviations carry their units; the old names answer the same for one release.
    let deviation = plan["max_translation_deviation_m"].as_f64().unwrap();
    assert!((0.0..=0.01).contains(&deviation), "{plan}");
    assert!(plan["max_rotation_deviation_rad"].as_f64().unwrap() <= 0.01);
    assert_eq!(
        plan["max_translation_deviation"],
        plan["max_translation_deviation_m"]
    );
    assert_eq!(
        plan["max_rotation_deviation"],
        plan["max_rotation_deviation_rad"]
    );
    assert_eq!(plan["base_motion"], "fixed");
    // `--base-motion holonomic` without a model ranks with the shipped model trained on labels
    // with base motion, and decodes with the base moving: a 122° microwave door.
    let out = mpao(
        &[
            "plan",
            "--world",
            w,
            "--object",
            "s082_o008",
            "--base-motion",
            "holonomic",
            "--json",
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let moving: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(moving["base_motion"], "holonomic", "{moving}");
    assert_eq!(
        moving["trajectory"][0].as_array().unwrap().len(),
        3 + 7,
        "whole-body states: the base's x, y, heading, then the arm"
    );
    assert!(
        !world.join("theta.json").exists(),
        "plan writes nothing into the world"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
