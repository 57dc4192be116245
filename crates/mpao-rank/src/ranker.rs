//! A trained network scoring images at query time (CPU, no gradients).

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;

use crate::input::{image_tensor, InputImage};
use crate::model::{RankNet, RankNetConfig};
use crate::store::{load_model, ModelInfo};
use crate::task_prior::{TaskPrior, FILE as TASK_PRIOR_FILE};
use crate::RankError;

/// A loaded ranking network.
pub struct Ranker {
    model: RankNet,
    info: ModelInfo,
    device: Device,
    task_prior: Option<TaskPrior>,
}

impl Ranker {
    /// Loads `dir/model.json` and `dir/model.safetensors` for inference on the CPU, and
    /// `dir/task_prior.json` if the model has one (models trained before it was written have not:
    /// `mpao train --priors-only` adds it).
    pub fn load(dir: &Path) -> Result<Self, RankError> {
        let device = Device::flex();
        let (model, info) = load_model(dir, &device)?;
        let prior_path = dir.join(TASK_PRIOR_FILE);
        let task_prior = if prior_path.exists() {
            Some(TaskPrior::read(&prior_path)?)
        } else {
            None
        };
        Ok(Self {
            model: model.valid(),
            info,
            device,
            task_prior,
        })
    }

    /// The task prior the query conditions on, if the model has one.
    pub fn task_prior(&self) -> Option<&TaskPrior> {
        self.task_prior.as_ref()
    }

    /// Architecture and input resolution.
    pub fn config(&self) -> &RankNetConfig {
        &self.info.config
    }

    /// What `model.json` says about the model.
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    /// The 7040 logits of one image (candidate index order) and the seconds the forward pass took.
    pub fn scores(&self, image: &InputImage) -> (Vec<f32>, f64) {
        let start = Instant::now();
        let x = image_tensor(&[image], &self.info.config, None, &self.device);
        let scores = self
            .model
            .forward(x)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_else(|_| vec![f32::NAN; mpao_search::theta::SIZE]);
        (scores, start.elapsed().as_secs_f64())
    }

    /// The query's scores for `object`: f's logits of `image` shifted by the task prior (f's
    /// logits alone without one), and the seconds it took.
    pub fn query_scores(
        &self,
        image: &InputImage,
        object: &mpao_world::ArticulatedObject,
    ) -> (Vec<f32>, f64) {
        let start = Instant::now();
        let (mut scores, _) = self.scores(image);
        self.condition(&mut scores, object);
        (scores, start.elapsed().as_secs_f64())
    }

    /// Shifts f's logits `scores` for `object` by the model's task prior (none: unchanged).
    pub fn condition(&self, scores: &mut [f32], object: &mpao_world::ArticulatedObject) {
        if let Some(prior) = &self.task_prior {
            prior.condition(scores, object);
        }
    }
}
