//! `mpao baseline rrt|constrained`: the planning baselines on a split, as Table II rows.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_check::SphereModel;
use mpao_plan::baseline::{rows, run_object, BaselineSettings, Method};
use mpao_plan::constrained::ConstrainedSettings;
use mpao_plan::rrt::RrtSettings;
use mpao_robot::panda;
use mpao_search::search::{fixed_order, scene_collider};
use mpao_world::io::load_world;
use mpao_world::Split;
use rayon::prelude::*;

use super::progress::bar;
use super::search::load_or_select_theta;

/// `mpao baseline` subcommands.
#[derive(Subcommand, Debug)]
pub enum BaselineCommand {
    /// RRT-Connect in joint space between IK solutions of the first and last waypoints.
    Rrt(RrtArgs),
    /// RRT-Connect on the task manifold (projected state space), first to last waypoint.
    Constrained(RrtArgs),
}

/// Arguments of `mpao baseline rrt`.
#[derive(Args, Debug)]
pub struct RrtArgs {
    /// World directory.
    #[arg(long)]
    world: PathBuf,
    /// Split.
    #[arg(long, default_value = "test")]
    split: String,
    /// Wall-clock budget per object (s).
    #[arg(long, default_value_t = 5.0)]
    budget: f64,
    /// Plan through all ten waypoints as intermediate goals (`rrt` only).
    #[arg(long)]
    through_waypoints: bool,
    /// Only the first N objects of the split (for quick runs).
    #[arg(long)]
    objects: Option<usize>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `mpao baseline …`.
pub fn run(command: BaselineCommand) -> Result<()> {
    let (a, constrained) = match command {
        BaselineCommand::Rrt(a) => (a, false),
        BaselineCommand::Constrained(a) => (a, true),
    };
    let method = match (constrained, a.through_waypoints) {
        (true, true) => bail!("--through-waypoints is for `mpao baseline rrt`"),
        (true, false) => Method::Constrained,
        (false, true) => Method::RrtThroughWaypoints,
        (false, false) => Method::Rrt,
    };
    let Some(split) = Split::parse(&a.split) else {
        bail!("--split {:?}: expected train, val or test", a.split);
    };
    if !(a.budget.is_finite() && a.budget > 0.0) {
        bail!(
            "--budget {}: must be a positive number of seconds",
            a.budget
        );
    }
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let theta = load_or_select_theta(&world, &a.world)?;
    let chain = panda::chain(panda::TCP_LINK)?;
    let model = SphereModel::panda(&chain)?;
    let scenes: Vec<_> = world.scenes.iter().filter(|s| s.split == split).collect();
    let colliders: Vec<_> = scenes.par_iter().map(|s| scene_collider(s)).collect();
    let mut jobs: Vec<(usize, usize)> = scenes
        .iter()
        .enumerate()
        .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
        .collect();
    if let Some(n) = a.objects {
        jobs.truncate(n);
    }
    let settings = BaselineSettings {
        budget: Duration::from_secs_f64(a.budget),
        method,
        rrt: RrtSettings::default(),
        constrained: ConstrainedSettings::default(),
    };
    let order = fixed_order(0);
    let pb = bar(jobs.len() as u64, "baseline");
    let results: Vec<_> = jobs
        .par_iter()
        .map(|&(si, oi)| {
            let r = run_object(
                &chain,
                &model,
                &colliders[si],
                scenes[si],
                &scenes[si].objects[oi],
                &theta,
                &order,
                &settings,
            );
            pb.inc(1);
            r
        })
        .collect();
    pb.finish_and_clear();
    let table = rows(&results);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({"method": match method { Method::Rrt => "rrt_connect", Method::RrtThroughWaypoints => "rrt_connect_waypoints", Method::Constrained => "constrained_projected" }, "budget_s": a.budget, "rows": table, "objects": results})
            )?
        );
        return Ok(());
    }
    println!("| Articulation type | Objects | Planned (%) | Success rate (%) | Translational deviation (m) | Rotational deviation (rad) | Time per object (s) |\n|---|---|---|---|---|---|---|");
    for r in &table {
        println!(
            "| {} | {} | {:.1} | {:.1} | {:.4} | {:.4} | {:.2} |",
            r.articulation.as_str(),
            r.objects,
            r.planned_percent,
            r.success_rate_percent,
            r.mean_translation_deviation_m,
            r.mean_rotation_deviation_rad,
            r.mean_seconds
        );
    }
    Ok(())
}
