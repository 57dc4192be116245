//! A trained network scoring images at query time (CPU, no gradients).

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;

use crate::input::{image_tensor, InputImage};
use crate::model::{RankNet, RankNetConfig};
use crate::model_dir::ModelDir;
use crate::store::ModelInfo;
use crate::task_prior::TaskPrior;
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
    /// `dir/task_prior.json` if the model has one.
    pub fn load(dir: &Path) -> Result<Self, RankError> {
        Self::open(&ModelDir::at(dir))
    }

    /// Loads the network of `dir` (on disk or shipped) for inference on the CPU, with its task
    /// prior if it has one.
    pub fn open(dir: &ModelDir) -> Result<Self, RankError> {
        let device = Device::flex();
        let (model, info) = dir.network(&device)?;
        Ok(Self {
            model: model.valid(),
            info,
            device,
            task_prior: dir.task_prior()?,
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
