//! End-to-end: the MPAO chain through the real binary — label, train (and resume), plan, eval —
//! on the `small` preset, plus the errors a user gets for bad model files.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

use common::{full_search_ceiling, mpao, ok, s, small_world};

fn workdir() -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao_e2e_mpao");
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The `small` world (seed 0) and its labels, made once per test binary and only read after.
fn labelled_small_world() -> &'static (PathBuf, PathBuf) {
    static LABELLED: std::sync::OnceLock<(PathBuf, PathBuf)> = std::sync::OnceLock::new();
    LABELLED.get_or_init(|| {
        let d = common::temp("labelled");
        let (world, labels) = (d.join("w"), d.join("l"));
        small_world("0", &world);
        ok(&mpao(&["label", "--world", s(&world), "--out", s(&labels)]));
        (world, labels)
    })
}

#[test]
fn label_train_plan_eval_on_the_small_world() {
    let d = workdir();
    let (world, labels) = labelled_small_world().clone();
    let (model, report) = (d.join("m"), d.join("r"));
    // The manifest records the world, so --world is optional for training.
    let train = |epochs: &str| {
        mpao(&[
            "train",
            "--data",
            s(&labels),
            "--out",
            s(&model),
            "--epochs",
            epochs,
            "--views",
            "1",
            "--json",
        ])
    };
    let one: serde_json::Value = serde_json::from_str(&ok(&train("1"))).unwrap();
    assert_eq!(one.as_array().unwrap().len(), 1);
    // Asking for two epochs resumes from the checkpoint: epoch 1 is kept, epoch 2 is added.
    let two: serde_json::Value = serde_json::from_str(&ok(&train("2"))).unwrap();
    let two = two.as_array().unwrap();
    assert_eq!(two.len(), 2);
    assert_eq!(two[0], one[0]);
    for f in [
        "model.safetensors",
        "model.json",
        "prior.json",
        "task_prior.json",
        "loss.png",
        "metrics.csv",
    ] {
        assert!(model.join(f).exists(), "{f} missing");
    }
    let prior: Vec<f64> =
        serde_json::from_str(&std::fs::read_to_string(model.join("prior.json")).unwrap()).unwrap();
    assert_eq!(prior.len(), 7040);
    assert!(
        prior.iter().all(|&c| (0.0..=20.0).contains(&c)),
        "counts over 20 training objects"
    );
    // The task prior splits the same counts by task, and by task and handle band: each split
    // adds up to prior.json's.
    let tasks = mpao_rank::task_prior::TaskPrior::read(&model.join("task_prior.json")).unwrap();
    assert_eq!(tasks.objects, 20.0);
    assert_eq!(tasks.successes, prior);
    for split in [&tasks.tasks, &tasks.bands] {
        let objects: f64 = split.values().map(|(n, _)| n).sum();
        assert_eq!(objects, 20.0);
        for i in [0, 1234, 7039] {
            let sum: f64 = split.values().map(|(_, c)| c[i]).sum();
            assert_eq!(sum, prior[i], "candidate {i}");
        }
    }
    assert!(tasks.bands.len() >= tasks.tasks.len());

    // One query, judged in the full scene.
    let pictures = d.join("p");
    let plan_of = |extra: &[&str]| -> Output {
        let mut args = vec![
            "plan",
            "--world",
            s(&world),
            "--object",
            "s003_o007",
            "--model",
            s(&model),
        ];
        args.extend_from_slice(extra);
        mpao(&args)
    };
    let query = |extra: &[&str]| -> serde_json::Value {
        let with_json = [extra, &["--json"]].concat();
        serde_json::from_str(&ok(&plan_of(&with_json))).unwrap()
    };
    let plan = query(&["--out", s(&pictures)]);
    assert_eq!(plan["object"], "s003_o007");
    let tries = plan["tries"].as_u64().unwrap();
    assert!((1..=100).contains(&tries));
    // Candidates refused before decoding are looked at but are not tries.
    assert!(plan["examined"].as_u64().unwrap() >= tries);
    assert_eq!(plan["found"], true);
    assert_eq!(plan["substeps"], mpao_decode::DEFAULT_SUBSTEPS as u64);
    assert_eq!(
        plan["trajectory"].as_array().unwrap().len(),
        9 * mpao_decode::DEFAULT_SUBSTEPS + 1
    );
    assert!(plan["full_check_feasible"].is_boolean());
    assert!(d.join("p/plan_states.png").exists());
    assert!(d.join("p/observation.png").exists());
    assert_eq!(plan["base_support"], true);
    // The paper's internal check (no base support) is one flag away, and says so.
    let paper_check = query(&["--no-base-support"]);
    assert_eq!(paper_check["base_support"], false);
    assert_eq!(paper_check["object"], "s003_o007");
    assert!(d.join("p/ranking_heatmap.png").exists());
    assert!(plan["seconds"]["total"].as_f64().unwrap() > 0.0);
    assert!(plan["view_files"].is_null());

    // The same query from the view's files (what `--out` wrote): the same plan, at the same try.
    let prefix = pictures.join("view");
    let from_files = query(&["--rgbd", s(&prefix)]);
    for field in [
        "found",
        "tries",
        "examined",
        "candidate_index",
        "full_check_feasible",
    ] {
        assert_eq!(from_files[field], plan[field], "{field}");
    }
    assert_eq!(from_files["view_files"], s(&prefix));
    assert_eq!(from_files["target_from_annotation"], false);
    // A camera frame without instance ids: the target's pixels come from its annotation.
    let bare = d.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    for f in ["view_rgb.png", "view_depth.png", "view_camera.json"] {
        std::fs::copy(pictures.join(f), bare.join(f)).unwrap();
    }
    let annotated = query(&["--rgbd", s(&bare.join("view"))]);
    assert_eq!(annotated["target_from_annotation"], true);
    assert!(annotated["found"].is_boolean());
    // A malformed camera file is refused, naming the file and the field.
    let camera_path = bare.join("view_camera.json");
    let mut camera: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&camera_path).unwrap()).unwrap();
    camera["fx"] = (-1.0).into();
    std::fs::write(&camera_path, camera.to_string()).unwrap();
    let refused = plan_of(&["--rgbd", s(&bare.join("view"))]);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(
        message.contains("view_camera.json") && message.contains("fx"),
        "{message}"
    );

    // Evaluation: every method, curves non-decreasing in tries and never above full search.
    let curves: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "eval",
        "--world",
        s(&world),
        "--model",
        s(&model),
        "--max-tries",
        "20",
        "--methods",
        "mpao,mpao-image,no-nn,random,ik-init",
        "--out",
        s(&report),
        "--json",
    ])))
    .unwrap();
    let curves = curves.as_array().unwrap();
    // The paper's four types and the utility room's sliding panels.
    assert_eq!(curves.len(), 5 * 5, "5 methods × 5 types");
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("eval.json")).unwrap()).unwrap();
    for c in curves {
        let v: Vec<f64> = c["success_percent"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(v.len(), 20);
        assert!(v.windows(2).all(|w| w[0] <= w[1]), "{c}");
        // Counting every candidate looked at can only take more tries to the same plan.
        let looked_at = c["success_percent_examined"].as_array().unwrap();
        for (a, b) in looked_at.iter().zip(&v) {
            assert!(a.as_f64().unwrap() <= *b + 1e-9, "{c}");
        }
        let t = c["articulation"].as_str().unwrap();
        let ceiling = full_search_ceiling(&full, t);
        assert!(
            v[19] <= ceiling + 1e-9,
            "{t}: {} above full search {ceiling}",
            v[19]
        );
    }
    for r in full["results"].as_array().unwrap() {
        if let Some(tries) = r["tries"].as_u64() {
            assert!(r["examined"].as_u64().unwrap() >= tries, "{r}");
        }
    }
    for f in ["fig6.md", "fig6.csv", "fig6_prismatic.png"] {
        assert!(report.join(f).exists(), "{f} missing");
    }
    // The model records the decoder of its labels, and queries decode with it.
    let info_path = model.join("model.json");
    let mut info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&info_path).unwrap()).unwrap();
    let default = mpao_decode::DEFAULT_SUBSTEPS as u64;
    assert_eq!(info["options"]["seqik_substeps"], default);
    assert_eq!(full["seqik_substeps"], default);
    // A model trained on labels of the paper's SeqIK (`mpao label --seqik-substeps 1`).
    info["options"]["seqik_substeps"] = 1.into();
    std::fs::write(&info_path, serde_json::to_string(&info).unwrap()).unwrap();
    let paper = query(&["--out", s(&pictures)]);
    assert_eq!(paper["substeps"], 1);
    // Both queries find a plan for this object (deterministic: seeded training and views).
    assert_eq!(paper["found"], true);
    assert_eq!(paper["trajectory"].as_array().unwrap().len(), 10);
    // A model trained on labels with base motion (`mpao label --base-motion holonomic`): the
    // query decodes whole-body states and judges them with the moving column.
    info["options"]["seqik_substeps"] = default.into();
    info["options"]["base_motion"] = "holonomic".into();
    std::fs::write(&info_path, serde_json::to_string(&info).unwrap()).unwrap();
    let moving = query(&["--out", s(&pictures)]);
    assert_eq!(moving["base_motion"], "holonomic", "{moving}");
    assert_eq!(moving["found"], true, "{moving}");
    assert!(moving["full_check_feasible"].is_boolean());
    let states = moving["trajectory"].as_array().unwrap();
    assert!(states.iter().all(|q| q.as_array().unwrap().len() == 10));
    assert!(pictures.join("plan.glb").exists() && pictures.join("plan_states.png").exists());
    let refused = plan_of(&["--base-motion", "fixed"]);
    assert_eq!(refused.status.code(), Some(2));
    let e = String::from_utf8_lossy(&refused.stderr);
    assert!(
        e.contains("--base-motion fixed") && e.contains("holonomic"),
        "{e}"
    );
    let eval = mpao(&[
        "eval",
        "--world",
        s(&world),
        "--model",
        s(&model),
        "--methods",
        "mpao",
        "--per-type",
        "1",
        "--max-tries",
        "5",
        "--out",
        s(&report),
        "--base-motion",
        "fixed",
    ]);
    assert_eq!(eval.status.code(), Some(2));
    ok(&mpao(&[
        "eval",
        "--world",
        s(&world),
        "--model",
        s(&model),
        "--methods",
        "mpao,random",
        "--per-type",
        "1",
        "--max-tries",
        "5",
        "--out",
        s(&report),
    ]));
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("eval.json")).unwrap()).unwrap();
    assert_eq!(full["base_motion"], "holonomic");
    assert!(full["command"]
        .as_str()
        .unwrap()
        .ends_with("--base-motion holonomic"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_model_files_are_named_in_the_error() {
    let d = workdir().with_extension("bad");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let world = d.join("w");
    small_world("0", &world);
    // No model.json.
    let out = mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        "s003_o000",
        "--model",
        s(&d),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("model.json"), "{err}");
    // A truncated model.json.
    std::fs::write(
        d.join("model.json"),
        "{\"format\": \"mpao-ranknet\", \"config\": ",
    )
    .unwrap();
    let out = mpao(&[
        "plan",
        "--world",
        s(&world),
        "--object",
        "s003_o000",
        "--model",
        s(&d),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("model.json"));
    // A prior with a NaN, in a directory of priors only (no model.json).
    std::fs::remove_file(d.join("model.json")).unwrap();
    std::fs::write(d.join("prior.json"), "[1, 2, NaN]").unwrap();
    let out = mpao(&[
        "eval",
        "--world",
        s(&world),
        "--model",
        s(&d),
        "--methods",
        "no-nn",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("prior.json"));
    // Unknown object, unknown method.
    let out = mpao(&["eval", "--world", s(&world), "--methods", "mpao,teleport"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("teleport"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn crosscheck_problems_export_and_both_planner_variants_solve_them() {
    let d = workdir().with_extension("cc");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let problems = d.join("problems.json");
    ok(&mpao(&[
        "baseline",
        "crosscheck",
        "--export",
        s(&problems),
        "--count",
        "2",
    ]));
    // The export reproduces the problems the committed OMPL results were computed on.
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let committed = read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/results/ompl_crosscheck/problems.json"),
    );
    let exported = read(&problems);
    assert_eq!(
        exported["problems"].as_array().unwrap()[..],
        committed["problems"].as_array().unwrap()[..2]
    );
    for variant in ["projected", "tangent-bundle"] {
        let out: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
            "baseline",
            "crosscheck",
            "--problems",
            s(&problems),
            "--budget",
            "2",
            "--runs",
            "1",
            "--variant",
            variant,
            "--json",
        ])))
        .unwrap();
        let results = out["results"].as_array().unwrap();
        assert_eq!(results.len(), 2);
        for r in results {
            assert_eq!(r["success"], true, "{variant}: {r}");
            assert!(r["max_translation_deviation"].as_f64().unwrap() <= 0.01);
            assert!(r["max_rotation_deviation"].as_f64().unwrap() <= 0.01);
        }
    }
    // A malformed problem file names the file.
    std::fs::write(&problems, "[{\"name\": 3}]").unwrap();
    let out = mpao(&[
        "baseline",
        "crosscheck",
        "--problems",
        s(&problems),
        "--budget",
        "1",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("problems.json"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_imitation_baseline_trains_and_ranks_in_eval() {
    let d = common::temp("imitation");
    let (world, labels) = labelled_small_world().clone();
    let (model, report) = (d.join("m"), d.join("r"));
    let metrics: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
        "train",
        "--kind",
        "imitation",
        "--data",
        s(&labels),
        "--out",
        s(&model),
        "--epochs",
        "1",
        "--views",
        "1",
        "--json",
    ])))
    .unwrap();
    let epochs = metrics.as_array().unwrap();
    assert_eq!(epochs.len(), 1);
    let first = epochs[0]["val_first_error"].as_f64().unwrap();
    let best = epochs[0]["val_best_error"].as_f64().unwrap();
    // The best of the proposals is at least as close as the first-ranked one.
    assert!(best.is_finite() && best <= first, "{metrics}");
    for f in ["model.safetensors", "model.json", "loss.png"] {
        assert!(model.join(f).exists(), "{f} missing");
    }
    ok(&mpao(&[
        "eval",
        "--world",
        s(&world),
        "--imitation",
        s(&model),
        "--methods",
        "il,il-loose",
        "--per-type",
        "1",
        "--max-tries",
        "5",
        "--out",
        s(&report),
    ]));
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("eval.json")).unwrap()).unwrap();
    let methods: std::collections::BTreeSet<&str> = eval["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods.len(), 2, "{methods:?}");
    let _ = std::fs::remove_dir_all(&d);
}
