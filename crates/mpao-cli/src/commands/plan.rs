//! `mpao plan`: one MPAO query — rank Θ from a view's RGB image, decode in ranking order, return
//! the first plan the view's partial observation accepts; then judge it in the full simulator.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_query::query::{run_query, QueryRun, QuerySettings};
use mpao_query::QueryError;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_render::view_files::write_view;
use mpao_search::theta::{COLS, ROWS, SIZE};
use mpao_world::io::load_world;

/// Arguments of `mpao plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: PathBuf,
    /// Object id.
    #[arg(long)]
    pub(crate) object: String,
    /// View index (views are drawn deterministically from --seed and the object's split).
    #[arg(long, default_value_t = 0)]
    pub(crate) view: usize,
    /// Read the view from files instead of rendering it: `PREFIX_camera.json`, `PREFIX_rgb.png`,
    /// `PREFIX_depth.png` and, if present, `PREFIX_ids.png` (what `--out DIR` writes as
    /// `DIR/view_*`, or a camera's own frame posed in the world's frame, floor at z = 0).
    /// Without ids, the target's pixels are those within 2 cm of its annotated closed geometry.
    #[arg(long, value_name = "PREFIX", conflicts_with = "view")]
    pub(crate) rgbd: Option<PathBuf>,
    /// Trained model directory (from `mpao train`); without it, the model that ships with mpao
    /// (trained on the `paper` preset, seed 0).
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// Tries before giving up.
    #[arg(long, default_value_t = 100, value_parser = super::count_in(1, mpao_search::theta::SIZE))]
    pub(crate) max_tries: usize,
    /// Seed of the views.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Also write the view (RGB with marker, depth, ids, camera), the ranking heat map, the
    /// observation and the plan's states here, and, when a plan is found, its 3D view
    /// (`plan.glb`, `plan.html`: see it with `mpao view DIR`).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Check plans against the depth image's voxels alone, unseen space free everywhere (the
    /// paper's internal check), without the base support under surfaces seen from above.
    #[arg(long)]
    pub(crate) no_base_support: bool,
    /// Whether the base moves during execution: the model's labels decide (`mpao label
    /// --base-motion`); given, it must agree with them.
    #[arg(long, value_enum)]
    pub(crate) base_motion: Option<super::BaseMotionArg>,
    /// Plan from what this detector finds at the view's marker pixel instead of the world's
    /// annotation of the object (the world then only judges the plan); the JSON gains
    /// `detection` with the detection's waypoint error against the annotation.
    #[arg(long, value_name = "DET|geometric")]
    pub(crate) detect: Option<String>,
    /// The robot (a directory from `mpao robot import`; default: the built-in Panda).
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

/// Writes the view (`view_*`), the ranking heat map, what the robot knew (`observation.png`) and,
/// when a plan was returned, the robot at four states of it (`plan_states.png`) into `dir`.
pub fn write_pictures(
    run: &QueryRun,
    robot: &mpao_check::Robot,
    world: &mpao_world::World,
    dir: &std::path::Path,
) -> Result<()> {
    write_view(&run.view, dir, "view")?;
    let probabilities: Vec<f64> = run
        .scores
        .iter()
        .map(|&s| 1.0 / (1.0 + (-f64::from(s)).exp()))
        .collect();
    mpao_render::plot::heat_map(
        &dir.join("ranking_heatmap.png"),
        &format!(
            "MPAO ranking over the base grid: {} (best over arms and heights, ÷ max)",
            run.output.object
        ),
        "grid column (0.1 m steps across the object)",
        "grid row (0.1 m steps outward)",
        ROWS,
        COLS,
        &relative(&grid_maximum(&probabilities)),
    )?;
    super::plan_picture::draw_observation(
        robot,
        world,
        &run.output.object,
        &run.observation,
        run.candidate.as_ref(),
        &dir.join("observation.png"),
    )?;
    if let (Some(c), false) = (&run.candidate, run.output.trajectory.is_empty()) {
        let (scene, index) = world
            .object_index(&run.output.object)
            .context("the planned object is in the world")?;
        super::view::write_plan_view(
            dir,
            robot,
            scene,
            index,
            super::view::PlanToDraw {
                candidate: c,
                trajectory: &run.output.trajectory,
                base_moves: !run.output.base_motion.is_fixed(),
                feasible: run.output.full_check_feasible,
                title: format!(
                    "mpao plan: {} after {} tries",
                    run.output.object, run.output.tries
                ),
            },
        )?;
    }
    if let Some(c) = &run.candidate {
        super::plan_picture::draw_plan_states(
            robot,
            world,
            &run.output.object,
            c,
            &run.output.trajectory,
            &dir.join("plan_states.png"),
        )?;
    }
    Ok(())
}

/// Runs `mpao plan`.
pub fn run(args: PlanArgs) -> Result<()> {
    if args.max_tries == 0 {
        bail!("--max-tries must be at least 1");
    }
    let world = load_world(&args.world)
        .with_context(|| format!("loading the world in {}", args.world.display()))?;
    let model_dir = ModelDir::or_shipped(args.model.as_deref());
    super::model_base_motion(args.base_motion, Some(&model_dir))?;
    let ranker = Ranker::open(&model_dir)?;
    let robot = args.robot.load()?;
    let theta = super::model_theta(&args.world, &model_dir, &robot)?;
    let detector = args
        .detect
        .as_deref()
        .map(super::detect::open_detector)
        .transpose()
        .context("--detect")?;
    let run = run_query(
        &world,
        &theta,
        &ranker,
        &args.object,
        QuerySettings {
            view: args.view,
            view_files: args.rgbd.as_deref(),
            seed: args.seed,
            max_tries: args.max_tries,
            base_support: !args.no_base_support,
            detect: detector.as_ref(),
            robot: Some(&robot),
        },
    )
    .map_err(|e| {
        let flag = match &e {
            QueryError::NoSuchObject(_) => "--object",
            QueryError::TooFewViews { .. } => "--view",
            QueryError::NoStem(_) | QueryError::ViewFiles { .. } => "--rgbd",
            QueryError::Detect(_) => "--detect",
            _ => "mpao plan",
        };
        anyhow::Error::new(e).context(flag)
    })?;
    if let Some(dir) = &args.out {
        write_pictures(&run, &robot, &world, dir)?;
    }
    let out = &run.output;
    let t = &out.seconds;
    if args.json {
        println!("{}", serde_json::to_string_pretty(out)?);
    } else if let (Some(i), Some(b)) = (out.candidate_index, out.base) {
        println!(
            "{}: plan from candidate {i} (base x {:.2} y {:.2} height {:.2} m) after {} tries ({} candidates looked at); full check: {}; {:.1} ms (rank {:.1}, observe {:.1}, decode {:.1})",
            out.object,
            b[0],
            b[1],
            b[2],
            out.tries,
            out.examined,
            if out.full_check_feasible == Some(true) { "feasible" } else { "infeasible" },
            1000.0 * t.total,
            1000.0 * t.rank,
            1000.0 * t.observe,
            1000.0 * t.decode
        );
    } else {
        println!(
            "{}: no plan passed the check within {} tries ({} candidates looked at; {:.1} ms)",
            out.object,
            out.tries,
            out.examined,
            1000.0 * t.total
        );
    }
    Ok(())
}

/// Per base-grid cell, the best value over every arm and height channel.
pub fn grid_maximum(values: &[f64]) -> Vec<f64> {
    let cells = ROWS * COLS;
    (0..cells)
        .map(|cell| {
            (0..SIZE / cells)
                .map(|ch| values[ch * cells + cell])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}

/// `values` divided by their maximum (for colour maps).
fn relative(values: &[f64]) -> Vec<f64> {
    let max = values.iter().copied().fold(0.0f64, f64::max);
    values
        .iter()
        .map(|v| if max > 0.0 { v / max } else { 0.0 })
        .collect()
}
