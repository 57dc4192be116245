//! The network's output map read back: per cell the mask logit, and over a set of cells the
//! part's kind and hinge side as mean probabilities.

use super::net::{HINGE0, KIND0, KINDS, MASK, OUTPUTS};

/// One image's output map, `OUTPUTS` planes of `width` × `height` cells.
#[derive(Clone, Debug)]
pub struct OutputMap {
    /// Cells a row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    data: Vec<f32>,
}

impl OutputMap {
    /// The maps of a batch's flattened output `[b, OUTPUTS, height, width]`.
    pub fn split(flat: &[f32], width: usize, height: usize) -> Vec<Self> {
        flat.chunks_exact(OUTPUTS * width * height)
            .map(|c| Self {
                width,
                height,
                data: c.to_vec(),
            })
            .collect()
    }

    fn at(&self, channel: usize, x: usize, y: usize) -> f32 {
        self.data[(channel * self.height + y) * self.width + x]
    }

    /// The mask logit of cell (x, y).
    pub fn mask_logit(&self, x: usize, y: usize) -> f32 {
        self.at(MASK, x, y)
    }

    /// The mask logit at continuous cell coordinates (bilinear between cell centres).
    pub fn mask_logit_at(&self, x: f64, y: f64) -> f32 {
        let cx = (x - 0.5).clamp(0.0, (self.width - 1) as f64);
        let cy = (y - 0.5).clamp(0.0, (self.height - 1) as f64);
        let (x0, y0) = (cx.floor() as usize, cy.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = ((cx - x0 as f64) as f32, (cy - y0 as f64) as f32);
        let top = self.mask_logit(x0, y0) * (1.0 - fx) + self.mask_logit(x1, y0) * fx;
        let bottom = self.mask_logit(x0, y1) * (1.0 - fx) + self.mask_logit(x1, y1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// Mean softmax of `n` logits from channel `first` over `cells`.
    fn mean_softmax(&self, first: usize, n: usize, cells: &[(usize, usize)]) -> Vec<f64> {
        let mut mean = vec![0.0; n];
        for &(x, y) in cells {
            let logits: Vec<f64> = (0..n)
                .map(|k| f64::from(self.at(first + k, x, y)))
                .collect();
            let top = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = logits.iter().map(|l| (l - top).exp()).collect();
            let sum: f64 = e.iter().sum();
            for (m, v) in mean.iter_mut().zip(&e) {
                *m += v / sum / cells.len() as f64;
            }
        }
        mean
    }

    /// The most probable kind over `cells` (index in [`KINDS`]) and its mean probability.
    pub fn kind(&self, cells: &[(usize, usize)]) -> (usize, f64) {
        argmax(&self.mean_softmax(KIND0, KINDS.len(), cells))
    }

    /// The more probable hinge side over `cells` (0 left, 1 right) and its mean probability.
    pub fn hinge(&self, cells: &[(usize, usize)]) -> (usize, f64) {
        argmax(&self.mean_softmax(HINGE0, 2, cells))
    }
}

fn argmax(p: &[f64]) -> (usize, f64) {
    p.iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |best, (i, v)| {
            if v > best.1 {
                (i, v)
            } else {
                best
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_is_the_mean_softmax_over_the_cells() {
        // Two cells; kind 3 has logit 10 in the first, kind 5 logit 10 in the second, and kind 3
        // logit 5 in the second too: kind 3 wins on the mean.
        let (w, h) = (2, 1);
        let mut flat = vec![0.0f32; OUTPUTS * w * h];
        let idx = |c: usize, x: usize| c * w + x;
        flat[idx(KIND0 + 3, 0)] = 10.0;
        flat[idx(KIND0 + 5, 1)] = 10.0;
        flat[idx(KIND0 + 3, 1)] = 5.0;
        let map = &OutputMap::split(&flat, w, h)[0];
        let (k, p) = map.kind(&[(0, 0), (1, 0)]);
        assert_eq!(k, 3);
        assert!(p > 0.5 && p < 1.0, "{p}");
    }

    #[test]
    fn bilinear_mask_logits_meet_the_cell_values_at_centres() {
        let (w, h) = (2, 2);
        let mut flat = vec![0.0f32; OUTPUTS * w * h];
        flat[..4].copy_from_slice(&[0.0, 4.0, 8.0, 12.0]);
        let map = &OutputMap::split(&flat, w, h)[0];
        assert_eq!(map.mask_logit_at(0.5, 0.5), 0.0);
        assert_eq!(map.mask_logit_at(1.5, 1.5), 12.0);
        assert!((map.mask_logit_at(1.0, 1.0) - 6.0).abs() < 1e-6);
    }
}
