//! `mpao train`: train the ranking network f on a label dataset (train split), validating on the
//! val split after every epoch; resumable; writes weights, metrics, a loss curve and the
//! training-split prior the "No NN" baseline ranks by.

use mpao_rank::options::limits;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_rank::data::world_of_labels;
use mpao_rank::imitation_job::{train_imitation_run, ImitationSettings};
use mpao_rank::model::RankNetConfig;
use mpao_rank::train::{TrainEvent, TrainOptions};
use mpao_rank::train_job::{
    labels_substeps, train_ranking, write_priors, JobEvent, RankingSettings,
};
use mpao_search::dataset::LabelSet;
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
    #[arg(long, value_enum, default_value_t = KindArg::Ranking)]
    pub(crate) kind: KindArg,
    /// Architecture: resnet18-w16 (CPU default), resnet34-w16, resnet18, resnet34 (the paper's).
    #[arg(long, value_enum, default_value_t = ArchArg::Resnet18W16)]
    pub(crate) arch: ArchArg,
    /// Epochs.
    #[arg(long, default_value_t = 12, value_parser = super::count_in(*limits::EPOCHS.start(), *limits::EPOCHS.end()))]
    pub(crate) epochs: usize,
    /// Images per step.
    #[arg(long, default_value_t = 32, value_parser = super::count_in(*limits::BATCH_SIZE.start(), *limits::BATCH_SIZE.end()))]
    pub(crate) batch_size: usize,
    /// Adam's initial learning rate (cosine decay to 5 %).
    #[arg(long, default_value_t = 1e-3, value_parser = super::finite_in(*limits::LEARNING_RATE.start(), *limits::LEARNING_RATE.end()))]
    pub(crate) learning_rate: f64,
    /// Weight of the listwise cross-entropy added to BCE (0: BCE alone, as the paper; the default
    /// 0.05 ranks doors and ovens far better, see docs/learning.md).
    #[arg(long, default_value_t = 0.05, value_parser = super::finite_in(*limits::LISTWISE_WEIGHT.start(), *limits::LISTWISE_WEIGHT.end()))]
    pub(crate) listwise_weight: f64,
    /// Training views per object.
    #[arg(long, default_value_t = 2, value_parser = super::count_in(*limits::VIEWS.start(), *limits::VIEWS.end()))]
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
    /// The labels' robot, for `--kind imitation`, which decodes its plans (a directory from
    /// `mpao robot import`; default: the built-in Panda). The ranking needs none: its Θ records it.
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

/// `--kind` values: which network to train.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    /// MPAO's ranking network f.
    Ranking,
    /// The imitation-learning baseline.
    Imitation,
}

/// `--arch` values: the ranking network's trunk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ArchArg {
    /// ResNet-18 at width 16 (the default, sized for CPU training).
    #[value(name = "resnet18-w16")]
    Resnet18W16,
    /// ResNet-34 at width 16.
    #[value(name = "resnet34-w16")]
    Resnet34W16,
    /// Full-width ResNet-18.
    Resnet18,
    /// Full-width ResNet-34.
    Resnet34,
}

impl ArchArg {
    /// Its name on the command line.
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default()
    }

    /// The network configuration it names.
    pub fn config(self) -> RankNetConfig {
        RankNetConfig::by_name(&self.name()).unwrap_or_else(RankNetConfig::cpu_default)
    }
}

impl TrainArgs {
    /// The training loop's options these flags set (epochs, batch size, learning rate, seed).
    fn loop_options(&self) -> TrainOptions {
        TrainOptions {
            epochs: self.epochs,
            batch_size: self.batch_size,
            learning_rate: self.learning_rate,
            seed: self.seed,
            ..TrainOptions::default()
        }
    }
}

/// Runs `mpao train`.
pub fn run(args: TrainArgs) -> Result<()> {
    // The flags' bounds (`mpao_rank::options::limits`) are checked as they are parsed.
    let config = args.arch.config();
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
    labels_substeps(&labels, &args.data)?;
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
    if args.kind == KindArg::Imitation {
        return train_imitation_cli(&args, config, &world, &labels);
    }
    let pb = bar(count(Split::Train) + count(Split::Val), "rendering views");
    let settings = RankingSettings {
        config,
        options: TrainOptions {
            listwise_weight: args.listwise_weight,
            ..args.loop_options()
        },
        views: args.views,
        init_weights: args.init_weights.clone(),
        stop: None,
    };
    let mut bar_now: Option<indicatif::ProgressBar> = None;
    let metrics = train_ranking(
        &world,
        &labels,
        &args.data,
        &args.out,
        &settings,
        &|| pb.inc(1),
        &mut |e| match e {
            JobEvent::Samples { train, val } => {
                pb.finish_and_clear();
                eprintln!(
                    "{train} training images ({} views per object), {val} validation images, {}×{} input, {}",
                    args.views, config.input_width, config.input_height, args.arch.name()
                );
            }
            JobEvent::ImitationSamples { .. } => {}
            JobEvent::Train(e) => show_train_event(&mut bar_now, e),
        },
    )?;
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

/// Shows one event of the training loop on the progress bar (a new bar per (re)start).
pub(crate) fn show_train_event(pb: &mut Option<indicatif::ProgressBar>, e: TrainEvent<'_>) {
    let say = |pb: &Option<indicatif::ProgressBar>, line: &str| match pb {
        Some(b) => b.suspend(|| eprintln!("{line}")),
        None => eprintln!("{line}"),
    };
    match e {
        TrainEvent::Start {
            epoch,
            epochs,
            steps,
        } => *pb = Some(bar(((epochs + 1 - epoch) * steps) as u64, "training")),
        TrainEvent::Step(loss) => {
            if let Some(b) = pb {
                b.set_message(format!("training (loss {loss:.4})"));
                b.inc(1);
            }
        }
        TrainEvent::Message(line) => say(pb, &line),
        TrainEvent::Epoch(m) => say(
            pb,
            &format!(
                "epoch {:>3}: train loss {:.4}, val loss {:.4}, val AP {:.3}, val success@1 {:.1} %, @10 {:.1} % (ceiling {:.1} %), {:.0} s",
                m.epoch, m.train_loss, m.val_loss, m.val_average_precision, m.val_success_at_1,
                m.val_success_at_10, m.val_any_feasible, m.seconds
            ),
        ),
    }
}

/// Trains the imitation baseline (`mpao_rank::imitation_job`), with progress bars on stderr.
fn train_imitation_cli(
    args: &TrainArgs,
    config: RankNetConfig,
    world: &World,
    labels: &LabelSet,
) -> Result<()> {
    let robot = args.robot.load()?;
    let n: usize = world.scenes.iter().map(|s| s.objects.len()).sum();
    let pb = bar(n as u64, "views and ground-truth plans");
    let settings = ImitationSettings {
        config,
        options: args.loop_options(),
        views: args.views,
    };
    let mut bar_now: Option<indicatif::ProgressBar> = None;
    let metrics = train_imitation_run(
        world,
        labels,
        &args.out,
        &settings,
        &robot,
        &|| pb.inc(1),
        &mut |e| match e {
            JobEvent::ImitationSamples {
                train,
                with_plan,
                val,
            } => {
                pb.finish_and_clear();
                eprintln!("{train} training images ({with_plan} with a ground-truth plan), {val} validation images");
            }
            JobEvent::Samples { .. } => {}
            JobEvent::Train(e) => show_train_event(&mut bar_now, e),
        },
    )
    .context("--kind imitation")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&metrics)?);
    } else {
        eprintln!("imitation model written to {}", args.out.display());
    }
    Ok(())
}
