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

use super::seqik::{decode_and_check, SeqikOutput, SeqikProblem};

/// Arguments of `mpao demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Random θ0 to decode per problem, to show how often a random strategy works.
    #[arg(long, default_value_t = 1000)]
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
                .map(|j| rng.random_range(j.lower..=j.upper))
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
    let world_part = if args.builtin_only {
        None
    } else {
        Some(world_search(&args)?)
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({ "problems": results, "world": world_part })
            )?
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
        println!(
            "\nreport (Table II, Fig. 5, the test scene): {}",
            w.report_dir
        );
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
    let chain = panda::chain(panda::TCP_LINK)?;
    let model = mpao_check::SphereModel::panda(&chain)?;
    let (theta, _) = select_theta(&chain, &model, &world, 20, 8, 0, &|| {});
    mpao_world::io::write_atomic(
        &world_dir.join("theta.json"),
        serde_json::to_string_pretty(&theta)?.as_bytes(),
    )?;
    let start = std::time::Instant::now();
    let results = search_split(
        &chain,
        &model,
        &world,
        mpao_world::Split::Test,
        &theta,
        &fixed_order(0),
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
        table_markdown: super::search::table_two_markdown(&rows),
        table_ii: rows,
    })
}
