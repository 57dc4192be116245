//! `mpao detect`: the articulated part under a pixel of one RGB-D frame, as a 2D annotation and a
//! lifted 3D object; `mpao detect train`: the learned detector trained on a world's views;
//! `mpao detect eval`: a detector on each object's view of a split.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_perceive::{Detector, Frame};
use mpao_world::id::check_id;
use mpao_world::io::load_world;

use super::eval::SplitArg;
use super::progress::bar;

/// Arguments of `mpao detect`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct DetectArgs {
    #[command(subcommand)]
    command: Option<DetectCommand>,
    #[command(flatten)]
    frame: DetectFrameArgs,
}

/// `mpao detect` subcommands.
#[derive(Subcommand, Debug)]
pub enum DetectCommand {
    /// The detector on the first view of every object of a split, against the world's
    /// annotation: per type, the share detected and the waypoint errors.
    Eval(DetectEvalArgs),
    /// Trains the learned detector on a world's views (progress, a checkpoint per epoch; run it
    /// again with the same flags to resume a killed run).
    Train(DetectTrainArgs),
}

/// Opens `--model` / `--detector` / `--detect`: `geometric` (no model: the planar segment under
/// the pixel, bounded by the gaps around it, and the handle protruding from it) or a detector
/// directory written by `mpao detect train`.
pub(crate) fn open_detector(choice: &str) -> Result<Detector> {
    Detector::open(choice).with_context(|| {
        format!("opening the detector {choice:?} (`geometric`, or a directory from `mpao detect train --out DET`)")
    })
}

/// Arguments of `mpao detect train`.
#[derive(Args, Debug)]
pub struct DetectTrainArgs {
    /// World directory whose training split's views are learned from (validation: its val split).
    #[arg(long)]
    world: PathBuf,
    /// Detector directory to write (`detector.safetensors`, `detector.json`, `metrics.csv`,
    /// `loss.png`, `checkpoint/`).
    #[arg(long)]
    out: PathBuf,
    /// Passes over the training objects, each with a fresh view.
    #[arg(long, default_value_t = 14, value_parser = super::count_in(1, 10_000))]
    epochs: usize,
    /// Images per step.
    #[arg(long, default_value_t = 16, value_parser = super::count_in(1, 1024))]
    batch_size: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 2e-3)]
    learning_rate: f64,
    /// Seed of initialisation, views, shuffles and augmentations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Starting weights (a safetensors file with the network's tensor names, e.g. another
    /// detector's `detector.safetensors`; tensors it lacks keep their initialisation).
    #[arg(long, value_name = "FILE.safetensors")]
    init_weights: Option<PathBuf>,
    /// Show each training object the same view every epoch (the first one `mpao render --seed
    /// SEED` writes) instead of a fresh view: for worlds too small to generalise from.
    #[arg(long)]
    fixed_views: bool,
}

/// Arguments of a detection on one frame.
#[derive(Args, Debug)]
pub struct DetectFrameArgs {
    /// The detector: `geometric` or a directory from `mpao detect train`.
    #[arg(long, value_name = "DET|geometric", default_value = "geometric")]
    model: String,
    /// The frame: `PREFIX_camera.json`, `PREFIX_rgb.png`, `PREFIX_depth.png` (what `mpao render`
    /// writes as `DIR/OBJECT_viewK_*`, or a camera's own frame posed in the scene, floor at z = 0).
    #[arg(long, value_name = "PREFIX")]
    rgbd: Option<PathBuf>,
    /// The target pixel `U,V` (column, row); default: the `handle_pixel` the camera file records.
    #[arg(long, value_name = "U,V", allow_hyphen_values = true)]
    pixel: Option<String>,
    /// Id of the detected object.
    #[arg(long, default_value = "detected_o000")]
    id: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also draw the detection over the frame's RGB image into this PNG (face tinted green,
    /// handle red, hinge axis blue).
    #[arg(long, value_name = "FILE.png")]
    picture: Option<PathBuf>,
}

/// Arguments of `mpao detect eval`.
#[derive(Args, Debug)]
pub struct DetectEvalArgs {
    /// World directory.
    #[arg(long)]
    world: PathBuf,
    /// Split to evaluate.
    #[arg(long, value_enum, default_value_t = SplitArg::Test)]
    split: SplitArg,
    /// The detector: `geometric` or a directory from `mpao detect train`.
    #[arg(long, value_name = "DET|geometric", default_value = "geometric")]
    detector: String,
    /// Seed of the views (the queries' views of `mpao eval --seed`).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// An even sample of at most N objects per articulation type instead of all of them.
    #[arg(long, value_name = "N", value_parser = super::count_in(1, 1_000_000))]
    per_type: Option<usize>,
    /// The MPAO model that plans from each detection (default: the one that ships with mpao).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Only detect: no plans, no plan figures.
    #[arg(long)]
    no_plans: bool,
    /// Write Fig. 6 with detected beside known waypoints (`fig6_detected_TYPE.png`,
    /// `fig6_detected.csv`) into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON: `{"detector", "types": {"prismatic": {"objects", "detected", …}, …}, "results"}`.
    #[arg(long)]
    json: bool,
}

/// Parses `U,V`.
pub(crate) fn parse_pixel(text: &str) -> Result<[f64; 2]> {
    let values: Vec<&str> = text.split(',').collect();
    let [u, v] = values[..] else {
        bail!("--pixel {text:?}: expected U,V (two numbers, column then row)");
    };
    let number = |s: &str| -> Result<f64> {
        let x: f64 = s
            .trim()
            .parse()
            .with_context(|| format!("--pixel: {s:?} is not a number"))?;
        if !x.is_finite() {
            bail!("--pixel: {x} is not a finite number");
        }
        Ok(x)
    };
    Ok([number(u)?, number(v)?])
}

/// Runs `mpao detect …`.
pub fn run(args: DetectArgs) -> Result<()> {
    match args.command {
        Some(DetectCommand::Eval(a)) => return eval(&a),
        Some(DetectCommand::Train(a)) => return train(&a),
        None => {}
    }
    let a = args.frame;
    let Some(prefix) = &a.rgbd else {
        bail!("mpao detect needs --rgbd PREFIX (or the `eval` subcommand)");
    };
    check_id(&a.id).map_err(|r| anyhow::anyhow!("--id: {r}"))?;
    let detector = open_detector(&a.model).context("--model")?;
    let given = a.pixel.as_deref().map(parse_pixel).transpose()?;
    let (dir, stem) = mpao_query::query::split_prefix(prefix).context("--rgbd")?;
    let frame = Frame::read(dir, stem).context("--rgbd")?;
    let pixel = match (given, frame.marked_pixel) {
        (Some(p), _) => p,
        (None, Some(p)) => p,
        (None, None) => bail!(
            "--pixel: {} records no handle_pixel; give the target pixel as --pixel U,V",
            dir.join(format!("{stem}_camera.json")).display()
        ),
    };
    let detection = detector.detect(&frame, pixel, &a.id)?;
    if let Some(path) = &a.picture {
        mpao_perceive::picture::write(&frame, &detection, path)
            .with_context(|| format!("--picture {}", path.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&detection)?);
    } else {
        let o = &detection.object;
        println!(
            "{} at ({:.0}, {:.0}): {} ({}{}), face {:.2} m × {:.2} m, grasp at ({:.3}, {:.3}, {:.3}) m, range {:.2}, confidence {:.2}",
            detection.detector,
            pixel[0],
            pixel[1],
            o.category.as_str(),
            o.articulation.as_str(),
            o.hinge_side
                .map(|s| format!(", hinged {}", serde_json::to_value(s).unwrap_or_default().as_str().unwrap_or("?")))
                .unwrap_or_default(),
            o.face.width,
            o.face.height,
            o.handle.position.x,
            o.handle.position.y,
            o.handle.position.z,
            o.range,
            detection.confidence
        );
    }
    Ok(())
}

fn eval(a: &DetectEvalArgs) -> Result<()> {
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let split = a.split.split();
    let n = match a.per_type {
        Some(k) => mpao_eval::sample_per_type(&world, split, k).len(),
        None => mpao_rank::data::objects_of(&world, split).len(),
    };
    let detector = open_detector(&a.detector).context("--detector")?;
    let planner = if a.no_plans {
        None
    } else {
        let panda = mpao_check::Robot::panda()?;
        let model = super::query_model(&a.model, None, Some(&a.world), &panda)?;
        Some((model.theta, model.ranker))
    };
    let pb = bar(n as u64, "detecting");
    let start = std::time::Instant::now();
    let report = mpao_eval::detection::evaluate_detection(
        &detector,
        &world,
        split,
        a.seed,
        a.per_type,
        planner.as_ref().map(|(theta, ranker)| (theta, ranker)),
        &|| pb.inc(1),
    );
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    if let Some(dir) = &a.out {
        mpao_eval::detection_report::write_detected_fig6(dir, &report.curves)
            .with_context(|| format!("--out {}", dir.display()))?;
        eprintln!("wrote Fig. 6 with detected waypoints to {}", dir.display());
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    print!(
        "{}",
        mpao_eval::detection_report::detection_markdown(&report)
    );
    eprintln!(
        "{} targets in {seconds:.1} s ({:.1} ms each on average, rendering included)",
        report.results.len(),
        1e3 * seconds / report.results.len().max(1) as f64
    );
    Ok(())
}

fn train(a: &DetectTrainArgs) -> Result<()> {
    if !(a.learning_rate.is_finite() && a.learning_rate > 0.0 && a.learning_rate <= 1.0) {
        bail!(
            "--learning-rate {}: expected a number in (0, 1]",
            a.learning_rate
        );
    }
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let world_hash = mpao_search::dataset::world_hash(&a.world)
        .with_context(|| format!("hashing the world in {}", a.world.display()))?;
    let training = mpao_perceive::learned::train::DetectTraining {
        config: mpao_perceive::learned::net::DetectNetConfig::default(),
        options: mpao_perceive::learned::options::DetectOptions {
            epochs: a.epochs,
            batch_size: a.batch_size,
            learning_rate: a.learning_rate,
            seed: a.seed,
            fixed_views: a.fixed_views,
        },
        init_weights: a.init_weights.clone(),
    };
    let start = std::time::Instant::now();
    let mut pb = None;
    let metrics = mpao_perceive::learned::train::train_detector(
        &world,
        &world_hash,
        &a.out,
        &training,
        &mut |e| super::train::show_train_event(&mut pb, e),
    )
    .with_context(|| format!("training the detector into {}", a.out.display()))?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    if let Some(m) = metrics.last() {
        println!(
            "detector after {} epochs: validation mask IoU {:.3}, kind accuracy {:.1} %; {} ({:.0} s)",
            m.epoch,
            m.val_mask_iou,
            100.0 * m.val_kind_accuracy,
            a.out.display(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
