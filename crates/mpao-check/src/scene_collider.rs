//! The static scene for sphere queries: exact oriented boxes behind a clearance grid.
//!
//! Chosen by measurement over a BVH of triangles (parry's sphere–trimesh test costs ~76 ns in free
//! space, 5.5 µs in contact, see STACK.md) and a plain signed-distance grid (interpolation errors
//! of several mm at box edges): each 5 cm cell stores a lower bound on the distance from any point
//! in it to the geometry, so a sphere in free space costs one lookup; a sphere closer than that
//! bound is tested exactly against the few boxes listed for its cell. Verdicts are exact.

use mpao_world::OrientedBox;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Largest sphere radius the per-cell box lists of a default collider are built for (larger
/// spheres test every box).
pub const MAX_QUERY_RADIUS: f64 = 0.15;
/// Grid cell edge (m).
pub const CELL: f64 = 0.05;
/// Half the diagonal of a grid cell (m).
const HALF_DIAGONAL: f64 = CELL * 0.866_025_403_784_438_6;
/// Default distance up to which clearances are resolved (m); farther cells store the band. Each
/// cell lists the boxes within `r + HALF_DIAGONAL` of its centre, which answers spheres up to
/// `r = min(band − HALF_DIAGONAL, MAX_QUERY_RADIUS)`; the default's extra 0.1 m lets
/// whole-link bound spheres (up to ~0.2 m) be cleared by the grid: with a 0.2 m band they fell
/// through to the every-box test and a feasibility check took 15–20 % longer.
pub const BAND: f64 = MAX_QUERY_RADIUS + 0.1;
/// The smallest band a collider may use (m): spheres up to 1 cm use the lists.
pub const MIN_BAND: f64 = HALF_DIAGONAL + 0.01;

/// A box prepared for fast exact sphere tests (static boxes here, the base column in the
/// feasibility check). Boxes turn about z only, so the scene-to-box rotation is kept as its
/// cosine and sine: 4 products per point instead of a 3 × 3 matrix's 9 (this test is the inner
/// loop of every scene query near geometry).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedBox {
    center: Vector3<f64>,
    /// Cosine and sine of the box's yaw.
    cos_sin: (f64, f64),
    half: Vector3<f64>,
}

impl PreparedBox {
    pub(crate) fn new(b: &OrientedBox) -> Self {
        Self {
            center: b.center,
            cos_sin: (b.yaw.cos(), b.yaw.sin()),
            half: b.half_extents,
        }
    }

    /// `p` in the box's frame (centre at the origin, axes along its edges).
    #[inline(always)]
    fn local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let d = p - self.center;
        let (c, s) = self.cos_sin;
        Vector3::new(c * d.x + s * d.y, c * d.y - s * d.x, d.z)
    }

    /// Squared distance from `p` to the box (0 inside).
    #[inline(always)]
    pub(crate) fn distance_sq(&self, p: &Vector3<f64>) -> f64 {
        let local = self.local(p);
        let mut d = 0.0;
        for k in 0..3 {
            let excess = local[k].abs() - self.half[k];
            if excess > 0.0 {
                d += excess * excess;
            }
        }
        d
    }

    /// Whether a sphere overlaps the box.
    #[inline(always)]
    pub(crate) fn sphere_collides(&self, c: &Vector3<f64>, r: f64) -> bool {
        self.distance_sq(c) < r * r
    }

    /// Signed distance (negative inside).
    fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        let local = self.local(p);
        let q = local.abs() - self.half;
        Vector3::new(q.x.max(0.0), q.y.max(0.0), q.z.max(0.0)).norm() + q.max().min(0.0)
    }
}

/// Static scene geometry for exact sphere collision queries.
#[derive(Clone, Debug)]
pub struct SceneCollider {
    boxes: Vec<PreparedBox>,
    origin: Vector3<f64>,
    dims: [usize; 3],
    /// Per cell: distance (m) from the cell centre to the nearest box (capped at the band),
    /// rounded down to f32; by the 1-Lipschitz property, a point at offset δ from the centre is
    /// at least `clearance − |δ|` from every box.
    clearance: Vec<f32>,
    /// Per cell: `list_start[c]..list_start[c + 1]` index `lists`.
    list_start: Vec<u32>,
    lists: Vec<u32>,
    /// Clearances are resolved up to this distance (m).
    band: f64,
    /// Spheres up to this radius are answered from the cell lists; larger ones test every box.
    list_radius: f64,
}

impl SceneCollider {
    /// Builds the grid over the boxes' bounds (plus a margin of [`BAND`]).
    pub fn new(boxes: &[OrientedBox]) -> Self {
        Self::with_band(boxes, BAND)
    }

    /// Builds the grid resolving clearances up to `band` (at least [`MIN_BAND`]; smaller values
    /// are raised to it). Spheres up to `band − 0.043 m` (a cell's half diagonal; at most
    /// [`MAX_QUERY_RADIUS`]) are answered from the per-cell lists, larger ones by testing every
    /// box: a smaller band builds faster (a depth image's boxes, checked for a few candidates),
    /// a larger one answers big spheres faster (a scene's, checked millions of times).
    pub fn with_band(boxes: &[OrientedBox], band: f64) -> Self {
        let band = if band.is_finite() {
            band.max(MIN_BAND)
        } else {
            BAND
        };
        let prepared: Vec<PreparedBox> = boxes.iter().map(PreparedBox::new).collect();
        let (lo, hi) = scene_bounds(boxes);
        let origin = lo - Vector3::repeat(band);
        let extent = hi - lo + Vector3::repeat(2.0 * band);
        let dims = [0, 1, 2].map(|k| ((extent[k] / CELL).ceil() as usize).max(1));
        let n = dims[0] * dims[1] * dims[2];
        let list_radius = (band - HALF_DIAGONAL).min(MAX_QUERY_RADIUS);
        let list_reach = list_radius + HALF_DIAGONAL;
        // Each box's cell ranges (within the band of its axis-aligned bounds), then the grid layer
        // by layer of z in parallel: layers are contiguous in the cell order, so each worker owns
        // its slice of the clearance field and its own (cell, box) pairs, visited in box order.
        let ranges = box_cell_ranges(boxes, band, &origin, dims);
        let grid = GridLayout {
            origin,
            dims,
            layer: dims[0] * dims[1],
            band_sq: band * band,
            list_reach,
        };
        let mut clearance = vec![round_down(band); n];
        // (cell, box) pairs, bucketed by cell below: flat vectors instead of a Vec per cell
        // (the per-cell allocations were half the build time of a depth image's collider).
        let layer_pairs: Vec<Vec<(u32, u32)>> = clearance
            .par_chunks_mut(grid.layer)
            .enumerate()
            .map(|(iz, slab)| fill_layer(&grid, boxes, &prepared, &ranges, iz, slab))
            .collect();
        let (list_start, lists) = bucket_pairs(&layer_pairs, n);
        Self {
            boxes: prepared,
            origin,
            dims,
            clearance,
            list_start,
            lists,
            band,
            list_radius,
        }
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether there is no geometry.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Whether the sphere (`p`, `radius`) is certainly clear of every box by the cell's
    /// clearance: `clearance − |δ| ≥ radius`, tested without a square root.
    #[inline(always)]
    fn clear_by_grid(&self, cell: usize, offset_sq: f64, radius: f64) -> bool {
        let slack = f64::from(self.clearance[cell]) - radius;
        slack >= 0.0 && offset_sq <= slack * slack
    }

    /// The boxes listed for `cell` (those within the list reach of its centre).
    #[inline(always)]
    fn listed(&self, cell: usize) -> &[u32] {
        &self.lists[self.list_start[cell] as usize..self.list_start[cell + 1] as usize]
    }

    /// The cell containing `p` and `p`'s squared offset from the cell centre.
    #[inline(always)]
    fn cell_of(&self, p: &Vector3<f64>) -> Option<(usize, f64)> {
        let f = (p - self.origin) * (1.0 / CELL);
        if f.x < 0.0 || f.y < 0.0 || f.z < 0.0 {
            return None;
        }
        let (ix, iy, iz) = (f.x as usize, f.y as usize, f.z as usize);
        if ix >= self.dims[0] || iy >= self.dims[1] || iz >= self.dims[2] {
            return None;
        }
        let cell = (iz * self.dims[1] + iy) * self.dims[0] + ix;
        let offset = Vector3::new(
            f.x - ix as f64 - 0.5,
            f.y - iy as f64 - 0.5,
            f.z - iz as f64 - 0.5,
        ) * CELL;
        Some((cell, offset.norm_squared()))
    }

    /// Whether a sphere overlaps any box (touching counts as free).
    #[inline]
    pub fn sphere_collides(&self, center: &Vector3<f64>, radius: f64) -> bool {
        let Some((cell, offset_sq)) = self.cell_of(center) else {
            // Outside the grid: farther than the band from every box.
            return radius > self.band && self.sphere_collides_brute(center, radius);
        };
        if self.clear_by_grid(cell, offset_sq, radius) {
            return false;
        }
        if radius > self.list_radius {
            return self.sphere_collides_brute(center, radius);
        }
        let r_sq = radius * radius;
        self.listed(cell)
            .iter()
            .any(|&bi| self.boxes[bi as usize].distance_sq(center) < r_sq)
    }

    /// `None` when the sphere overlaps a box (exactly when [`SceneCollider::sphere_collides`]
    /// says so); otherwise a lower bound on the gap between the sphere and every box (m). A
    /// sphere that later moves less than that gap is still free: the feasibility check uses this
    /// to skip links between nearby robot states.
    #[inline]
    pub fn sphere_clearance(&self, center: &Vector3<f64>, radius: f64) -> Option<f64> {
        let Some((cell, offset_sq)) = self.cell_of(center) else {
            return if radius > self.band {
                self.clearance_brute(center, radius)
            } else {
                Some(self.band - radius)
            };
        };
        if self.clear_by_grid(cell, offset_sq, radius) {
            return Some(f64::from(self.clearance[cell]) - radius - offset_sq.sqrt());
        }
        if radius > self.list_radius {
            return self.clearance_brute(center, radius);
        }
        let nearest_sq = self
            .listed(cell)
            .iter()
            .map(|&bi| self.boxes[bi as usize].distance_sq(center))
            .fold(f64::INFINITY, f64::min);
        if nearest_sq < radius * radius {
            return None;
        }
        // Boxes left off the cell's list are farther than the list's reach from its centre.
        let unlisted = self.list_radius + HALF_DIAGONAL - offset_sq.sqrt();
        Some(nearest_sq.sqrt().min(unlisted) - radius)
    }

    /// [`SceneCollider::sphere_clearance`] by testing every box.
    fn clearance_brute(&self, center: &Vector3<f64>, radius: f64) -> Option<f64> {
        let nearest_sq = self
            .boxes
            .iter()
            .map(|b| b.distance_sq(center))
            .fold(f64::INFINITY, f64::min);
        (nearest_sq >= radius * radius).then(|| nearest_sq.sqrt() - radius)
    }

    /// Exact test against every box (reference for the grid, and for big spheres).
    pub fn sphere_collides_brute(&self, center: &Vector3<f64>, radius: f64) -> bool {
        let r_sq = radius * radius;
        self.boxes.iter().any(|b| b.distance_sq(center) < r_sq)
    }

    /// A lower bound on the gap between the sphere and every box when the grid alone proves it
    /// free (`clearance − |δ| − radius` of its cell), else `None` (the grid cannot tell).
    #[inline]
    pub fn grid_clearance(&self, center: &Vector3<f64>, radius: f64) -> Option<f64> {
        match self.cell_of(center) {
            Some((cell, offset_sq)) => self
                .clear_by_grid(cell, offset_sq, radius)
                .then(|| f64::from(self.clearance[cell]) - radius - offset_sq.sqrt()),
            None => (radius <= self.band).then_some(self.band - radius),
        }
    }
}

/// The grid geometry that [`fill_layer`] visits cells with.
struct GridLayout {
    /// Corner of the grid's first cell.
    origin: Vector3<f64>,
    dims: [usize; 3],
    /// Cells per layer of z.
    layer: usize,
    /// The band, squared.
    band_sq: f64,
    /// Distance from a cell centre within which a box is listed for the cell.
    list_reach: f64,
}

impl GridLayout {
    /// Coordinate `k` of the centre of the cells with index `i` along axis `k`.
    #[inline(always)]
    fn cell_center(&self, i: usize, k: usize) -> f64 {
        self.origin[k] + (i as f64 + 0.5) * CELL
    }
}

/// Axis-aligned bounds of all the boxes' corners (both zero when there are no boxes).
fn scene_bounds(boxes: &[OrientedBox]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for b in boxes {
        for c in b.corners() {
            lo = lo.inf(&c);
            hi = hi.sup(&c);
        }
    }
    if boxes.is_empty() {
        lo = Vector3::zeros();
        hi = Vector3::zeros();
    }
    (lo, hi)
}

/// Per box, the cell index ranges along each axis that lie within `band` of its axis-aligned
/// bounds (clipped to the grid).
fn box_cell_ranges(
    boxes: &[OrientedBox],
    band: f64,
    origin: &Vector3<f64>,
    dims: [usize; 3],
) -> Vec<[std::ops::Range<usize>; 3]> {
    boxes
        .iter()
        .map(|raw| {
            let mut blo = Vector3::repeat(f64::INFINITY);
            let mut bhi = Vector3::repeat(f64::NEG_INFINITY);
            for c in raw.corners() {
                blo = blo.inf(&c);
                bhi = bhi.sup(&c);
            }
            [0, 1, 2].map(|k| {
                let a = (((blo[k] - band - origin[k]) / CELL).floor().max(0.0)) as usize;
                let z = (((bhi[k] + band - origin[k]) / CELL).ceil() as usize).min(dims[k]);
                a..z
            })
        })
        .collect()
}

/// Lowers the clearances of layer `iz` (its cells in `slab`) to each box's distance and returns
/// the layer's (cell, box) pairs within the list reach, in box order.
fn fill_layer(
    grid: &GridLayout,
    boxes: &[OrientedBox],
    prepared: &[PreparedBox],
    ranges: &[[std::ops::Range<usize>; 3]],
    iz: usize,
    slab: &mut [f32],
) -> Vec<(u32, u32)> {
    let layer = grid.layer;
    let list_reach = grid.list_reach;
    let mut pairs = Vec::new();
    let mut visit = |local: usize, d: f64, bi: usize| {
        let bound = round_down(d);
        if bound < slab[local] {
            slab[local] = bound;
        }
        if d <= list_reach {
            pairs.push(((iz * layer + local) as u32, bi as u32));
        }
    };
    for (bi, (raw, r)) in boxes.iter().zip(ranges).enumerate() {
        if !r[2].contains(&iz) {
            continue;
        }
        if raw.yaw == 0.0 {
            visit_aligned_box(grid, raw, r, iz, bi, &mut visit);
            continue;
        }
        visit_rotated_box(grid, &prepared[bi], r, iz, bi, &mut visit);
    }
    pairs
}

/// Visits the cells of layer `iz` in range `r` that lie within the band of axis-aligned box
/// `raw` (index `bi`), with their signed distance to it.
#[inline]
fn visit_aligned_box(
    grid: &GridLayout,
    raw: &OrientedBox,
    r: &[std::ops::Range<usize>; 3],
    iz: usize,
    bi: usize,
    visit: &mut impl FnMut(usize, f64, usize),
) {
    // Axis-aligned (every voxel of a depth image): the distance separates per axis, and rows of
    // cells beyond the band are skipped whole. Hand-written because this loop was most of
    // building a depth image's collider.
    let band_sq = grid.band_sq;
    let (c, h) = (raw.center, raw.half_extents);
    let ez = (grid.cell_center(iz, 2) - c.z).abs() - h.z;
    let oz = ez.max(0.0);
    for ix in r[0].clone() {
        let ex = (grid.cell_center(ix, 0) - c.x).abs() - h.x;
        let ox = ex.max(0.0);
        let partial = ox * ox + oz * oz;
        if partial >= band_sq {
            continue;
        }
        for iy in r[1].clone() {
            let ey = (grid.cell_center(iy, 1) - c.y).abs() - h.y;
            let oy = ey.max(0.0);
            let outside_sq = partial + oy * oy;
            // Beyond the band neither the clearance (capped at the band) nor the list (its reach
            // is at most the band) changes: skipped before the square root, as are about half
            // the cells of a voxel's range.
            if outside_sq > band_sq {
                continue;
            }
            let d = outside_sq.sqrt() + ex.max(ey).max(ez).min(0.0);
            visit(iy * grid.dims[0] + ix, d, bi);
        }
    }
}

/// Visits every cell of layer `iz` in range `r` with its signed distance to the rotated box `b`
/// (index `bi`).
#[inline]
fn visit_rotated_box(
    grid: &GridLayout,
    b: &PreparedBox,
    r: &[std::ops::Range<usize>; 3],
    iz: usize,
    bi: usize,
    visit: &mut impl FnMut(usize, f64, usize),
) {
    for ix in r[0].clone() {
        for iy in r[1].clone() {
            let center = Vector3::new(
                grid.cell_center(ix, 0),
                grid.cell_center(iy, 1),
                grid.cell_center(iz, 2),
            );
            visit(iy * grid.dims[0] + ix, b.signed_distance(&center), bi);
        }
    }
}

/// Buckets the (cell, box) pairs by cell: the start of each of the `n` cells' lists (plus the
/// end) and the lists' box indices, each list in box order.
fn bucket_pairs(layer_pairs: &[Vec<(u32, u32)>], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut list_start = vec![0u32; n + 1];
    for &(c, _) in layer_pairs.iter().flatten() {
        list_start[c as usize + 1] += 1;
    }
    for c in 0..n {
        list_start[c + 1] += list_start[c];
    }
    let mut fill = list_start.clone();
    let mut lists = vec![0u32; list_start[n] as usize];
    // Within a layer boxes were visited in index order, so each cell's list stays in box order.
    for &(c, b) in layer_pairs.iter().flatten() {
        lists[fill[c as usize] as usize] = b;
        fill[c as usize] += 1;
    }
    (list_start, lists)
}

/// The largest f32 not above `d` (so the stored clearance never overstates the distance).
fn round_down(d: f64) -> f32 {
    let f = d as f32;
    if f64::from(f) > d {
        f32::from_bits(if f > 0.0 {
            f.to_bits() - 1
        } else if f < 0.0 {
            f.to_bits() + 1
        } else {
            (-f32::MIN_POSITIVE).to_bits()
        })
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// An axis-aligned block, a turned one, a wall and a 2 cm voxel.
    fn sample_boxes() -> [OrientedBox; 4] {
        let b = |c: [f64; 3], h: [f64; 3], yaw| OrientedBox {
            center: Vector3::from(c),
            half_extents: Vector3::from(h),
            yaw,
        };
        [
            b([0.0, 0.0, 0.45], [1.0, 0.3, 0.45], 0.0),
            b([1.5, 1.0, 1.0], [0.2, 0.4, 1.0], 0.7),
            b([0.0, 2.0, 1.3], [2.0, 0.05, 1.3], 0.0),
            b([-0.4, 0.9, 1.0], [0.01, 0.01, 0.01], 0.0),
        ]
    }

    #[test]
    fn grid_verdicts_equal_brute_force_everywhere() {
        let boxes = sample_boxes();
        // The default band, and a narrow one whose lists answer spheres up to 8.7 cm only (the
        // larger ones below take the every-box path).
        for collider in [
            SceneCollider::new(&boxes),
            SceneCollider::with_band(&boxes, 0.13),
        ] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let mut hits = 0;
            for _ in 0..200_000 {
                let p = Vector3::new(
                    rng.random_range(-2.5..2.5),
                    rng.random_range(-1.0..3.0),
                    rng.random_range(-0.3..2.8),
                );
                let r = rng.random_range(0.005..0.2);
                let exact = collider.sphere_collides_brute(&p, r);
                assert_eq!(collider.sphere_collides(&p, r), exact, "{p:?} r={r}");
                hits += usize::from(exact);
            }
            assert!(hits > 10_000 && hits < 150_000, "{hits}");
        }
    }

    #[test]
    fn clearance_agrees_with_the_verdict_and_bounds_the_true_gap() {
        let boxes = sample_boxes();
        for collider in [
            SceneCollider::new(&boxes),
            SceneCollider::with_band(&boxes, 0.13),
        ] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
            let mut free = 0;
            for _ in 0..100_000 {
                let p = Vector3::new(
                    rng.random_range(-2.0..2.5),
                    rng.random_range(-1.0..2.5),
                    rng.random_range(-0.3..2.5),
                );
                let r = rng.random_range(0.005..0.2);
                let clearance = collider.sphere_clearance(&p, r);
                assert_eq!(clearance.is_none(), collider.sphere_collides(&p, r));
                if let Some(gap) = clearance {
                    let true_gap = collider
                        .boxes
                        .iter()
                        .map(|b| b.distance_sq(&p).sqrt())
                        .fold(f64::INFINITY, f64::min)
                        - r;
                    assert!(gap >= 0.0 && gap <= true_gap + 1e-9, "{gap} > {true_gap}");
                    free += 1;
                }
            }
            assert!(free > 20_000 && free < 95_000, "{free}");
        }
    }

    #[test]
    fn box_distance_is_closed_form() {
        let b = PreparedBox::new(&OrientedBox {
            center: Vector3::zeros(),
            half_extents: Vector3::new(1.0, 2.0, 3.0),
            yaw: std::f64::consts::FRAC_PI_2,
        });
        // Rotated 90° about z: the 1 m half extent now lies along y.
        assert!((b.distance_sq(&Vector3::new(0.0, 1.5, 0.0)) - 0.25).abs() < 1e-12);
        assert!((b.distance_sq(&Vector3::new(2.5, 0.0, 0.0)) - 0.25).abs() < 1e-12);
        assert!((b.signed_distance(&Vector3::zeros()) + 1.0).abs() < 1e-12);
    }
}
