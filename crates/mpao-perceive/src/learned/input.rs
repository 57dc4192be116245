//! What the detection network reads and learns from: a frame resampled to its input size with
//! the target pixel, and (for training) the part's mask, kind and hinge side from a rendered
//! view's instance ids and the world's annotation.

use burn::tensor::{Device, Tensor, TensorData};
use mpao_render::rgbd::OBJECT_ID_BASE;
use mpao_render::views::View;
use mpao_world::{ArticulatedObject, HingeSide};

use super::net::{kind_index, DetectNetConfig, INPUTS, KINDS};
use crate::frame::Frame;

/// Standard deviation of the target channel's Gaussian (input pixels).
const TARGET_SIGMA: f32 = 2.0;
/// Depth the input's depth channel is divided by (m; the channel is `z / 4 − 0.5`, 0 at 2 m).
const DEPTH_SCALE: f32 = 4.0;

/// One frame at the network's input size: area-averaged RGB, the mean of the valid depths
/// under each input pixel (0: none), and the target pixel in input coordinates.
#[derive(Clone, Debug)]
pub struct NetInput {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
    depth_mm: Vec<u16>,
    target: [f32; 2],
}

/// The source pixels `[lo, hi)` that output pixel `i` of `n` covers in a row of `source` pixels.
fn footprint(i: usize, n: usize, source: usize) -> (usize, usize) {
    let lo = i * source / n;
    let hi = ((i + 1) * source).div_ceil(n).max(lo + 1).min(source);
    (lo, hi)
}

impl NetInput {
    /// `frame` resampled to `config`'s input size, the target at `pixel` (frame pixels).
    pub fn of_frame(frame: &Frame, pixel: [f64; 2], config: &DetectNetConfig) -> Self {
        let (fw, fh) = frame.size();
        let (w, h) = (config.input_width, config.input_height);
        let mut rgb = Vec::with_capacity(w * h);
        let mut depth_mm = Vec::with_capacity(w * h);
        for y in 0..h {
            let (y0, y1) = footprint(y, h, fh);
            for x in 0..w {
                let (x0, x1) = footprint(x, w, fw);
                let (mut sum, mut n) = ([0u32; 3], 0u32);
                let (mut z, mut nz) = (0.0f32, 0u32);
                for sy in y0..y1 {
                    for sx in x0..x1 {
                        let p = frame.rgb[sy * fw + sx];
                        for c in 0..3 {
                            sum[c] += u32::from(p[c]);
                        }
                        n += 1;
                        if let Some(d) = frame.depth[sy * fw + sx] {
                            z += d;
                            nz += 1;
                        }
                    }
                }
                rgb.push(sum.map(|s| (s / n.max(1)) as u8));
                let mean = if nz > 0 { z / nz as f32 } else { 0.0 };
                depth_mm.push((mean * 1000.0).round().clamp(0.0, 65535.0) as u16);
            }
        }
        let scale =
            |p: f64, n: usize, source: usize| ((p + 0.5) * n as f64 / source as f64 - 0.5) as f32;
        Self {
            width: w,
            height: h,
            rgb,
            depth_mm,
            target: [scale(pixel[0], w, fw), scale(pixel[1], h, fh)],
        }
    }

    /// Appends the six channels (RGB normalised, depth, depth valid, target), mirrored left to
    /// right with `flip`, colours scaled by `gain`.
    fn push_channels(&self, flip: bool, gain: f32, out: &mut Vec<f32>) {
        let (w, h) = (self.width, self.height);
        let at = |x: usize, y: usize| y * w + if flip { w - 1 - x } else { x };
        for c in 0..3 {
            for y in 0..h {
                for x in 0..w {
                    let v = f32::from(self.rgb[at(x, y)][c]) / 255.0 * gain;
                    out.push((v.min(1.0) - 0.5) / 0.25);
                }
            }
        }
        for y in 0..h {
            for x in 0..w {
                let z = f32::from(self.depth_mm[at(x, y)]) / 1000.0;
                out.push(if z > 0.0 { z / DEPTH_SCALE - 0.5 } else { 0.0 });
            }
        }
        for y in 0..h {
            for x in 0..w {
                out.push(f32::from(u8::from(self.depth_mm[at(x, y)] > 0)));
            }
        }
        let tu = if flip {
            (w - 1) as f32 - self.target[0]
        } else {
            self.target[0]
        };
        let k = -0.5 / (TARGET_SIGMA * TARGET_SIGMA);
        for y in 0..h {
            for x in 0..w {
                let (du, dv) = (x as f32 - tu, y as f32 - self.target[1]);
                out.push((k * (du * du + dv * dv)).exp());
            }
        }
    }
}

/// A batch of inputs `[b, 6, H, W]`, each with its mirroring and colour gain.
pub fn input_tensor(inputs: &[(&NetInput, bool, f32)], device: &Device) -> Tensor<4> {
    let (w, h) = inputs
        .first()
        .map_or((0, 0), |(i, _, _)| (i.width, i.height));
    let mut data = Vec::with_capacity(inputs.len() * INPUTS * w * h);
    for (input, flip, gain) in inputs {
        input.push_channels(*flip, *gain, &mut data);
    }
    Tensor::from_data(TensorData::new(data, [inputs.len(), INPUTS, h, w]), device)
}

/// What the network should answer for one input: the part's mask at the output map's size,
/// its kind (index in [`KINDS`]) and, for a side-hinged door, its hinge side (0 left, 1 right).
#[derive(Clone, Debug)]
pub struct NetTarget {
    /// 1 where the output cell lies at least half on the part.
    pub mask: Vec<u8>,
    /// The part's kind.
    pub kind: usize,
    /// The hinge side of a side-hinged door.
    pub hinge: Option<usize>,
}

/// Output cells the mask covers, of `w` × `h`: where `ids` (a `fw` × `fh` image) show `id` on at
/// least half of the cell's pixels.
fn mask_of(ids: &[u16], (fw, fh): (usize, usize), id: u16, (w, h): (usize, usize)) -> Vec<u8> {
    let mut mask = Vec::with_capacity(w * h);
    for y in 0..h {
        let (y0, y1) = footprint(y, h, fh);
        for x in 0..w {
            let (x0, x1) = footprint(x, w, fw);
            let (mut on, mut n) = (0, 0);
            for sy in y0..y1 {
                for sx in x0..x1 {
                    on += usize::from(ids[sy * fw + sx] == id);
                    n += 1;
                }
            }
            mask.push(u8::from(2 * on >= n.max(1)));
        }
    }
    mask
}

impl NetTarget {
    /// The answer for object `index` of its scene (`object`) in `view`; `None` for a kind the
    /// network does not know.
    pub fn of_view(
        view: &View,
        index: usize,
        object: &ArticulatedObject,
        config: &DetectNetConfig,
    ) -> Option<Self> {
        let img = &view.image;
        let kind = kind_index(object.category, object.articulation)?;
        let id = OBJECT_ID_BASE + index as u16;
        let mask = mask_of(
            &img.ids,
            (img.width as usize, img.height as usize),
            id,
            config.output_size(),
        );
        let hinge = match (KINDS[kind].1, object.hinge_side) {
            (mpao_world::ArticulationType::VerticalHinge, Some(HingeSide::Left)) => Some(0),
            (mpao_world::ArticulationType::VerticalHinge, Some(HingeSide::Right)) => Some(1),
            _ => None,
        };
        Some(Self { mask, kind, hinge })
    }

    /// The mask mirrored left to right (`w` cells a row) and the hinge side swapped, as a
    /// mirrored input needs.
    pub fn mirrored(&self, w: usize) -> Self {
        let mut mask = self.mask.clone();
        for row in mask.chunks_mut(w) {
            row.reverse();
        }
        Self {
            mask,
            kind: self.kind,
            hinge: self.hinge.map(|s| 1 - s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprints_tile_the_source_row() {
        for (n, source) in [(160, 320), (80, 320), (160, 300), (7, 20)] {
            let mut covered = vec![0; source];
            for i in 0..n {
                let (lo, hi) = footprint(i, n, source);
                assert!(lo < hi && hi <= source, "{i} {n} {source}");
                for c in &mut covered[lo..hi] {
                    *c += 1;
                }
            }
            assert!(covered.iter().all(|c| *c >= 1), "{n} {source}");
        }
        assert_eq!(footprint(3, 160, 320), (6, 8));
    }

    #[test]
    fn a_half_covered_cell_is_on_the_mask() {
        // A 4 × 2 id image, two 2 × 2 cells: the left one has 2 of 4 pixels of id 7.
        let ids = [7, 0, 1, 1, 7, 0, 7, 1];
        assert_eq!(mask_of(&ids, (4, 2), 7, (2, 1)), vec![1, 0]);
    }

    #[test]
    fn mirroring_reverses_rows_and_swaps_the_hinge() {
        let t = NetTarget {
            mask: vec![1, 0, 0, 0, 1, 1],
            kind: 1,
            hinge: Some(0),
        };
        let m = t.mirrored(3);
        assert_eq!(m.mask, vec![0, 0, 1, 1, 1, 0]);
        assert_eq!(m.hinge, Some(1));
        assert_eq!(m.mirrored(3).mask, t.mask);
    }
}
