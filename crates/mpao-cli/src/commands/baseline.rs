//! `mpao baseline rrt|constrained`: the planning baselines on a split, as Table II rows;
//! `mpao baseline crosscheck`: the free-space problems of the OMPL cross-check
//! (`tools/ompl_crosscheck.py`), exported or planned with our constrained planner.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_plan::baseline::{rows, BaselineSettings, Method};
use mpao_plan::baseline_split::{method_name, rows_markdown, run_split};
use mpao_plan::constrained::{ConstrainedSettings, ConstrainedVariant};
use mpao_plan::crosscheck::CrosscheckProblems;
use mpao_plan::crosscheck_run::{outcomes_markdown, plan_problems, CrosscheckPlanner};
use mpao_plan::rrt::RrtSettings;
use mpao_robot::panda;
use mpao_world::io::load_world;
use mpao_world::Split;

use super::progress::bar;

/// `mpao baseline` subcommands.
#[derive(Subcommand, Debug)]
pub enum BaselineCommand {
    /// RRT-Connect in joint space between IK solutions of the first and last waypoints.
    Rrt(RrtArgs),
    /// RRT-Connect on the task manifold (projected or tangent bundle), first to last waypoint.
    Constrained(RrtArgs),
    /// Free-space drawer/door problems for the OMPL cross-check: export them, or plan them.
    Crosscheck(CrosscheckArgs),
    /// The complete Cartesian-path planner (ladder graph): the ceiling beside Table II.
    Ladder(super::ladder::LadderArgs),
}

/// Arguments of `mpao baseline crosscheck`.
#[derive(Args, Debug)]
pub struct CrosscheckArgs {
    /// Write the built-in free-space problems (JSON) to this file.
    #[arg(long, conflicts_with = "problems")]
    export: Option<PathBuf>,
    /// How many problems to export, alternating drawers and doors (at most 8).
    #[arg(long, default_value_t = 6, value_parser = super::count_in(1, 10_000))]
    count: usize,
    /// Plan the problems of this file (as written by `--export`).
    #[arg(long)]
    problems: Option<PathBuf>,
    /// Wall-clock budget per run (s).
    #[arg(long, default_value_t = 5.0, value_parser = super::finite_in(1e-3, 86_400.0))]
    budget: f64,
    /// Runs per problem (seeds 0…runs−1).
    #[arg(long, default_value_t = 1, value_parser = super::count_in(1, 10_000))]
    runs: usize,
    /// Edge walk: projected or tangent-bundle.
    #[arg(long, default_value = "projected")]
    variant: String,
    /// The planner: mpao's constrained RRT-Connect, or the ladder (`mpao baseline ladder`'s
    /// planner, from the problem's start configuration, its default resolution).
    #[arg(long, default_value = "constrained")]
    planner: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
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
    #[arg(long, default_value_t = 5.0, value_parser = super::finite_in(1e-3, 86_400.0))]
    budget: f64,
    /// Plan through all ten waypoints as intermediate goals (`rrt` only).
    #[arg(long)]
    through_waypoints: bool,
    /// Edge walk of `constrained`: projected or tangent-bundle.
    #[arg(long, default_value = "projected")]
    variant: String,
    /// Only the first N objects of the split (for quick runs).
    #[arg(long)]
    objects: Option<usize>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// The robot (a directory from `mpao robot import`; default: the built-in Panda).
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

fn parse_variant(name: &str) -> Result<ConstrainedVariant> {
    ConstrainedVariant::parse(name)
        .with_context(|| format!("--variant {name:?}: expected projected or tangent-bundle"))
}

/// Runs `mpao baseline …`.
pub fn run(command: BaselineCommand) -> Result<()> {
    let (a, constrained) = match command {
        BaselineCommand::Rrt(a) => (a, false),
        BaselineCommand::Constrained(a) => (a, true),
        BaselineCommand::Crosscheck(a) => return crosscheck(a),
        BaselineCommand::Ladder(a) => return super::ladder::run(a),
    };
    let variant = parse_variant(&a.variant)?;
    if !constrained && variant != ConstrainedVariant::Projected {
        bail!("--variant is for `mpao baseline constrained`");
    }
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
    let robot = a.robot.load()?;
    let theta = super::world_theta(&robot, &world, &a.world)?;
    let settings = BaselineSettings {
        budget: Duration::from_secs_f64(a.budget),
        method,
        rrt: RrtSettings::default(),
        constrained: ConstrainedSettings {
            variant,
            ..ConstrainedSettings::default()
        },
    };
    let n = mpao_rank::data::objects_of(&world, split).len();
    let pb = bar(a.objects.map_or(n, |k| k.min(n)) as u64, "baseline");
    let results = run_split(&world, split, &robot, &theta, &settings, a.objects, &|| {
        pb.inc(1)
    });
    pb.finish_and_clear();
    let table = rows(&results);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "method": method_name(&settings), "budget_s": a.budget, "rows": table, "objects": results
            }))?
        );
    } else {
        print!("{}", rows_markdown(&table));
    }
    Ok(())
}

/// `mpao baseline crosscheck`: export the free-space problems, or plan them with our planner.
fn crosscheck(a: CrosscheckArgs) -> Result<()> {
    let chain = panda::chain(panda::TCP_LINK)?;
    let Some(out) = &a.export else {
        return plan_crosscheck_problems(&a, &chain);
    };
    let file = CrosscheckProblems::builtin(&chain, a.count)?;
    std::fs::write(out, serde_json::to_string_pretty(&file)? + "\n")
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "wrote {} problems to {}",
        file.problems.len(),
        out.display()
    );
    Ok(())
}

/// `mpao baseline crosscheck --problems FILE`: our constrained or ladder planner on each problem.
fn plan_crosscheck_problems(a: &CrosscheckArgs, chain: &mpao_robot::SerialChain) -> Result<()> {
    let Some(path) = &a.problems else {
        bail!("give --export FILE or --problems FILE");
    };
    let variant = parse_variant(&a.variant)?;
    if !(a.budget.is_finite() && a.budget > 0.0) {
        bail!(
            "--budget {}: must be a positive number of seconds",
            a.budget
        );
    }
    if a.runs == 0 {
        bail!("--runs 0: at least one run");
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let file: CrosscheckProblems = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a crosscheck problem file", path.display()))?;
    let prepared = file
        .prepare(chain)
        .with_context(|| format!("{}", path.display()))?;
    let settings = ConstrainedSettings {
        variant,
        ..ConstrainedSettings::default()
    };
    let budget = Duration::from_secs_f64(a.budget);
    let planner = match a.planner.as_str() {
        "constrained" => CrosscheckPlanner::Constrained(settings),
        "ladder" => CrosscheckPlanner::Ladder(mpao_plan::ladder::LadderSettings::default()),
        other => bail!("--planner {other:?}: expected constrained or ladder"),
    };
    let ladder = match &planner {
        CrosscheckPlanner::Ladder(l) => Some(l),
        CrosscheckPlanner::Constrained(_) => None,
    };
    let results = plan_problems(chain, &prepared, &planner, budget, a.runs);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "planner": match &ladder {
                    Some(_) => "mpao ladder".to_string(),
                    None => format!("mpao constrained RRT-Connect ({})", variant.as_str()),
                },
                "ladder_settings": ladder,
                "variant": variant.as_str(),
                "budget_s": a.budget,
                "runs": a.runs,
                "collision_checks": "none (free space: only the task constraint)",
                "settings": {
                    "step": settings.step,
                    "delta": settings.delta,
                    "tolerance": settings.tolerance,
                    "lazy_tolerance": settings.lazy_tolerance,
                },
                "results": results,
            }))?
        );
        return Ok(());
    }
    print!("{}", outcomes_markdown(&results));
    Ok(())
}
