//! A ranking-network training run from a label dataset to a model directory: the identity-checked
//! labels, the views rendered into samples, the training-split priors and Θ written beside the
//! model, the training loop, the curves. What `mpao train` and the Python API run.

use std::path::{Path, PathBuf};

use mpao_search::dataset::{write_atomic, LabelSet};
use mpao_world::{Split, World};

use crate::data::{build_samples, objects_of, SampleSettings};
use crate::model::{prior_logits, RankNetConfig};
use crate::model_dir::PRIOR_FILE;
use crate::options::{EpochMetrics, TrainOptions};
use crate::task_prior::{TaskPrior, FILE as TASK_PRIOR_FILE};
use crate::train::{train, TrainEvent, TrainInit};
use crate::RankError;

/// How a ranking network is trained.
#[derive(Clone, Debug)]
pub struct RankingSettings {
    /// Architecture and input resolution.
    pub config: RankNetConfig,
    /// Epochs, batch size, learning rate, seed, listwise weight (the hashes and substeps are
    /// filled in from the labels).
    pub options: TrainOptions,
    /// Training views per object.
    pub views: usize,
    /// Pretrained weights to start from (tensors the file lacks keep their initialisation).
    pub init_weights: Option<PathBuf>,
    /// Set, the run stops within a training step or an object's views, with
    /// [`RankError::Interrupted`], its checkpoint left as the last finished epoch wrote it.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// What a training run reports besides the loop's own events.
pub enum JobEvent<'a> {
    /// The samples are rendered: training and validation images.
    Samples {
        /// Training images.
        train: usize,
        /// Validation images.
        val: usize,
    },
    /// The imitation baseline's samples are made: training images, those of them with a
    /// ground-truth plan, validation images.
    ImitationSamples {
        /// Training images.
        train: usize,
        /// Training images with a ground-truth plan.
        with_plan: usize,
        /// Validation images.
        val: usize,
    },
    /// An event of the training loop.
    Train(TrainEvent<'a>),
}

fn model_err(path: &Path, reason: impl std::fmt::Display) -> RankError {
    RankError::Model {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Writes the training-split priors of `labels` into `out` with their Θ: `prior.json` (each
/// candidate's successes, the "No NN" ranking) and `task_prior.json` (the same per task, which the
/// query conditions on).
pub fn write_priors(world: &World, labels: &LabelSet, out: &Path) -> Result<TaskPrior, RankError> {
    let prior = TaskPrior::from_labels(world, labels)?;
    std::fs::create_dir_all(out).map_err(|e| crate::file_error(out, e))?;
    crate::store::write_theta(out, &labels.manifest().theta)?;
    let successes =
        serde_json::to_string(&prior.successes).map_err(|e| crate::file_error(out, e))?;
    write_atomic(&out.join(PRIOR_FILE), successes.as_bytes())?;
    let per_task = serde_json::to_string(&prior).map_err(|e| crate::file_error(out, e))?;
    write_atomic(&out.join(TASK_PRIOR_FILE), per_task.as_bytes())?;
    Ok(prior)
}

/// The SeqIK substeps the labels were made with (the model records them for its queries).
pub fn labels_substeps(labels: &LabelSet, data: &Path) -> Result<usize, RankError> {
    let s = labels.manifest().seqik_substeps;
    if !mpao_decode::SUBSTEPS_RANGE.contains(&s) {
        return Err(model_err(
            &data.join("manifest.json"),
            format!(
                "field `seqik_substeps`: {s} is not in {:?}",
                mpao_decode::SUBSTEPS_RANGE
            ),
        ));
    }
    Ok(s)
}

/// Trains f on `labels` (of `world`, from directory `data`) into the model directory `out`:
/// samples from `settings.views` views per training object and one per validation object
/// (`rendered` is called once per object), priors and Θ, then the loop (resuming from
/// `out/checkpoint`), `metrics.csv` and the curves. Returns the per-epoch metrics.
pub fn train_ranking(
    world: &World,
    labels: &LabelSet,
    data: &Path,
    out: &Path,
    settings: &RankingSettings,
    rendered: &(dyn Fn() + Sync),
    report: &mut dyn FnMut(JobEvent<'_>),
) -> Result<Vec<EpochMetrics>, RankError> {
    let substeps = labels_substeps(labels, data)?;
    let (config, seed) = (settings.config, settings.options.seed);
    let stop = settings.stop.as_deref();
    let sampling = SampleSettings {
        seed,
        config: &config,
        stop,
    };
    let train_samples = build_samples(
        world,
        labels,
        Split::Train,
        settings.views,
        &sampling,
        rendered,
    )?;
    let val_samples = build_samples(world, labels, Split::Val, 1, &sampling, rendered)?;
    report(JobEvent::Samples {
        train: train_samples.len(),
        val: val_samples.len(),
    });
    let prior = write_priors(world, labels, out)?.successes;
    let options = TrainOptions {
        seqik_substeps: substeps,
        base_motion: labels.manifest().base_motion,
        theta_hash: Some(labels.manifest().theta.hash()),
        labels_world_hash: Some(labels.manifest().world_hash.clone()),
        ..settings.options.clone()
    };
    let train_objects = objects_of(world, Split::Train).len();
    let metrics = train(
        out,
        config,
        &options,
        &train_samples,
        &val_samples,
        &TrainInit {
            prior_logits: Some(&prior_logits(&prior, train_objects)),
            weights: settings.init_weights.as_deref(),
            stop,
        },
        &mut |e| report(JobEvent::Train(e)),
    )?;
    write_curves(out, &metrics)?;
    Ok(metrics)
}

/// Writes `metrics.csv`, `loss.png` and `val_success.png` into `dir`.
pub fn write_curves(dir: &Path, metrics: &[EpochMetrics]) -> Result<(), RankError> {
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
    write_atomic(&dir.join("metrics.csv"), csv.as_bytes())?;
    let points = |f: &dyn Fn(&EpochMetrics) -> f64| -> Vec<(f64, f64)> {
        metrics.iter().map(|m| (m.epoch as f64, f(m))).collect()
    };
    let plot_err = RankError::Plot;
    mpao_render::plot::line_chart_fitted(
        &dir.join("loss.png"),
        "Training of the ranking network",
        "epoch",
        "binary cross-entropy",
        &[
            ("train".into(), points(&|m| m.train_loss)),
            ("validation".into(), points(&|m| m.val_loss)),
        ],
    )
    .map_err(plot_err)?;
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
    )
    .map_err(plot_err)
}
