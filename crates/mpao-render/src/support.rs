//! The base support assumption: what stands under a horizontal surface the camera sees from above.
//!
//! A head camera looking at a wall cabinet's handle sees the counter below it but not the lower
//! run under the counter, and the partial observation treats unseen space as free, so the check
//! accepted base columns standing against carcasses, plinths and doors below the picture (the
//! false accepts in `docs/learning.md`). Near the floor a mobile base's world is 2.5D: a surface
//! seen from above rests on something. [`ObservedPoints::base_support`] returns, under every
//! seen horizontal surface below the camera, boxes from the floor up to it.
//!
//! The query lets these boxes block the base column only. The arm reaches under counters and
//! over tables, where solid columns would refuse feasible plans (tried on the `paper` preset's
//! validation split: drawers fell from 92 % to 60 % within 10 tries). The surface's outline is
//! eroded by one 2 cm cell first, so a counter's 2.5 cm overhang does not push the base back
//! and a handle bar's top (one cell wide) holds nothing up; without the erosion two of six
//! solvable validation ovens were lost.

use mpao_world::OrientedBox;
use nalgebra::Vector3;

use crate::observation::{ObservedPoints, VOXEL};

/// A pixel's surface is horizontal when its normal is within ~20° of vertical (cosine).
pub const HORIZONTAL_COS: f64 = 0.94;
/// Neighbouring pixels farther apart than this are not on one surface (m).
pub const SURFACE_GAP: f64 = 0.05;
/// A surface is seen from above when it lies this much below the camera (m).
pub const BELOW_CAMERA: f64 = 0.05;
/// Cells eroded from the outline of the seen horizontal surfaces.
pub const EROSION: usize = 1;
/// Support cells in a row merge into one box when their tops agree within this much (m).
pub const TOP_TOLERANCE: f64 = VOXEL * 0.5;
/// Most cells a support grid may have: the points of one view lie within 5 m of its camera
/// (500 × 500 cells); more means the points are not one view's, and no support is assumed.
const MAX_CELLS: usize = 1 << 22;

/// Tops of seen horizontal surfaces on a grid of 2 cm floor cells (NaN: none).
struct TopGrid {
    /// Cell index of the grid's first cell (x, y).
    origin: (i64, i64),
    /// Cells along x and y.
    dims: (usize, usize),
    /// Highest seen surface per cell, row-major in y.
    tops: Vec<f64>,
}

impl TopGrid {
    /// The grid of `points`' highest tops (`None` without points, or when they span more than
    /// [`MAX_CELLS`]).
    fn from_surface_points(points: &[Vector3<f64>]) -> Option<Self> {
        let cell = |p: &Vector3<f64>| ((p.x / VOXEL).floor() as i64, (p.y / VOXEL).floor() as i64);
        let first = cell(points.first()?);
        let (mut lo, mut hi) = (first, first);
        for c in points.iter().map(cell) {
            lo = (lo.0.min(c.0), lo.1.min(c.1));
            hi = (hi.0.max(c.0), hi.1.max(c.1));
        }
        let span = |a: i64, b: i64| {
            b.checked_sub(a)
                .and_then(|d| usize::try_from(d).ok())
                .and_then(|d| d.checked_add(1))
        };
        let dims = (span(lo.0, hi.0)?, span(lo.1, hi.1)?);
        if dims.0.checked_mul(dims.1)? > MAX_CELLS {
            return None;
        }
        let mut grid = Self {
            origin: lo,
            dims,
            tops: vec![f64::NAN; dims.0 * dims.1],
        };
        for p in points {
            let (i, j) = cell(p);
            let k = (j - lo.1) as usize * dims.0 + (i - lo.0) as usize;
            // NaN.max(z) is z.
            grid.tops[k] = grid.tops[k].max(p.z);
        }
        Some(grid)
    }

    fn occupied(&self, i: i64, j: i64) -> bool {
        i >= 0
            && j >= 0
            && (i as usize) < self.dims.0
            && (j as usize) < self.dims.1
            && !self.tops[j as usize * self.dims.0 + i as usize].is_nan()
    }

    /// Keeps the cells whose eight neighbours are occupied too.
    fn erode(&mut self) {
        let kept: Vec<bool> = (0..self.tops.len())
            .map(|k| {
                let (i, j) = ((k % self.dims.0) as i64, (k / self.dims.0) as i64);
                (-1..=1).all(|dj| (-1..=1).all(|di| self.occupied(i + di, j + dj)))
            })
            .collect();
        for (top, keep) in self.tops.iter_mut().zip(kept) {
            if !keep {
                *top = f64::NAN;
            }
        }
    }

    /// Boxes from the floor (above the 2 cm floor layer the observation leaves out) to each
    /// cell's top, cells of a row merged while their tops agree within [`TOP_TOLERANCE`] (the run
    /// takes the highest top, so it contains every cell's column).
    fn columns(&self) -> Vec<OrientedBox> {
        let mut boxes = Vec::new();
        let push = |boxes: &mut Vec<OrientedBox>, j: usize, i0: usize, i1: usize, top: f64| {
            let x = (self.origin.0 + i0 as i64) as f64 * VOXEL;
            let y = (self.origin.1 + j as i64) as f64 * VOXEL;
            boxes.push(OrientedBox::from_min_max(
                Vector3::new(x, y, VOXEL),
                Vector3::new(x + (i1 - i0 + 1) as f64 * VOXEL, y + VOXEL, top),
            ));
        };
        for j in 0..self.dims.1 {
            // (first cell, last cell, lowest top, highest top) of the open run.
            let mut run: Option<(usize, usize, f64, f64)> = None;
            for i in 0..self.dims.0 {
                // A top at or below the floor layer holds up no column.
                let t = match self.tops[j * self.dims.0 + i] {
                    t if t > VOXEL => t,
                    _ => f64::NAN,
                };
                run = match run {
                    _ if t.is_nan() => {
                        if let Some((i0, i1, _, hi)) = run {
                            push(&mut boxes, j, i0, i1, hi);
                        }
                        None
                    }
                    Some((i0, _, lo, hi)) if t.max(hi) - t.min(lo) <= TOP_TOLERANCE => {
                        Some((i0, i, lo.min(t), hi.max(t)))
                    }
                    Some((i0, i1, _, hi)) => {
                        push(&mut boxes, j, i0, i1, hi);
                        Some((i, i, t, t))
                    }
                    None => Some((i, i, t, t)),
                };
            }
            if let Some((i0, i1, _, hi)) = run {
                push(&mut boxes, j, i0, i1, hi);
            }
        }
        boxes
    }
}

impl ObservedPoints {
    /// The points on horizontal surfaces seen from above: a pixel whose right and lower
    /// neighbours lie within [`SURFACE_GAP`] of it, with a normal within ~20° of vertical
    /// ([`HORIZONTAL_COS`]), at least [`BELOW_CAMERA`] below the camera.
    pub fn horizontal_surface_points(&self) -> Vec<Vector3<f64>> {
        let w = self.width;
        let h = self.points.len() / w.max(1);
        let mut out = Vec::new();
        for v in 0..h.saturating_sub(1) {
            for u in 0..w.saturating_sub(1) {
                let i = v * w + u;
                let (Some(p), Some(right), Some(below)) =
                    (self.points[i], self.points[i + 1], self.points[i + w])
                else {
                    continue;
                };
                let (a, b) = (right - p, below - p);
                // Written so that a NaN camera height keeps nothing.
                let below_camera = p.z <= self.eye_height - BELOW_CAMERA;
                if !below_camera || a.norm() > SURFACE_GAP || b.norm() > SURFACE_GAP {
                    continue;
                }
                let n = a.cross(&b);
                let len = n.norm();
                if len > 0.0 && n.z.abs() >= HORIZONTAL_COS * len {
                    out.push(p);
                }
            }
        }
        out
    }

    /// Boxes the base column may not overlap: under each seen horizontal surface below the camera
    /// (its outline eroded by [`EROSION`] cells), a column of 2 cm cells from the floor to it.
    pub fn base_support(&self) -> Vec<OrientedBox> {
        let Some(mut grid) = TopGrid::from_surface_points(&self.horizontal_surface_points()) else {
            return Vec::new();
        };
        for _ in 0..EROSION {
            grid.erode();
        }
        grid.columns()
    }
}
