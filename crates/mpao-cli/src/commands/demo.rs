//! `mpao demo`: the main job on the embedded default. For now it decodes the built-in drawer
//! pull and door swing with SeqIK+θ0, checks both plans with the paper's metric, and shows how
//! much θ0 matters by decoding a batch of random θ0 for each.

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
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "problems": results }))?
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
