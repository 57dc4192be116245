//! `mpao theta select` and `mpao search`: choosing Θ's arm configurations, and full-information
//! search with Table II and Fig. 5.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_search::search::{
    fixed_order, search_split, table_two, Decoding, ObjectSearch, TableTwoRow, THETA_SELECTION,
};
use mpao_view::search_views::SearchViews;
use mpao_world::io::load_world;
use mpao_world::Split;

use super::progress::bar;
use crate::robot_arg::RobotDirArg;

/// `mpao theta` subcommands.
#[derive(Subcommand, Debug)]
pub enum ThetaCommand {
    /// Choose Θ's 10 arm configurations from 20 random ones by training successes; saves DIR/theta.json.
    Select(SelectArgs),
}

/// Arguments of `mpao theta select`.
#[derive(Args, Debug)]
pub struct SelectArgs {
    /// World directory.
    #[arg(long)]
    world: PathBuf,
    /// Random arm configurations to choose from.
    #[arg(long, default_value_t = THETA_SELECTION.pool, value_parser = super::count_in(mpao_search::theta::ARMS, 10_000))]
    pool: usize,
    /// Training objects (an even sample) to count successes on.
    #[arg(long, default_value_t = THETA_SELECTION.sample_objects, value_parser = super::count_in(1, 1_000_000))]
    objects: usize,
    /// Seed of the random configurations.
    #[arg(long, default_value_t = THETA_SELECTION.seed)]
    seed: u64,
    #[command(flatten)]
    robot: RobotDirArg,
}

/// Arguments of `mpao search`.
#[derive(Args, Debug)]
pub struct SearchArgs {
    /// World directory (with theta.json, or `mpao theta select` runs first).
    #[arg(long)]
    world: PathBuf,
    /// Split to search.
    #[arg(long, default_value = "test")]
    split: String,
    /// Write Table II (markdown + JSON) and Fig. 5 (PNG + CSV) into this directory.
    #[arg(long)]
    report: Option<PathBuf>,
    /// With `--report`: the 3D views (`plans/OBJECT/plan.glb`, `plan.html`, about 3 MB each)
    /// of the first N found plans in world order (0: none).
    #[arg(long, default_value_t = 20, value_parser = super::count_in(0, 1_000_000))]
    report_views: usize,
    /// Print JSON (Table II and per-object results) instead of markdown.
    #[arg(long)]
    json: bool,
    /// Seed of the fixed order in which Θ is tried.
    #[arg(long, default_value_t = 0)]
    order_seed: u64,
    /// SeqIK's IK solves per interval between waypoints (1: the paper's SeqIK), as in `mpao label`.
    #[arg(long, default_value_t = mpao_decode::DEFAULT_SUBSTEPS, value_parser = super::parse_substeps)]
    seqik_substeps: usize,
    /// Whether the base moves during execution (holonomic: whole-body SeqIK).
    #[arg(long, value_enum, default_value_t)]
    base_motion: super::BaseMotionArg,
    /// What the base is checked as: the column, or nothing (floating).
    #[arg(long, value_enum, default_value_t)]
    base_model: super::BaseModelArg,
    /// Grasps: as the object states it (the paper), or both it and, for objects no candidate
    /// solves, the grasp turned half a turn about the approach axis (Θ tried a second time).
    #[arg(long, default_value = "stated")]
    grasps: String,
    /// Base placements: Θ's grid (the paper), or `fine`: for objects none of Θ solves, Θ's arms
    /// again at the cells halfway between Θ's (5 cm), every height.
    #[arg(long, default_value = "theta")]
    bases: String,
    /// Gain of a null-space joint-limit avoidance in SeqIK's IK steps (0: the paper's plain step).
    #[arg(long, default_value_t = 0.0, value_parser = super::finite_in(0.0, 1.0))]
    seqik_joint_centering: f64,
    #[command(flatten)]
    robot: RobotDirArg,
}

/// Runs `mpao theta …`.
pub fn run_theta(command: ThetaCommand) -> Result<()> {
    match command {
        ThetaCommand::Select(a) => {
            let world = load_world(&a.world)
                .with_context(|| format!("loading the world in {}", a.world.display()))?;
            let robot = a.robot.load()?;
            let pb = bar(a.objects as u64, "theta select: training objects");
            let choice = mpao_rank::run_setup::select_and_save(
                &robot,
                &world,
                &a.world,
                (a.pool, a.objects, a.seed),
                &|| pb.inc(1),
            )?;
            pb.finish_and_clear();
            super::print_notes(&choice.notes);
            println!("{}", choice.theta.provenance);
            Ok(())
        }
    }
}

/// Runs `mpao search`.
pub fn run_search(a: SearchArgs) -> Result<()> {
    // Flags first: nothing is selected or written for a run that would be refused.
    let grasp_symmetry = match a.grasps.as_str() {
        "stated" => false,
        "both" => true,
        other => bail!("--grasps {other:?}: expected stated or both"),
    };
    let fine_bases = match a.bases.as_str() {
        "theta" => false,
        "fine" => true,
        other => bail!("--bases {other:?}: expected theta or fine"),
    };
    let (split, world) = super::split_and_world(&a.split, &a.world)?;
    let robot = a.robot.load()?;
    let theta = super::world_theta(&robot, &world, &a.world)?;
    let (chain, model) = (&robot.chain, &robot.spheres);
    let order = fixed_order(a.order_seed);
    let n: usize = world
        .scenes
        .iter()
        .filter(|s| s.split == split)
        .map(|s| s.objects.len())
        .sum();
    let pb = bar(n as u64, "search");
    let start = std::time::Instant::now();
    let whole_body = super::whole_body_chain(&robot, a.base_motion)?;
    let decoding = Decoding {
        substeps: a.seqik_substeps,
        whole_body: whole_body.as_ref(),
        base_model: a.base_model.model(),
        joint_centering: a.seqik_joint_centering,
        grasp_symmetry,
        fine_bases,
    };
    let results = search_split(
        chain,
        model,
        &world,
        split,
        &theta,
        &order,
        &decoding,
        &|| pb.inc(1),
    );
    pb.finish_and_clear();
    for refusal in results.iter().filter_map(|r| r.refused.as_deref()) {
        eprintln!("not searched: {refusal}");
    }
    let rows = table_two(&results);
    eprintln!(
        "searched {} objects in {:.1} s",
        results.len(),
        start.elapsed().as_secs_f64()
    );
    if let Some(dir) = &a.report {
        let command = format!(
            "mpao search --world {} --split {} --order-seed {} --seqik-substeps {} --base-motion {} --base-model {} --report {}",
            a.world.display(),
            a.split,
            a.order_seed,
            a.seqik_substeps,
            if whole_body.is_some() { "holonomic" } else { "fixed" },
            decoding.base_model.as_str(),
            dir.display()
        );
        write_report(dir, split, &rows, &results, &command)?;
        let views = SearchViews {
            world: &world,
            theta: &theta,
            robot: &robot,
            decoding,
        };
        let plans = dir.join("plans");
        let written = views
            .write(&plans, &results, a.report_views)
            .with_context(|| format!("writing the 3D views into {}", plans.display()))?;
        for view in &written {
            super::view::say_written(&view.dir, &view.summary, view.millis);
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({"split": split.as_str(), "table_ii": rows, "objects": results})
            )?
        );
    } else {
        print!("{}", mpao_eval::report::table_two_markdown(&rows));
    }
    Ok(())
}

/// Writes Table II and Fig. 5 of `results` into `dir` (`mpao_eval::table_two_report`) and says so.
fn write_report(
    dir: &Path,
    split: Split,
    rows: &[TableTwoRow],
    results: &[ObjectSearch],
    command: &str,
) -> Result<()> {
    mpao_eval::table_two_report::write_table_two(dir, split, rows, results, command)
        .with_context(|| format!("--report {}", dir.display()))?;
    eprintln!("wrote Table II and Fig. 5 to {}", dir.display());
    Ok(())
}
