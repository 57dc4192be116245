//! `mpao baseline ladder`: the complete Cartesian-path planner on a split, as the ceiling beside
//! Table II.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Result};
use clap::Args;
use mpao_plan::ladder::{plan_objects, summarize, BaseGrid, LadderSettings};
use mpao_search::search::fixed_order;

use super::progress::bar;

/// Arguments of `mpao baseline ladder`.
#[derive(Args, Debug)]
pub struct LadderArgs {
    /// World directory (with theta.json, or `mpao theta select` runs first).
    #[arg(long)]
    world: PathBuf,
    /// Split.
    #[arg(long, default_value = "test")]
    split: String,
    /// At most N objects per articulation type, spread evenly over each type (default: all).
    #[arg(long, value_parser = super::count_in(1, 1_000_000), conflicts_with = "object")]
    per_type: Option<usize>,
    /// Only these objects (ids of the split; repeat the flag for more).
    #[arg(long)]
    object: Vec<String>,
    /// Whether the base moves during execution: the ladder plans with it fixed.
    #[arg(long, value_enum, default_value_t)]
    base_motion: super::BaseMotionArg,
    /// What the base is checked as: the column, or nothing (the floating arm).
    #[arg(long, value_enum, default_value_t)]
    base_model: super::BaseModelArg,
    /// Base placements: Θ's grid, or `fine` (Θ's cells and the ones halfway between, 5 cm).
    #[arg(long, default_value = "theta")]
    bases: String,
    /// Grasps tried at each base: as the object states it, or both it and the grasp turned half
    /// a turn about the approach axis (the Panda's fingers are the same under that turn).
    #[arg(long, default_value = "both")]
    grasps: String,
    /// Rungs per interval between waypoints (3: one per SeqIK state).
    #[arg(long, default_value_t = LadderSettings::default().substeps, value_parser = super::count_in(1, 12))]
    substeps: usize,
    /// Values the redundancy joint is locked at in a sweep.
    #[arg(long, default_value_t = LadderSettings::default().redundancy_steps, value_parser = super::count_in(1, 256))]
    redundancy_steps: usize,
    /// Random IK seeds per locked value.
    #[arg(long, default_value_t = LadderSettings::default().sweep_attempts, value_parser = super::count_in(1, 64))]
    sweep_attempts: usize,
    /// A sweep at every N-th rung (0: the first rung only).
    #[arg(long, default_value_t = LadderSettings::default().sweep_every, value_parser = super::count_in(0, 1200))]
    sweep_every: usize,
    /// Vertices kept per rung besides SeqIK's own states.
    #[arg(long, default_value_t = LadderSettings::default().max_vertices, value_parser = super::count_in(1, 4096))]
    max_vertices: usize,
    /// Wall-clock budget per object (s).
    #[arg(long, default_value_t = LadderSettings::default().budget.as_secs_f64(), value_parser = super::finite_in(0.01, 3600.0))]
    budget: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

/// The settings the flags give.
fn settings(a: &LadderArgs) -> Result<LadderSettings> {
    if a.base_motion != super::BaseMotionArg::Fixed {
        bail!(
            "--base-motion {}: the ladder plans with the base fixed during the motion; use --base-model floating for the arm without a base body",
            a.base_motion.motion().as_str()
        );
    }
    let grasp_symmetry = match a.grasps.as_str() {
        "stated" => false,
        "both" => true,
        other => bail!("--grasps {other:?}: expected stated or both"),
    };
    let Some(bases) = BaseGrid::parse(&a.bases) else {
        bail!("--bases {:?}: expected theta or fine", a.bases);
    };
    Ok(LadderSettings {
        substeps: a.substeps,
        redundancy_steps: a.redundancy_steps,
        sweep_attempts: a.sweep_attempts,
        sweep_every: a.sweep_every,
        max_vertices: a.max_vertices,
        bases,
        base_model: a.base_model.model(),
        grasp_symmetry,
        budget: Duration::from_secs_f64(a.budget),
        ..LadderSettings::default()
    })
}

/// Runs `mpao baseline ladder`.
pub fn run(a: LadderArgs) -> Result<()> {
    let settings = settings(&a)?;
    let (split, world) = super::split_and_world(&a.split, &a.world)?;
    let robot = a.robot.load()?;
    let mut objects = mpao_eval::sample_per_type(&world, split, a.per_type.unwrap_or(usize::MAX));
    if !a.object.is_empty() {
        for id in &a.object {
            if !objects
                .iter()
                .any(|&(si, oi)| &world.scenes[si].objects[oi].id == id)
            {
                bail!(
                    "--object {id:?}: no such object in the {} split of {}",
                    a.split,
                    a.world.display()
                );
            }
        }
        objects.retain(|&(si, oi)| a.object.contains(&world.scenes[si].objects[oi].id));
    }
    let theta = super::world_theta(&robot, &world, &a.world)?;
    let pb = bar(objects.len() as u64, "ladder");
    let results = plan_objects(
        &robot,
        &world,
        &objects,
        &theta,
        &fixed_order(0),
        &settings,
        &|| pb.inc(1),
    );
    pb.finish_and_clear();
    let types = summarize(&results);
    if a.json {
        let out = serde_json::json!({
            "planner": "ladder",
            "robot": robot.file.name,
            "split": a.split,
            "settings": settings,
            "types": types,
            "results": results,
        });
        println!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    println!(
        "ladder: {} rungs per path ({} per waypoint interval), redundancy swept at {} values × {} seeds, ≤ {} vertices per rung, bases {}, grasps {}, base {}, budget {} s per object\n",
        results.first().map_or(0, |r| r.rungs),
        settings.substeps,
        settings.redundancy_steps,
        settings.sweep_attempts,
        settings.max_vertices,
        a.bases,
        a.grasps,
        settings.base_model.as_str(),
        a.budget
    );
    println!("| Articulation type | Objects | Solved | Solved (%) | Median time per object (s) |\n|---|---|---|---|---|");
    for (t, s) in &types.0 {
        println!(
            "| {} | {} | {} | {:.1} | {:.3} |",
            t.as_str(),
            s.objects,
            s.solved,
            s.solved_percent,
            s.median_seconds
        );
    }
    Ok(())
}
