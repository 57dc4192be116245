//! `mpao demo`: the main job on the embedded default. It decodes the built-in drawer pull and
//! door swing with SeqIK+θ0 and shows how much θ0 matters by decoding random θ0 for each; then it
//! generates the `small` ArtObjSim world, chooses Θ, runs the full-information search on its test
//! split, and writes Table II, Fig. 5 and a picture of the test scene under `--out`.

use anyhow::Result;
use clap::Args;
use mpao_decode::builtin::{panda_door, panda_drawer, DecodeProblem};
use mpao_decode::PlanTolerances;
use mpao_robot::panda;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use mpao_decode::SeqikProblem;

use super::seqik::{decode_and_check, SeqikOutput};

/// Arguments of `mpao demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Random θ0 to decode per problem, to show how often a random strategy works.
    #[arg(long, default_value_t = 1000, value_parser = super::count_in(0, 1_000_000))]
    random_theta0: usize,
    /// Seed of the random θ0.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON instead of a report.
    #[arg(long)]
    json: bool,
    /// Where the world and the report go.
    #[arg(long, default_value = "mpao-demo")]
    out: std::path::PathBuf,
    /// Seed of the generated world.
    #[arg(long, default_value_t = 0)]
    world_seed: u64,
    /// Only the built-in problems (no world, no search).
    #[arg(long)]
    builtin_only: bool,
    /// Epochs of the short training of the ranking network.
    #[arg(long, default_value_t = 8, value_parser = super::count_in(1, 10_000))]
    epochs: usize,
    /// Training views per object.
    #[arg(long, default_value_t = 6, value_parser = super::count_in(1, 64))]
    train_views: usize,
    /// Only the built-in problems and the `small` world (no paper-scale part).
    #[arg(long)]
    quick: bool,
    /// Test objects per articulation type in the paper-scale part.
    #[arg(long, default_value_t = 20, value_parser = super::count_in(1, 10_000))]
    per_type: usize,
}

#[derive(Serialize)]
struct DemoProblemResult {
    name: &'static str,
    builtin_theta0: SeqikOutput,
    random_theta0_tried: usize,
    random_theta0_successes: usize,
    random_theta0_median_micros: f64,
}

/// Runs `mpao demo`.
pub fn run(args: DemoArgs) -> Result<()> {
    let chain = panda::chain(panda::TCP_LINK)?;
    let mut results = Vec::new();
    for problem in [panda_drawer(), panda_door()] {
        let seqik_problem = to_seqik(&problem, problem.theta0.clone());
        let builtin = decode_and_check(&chain, &seqik_problem);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed);
        let mut successes = 0;
        let mut micros = Vec::with_capacity(args.random_theta0);
        for _ in 0..args.random_theta0 {
            let theta0 = chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.sampling_range()))
                .collect();
            let out = decode_and_check(&chain, &to_seqik(&problem, theta0));
            successes += usize::from(out.success);
            micros.push(out.micros);
        }
        micros.sort_by(f64::total_cmp);
        results.push(DemoProblemResult {
            name: problem.name,
            builtin_theta0: builtin,
            random_theta0_tried: args.random_theta0,
            random_theta0_successes: successes,
            random_theta0_median_micros: micros.get(micros.len() / 2).copied().unwrap_or(f64::NAN),
        });
    }
    let (world_part, learned) = if args.builtin_only {
        (None, None)
    } else {
        let w = world_search(&args)?;
        let l = learn(&args, &w)?;
        (Some(w), Some(l))
    };
    let paper = if args.builtin_only || args.quick {
        None
    } else {
        Some(super::demo_paper::paper_scale(&args.out, args.per_type)?)
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "problems": results, "world": world_part, "mpao": learned, "paper_scale": paper
            }))?
        );
        return Ok(());
    }
    println!("mpao demo: SeqIK+θ0 on the built-in problems (Franka Panda, 10 waypoints, metric 0.01 m / 0.01 rad)\n");
    for r in &results {
        let b = &r.builtin_theta0;
        println!("{}:", r.name);
        println!(
            "  built-in θ0: {} in {:.0} µs; {} densified states, max deviation {:.4} m / {:.4} rad, goal error {:.1e} m",
            if b.success { "plan passes" } else { "plan FAILS" },
            b.micros,
            b.densified_states,
            b.max_translation_deviation_m,
            b.max_rotation_deviation_rad,
            b.goal_translation_error_m.unwrap_or(f64::NAN),
        );
        if let Some(f) = &b.failure {
            println!("  failure: {f}");
        }
        println!(
            "  random θ0: {}/{} decode into passing plans ({:.1}%), median {:.0} µs per decode + check",
            r.random_theta0_successes,
            r.random_theta0_tried,
            100.0 * r.random_theta0_successes as f64 / r.random_theta0_tried.max(1) as f64,
            r.random_theta0_median_micros,
        );
    }
    if let Some(w) = &world_part {
        println!("\nArtObjSim `small` world (seed {}) in {}: {} scenes, {} objects; full-information search on its test split ({} objects) in {:.1} s:\n", args.world_seed, w.world_dir, w.scenes, w.objects, w.test_objects, w.search_seconds);
        print!("{}", w.table_markdown);
    }
    if let Some(l) = &learned {
        println!("\nMPAO on the same test split: labels for all {} objects, {} epochs of training ({:.0} s), then every method's queries (first plan passing the partial-observation check, judged in the full scene):\n", l.labelled_objects, args.epochs, l.train_seconds);
        for line in l.summary.lines() {
            println!("  {line}");
        }
        if let Some(reason) = l
            .detected
            .as_ref()
            .and_then(|d| d.detection_failure.as_ref())
        {
            println!("\nplanned from a detection: {reason}");
        } else if let Some(d) = &l.detected {
            let error = d.detection.as_ref().map_or(String::new(), |s| {
                format!(", waypoints {:.1} cm off", 100.0 * s.waypoint_error_m)
            });
            println!(
                "\nplanned from a detection (no annotation): {} detected as {}{error}; plan found: {}, feasible in the full scene: {}",
                d.object,
                d.detection
                    .as_ref()
                    .map_or("nothing", |s| s.articulation.as_str()),
                d.found,
                d.full_check_feasible.map_or("—".into(), |f| f.to_string())
            );
        }
        println!("\nreport (Table II, Fig. 5, Fig. 6, training curves, ranking heat map, a returned plan, a plan from a detection): {}/README.md", l.report_dir);
    }
    if let Some(p) = &paper {
        println!("\nThe shipped model at paper scale: the `paper` preset (seed 0) in {}, {} test objects ({} per type), MPAO against its ablation and a random order ({:.0} s):\n", p.world_dir, p.objects, p.per_type, p.eval_seconds);
        for line in summary(&p.curves).lines() {
            println!("  {line}");
        }
        match &p.pictured_object {
            Some(id) => println!(
                "\nreport (Fig. 6 at paper scale, one door query {id} drawn): {}/README.md",
                p.report_dir
            ),
            None => println!(
                "\nreport (Fig. 6 at paper scale): {}/README.md",
                p.report_dir
            ),
        }
    }
    if results.iter().any(|r| !r.builtin_theta0.success) {
        anyhow::bail!("a built-in problem did not decode into a passing plan");
    }
    Ok(())
}

fn to_seqik(problem: &DecodeProblem, theta0: Vec<f64>) -> SeqikProblem {
    SeqikProblem {
        theta0,
        path: problem.path.clone(),
        waypoints: problem.path.waypoints(problem.waypoints),
        tolerances: PlanTolerances::default(),
        substeps: mpao_decode::DEFAULT_SUBSTEPS,
    }
}

#[derive(Serialize)]
struct WorldPart {
    world_dir: String,
    report_dir: String,
    scenes: usize,
    objects: usize,
    test_objects: usize,
    search_seconds: f64,
    table_ii: Vec<mpao_search::search::TableTwoRow>,
    #[serde(skip)]
    table_markdown: String,
}

/// The world half of the demo: generate, choose Θ, search the test split, write the report.
fn world_search(args: &DemoArgs) -> Result<WorldPart> {
    use anyhow::Context;
    use mpao_search::search::{fixed_order, search_split, select_theta, table_two};
    let world_dir = args.out.join("world");
    let report_dir = args.out.join("report");
    let world =
        mpao_world::generate::generate_world(mpao_world::generate::Preset::Small, args.world_seed);
    mpao_world::io::save_world(&world, &world_dir)
        .with_context(|| format!("writing {}", world_dir.display()))?;
    let robot = mpao_check::Robot::panda()?;
    let (chain, model) = (&robot.chain, &robot.spheres);
    let (theta, _) = select_theta(&robot, &world, 20, 8, 0, &|| {});
    mpao_world::io::write_atomic(
        &world_dir.join("theta.json"),
        serde_json::to_string_pretty(&theta)?.as_bytes(),
    )?;
    let start = std::time::Instant::now();
    let results = search_split(
        chain,
        model,
        &world,
        mpao_world::Split::Test,
        &theta,
        &fixed_order(0),
        &mpao_search::search::Decoding::fixed(mpao_decode::DEFAULT_SUBSTEPS),
        &|| {},
    );
    let search_seconds = start.elapsed().as_secs_f64();
    let rows = table_two(&results);
    let command = format!(
        "mpao demo --out {} --world-seed {}",
        args.out.display(),
        args.world_seed
    );
    super::search::write_report(
        &report_dir,
        mpao_world::Split::Test,
        &rows,
        &results,
        &command,
    )?;
    if let Some(scene) = world
        .scenes
        .iter()
        .find(|s| s.split == mpao_world::Split::Test)
    {
        mpao_render::render_overview(scene, &report_dir.join("test_scene.png"), 1600, 800)?;
    }
    let stats = mpao_world::stats::world_stats(&world);
    Ok(WorldPart {
        world_dir: world_dir.display().to_string(),
        report_dir: report_dir.display().to_string(),
        scenes: stats.total.scenes,
        objects: stats.total.objects,
        test_objects: results.len(),
        search_seconds,
        table_markdown: mpao_eval::report::table_two_markdown(&rows),
        table_ii: rows,
    })
}

#[derive(Serialize)]
struct LearnedPart {
    labelled_objects: usize,
    model_dir: String,
    report_dir: String,
    train_seconds: f64,
    eval_seconds: f64,
    curves: Vec<mpao_eval::report::Curve>,
    pictured_object: Option<String>,
    /// One test drawer planned from the geometric detector's answer instead of the annotation.
    detected: Option<DetectedQuery>,
    #[serde(skip)]
    summary: String,
}

/// The demo's query planned from a detection.
#[derive(serde::Serialize)]
struct DetectedQuery {
    object: String,
    detection: Option<mpao_query::query::DetectionSummary>,
    found: bool,
    full_check_feasible: Option<bool>,
    max_translation_deviation_m: Option<f64>,
    /// Why the detector found nothing, when it did not.
    detection_failure: Option<String>,
}

/// The first test drawer planned from what the geometric detector finds at its marker: the
/// detection drawn over the view, the plan's pictures in `dir`.
fn detected_query(
    world: &mpao_world::World,
    theta: &mpao_search::theta::ThetaSet,
    ranker: &mpao_rank::ranker::Ranker,
    dir: &std::path::Path,
) -> Result<Option<DetectedQuery>> {
    let Some(object) = world
        .scenes
        .iter()
        .filter(|s| s.split == mpao_world::Split::Test)
        .flat_map(|s| &s.objects)
        .find(|o| o.articulation == mpao_world::ArticulationType::Prismatic)
    else {
        return Ok(None);
    };
    let settings = mpao_query::QuerySettings {
        detect: Some(&mpao_perceive::Detector::Geometric),
        ..mpao_query::QuerySettings::default()
    };
    let run = match mpao_query::run_query(world, theta, ranker, &object.id, settings) {
        Err(mpao_query::QueryError::Detect(e)) => {
            return Ok(Some(DetectedQuery {
                object: object.id.clone(),
                detection: None,
                found: false,
                full_check_feasible: None,
                max_translation_deviation_m: None,
                detection_failure: Some(mpao_world::error::with_causes(&e)),
            }))
        }
        other => other?,
    };
    super::plan::write_query_pictures(&run, &mpao_check::Robot::panda()?, world, dir)?;
    let frame = mpao_perceive::Frame::of_view(&run.view);
    let found = mpao_perceive::geometric::detect(&frame, run.view.handle_pixel, &object.id)?;
    mpao_perceive::picture::write(&frame, &found, &dir.join("detection.png"))?;
    let out = run.output;
    Ok(Some(DetectedQuery {
        object: out.object,
        detection: out.detection,
        found: out.plan.found,
        full_check_feasible: out.full_check_feasible,
        max_translation_deviation_m: out.max_translation_deviation_m,
        detection_failure: None,
    }))
}

/// The learning half of the demo: label the world, train f briefly, evaluate every method on the
/// test split, draw one returned plan, and write the report.
fn learn(args: &DemoArgs, w: &WorldPart) -> Result<LearnedPart> {
    use std::path::PathBuf;
    let world_dir = PathBuf::from(&w.world_dir);
    let report_dir = PathBuf::from(&w.report_dir);
    let labels_dir = args.out.join("labels");
    let model_dir = args.out.join("model");
    let world = mpao_world::io::load_world(&world_dir)?;
    label_world(&world, &world_dir, &labels_dir)?;
    let t = std::time::Instant::now();
    let labels = mpao_search::dataset::LabelSet::open(&labels_dir, &world_dir)?;
    let settings = mpao_rank::train_job::RankingSettings {
        config: mpao_rank::model::RankNetConfig::cpu_default(),
        options: mpao_rank::train::TrainOptions {
            epochs: args.epochs,
            // BCE alone: on the small preset's 20 training objects the listwise term pulls the
            // ranking away from the prior faster than the images can justify (drawers within
            // 10 tries: 1/3 with it, 3/3 without).
            listwise_weight: 0.0,
            ..mpao_rank::train::TrainOptions::default()
        },
        views: args.train_views,
        init_weights: None,
        stop: None,
    };
    let mut pb = None;
    mpao_rank::train_job::train_ranking(
        &world,
        &labels,
        &labels_dir,
        &model_dir,
        &settings,
        &|| {},
        &mut |e| {
            if let mpao_rank::train_job::JobEvent::Train(e) = e {
                super::train::show_train_event(&mut pb, e);
            }
        },
    )?;
    let train_seconds = t.elapsed().as_secs_f64();
    let eval_dir = report_dir.join("eval");
    let request = mpao_eval::EvalRequest {
        model: Some(model_dir.clone()),
        ..mpao_eval::EvalRequest::new(&world_dir, mpao_world::Split::Test, eval_dir)
    };
    let report = super::eval::evaluate_and_report(&request, &Default::default())?;
    // Picture one returned plan: the first test object MPAO solved.
    let theta = super::world_theta(&mpao_check::Robot::panda()?, &world, &world_dir)?;
    let ranker = mpao_rank::ranker::Ranker::load(&model_dir)?;
    let pictured = report
        .results
        .iter()
        .find(|r| r.method == mpao_eval::Method::Mpao && r.success)
        .map(|r| r.object.clone());
    let plan_dir = report_dir.join("plan");
    if let Some(id) = &pictured {
        let run = mpao_query::run_query(
            &world,
            &theta,
            &ranker,
            id,
            mpao_query::QuerySettings::default(),
        )?;
        super::plan::write_query_pictures(&run, &mpao_check::Robot::panda()?, &world, &plan_dir)?;
    }
    let detected = detected_query(&world, &theta, &ranker, &report_dir.join("detected"))?;
    let mut md = String::from("# mpao demo report\n\n");
    md.push_str(&format!(
        "Made by `mpao demo --out {} --world-seed {} --epochs {} --train-views {}` on the `small` ArtObjSim preset.\n\n",
        args.out.display(), args.world_seed, args.epochs, args.train_views
    ));
    md.push_str(
        "![test scene](test_scene.png)\n\n## Full-information search (Table II, Fig. 5)\n\n",
    );
    md.push_str("### Table II on split `test`\n\n");
    md.push_str(&w.table_markdown);
    md.push_str("\n\n![Fig. 5](fig5.png)\n\n## Training of the ranking network\n\n");
    md.push_str("![loss](../model/loss.png)\n\n![validation](../model/val_success.png)\n\n");
    md.push_str(&mpao_eval::report::markdown_at(
        &report.curves,
        &report.full,
        &report.command,
        2,
    ));
    for t in mpao_world::ArticulationType::reported(report.curves.iter().map(|c| c.articulation)) {
        md.push_str(&format!("![{0}](eval/fig6_{0}.png)\n", t.as_str()));
    }
    if let Some(id) = &pictured {
        md.push_str(&format!("\n## One MPAO query: {id}\n\nThe view the network saw (red marker on the handle), its ranking over the base grid (paper Fig. 7b), the returned plan at four states (Fig. 7c–e; the robot drawn as its collision spheres) and what the robot knew when it checked the plans (the depth image's voxels in grey, the base support under surfaces seen from above in amber, the returned base column in blue):\n\n![view](plan/view_rgb.png) ![heat map](plan/ranking_heatmap.png)\n\n![plan](plan/plan_states.png)\n\n![observation](plan/observation.png)\n"));
    }
    if let Some(d) = detected.as_ref().filter(|d| d.detection.is_some()) {
        let figures = d.detection.as_ref().map_or(String::new(), |s| {
            format!(
                "the detector took it for a {} ({}), its waypoints {:.1} cm from the annotation's on average; ",
                s.category.as_str(),
                s.articulation.as_str(),
                100.0 * s.waypoint_error_m
            )
        });
        md.push_str(&format!(
            "\n## Planned from a detection: {}\n\nThe same query, but the target is what the geometric detector finds at the marker (face green, handle red; docs/perception.md), not the world's annotation: {figures}plan found: {}, feasible in the full scene: {}, largest distance from the true task path {}.\n\n![detection](detected/detection.png) ![plan](detected/plan_states.png)\n",
            d.object,
            d.found,
            d.full_check_feasible.map_or("—".into(), |f| f.to_string()),
            d.max_translation_deviation_m.map_or("—".into(), |m| format!("{:.1} mm", 1e3 * m)),
        ));
    }
    mpao_world::io::write_atomic(&report_dir.join("README.md"), md.as_bytes())?;
    let summary = summary(&report.curves);
    Ok(LearnedPart {
        labelled_objects: w.objects,
        model_dir: model_dir.display().to_string(),
        report_dir: report_dir.display().to_string(),
        train_seconds,
        eval_seconds: report.seconds,
        curves: report.curves,
        pictured_object: pictured,
        detected,
        summary,
    })
}

/// One line per method and type: success within 1, 10 and 100 tries.
fn summary(curves: &[mpao_eval::report::Curve]) -> String {
    curves
        .iter()
        .map(|c| {
            format!(
                "{:<18} {:<15} success within 1 / 10 / 100 tries: {:5.1} / {:5.1} / {:5.1} %\n",
                c.method.label(),
                c.articulation.as_str(),
                mpao_eval::report::at(c, 1),
                mpao_eval::report::at(c, 10),
                mpao_eval::report::at(c, 100)
            )
        })
        .collect()
}

/// Labels every candidate of every object of `world` (in `world_dir`, with its `theta.json`) into
/// `labels_dir`, with a progress bar.
fn label_world(
    world: &mpao_world::World,
    world_dir: &std::path::Path,
    labels_dir: &std::path::Path,
) -> Result<()> {
    use mpao_search::job::{LabelEvent, LabelJob, LabelSettings, Shard};
    let theta = mpao_search::theta::ThetaSet::read(&world_dir.join("theta.json"), panda::DOF)?;
    let settings = LabelSettings {
        substeps: mpao_decode::DEFAULT_SUBSTEPS,
        early_rejection: true,
        base_motion: mpao_decode::whole_body::BaseMotion::Fixed,
    };
    let job = LabelJob::prepare(world, world_dir, &theta, labels_dir, Shard::ALL, settings)?;
    let robot = mpao_check::Robot::panda()?;
    let mut pb = None;
    job.run(&robot, |event| match event {
        LabelEvent::Start { todo, .. } => pb = Some(super::progress::bar(todo as u64, "label")),
        _ => pb.iter().for_each(|b| b.inc(1)),
    })?;
    pb.iter().for_each(|b| b.finish_and_clear());
    Ok(())
}
