//! The network's input: the view's RGB image with the target marker, box-filtered down to the
//! input resolution, and the training-time augmentations (colour jitter, small shifts that keep
//! the marker inside the image).

use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

use crate::model::RankNetConfig;

/// Per-channel mean of the normalisation (ImageNet's, so pretrained weights fit).
pub const MEAN: [f32; 3] = [0.485, 0.456, 0.406];
/// Per-channel standard deviation of the normalisation.
pub const STD: [f32; 3] = [0.229, 0.224, 0.225];

/// One input image: `height × width × 3` bytes (row-major RGB) and where the marker is.
#[derive(Clone, Debug, PartialEq)]
pub struct InputImage {
    /// Width (pixels).
    pub width: usize,
    /// Height (pixels).
    pub height: usize,
    /// Row-major RGB bytes.
    pub rgb: Vec<u8>,
    /// The target marker's centre in this image's pixels.
    pub marker: [f32; 2],
}

impl InputImage {
    /// Box-filters a `src_w × src_h` RGB image (with its marker at `marker`) to `width × height`.
    /// Each output pixel averages the source pixels whose centres fall inside it.
    pub fn from_rgb(
        src: &[[u8; 3]],
        src_w: usize,
        src_h: usize,
        marker: [f64; 2],
        width: usize,
        height: usize,
    ) -> Self {
        let mut sums = vec![[0u32; 4]; width * height];
        for y in 0..src_h {
            let oy = (y * height / src_h).min(height - 1);
            for x in 0..src_w {
                let ox = (x * width / src_w).min(width - 1);
                let s = &mut sums[oy * width + ox];
                let p = src[y * src_w + x];
                s[0] += u32::from(p[0]);
                s[1] += u32::from(p[1]);
                s[2] += u32::from(p[2]);
                s[3] += 1;
            }
        }
        let rgb = sums
            .iter()
            .flat_map(|s| {
                let n = s[3].max(1);
                [0, 1, 2].map(|c| ((s[c] + n / 2) / n) as u8)
            })
            .collect();
        let scale = [width as f64 / src_w as f64, height as f64 / src_h as f64];
        Self {
            width,
            height,
            rgb,
            marker: [(marker[0] * scale[0]) as f32, (marker[1] * scale[1]) as f32],
        }
    }

    /// Writes the normalised image, channel-major (`3 × height × width`), into `out`.
    pub fn write_normalised(&self, out: &mut [f32]) {
        let plane = self.width * self.height;
        for i in 0..plane {
            for c in 0..3 {
                out[c * plane + i] = (f32::from(self.rgb[3 * i + c]) / 255.0 - MEAN[c]) / STD[c];
            }
        }
    }
}

/// Strength of the training-time augmentations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Augmentation {
    /// Largest shift in each direction (pixels of the input image).
    pub max_shift: i32,
    /// The marker stays at least this far inside the image after a shift (pixels).
    pub marker_margin: f32,
    /// Brightness gain range: 1 ± this.
    pub brightness: f32,
    /// Contrast gain range about the image mean: 1 ± this.
    pub contrast: f32,
    /// Per-channel gain range: 1 ± this.
    pub channel: f32,
}

impl Default for Augmentation {
    fn default() -> Self {
        Self {
            max_shift: 6,
            marker_margin: 3.0,
            brightness: 0.2,
            contrast: 0.2,
            channel: 0.05,
        }
    }
}

impl Augmentation {
    /// No augmentation.
    pub fn none() -> Self {
        Self {
            max_shift: 0,
            marker_margin: 0.0,
            brightness: 0.0,
            contrast: 0.0,
            channel: 0.0,
        }
    }

    /// A randomly jittered and shifted copy of `image` (edge pixels repeat into the gap).
    pub fn apply(&self, image: &InputImage, rng: &mut impl Rng) -> InputImage {
        let (w, h) = (image.width as i32, image.height as i32);
        let shift = |rng: &mut dyn rand::RngCore, pos: f32, size: i32| -> i32 {
            if self.max_shift == 0 {
                return 0;
            }
            // Keep pos + shift within [margin, size - 1 - margin].
            let lo = (self.marker_margin - pos).ceil() as i32;
            let hi = ((size - 1) as f32 - self.marker_margin - pos).floor() as i32;
            let (lo, hi) = (lo.max(-self.max_shift), hi.min(self.max_shift));
            if lo > hi {
                0
            } else {
                rng.random_range(lo..=hi)
            }
        };
        let dx = shift(rng, image.marker[0], w);
        let dy = shift(rng, image.marker[1], h);
        let jitter = |rng: &mut dyn rand::RngCore, a: f32| {
            if a > 0.0 {
                1.0 + rng.random_range(-a..a)
            } else {
                1.0
            }
        };
        let brightness = jitter(rng, self.brightness);
        let contrast = jitter(rng, self.contrast);
        let channel = [0; 3].map(|_| jitter(rng, self.channel));
        let mean = image.rgb.iter().map(|&v| f32::from(v)).sum::<f32>() / image.rgb.len() as f32;
        let mut rgb = vec![0u8; image.rgb.len()];
        for y in 0..h {
            let sy = (y - dy).clamp(0, h - 1);
            for x in 0..w {
                let sx = (x - dx).clamp(0, w - 1);
                let src = 3 * (sy * w + sx) as usize;
                let dst = 3 * (y * w + x) as usize;
                for c in 0..3 {
                    let v = f32::from(image.rgb[src + c]);
                    let v = ((v - mean) * contrast + mean) * brightness * channel[c];
                    rgb[dst + c] = v.round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        InputImage {
            width: image.width,
            height: image.height,
            rgb,
            marker: [image.marker[0] + dx as f32, image.marker[1] + dy as f32],
        }
    }
}

/// Normalised (and, with `augment`, augmented) images as one tensor `[b, 3, H, W]`.
pub fn image_tensor(
    images: &[&InputImage],
    config: &RankNetConfig,
    augment: Option<(&Augmentation, &mut rand_chacha::ChaCha8Rng)>,
    device: &Device,
) -> Tensor<4> {
    let (w, h) = (config.input_width, config.input_height);
    let plane = 3 * w * h;
    let mut pixels = vec![0f32; images.len() * plane];
    let mut augment = augment;
    for (k, image) in images.iter().enumerate() {
        let out = &mut pixels[k * plane..(k + 1) * plane];
        match augment.as_mut() {
            Some((aug, rng)) => aug.apply(image, *rng).write_normalised(out),
            None => image.write_normalised(out),
        }
    }
    Tensor::from_data(TensorData::new(pixels, [images.len(), 3, h, w]), device)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn gradient(w: usize, h: usize) -> Vec<[u8; 3]> {
        (0..w * h)
            .map(|i| [(i % w) as u8, (i / w) as u8, 7])
            .collect()
    }

    #[test]
    fn box_filter_halves_exactly() {
        let src = gradient(8, 6);
        let img = InputImage::from_rgb(&src, 8, 6, [4.0, 2.0], 4, 3);
        // Output pixel (1, 2) averages x ∈ {2, 3}, y ∈ {4, 5}: red 2.5 → 3 (rounded half up), green 4.5 → 5.
        let p = &img.rgb[3 * (2 * 4 + 1)..3 * (2 * 4 + 1) + 3];
        assert_eq!(p, &[3, 5, 7]);
        assert_eq!(img.marker, [2.0, 1.0]);
    }

    #[test]
    fn shifts_keep_the_marker_inside_and_move_it_with_the_pixels() {
        let src: Vec<[u8; 3]> = gradient(40, 30);
        let mut img = InputImage::from_rgb(&src, 40, 30, [1.0, 28.0], 40, 30);
        // A red marker pixel at (1, 28).
        let m = 3 * (28 * 40 + 1);
        img.rgb[m..m + 3].copy_from_slice(&[255, 0, 0]);
        let aug = Augmentation {
            brightness: 0.0,
            contrast: 0.0,
            channel: 0.0,
            ..Augmentation::default()
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let out = aug.apply(&img, &mut rng);
            let [u, v] = out.marker;
            assert!(
                (3.0..=36.0).contains(&u) && (3.0..=26.0).contains(&v),
                "{u} {v}"
            );
            let i = 3 * (v as usize * 40 + u as usize);
            assert_eq!(&out.rgb[i..i + 3], &[255, 0, 0]);
        }
    }

    #[test]
    fn normalisation_inverts() {
        let img = InputImage {
            width: 1,
            height: 1,
            rgb: vec![0, 128, 255],
            marker: [0.0, 0.0],
        };
        let mut out = [0f32; 3];
        img.write_normalised(&mut out);
        for c in 0..3 {
            let back = (out[c] * STD[c] + MEAN[c]) * 255.0;
            assert!((back - f32::from(img.rgb[c])).abs() < 1e-3);
        }
    }
}
