//! The ranking network f (paper §IV-B): a ResNet backbone, two fully connected layers to 7040
//! values, reshaped to the 40 × 11 × 16 candidate map, and three convolutions over that map to
//! one logit per candidate θ0 (channel = arm × 4 + height, then grid row and column — the same
//! layout as [`mpao_search::theta::ThetaIndex`]).

use burn::module::{Module, Param};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::Initializer;
use burn::nn::{Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use mpao_search::theta::{ARMS, COLS, HEIGHTS, ROWS, SIZE};
use serde::{Deserialize, Serialize};

use crate::backbone::Backbone;

/// Channels of the candidate map: arm configurations × heights.
pub const MAP_CHANNELS: usize = ARMS * HEIGHTS.len();

/// Architecture and input of the ranking network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RankNetConfig {
    /// Basic blocks per ResNet stage: `[2, 2, 2, 2]` is ResNet-18, `[3, 4, 6, 3]` ResNet-34.
    pub blocks: [usize; 4],
    /// Channels of the first stage (64 in the standard ResNets; later stages double it).
    pub width: usize,
    /// Hidden units of the first fully connected layer.
    pub hidden: usize,
    /// Channels of the convolutions over the candidate map.
    pub head_channels: usize,
    /// Input image width (pixels).
    pub input_width: usize,
    /// Input image height (pixels).
    pub input_height: usize,
}

impl RankNetConfig {
    /// The CPU default: ResNet-18's topology at a quarter of its width, 160 × 120 input.
    pub fn cpu_default() -> Self {
        Self {
            blocks: [2, 2, 2, 2],
            width: 16,
            hidden: 512,
            head_channels: 64,
            input_width: 160,
            input_height: 120,
        }
    }

    /// Why this configuration cannot be built within bounded memory and time, naming the field
    /// and the bound; `None` when it can.
    pub fn problem(&self) -> Option<String> {
        let bounds: [(&str, usize, usize, usize); 5] = [
            ("width", self.width, 4, 256),
            ("hidden", self.hidden, 1, 8192),
            ("head_channels", self.head_channels, 1, 1024),
            ("input_width", self.input_width, 16, 1280),
            ("input_height", self.input_height, 16, 960),
        ];
        if let Some(b) = self.blocks.iter().find(|b| !(1..=16).contains(*b)) {
            return Some(format!(
                "`config.blocks`: {b} blocks in a stage (1..=16 accepted)"
            ));
        }
        bounds
            .iter()
            .find(|(_, v, lo, hi)| !(lo..=hi).contains(&v))
            .map(|(name, v, lo, hi)| format!("`config.{name}`: {v} is outside {lo}..={hi}"))
    }

    /// The paper's backbone: ResNet-34 (full width), 160 × 120 input.
    pub fn resnet34() -> Self {
        Self {
            blocks: [3, 4, 6, 3],
            width: 64,
            ..Self::cpu_default()
        }
    }

    /// A configuration by name: `resnet18-w16` (default), `resnet18`, `resnet34`, `resnet34-w16`.
    pub fn by_name(name: &str) -> Option<Self> {
        let base = Self::cpu_default();
        Some(match name {
            "resnet18-w16" => base,
            "resnet18" => Self { width: 64, ..base },
            "resnet34" => Self::resnet34(),
            "resnet34-w16" => Self {
                blocks: [3, 4, 6, 3],
                ..base
            },
            _ => return None,
        })
    }

    /// Builds the network with freshly initialised weights on `device`.
    pub fn init(&self, device: &Device) -> RankNet {
        let backbone = Backbone::new(&self.blocks, self.width, device);
        let head_conv = |i: usize, o: usize| {
            Conv2dConfig::new([i, o], [3, 3])
                .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                .init(device)
        };
        RankNet {
            fc1: LinearConfig::new(backbone.channels(), self.hidden).init(device),
            backbone,
            // Small weights: at the start the logits are the bias, which
            // [`RankNet::set_prior_logits`] sets to the training-split prior.
            fc2: LinearConfig::new(self.hidden, SIZE)
                .with_initializer(Initializer::Uniform {
                    min: -0.005,
                    max: 0.005,
                })
                .init(device),
            map1: head_conv(MAP_CHANNELS, self.head_channels),
            map2: head_conv(self.head_channels, self.head_channels),
            // Zero: the convolutions start as the identity of the residual head.
            map3: Conv2dConfig::new([self.head_channels, MAP_CHANNELS], [3, 3])
                .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                .with_initializer(Initializer::Zeros)
                .init(device),
        }
    }
}

/// The ranking network f: RGB image → one logit per candidate θ0. The three convolutions over
/// the candidate map are residual (they refine the fully connected layers' map), which lets the
/// network start from the training-split prior and learn what the image adds.
#[derive(Module, Debug)]
pub struct RankNet {
    backbone: Backbone,
    fc1: Linear,
    /// The second fully connected layer (7040 outputs).
    pub fc2: Linear,
    map1: Conv2d,
    map2: Conv2d,
    map3: Conv2d,
}

impl RankNet {
    /// Logits `[batch, 7040]` (candidate index order) of normalised images `[batch, 3, H, W]`.
    pub fn forward(&self, images: Tensor<4>) -> Tensor<2> {
        let [batch, _, _, _] = images.dims();
        let pooled = self.backbone.forward(images);
        let values = self.fc2.forward(relu(self.fc1.forward(pooled)));
        let map = values.reshape([batch, MAP_CHANNELS, ROWS, COLS]);
        let refined = relu(self.map1.forward(map.clone()));
        let refined = relu(self.map2.forward(refined));
        (map + self.map3.forward(refined)).reshape([batch, SIZE])
    }

    /// Sets the bias of the last fully connected layer to `logits` (one per candidate), so that
    /// an untrained network ranks Θ as the training split's success rates do.
    pub fn set_prior_logits(&mut self, logits: &[f32], device: &Device) {
        let bias = Tensor::<1>::from_data(TensorData::new(logits.to_vec(), [SIZE]), device);
        self.fc2.bias = Some(Param::from_tensor(bias));
    }
}

/// Log-odds of each candidate's training-split success rate, from `counts` successes out of
/// `objects` (add-½ smoothing, so no candidate is ruled out for ever).
pub fn prior_logits(counts: &[f64], objects: usize) -> Vec<f32> {
    counts
        .iter()
        .map(|&c| {
            let p = (c + 0.5) / (objects as f64 + 1.0);
            (p / (1.0 - p)).ln() as f32
        })
        .collect()
}

/// Mean binary cross-entropy of `logits` against 0/1 `targets` (both `[batch, 7040]`), computed
/// as max(x, 0) − x·y + log(1 + e^−|x|), which never overflows.
pub fn bce_with_logits(logits: Tensor<2>, targets: Tensor<2>) -> Tensor<1> {
    let stable = relu(logits.clone()) - logits.clone() * targets + logits.abs().neg().exp().log1p();
    stable.mean()
}

/// Listwise cross-entropy: per image, −Σ q·log softmax(logits) with q uniform over its feasible
/// candidates, averaged over images with at least one. It rewards putting probability on *some*
/// feasible candidate, one unit per object however many it has — what success within k tries
/// needs — where BCE's gradient is dominated by objects with many feasible candidates (drawers).
pub fn listwise_cross_entropy(logits: Tensor<2>, targets: Tensor<2>) -> Tensor<1> {
    let [batch, _] = logits.dims();
    let counts = targets.clone().sum_dim(1); // [batch, 1]
    let has = counts.clone().clamp_max(1.0);
    let q = targets / counts.clamp_min(1.0);
    let per_image = (q * burn::tensor::activation::log_softmax(logits, 1))
        .sum_dim(1)
        .neg()
        .reshape([batch]);
    per_image.sum() / has.sum().clamp_min(1.0)
}
