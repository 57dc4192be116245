//! What a training run is set to and what it measured: the options and per-epoch metrics that
//! `model.json` and the checkpoints record.

use mpao_decode::whole_body::BaseMotion;
use serde::{Deserialize, Serialize};

use crate::input::Augmentation;

/// What a training run accepts, each setting's bounds: `mpao train`'s flags and Python's
/// `mpao.train` check against these (counts that size work or memory are bounded).
pub mod limits {
    use std::ops::RangeInclusive;

    /// Passes over the training set.
    pub const EPOCHS: RangeInclusive<usize> = 1..=10_000;
    /// Images per optimisation step.
    pub const BATCH_SIZE: RangeInclusive<usize> = 1..=1024;
    /// Rendered views per training object.
    pub const VIEWS: RangeInclusive<usize> = 1..=64;
    /// Adam's learning rate.
    pub const LEARNING_RATE: RangeInclusive<f64> = 1e-9..=1.0;
    /// Weight of the listwise ranking term.
    pub const LISTWISE_WEIGHT: RangeInclusive<f64> = 0.0..=100.0;
}

/// Training hyper-parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainOptions {
    /// Passes over the training samples.
    pub epochs: usize,
    /// Images per step.
    pub batch_size: usize,
    /// Adam's learning rate (cosine-decayed to 5% over the run).
    pub learning_rate: f64,
    /// Seed of initialisation, shuffles and augmentations.
    pub seed: u64,
    /// Weight of the listwise cross-entropy added to BCE (0: the paper's BCE alone).
    #[serde(default)]
    pub listwise_weight: f64,
    /// SeqIK's substeps in the labels trained on (their manifest's `seqik_substeps`): the
    /// decoder the ranking is for, which queries with this model decode with. Models trained
    /// before it was recorded were trained on labels of the default decoder.
    #[serde(default = "default_substeps")]
    pub seqik_substeps: usize,
    /// How the base moved in the labels trained on (their manifest's `base_motion`): queries
    /// with this model decode with the same base motion. Absent: fixed, the paper's.
    #[serde(default, skip_serializing_if = "BaseMotion::is_fixed")]
    pub base_motion: BaseMotion,
    /// Hash of the Θ the labels were made with ([`mpao_search::theta::ThetaSet::hash`]); the
    /// model directory holds that Θ as `theta.json`, and queries rank it, never another.
    /// `None` for models trained before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hash: Option<String>,
    /// Hash of the world the labels were made from (for the record: a model ranks views of any
    /// world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels_world_hash: Option<String>,
    /// Augmentation of training images.
    #[serde(skip, default)]
    pub augmentation: Augmentation,
}

impl Default for TrainOptions {
    fn default() -> Self {
        Self {
            epochs: 12,
            batch_size: 32,
            learning_rate: 1e-3,
            seed: 0,
            listwise_weight: 0.0,
            seqik_substeps: mpao_decode::DEFAULT_SUBSTEPS,
            base_motion: BaseMotion::Fixed,
            theta_hash: None,
            labels_world_hash: None,
            augmentation: Augmentation::default(),
        }
    }
}

fn default_substeps() -> usize {
    mpao_decode::DEFAULT_SUBSTEPS
}

/// Metrics after one epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochMetrics {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss over the epoch's steps.
    pub train_loss: f64,
    /// Mean loss on the validation samples.
    pub val_loss: f64,
    /// Mean average precision of the ranking over validation samples with a feasible candidate.
    pub val_average_precision: f64,
    /// Validation samples whose top-ranked candidate is feasible (%).
    pub val_success_at_1: f64,
    /// Validation samples with a feasible candidate among the top 10 (%).
    pub val_success_at_10: f64,
    /// Validation samples with any feasible candidate: the ceiling of success@k (%).
    pub val_any_feasible: f64,
    /// Wall time of the epoch (s).
    pub seconds: f64,
}
