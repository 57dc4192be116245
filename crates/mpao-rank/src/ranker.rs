//! A trained network scoring images at query time (CPU, no gradients).

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;

use crate::input::InputImage;
use crate::model::{RankNet, RankNetConfig};
use crate::store::{load_model, ModelInfo};
use crate::train::image_tensor;
use crate::RankError;

/// A loaded ranking network.
pub struct Ranker {
    model: RankNet,
    info: ModelInfo,
    device: Device,
}

impl Ranker {
    /// Loads `dir/model.json` and `dir/model.safetensors` for inference on the CPU.
    pub fn load(dir: &Path) -> Result<Self, RankError> {
        let device = Device::flex();
        let (model, info) = load_model(dir, &device)?;
        Ok(Self {
            model: model.valid(),
            info,
            device,
        })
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
}
