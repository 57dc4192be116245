//! MPAO's learned ranking (paper §IV-B): a CNN f that scores the 7040 candidate θ0 of Θ from one
//! RGB image with the target marker, trained with binary cross-entropy against the labels.
//!
//! - [`backbone`]: the ResNet trunk;
//! - [`model`]: the network (ResNet backbone → 2 FC → 40 × 11 × 16 map → 3 convolutions);
//! - [`input`]: the input image (marker, resolution, normalisation) and augmentations;
//! - [`data`]: training samples from the world's views and the label dataset;
//! - [`options`]: a training run's options and per-epoch metrics, as model files record them;
//! - [`train`]: the training loop, validation metrics, checkpoints and resume;
//! - [`imitation_job`]: the imitation baseline's training run, label dataset in, model out;
//! - [`train_job`]: a whole training run, label dataset in, model directory out (priors, Θ, curves);
//! - [`store`]: model files (safetensors weights + JSON);
//! - [`model_dir`]: a model directory on disk or shipped — its network, Θ and priors, checked;
//! - [`shipped`]: the model trained on the `paper` preset that ships inside mpao;
//! - [`metrics`]: average precision and success@k of a ranking;
//! - [`imitation`], [`imitation_train`]: the imitation-learning baseline (K plans, Hungarian
//!   matching, an error head to sort them);
//! - [`ranker`]: a trained model scoring one image at query time;
//! - [`task_prior`]: training success rates per task, which shift f's logits at query time;

pub mod backbone;
pub mod data;
pub mod imitation;
pub mod imitation_job;
pub mod imitation_train;
pub mod input;
pub mod metrics;
pub mod model;
pub mod model_dir;
pub mod options;
pub mod ranker;
pub mod run_setup;
pub mod shipped;
pub mod store;
pub mod task_prior;
pub mod train;
pub mod train_job;

use std::path::PathBuf;

/// Errors of the learned ranking.
#[derive(Debug, thiserror::Error)]
pub enum RankError {
    /// The run was asked to stop (its `stop` flag set); the checkpoint holds every finished epoch.
    #[error("stopped on request; the checkpoint keeps every finished epoch and the same call resumes from it")]
    Interrupted,
    /// An object has no label file.
    #[error("{path}: no labels for object {object} (run `mpao label` on this world first)")]
    MissingLabels {
        /// The missing file.
        path: PathBuf,
        /// The object.
        object: String,
    },
    /// A label file could not be read, or is of another world or Θ.
    #[error(transparent)]
    Labels(#[from] mpao_search::DatasetError),
    /// A model or checkpoint file could not be written or read.
    #[error("{path}: {reason}")]
    Model {
        /// The file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// A model or checkpoint file could not be written or read; the cause is the source.
    #[error("{path}")]
    File {
        /// The file.
        path: PathBuf,
        /// What failed (I/O, JSON, safetensors, burn's recorder).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A training curve could not be drawn.
    #[error(transparent)]
    Plot(#[from] mpao_render::plot::PlotError),
    /// A split has no samples.
    #[error("no {0} samples (no object of that split has a valid view)")]
    NoSamples(String),
}

/// A [`RankError::File`] on `path` caused by `source`.
pub(crate) fn file_error(
    path: &std::path::Path,
    source: impl Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
) -> RankError {
    RankError::File {
        path: path.to_path_buf(),
        source: source.into(),
    }
}
