//! The ResNet backbone shared by the ranking network and the imitation-learning baseline: a 7 × 7
//! stride-2 stem, 3 × 3 max-pool, four stages of basic blocks (channels doubling, stride 2 from
//! the second stage), global average pooling.

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};

/// A ResNet trunk: images `[batch, 3, H, W]` → pooled features `[batch, 8 × width]`.
#[derive(Module, Debug)]
pub struct Backbone {
    stem: Conv2d,
    stem_bn: BatchNorm,
    pool: MaxPool2d,
    blocks: Vec<BasicBlock>,
    channels: usize,
}

impl Backbone {
    /// A trunk with `blocks[s]` basic blocks in stage s and `width` channels in the first stage.
    pub fn new(blocks: &[usize; 4], width: usize, device: &Device) -> Self {
        let conv = |i: usize, o: usize, k: usize, s: usize| {
            Conv2dConfig::new([i, o], [k, k])
                .with_stride([s, s])
                .with_padding(PaddingConfig2d::Explicit(k / 2, k / 2, k / 2, k / 2))
                .with_bias(false)
                .init(device)
        };
        let mut stages = Vec::new();
        let mut channels = width;
        for (s, &n) in blocks.iter().enumerate() {
            let out = width << s;
            for b in 0..n {
                let stride = if b == 0 && s > 0 { 2 } else { 1 };
                let downsample = (stride != 1 || channels != out).then(|| Downsample {
                    conv: conv(channels, out, 1, stride),
                    bn: BatchNormConfig::new(out).init(device),
                });
                stages.push(BasicBlock {
                    conv1: conv(channels, out, 3, stride),
                    bn1: BatchNormConfig::new(out).init(device),
                    conv2: conv(out, out, 3, 1),
                    bn2: BatchNormConfig::new(out).init(device),
                    downsample,
                });
                channels = out;
            }
        }
        Self {
            stem: conv(3, width, 7, 2),
            stem_bn: BatchNormConfig::new(width).init(device),
            pool: MaxPool2dConfig::new([3, 3])
                .with_strides([2, 2])
                .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                .init(),
            blocks: stages,
            channels,
        }
    }

    /// Channels of the pooled features.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Pooled features `[batch, channels]` of normalised images `[batch, 3, H, W]`.
    pub fn forward(&self, images: Tensor<4>) -> Tensor<2> {
        let [batch, _, _, _] = images.dims();
        let mut x = self
            .pool
            .forward(relu(self.stem_bn.forward(self.stem.forward(images))));
        for block in &self.blocks {
            x = block.forward(x);
        }
        let [_, c, h, w] = x.dims();
        x.reshape([batch, c, h * w]).mean_dim(2).reshape([batch, c])
    }
}

/// A 1 × 1 projection of a residual branch.
#[derive(Module, Debug)]
pub struct Downsample {
    conv: Conv2d,
    bn: BatchNorm,
}

/// ResNet's basic block: two 3 × 3 convolutions with batch norm and a residual connection.
#[derive(Module, Debug)]
pub struct BasicBlock {
    conv1: Conv2d,
    bn1: BatchNorm,
    conv2: Conv2d,
    bn2: BatchNorm,
    downsample: Option<Downsample>,
}

impl BasicBlock {
    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let y = relu(self.bn1.forward(self.conv1.forward(x.clone())));
        let y = self.bn2.forward(self.conv2.forward(y));
        let skip = match &self.downsample {
            Some(d) => d.bn.forward(d.conv.forward(x)),
            None => x,
        };
        relu(y + skip)
    }
}
