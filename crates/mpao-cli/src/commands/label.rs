//! `mpao label`: decode and check all 7040 candidates of every object into a dataset, resumable
//! and shardable; `mpao label merge` combines the per-object files.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_search::dataset;
use mpao_search::job::{LabelEvent, LabelJob, LabelSettings, Shard};
use mpao_world::io::load_world;

use super::progress::bar;
use crate::robot_arg::RobotDirArg;

/// Arguments of `mpao label`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct LabelArgs {
    #[command(subcommand)]
    pub(crate) command: Option<LabelCommand>,
    #[command(flatten)]
    pub(crate) run: LabelRunArgs,
}

/// `mpao label` subcommands.
#[derive(Subcommand, Debug)]
pub enum LabelCommand {
    /// Combine the per-object files of DATA into DATA/labels.safetensors.
    Merge(MergeArgs),
    /// Share of candidates per failure reason and articulation type, for one split.
    Stats(StatsArgs),
}

/// Arguments of `mpao label stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// World directory the dataset was made from.
    #[arg(long)]
    world: PathBuf,
    /// Dataset directory.
    #[arg(long)]
    out: PathBuf,
    /// Split to summarise.
    #[arg(long, default_value = "test")]
    split: String,
}

/// Arguments of `mpao label merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Dataset directory.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of a labelling run.
#[derive(Args, Debug)]
pub struct LabelRunArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: Option<PathBuf>,
    /// Dataset directory (created; a rerun resumes where a killed run stopped).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Label only shard I of N (objects whose index modulo N is I), e.g. `--shard 3/16`.
    #[arg(long, value_name = "I/N", default_value = "0/1", value_parser = Shard::parse)]
    pub(crate) shard: Shard,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = super::count_in(1, 1024))]
    pub(crate) threads: Option<usize>,
    /// Skip the early rejections (slower; the same feasible/infeasible labels, but a rejected
    /// candidate records the stage where its full decode failed instead of the early reason).
    #[arg(long)]
    pub(crate) no_early_rejection: bool,
    /// SeqIK's IK solves per interval between waypoints (1: the paper's SeqIK, one state per
    /// waypoint); recorded in the manifest.
    #[arg(long, default_value_t = mpao_decode::DEFAULT_SUBSTEPS, value_parser = super::parse_substeps)]
    pub(crate) seqik_substeps: usize,
    /// Whether the base moves during execution (holonomic: whole-body SeqIK, the base column
    /// checked where it moves); recorded in the manifest, and models trained on the labels
    /// decode with it.
    #[arg(long, value_enum, default_value_t)]
    pub(crate) base_motion: super::BaseMotionArg,
    /// The robot labelled with (its Θ is the world's `theta-NAME.json`); recorded in the manifest.
    #[command(flatten)]
    pub(crate) robot: RobotDirArg,
}

/// Runs `mpao label …`.
pub fn run(args: LabelArgs) -> Result<()> {
    match args.command {
        Some(LabelCommand::Merge(m)) => {
            let n = dataset::merge(&m.out)?;
            eprintln!(
                "merged {n} objects into {}",
                m.out.join("labels.safetensors").display()
            );
            return Ok(());
        }
        Some(LabelCommand::Stats(st)) => return stats(&st),
        None => {}
    }
    let a = args.run;
    let (Some(world_dir), Some(out)) = (a.world, a.out) else {
        bail!("mpao label needs --world DIR and --out DATA (or the `merge` subcommand)");
    };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        pool = pool.num_threads(t);
    }
    let pool = pool.build().context("starting worker threads")?;
    let robot = a.robot.load()?;
    let world = load_world(&world_dir)
        .with_context(|| format!("loading the world in {}", world_dir.display()))?;
    let theta = super::world_theta(&robot, &world, &world_dir)?;
    let settings = LabelSettings {
        substeps: a.seqik_substeps,
        early_rejection: !a.no_early_rejection,
        base_motion: a.base_motion.motion(),
    };
    let job = LabelJob::prepare(&world, &world_dir, &theta, &out, a.shard, settings)?;
    let mut pb = None;
    let mut times = Vec::new();
    let start = Instant::now();
    pool.install(|| {
        job.run(&robot, |event| match event {
            LabelEvent::Start { todo, in_shard } => {
                eprintln!(
                    "labelling {todo} of {in_shard} objects in shard {}/{} ({} already done), {} threads",
                    a.shard.index,
                    a.shard.count,
                    in_shard - todo,
                    rayon::current_num_threads()
                );
                pb = Some(bar(todo as u64, "label"));
            }
            LabelEvent::Labelled { seconds, .. } => {
                times.push(seconds);
                pb.iter().for_each(|b| b.inc(1));
            }
            LabelEvent::SkippedDoneElsewhere { .. } => pb.iter().for_each(|b| b.inc(1)),
        })
    })?;
    pb.iter().for_each(|b| b.finish_and_clear());
    times.sort_by(f64::total_cmp);
    if !times.is_empty() {
        eprintln!(
            "labelled {} objects × 7040 candidates in {:.1} s: median {:.3} s per object, {:.1} µs per candidate",
            times.len(),
            start.elapsed().as_secs_f64(),
            times[times.len() / 2],
            1e6 * times.iter().sum::<f64>() / (times.len() * 7040) as f64
        );
    }
    Ok(())
}

fn stats(a: &StatsArgs) -> Result<()> {
    let Some(split) = mpao_world::Split::parse(&a.split) else {
        bail!("--split {:?}: expected train, val or test", a.split);
    };
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let stats = mpao_search::label_stats::label_stats(&world, &a.world, split, &a.out)?;
    print!("{}", stats.markdown());
    Ok(())
}
