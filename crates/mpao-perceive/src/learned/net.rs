//! The detection network: a small encoder–decoder over the RGB-D frame and a target channel.
//!
//! Input `[batch, 6, H, W]` (RGB, depth, depth-valid, a Gaussian at the target pixel) at
//! [`DetectNetConfig::input_width`] × `input_height`; three stride-2 stages to an eighth of
//! that, three dilated convolutions there (so the target's mark reaches across a fridge door),
//! two upsampling stages with skips back to a half-size map with, per cell: the logit that
//! it belongs to the part under the target ([`MASK`]), the logits of the part's kind
//! ([`KINDS`]) and of its hinge side.

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::module::interpolate;
use burn::tensor::ops::{InterpolateMode, InterpolateOptions};
use burn::tensor::{Device, Tensor};
use mpao_world::{ArticulationType, Category};
use serde::{Deserialize, Serialize};

/// The kinds of part the network tells apart: each a category with its articulation type (the
/// combinations the world generator makes).
pub const KINDS: [(Category, ArticulationType); 12] = [
    (Category::Drawer, ArticulationType::Prismatic),
    (Category::BaseCabinetDoor, ArticulationType::VerticalHinge),
    (Category::WallCabinetDoor, ArticulationType::VerticalHinge),
    (Category::WallCabinetDoor, ArticulationType::UpHinge),
    (Category::PantryDoor, ArticulationType::VerticalHinge),
    (Category::FridgeDoor, ArticulationType::VerticalHinge),
    (Category::OvenDoor, ArticulationType::DownHinge),
    (Category::DishwasherDoor, ArticulationType::DownHinge),
    (Category::MicrowaveDoor, ArticulationType::VerticalHinge),
    (Category::VanityDoor, ArticulationType::VerticalHinge),
    (Category::ToiletLid, ArticulationType::UpHinge),
    (Category::SlidingDoor, ArticulationType::Sliding),
];

/// The index in [`KINDS`] of a category and type; sliding sashes count as sliding doors.
pub fn kind_index(category: Category, articulation: ArticulationType) -> Option<usize> {
    let category = match category {
        Category::SlidingWindow => Category::SlidingDoor,
        c => c,
    };
    KINDS
        .iter()
        .position(|&(c, a)| c == category && a == articulation)
}

/// Output channel of the mask logit.
pub const MASK: usize = 0;
/// First output channel of the kind logits.
pub const KIND0: usize = 1;
/// First of the two hinge-side logits (left, right).
pub const HINGE0: usize = KIND0 + KINDS.len();
/// Output channels.
pub const OUTPUTS: usize = HINGE0 + 2;
/// Input channels: RGB, depth, depth valid, target.
pub const INPUTS: usize = 6;
/// The input's size relative to the output map's (the map is half the input).
pub const OUTPUT_STRIDE: usize = 2;

/// Architecture and input of the detection network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectNetConfig {
    /// Channels of the full-size first stage and of the three stride-2 stages (at most 64, so
    /// a hostile file cannot ask for gigabytes of activations).
    pub widths: [usize; 4],
    /// Input width (pixels; a multiple of 8, at most 640). Frames of another aspect ratio are
    /// resampled to it unevenly.
    pub input_width: usize,
    /// Input height (pixels; a multiple of 8, at most 480).
    pub input_height: usize,
}

impl Default for DetectNetConfig {
    /// The CPU default: 160 × 120 input (half a 320 × 240 frame), widths 12–48.
    fn default() -> Self {
        Self {
            widths: [12, 24, 32, 48],
            input_width: 160,
            input_height: 120,
        }
    }
}

impl DetectNetConfig {
    /// Why this configuration cannot be built within bounded memory and time, naming the field
    /// and the bound; `None` when it can.
    pub fn problem(&self) -> Option<String> {
        if let Some(w) = self.widths.iter().find(|w| !(4..=64).contains(*w)) {
            return Some(format!("`config.widths`: {w} channels (4..=64 accepted)"));
        }
        for (name, v, hi) in [
            ("input_width", self.input_width, 640),
            ("input_height", self.input_height, 480),
        ] {
            if !(32..=hi).contains(&v) || v % 8 != 0 {
                return Some(format!(
                    "`config.{name}`: {v} is not a multiple of 8 in 32..={hi}"
                ));
            }
        }
        None
    }

    /// Width and height of the output map.
    pub fn output_size(&self) -> (usize, usize) {
        (
            self.input_width / OUTPUT_STRIDE,
            self.input_height / OUTPUT_STRIDE,
        )
    }

    /// Builds the network with freshly initialised weights on `device`.
    pub fn init(&self, device: &Device) -> DetectNet {
        let [w0, w1, w2, w3] = self.widths;
        let block = |i, o, stride, dilation| ConvBn::new(i, o, stride, dilation, device);
        DetectNet {
            stem: block(INPUTS, w0, 1, 1),
            down1: block(w0, w1, 2, 1),
            conv1: block(w1, w1, 1, 1),
            down2: block(w1, w2, 2, 1),
            conv2: block(w2, w2, 1, 1),
            down3: block(w2, w3, 2, 1),
            context: vec![
                block(w3, w3, 1, 1),
                block(w3, w3, 1, 2),
                block(w3, w3, 1, 4),
            ],
            up2: block(w3 + w2, w2, 1, 1),
            up1: block(w2 + w1, w1, 1, 1),
            head: Conv2dConfig::new([w1, OUTPUTS], [1, 1]).init(device),
        }
    }
}

/// A 3 × 3 convolution, batch norm and ReLU.
#[derive(Module, Debug)]
pub struct ConvBn {
    conv: Conv2d,
    bn: BatchNorm,
}

impl ConvBn {
    fn new(i: usize, o: usize, stride: usize, dilation: usize, device: &Device) -> Self {
        Self {
            conv: Conv2dConfig::new([i, o], [3, 3])
                .with_stride([stride, stride])
                .with_dilation([dilation, dilation])
                .with_padding(PaddingConfig2d::Explicit(
                    dilation, dilation, dilation, dilation,
                ))
                .with_bias(false)
                .init(device),
            bn: BatchNormConfig::new(o).init(device),
        }
    }

    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        relu(self.bn.forward(self.conv.forward(x)))
    }
}

/// The detection network (see the module's documentation).
#[derive(Module, Debug)]
pub struct DetectNet {
    stem: ConvBn,
    down1: ConvBn,
    conv1: ConvBn,
    down2: ConvBn,
    conv2: ConvBn,
    down3: ConvBn,
    context: Vec<ConvBn>,
    up2: ConvBn,
    up1: ConvBn,
    head: Conv2d,
}

/// `x` upsampled to the height and width of `like` (nearest neighbour).
fn upsample_to(x: Tensor<4>, like: &Tensor<4>) -> Tensor<4> {
    let [_, _, h, w] = like.dims();
    interpolate(
        x,
        InterpolateOptions::new(InterpolateMode::Nearest).with_output_size([h, w]),
    )
}

impl DetectNet {
    /// The output map `[batch, OUTPUTS, H/2, W/2]` of inputs `[batch, 6, H, W]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let s0 = self.stem.forward(x);
        let s1 = self.conv1.forward(self.down1.forward(s0));
        let s2 = self.conv2.forward(self.down2.forward(s1.clone()));
        let mut s3 = self.down3.forward(s2.clone());
        for c in &self.context {
            s3 = c.forward(s3);
        }
        let u2 = self
            .up2
            .forward(Tensor::cat(vec![upsample_to(s3, &s2), s2], 1));
        let u1 = self
            .up1
            .forward(Tensor::cat(vec![upsample_to(u2, &s1), s1], 1));
        self.head.forward(u1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_generated_category_has_a_kind_and_kinds_are_distinct() {
        for (i, (c, a)) in KINDS.iter().enumerate() {
            assert_eq!(kind_index(*c, *a), Some(i));
        }
        assert_eq!(
            kind_index(Category::SlidingWindow, ArticulationType::Sliding),
            kind_index(Category::SlidingDoor, ArticulationType::Sliding)
        );
        assert_eq!(
            kind_index(Category::Drawer, ArticulationType::UpHinge),
            None
        );
    }

    #[test]
    fn the_output_map_is_half_the_input() {
        let _turn = crate::learned::DEVICE_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        let device = Device::flex();
        let config = DetectNetConfig::default();
        let net = config.init(&device);
        let x = Tensor::<4>::zeros([2, INPUTS, 120, 160], &device);
        assert_eq!(net.forward(x).dims(), [2, OUTPUTS, 60, 80]);
        assert_eq!(config.output_size(), (80, 60));
    }

    #[test]
    fn sizes_that_do_not_halve_three_times_are_refused() {
        let bad = DetectNetConfig {
            input_width: 100,
            ..DetectNetConfig::default()
        };
        assert!(bad.problem().unwrap().contains("input_width"));
        assert!(DetectNetConfig::default().problem().is_none());
    }
}
