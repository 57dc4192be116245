//! `mpao train`: train the ranking network f on a label dataset (train split), validating on the
//! val split after every epoch; resumable; writes weights, metrics, a loss curve and the
//! training-split prior the "No NN" baseline ranks by.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_rank::data::{build_samples, world_of_labels};
use mpao_rank::model::{prior_logits, RankNetConfig};
use mpao_rank::task_prior::TaskPrior;
use mpao_rank::train::{train, EpochMetrics, TrainEvent, TrainInit, TrainOptions};
use mpao_search::dataset::{LabelSet, Manifest};
use mpao_world::io::load_world;
use mpao_world::{Split, World};

use super::progress::bar;

/// Arguments of `mpao train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Label dataset (from `mpao label`).
    #[arg(long)]
    pub(crate) data: PathBuf,
    /// World directory (default: the one the dataset's manifest records).
    #[arg(long)]
    pub(crate) world: Option<PathBuf>,
    /// Model directory (created; a rerun resumes from its last checkpoint).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// What to train: `ranking` (MPAO's network f) or `imitation` (the imitation-learning
    /// baseline: K = 100 plans per image, Hungarian-matched to the ground-truth plans).
    #[arg(long, default_value = "ranking")]
    pub(crate) kind: String,
    /// Architecture: resnet18-w16 (CPU default), resnet34-w16, resnet18, resnet34 (the paper's).
    #[arg(long, default_value = "resnet18-w16")]
    pub(crate) arch: String,
    /// Epochs.
    #[arg(long, default_value_t = 12, value_parser = super::count_in(1, 10_000))]
    pub(crate) epochs: usize,
    /// Images per step.
    #[arg(long, default_value_t = 32, value_parser = super::count_in(1, 1024))]
    pub(crate) batch_size: usize,
    /// Adam's initial learning rate (cosine decay to 5 %).
    #[arg(long, default_value_t = 1e-3, value_parser = super::finite_in(1e-9, 1.0))]
    pub(crate) learning_rate: f64,
    /// Weight of the listwise cross-entropy added to BCE (0: BCE alone, as the paper; the default
    /// 0.05 ranks doors and ovens far better, see docs/learning.md).
    #[arg(long, default_value_t = 0.05, value_parser = super::finite_in(0.0, 100.0))]
    pub(crate) listwise_weight: f64,
    /// Training views per object.
    #[arg(long, default_value_t = 2, value_parser = super::count_in(1, 64))]
    pub(crate) views: usize,
    /// Seed of views, initialisation, shuffles and augmentations.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Pretrained weights (safetensors with this network's tensor names) to start from; tensors
    /// the file lacks keep their random initialisation.
    #[arg(long)]
    pub(crate) init_weights: Option<PathBuf>,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Only write the training-split priors (`prior.json`, `task_prior.json`) into `--out` and
    /// stop: for models trained before the task prior existed, or pretrained elsewhere.
    #[arg(long)]
    pub(crate) priors_only: bool,
}

/// Writes the training-split priors of `data` into `out`: `prior.json` (each candidate's successes,
/// the "No NN" ranking) and `task_prior.json` (the same per task, which the query conditions on).
fn write_priors(world: &World, labels: &LabelSet, out: &Path) -> Result<TaskPrior> {
    let prior = TaskPrior::from_labels(world, labels)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    mpao_rank::store::write_theta(out, &labels.manifest().theta)?;
    mpao_search::dataset::write_atomic(
        &out.join("prior.json"),
        serde_json::to_string(&prior.successes)?.as_bytes(),
    )?;
    mpao_search::dataset::write_atomic(
        &out.join(mpao_rank::task_prior::FILE),
        serde_json::to_string(&prior)?.as_bytes(),
    )?;
    Ok(prior)
}

/// Runs `mpao train`.
pub fn run(args: TrainArgs) -> Result<()> {
    let config = RankNetConfig::by_name(&args.arch).with_context(|| {
        format!(
            "--arch {:?}: expected resnet18-w16, resnet34-w16, resnet18 or resnet34",
            args.arch
        )
    })?;
    if args.epochs == 0 || args.batch_size == 0 || args.views == 0 {
        bail!("--epochs, --batch-size and --views must be at least 1");
    }
    if !(args.listwise_weight.is_finite() && args.listwise_weight >= 0.0) {
        bail!(
            "--listwise-weight {}: must be a number ≥ 0",
            args.listwise_weight
        );
    }
    if !(args.learning_rate.is_finite() && args.learning_rate > 0.0) {
        bail!(
            "--learning-rate {}: must be a positive number",
            args.learning_rate
        );
    }
    let world_dir = match args.world.clone().or_else(|| world_of_labels(&args.data)) {
        Some(w) => w,
        None => bail!(
            "{}: the manifest records no world; pass --world DIR",
            args.data.join("manifest.json").display()
        ),
    };
    let world = load_world(&world_dir)
        .with_context(|| format!("loading the world in {}", world_dir.display()))?;
    // Before any work: labels of this world, and which SeqIK they are for (the model records it
    // for its queries).
    let labels = LabelSet::open(&args.data, &world_dir)?;
    let substeps = labels_substeps(labels.manifest(), &args.data)?;
    let count = |split| {
        world
            .scenes
            .iter()
            .filter(|s| s.split == split)
            .map(|s| s.objects.len())
            .sum::<usize>() as u64
    };
    if args.priors_only {
        write_priors(&world, &labels, &args.out)?;
        eprintln!(
            "priors written to {} (prior.json, {})",
            args.out.display(),
            mpao_rank::task_prior::FILE
        );
        return Ok(());
    }
    if args.kind == "imitation" {
        return train_imitation_cli(&args, config, &world, &labels, substeps);
    } else if args.kind != "ranking" {
        bail!("--kind {:?}: expected ranking or imitation", args.kind);
    }
    let pb = bar(count(Split::Train) + count(Split::Val), "rendering views");
    let tick = || pb.inc(1);
    let train_samples = build_samples(
        &world,
        &labels,
        Split::Train,
        args.views,
        args.seed,
        &config,
        &tick,
    )?;
    let val_samples = build_samples(&world, &labels, Split::Val, 1, args.seed, &config, &tick)?;
    pb.finish_and_clear();
    eprintln!(
        "{} training images ({} views per object), {} validation images, {}×{} input, {}",
        train_samples.len(),
        args.views,
        val_samples.len(),
        config.input_width,
        config.input_height,
        args.arch
    );
    let prior = write_priors(&world, &labels, &args.out)?.successes;
    let train_objects = count(Split::Train) as usize;
    let options = TrainOptions {
        epochs: args.epochs,
        batch_size: args.batch_size,
        learning_rate: args.learning_rate,
        seed: args.seed,
        listwise_weight: args.listwise_weight,
        seqik_substeps: substeps,
        theta_hash: Some(labels.manifest().theta.hash()),
        labels_world_hash: Some(labels.manifest().world_hash.clone()),
        ..TrainOptions::default()
    };
    let mut pb: Option<indicatif::ProgressBar> = None;
    let mut report = |e: TrainEvent<'_>| match e {
        TrainEvent::Start {
            epoch,
            epochs,
            steps,
        } => {
            let b = bar(((epochs + 1 - epoch) * steps) as u64, "training");
            pb = Some(b);
        }
        TrainEvent::Step(loss) => {
            if let Some(b) = &pb {
                b.set_message(format!("training (loss {loss:.4})"));
                b.inc(1);
            }
        }
        TrainEvent::Message(line) => match &pb {
            Some(b) => b.suspend(|| eprintln!("{line}")),
            None => eprintln!("{line}"),
        },
        TrainEvent::Epoch(m) => {
            let line = format!(
                "epoch {:>3}: train loss {:.4}, val loss {:.4}, val AP {:.3}, val success@1 {:.1} %, @10 {:.1} % (ceiling {:.1} %), {:.0} s",
                m.epoch, m.train_loss, m.val_loss, m.val_average_precision, m.val_success_at_1,
                m.val_success_at_10, m.val_any_feasible, m.seconds
            );
            match &pb {
                Some(b) => b.suspend(|| eprintln!("{line}")),
                None => eprintln!("{line}"),
            }
        }
    };
    let metrics = train(
        &args.out,
        config,
        &options,
        &train_samples,
        &val_samples,
        &TrainInit {
            prior_logits: Some(&prior_logits(&prior, train_objects)),
            weights: args.init_weights.as_deref(),
        },
        &mut report,
    )?;
    write_curves(&args.out, &metrics)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&metrics)?);
    } else {
        eprintln!(
            "model written to {} (model.safetensors, model.json, metrics.csv, loss.png, prior.json, task_prior.json)",
            args.out.display()
        );
    }
    Ok(())
}

/// The SeqIK substeps a label dataset was made with (its manifest's `seqik_substeps`), checked.
fn labels_substeps(manifest: &Manifest, data: &Path) -> Result<usize> {
    if !mpao_decode::SUBSTEPS_RANGE.contains(&manifest.seqik_substeps) {
        bail!(
            "{}: field `seqik_substeps`: {} is not in {:?}",
            data.join("manifest.json").display(),
            manifest.seqik_substeps,
            mpao_decode::SUBSTEPS_RANGE
        );
    }
    Ok(manifest.seqik_substeps)
}

fn write_curves(dir: &Path, metrics: &[EpochMetrics]) -> Result<()> {
    let mut csv = String::from(
        "epoch,train_loss,val_loss,val_average_precision,val_success_at_1,val_success_at_10,val_any_feasible,seconds\n",
    );
    for m in metrics {
        csv.push_str(&format!(
            "{},{:.6},{:.6},{:.5},{:.3},{:.3},{:.3},{:.2}\n",
            m.epoch,
            m.train_loss,
            m.val_loss,
            m.val_average_precision,
            m.val_success_at_1,
            m.val_success_at_10,
            m.val_any_feasible,
            m.seconds
        ));
    }
    mpao_search::dataset::write_atomic(&dir.join("metrics.csv"), csv.as_bytes())?;
    let points = |f: &dyn Fn(&EpochMetrics) -> f64| -> Vec<(f64, f64)> {
        metrics.iter().map(|m| (m.epoch as f64, f(m))).collect()
    };
    mpao_render::plot::line_chart_fitted(
        &dir.join("loss.png"),
        "Training of the ranking network",
        "epoch",
        "binary cross-entropy",
        &[
            ("train".into(), points(&|m| m.train_loss)),
            ("validation".into(), points(&|m| m.val_loss)),
        ],
    )?;
    mpao_render::plot::line_chart(
        &dir.join("val_success.png"),
        "Validation ranking quality",
        "epoch",
        "%",
        &[
            ("success@1".into(), points(&|m| m.val_success_at_1)),
            ("success@10".into(), points(&|m| m.val_success_at_10)),
            (
                "ceiling (any feasible)".into(),
                points(&|m| m.val_any_feasible),
            ),
            (
                "AP × 100".into(),
                points(&|m| 100.0 * m.val_average_precision),
            ),
        ],
    )?;
    Ok(())
}

/// `mpao train --kind imitation`.
fn train_imitation_cli(
    args: &TrainArgs,
    config: RankNetConfig,
    world: &World,
    labels: &LabelSet,
    substeps: usize,
) -> Result<()> {
    use mpao_rank::imitation_train::{build_imitation_samples, train_imitation};
    let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK)?;
    let model = mpao_check::SphereModel::panda(&chain)?;
    let theta = labels.manifest().theta.clone();
    let n: usize = world.scenes.iter().map(|s| s.objects.len()).sum();
    let pb = bar(n as u64, "views and ground-truth plans");
    let tick = || pb.inc(1);
    let robot = (&chain, &model, &theta);
    let train_set = build_imitation_samples(
        world,
        labels,
        Split::Train,
        args.views,
        args.seed,
        &config,
        robot,
        substeps,
        &tick,
    )?;
    let val = build_imitation_samples(
        world,
        labels,
        Split::Val,
        1,
        args.seed,
        &config,
        robot,
        substeps,
        &tick,
    )?;
    pb.finish_and_clear();
    eprintln!(
        "{} training images ({} with a ground-truth plan), {} validation images",
        train_set.len(),
        train_set.iter().filter(|s| !s.truths.is_empty()).count(),
        val.len()
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let options = TrainOptions {
        epochs: args.epochs,
        batch_size: args.batch_size,
        learning_rate: args.learning_rate,
        seed: args.seed,
        seqik_substeps: substeps,
        theta_hash: Some(theta.hash()),
        labels_world_hash: Some(labels.manifest().world_hash.clone()),
        ..TrainOptions::default()
    };
    let mut pb: Option<indicatif::ProgressBar> = None;
    let metrics = train_imitation(
        &args.out,
        config,
        &options,
        &train_set,
        &val,
        &mut |e| match e {
            TrainEvent::Start {
                epoch,
                epochs,
                steps,
            } => {
                pb = Some(bar(
                    ((epochs + 1 - epoch) * steps) as u64,
                    "training (imitation)",
                ));
            }
            TrainEvent::Step(_) => {
                if let Some(b) = &pb {
                    b.inc(1);
                }
            }
            TrainEvent::Message(line) => match &pb {
                Some(b) => b.suspend(|| eprintln!("{line}")),
                None => eprintln!("{line}"),
            },
            TrainEvent::Epoch(_) => {}
        },
    )?;
    let points: Vec<(f64, f64)> = metrics
        .iter()
        .map(|m| (m.epoch as f64, m.train_loss))
        .collect();
    mpao_render::plot::line_chart_fitted(
        &args.out.join("loss.png"),
        "Training of the imitation baseline",
        "epoch",
        "loss (matched L2 + error head)",
        &[("train".into(), points)],
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&metrics)?);
    } else {
        eprintln!("imitation model written to {}", args.out.display());
    }
    Ok(())
}
