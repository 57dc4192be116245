//! How the detector trains and what each epoch measured: the records a detector directory keeps
//! (`detector.json`, `metrics.csv`) and training reads back to resume.

use serde::{Deserialize, Serialize};

/// How the detector trains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectOptions {
    /// Passes over the training objects (each with a fresh view).
    pub epochs: usize,
    /// Images per step.
    pub batch_size: usize,
    /// Adam's learning rate (cosine-decayed to 5 % over the run).
    pub learning_rate: f64,
    /// Seed of initialisation, views, shuffles and augmentations.
    pub seed: u64,
    /// Show each training object the same view every epoch (the first `mpao render --seed
    /// SEED` renders) instead of a fresh one: for a world too small to generalise from.
    #[serde(default)]
    pub fixed_views: bool,
}

impl Default for DetectOptions {
    fn default() -> Self {
        Self {
            epochs: 14,
            batch_size: 16,
            learning_rate: 2e-3,
            seed: 0,
            fixed_views: false,
        }
    }
}

/// One epoch's figures (`metrics.csv`, `detector.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectEpoch {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss.
    pub train_loss: f64,
    /// Mean validation loss.
    pub val_loss: f64,
    /// Mean intersection over union of predicted and true masks on the validation views.
    pub val_mask_iou: f64,
    /// Share of validation views whose kind (category and type) is right.
    pub val_kind_accuracy: f64,
    /// Seconds the epoch took (rendering included).
    pub seconds: f64,
}
