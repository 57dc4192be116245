//! `mpao plan`: one MPAO query — rank Θ from a view's RGB image, decode in ranking order, return
//! the first plan the view's partial observation accepts; then judge it in the full simulator.
//! Without `--world`, a camera frame alone: the detected part planned, nothing judged.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_query::query::{run_query, QueryRun, QuerySettings};
use mpao_query::{plan_frame, FrameSettings, PlanCore, QueryError};
use mpao_render::view_files::read_frame;
use mpao_view::pictures::{write_query_pictures as write_query_pictures_into, QueryPictures};
use mpao_world::io::load_world;

/// Arguments of `mpao plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// World directory (without it, `--rgbd` and `--detect` plan from the camera frame alone,
    /// in its floor frame, and nothing judges the plan).
    #[arg(long, requires = "object")]
    pub(crate) world: Option<PathBuf>,
    /// Object id (with `--world`).
    #[arg(long, requires = "world")]
    pub(crate) object: Option<String>,
    /// View index (views are drawn deterministically from --seed and the object's split).
    #[arg(long, default_value_t = 0)]
    pub(crate) view: usize,
    /// Read the view from files instead of rendering it: `PREFIX_camera.json`, `PREFIX_rgb.png`,
    /// `PREFIX_depth.png` and, if present, `PREFIX_ids.png` (what `--out DIR` writes as
    /// `DIR/view_*`, or a camera's own frame posed in the world's frame, floor at z = 0).
    /// Without ids, the target's pixels are those within 2 cm of its annotated closed geometry.
    /// Without `--world`, the camera's pose is in a floor frame (z up, floor at z = 0, e.g. the
    /// robot's base footprint), and the detected part's pixels are left out of the observation.
    #[arg(long, value_name = "PREFIX", conflicts_with = "view")]
    pub(crate) rgbd: Option<PathBuf>,
    /// The target pixel `U,V` (column, row) of a frame without `--world`; default: the
    /// `handle_pixel` its camera file records.
    #[arg(
        long,
        value_name = "U,V",
        allow_hyphen_values = true,
        conflicts_with = "world"
    )]
    pub(crate) pixel: Option<String>,
    /// Trained model directory (from `mpao train`); without it, the model that ships with mpao
    /// (trained on the `paper` preset, seed 0) for `--base-motion`: fixed-base labels by default,
    /// labels with base motion for `--base-motion holonomic`.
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
    /// --base-motion`); given with `--model`, it must agree with them; without `--model`, it
    /// picks the shipped model trained that way.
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

/// Writes a world query's pictures (`mpao_view::pictures`) into `dir`.
pub fn write_query_pictures(
    run: &QueryRun,
    robot: &mpao_check::Robot,
    world: &mpao_world::World,
    dir: &std::path::Path,
) -> Result<()> {
    let p = QueryPictures::of_run(run, world).context("the planned object is in the world")?;
    write_pictures(&p, robot, dir)
}

/// Writes `p` into `dir` and says where its 3D view went.
fn write_pictures(
    p: &QueryPictures<'_>,
    robot: &mpao_check::Robot,
    dir: &std::path::Path,
) -> Result<()> {
    let start = std::time::Instant::now();
    let summary = write_query_pictures_into(p, robot, dir)
        .with_context(|| format!("writing the pictures into {}", dir.display()))?;
    if let Some(summary) = summary {
        super::view::say_written(dir, &summary, start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(())
}

/// Runs `mpao plan`.
pub fn run(args: PlanArgs) -> Result<()> {
    let (Some(world_dir), Some(object)) = (&args.world, &args.object) else {
        return run_frame(&args);
    };
    let world = load_world(world_dir)
        .with_context(|| format!("loading the world in {}", world_dir.display()))?;
    let robot = args.robot.load()?;
    let model = super::query_model(&args.model, args.base_motion, Some(world_dir), &robot)?;
    let detector = args
        .detect
        .as_deref()
        .map(super::detect::open_detector)
        .transpose()
        .context("--detect")?;
    let run = run_query(
        &world,
        &model.theta,
        &model.ranker,
        object,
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
    .map_err(|e| query_error(e, "--object"))?;
    if let Some(dir) = &args.out {
        write_query_pictures(&run, &robot, &world, dir)?;
    }
    let out = &run.output;
    if args.json {
        println!("{}", serde_json::to_string_pretty(out)?);
    } else {
        let verdict = match out.full_check_feasible {
            Some(true) => "; full check: feasible",
            _ => "; full check: infeasible",
        };
        println!("{}", summary(&out.object, &out.plan, verdict));
    }
    Ok(())
}

/// A query's error with the flag it concerns as context.
fn query_error(e: QueryError, object_flag: &'static str) -> anyhow::Error {
    let flag = match &e {
        QueryError::NoSuchObject(_) => object_flag,
        QueryError::TooFewViews { .. } => "--view",
        QueryError::NoStem(_) | QueryError::ViewFiles { .. } => "--rgbd",
        QueryError::NoTargetPixel => "--pixel",
        QueryError::Detect(mpao_perceive::DetectError::PixelOutside { .. }) => "--pixel",
        QueryError::Detect(_) => "--detect",
        _ => "mpao plan",
    };
    anyhow::Error::new(e).context(flag)
}

/// `mpao plan --rgbd PREFIX --detect DET` without a world: the frame alone.
fn run_frame(args: &PlanArgs) -> Result<()> {
    let (Some(prefix), Some(detect)) = (&args.rgbd, &args.detect) else {
        bail!(
            "mpao plan needs --world W --object ID, or a camera frame alone: --rgbd PREFIX \
             --detect DET|geometric (optionally --pixel U,V)"
        );
    };
    let robot = args.robot.load()?;
    let model = super::query_model(&args.model, args.base_motion, None, &robot)?;
    let detector = super::detect::open_detector(detect).context("--detect")?;
    let pixel = args
        .pixel
        .as_deref()
        .map(super::detect::parse_pixel)
        .transpose()?;
    let (dir, stem) = mpao_query::query::split_prefix(prefix).context("--rgbd")?;
    let files = read_frame(dir, stem).context("--rgbd")?;
    let mut run = plan_frame(
        &files,
        pixel,
        &model.theta,
        &model.ranker,
        FrameSettings {
            detector: &detector,
            robot: &robot,
            max_tries: args.max_tries,
            base_support: !args.no_base_support,
        },
    )
    .map_err(|e| query_error(e, "--rgbd"))?;
    run.output.view_files = Some(prefix.display().to_string());
    if let Some(dir) = &args.out {
        write_pictures(&QueryPictures::of_frame(&run), &robot, dir)?;
    }
    let out = &run.output;
    if args.json {
        println!("{}", serde_json::to_string_pretty(out)?);
    } else {
        let d = &out.detection;
        let found = format!(
            "{} {} ({}, confidence {:.2}) at pixel ({:.0}, {:.0})",
            d.detector,
            d.object.category.as_str(),
            d.object.articulation.as_str(),
            d.confidence,
            out.pixel[0],
            out.pixel[1]
        );
        println!(
            "{}",
            summary(
                &found,
                &out.plan,
                "; not judged (no world), in the camera floor frame"
            )
        );
    }
    Ok(())
}

/// One line on a query's plan for `what`, `verdict` after the base.
fn summary(what: &str, plan: &PlanCore, verdict: &str) -> String {
    let t = &plan.seconds;
    match (plan.candidate_index, plan.base) {
        (Some(i), Some(b)) => format!(
            "{what}: plan from candidate {i} (base x {:.2} y {:.2} height {:.2} m) after {} tries ({} candidates looked at){verdict}; {:.1} ms (rank {:.1}, observe {:.1}, decode {:.1})",
            b[0],
            b[1],
            b[2],
            plan.tries,
            plan.examined,
            1000.0 * t.total,
            1000.0 * t.rank,
            1000.0 * t.observe,
            1000.0 * t.decode
        ),
        _ => format!(
            "{what}: no plan passed the check within {} tries ({} candidates looked at; {:.1} ms)",
            plan.tries,
            plan.examined,
            1000.0 * t.total
        ),
    }
}
