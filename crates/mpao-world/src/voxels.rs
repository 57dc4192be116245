//! Points gathered into voxels, each voxel keeping the bounds of its points: how scans and depth
//! images become box geometry (a seen plane stays a thin slab, not a layer of cubes).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::Vector3;

use crate::scene::OrientedBox;

/// Integer voxel coordinates.
type VoxelKey = (i64, i64, i64);

/// A multiply-rotate hasher for voxel keys. Hand-written because accumulating a depth image's
/// 77 000 points dominated building the partial observation with an ordered map (and SipHash is
/// several times slower for three integers); outputs are sorted, so iteration order never leaks.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// A voxel's point bounds (min, max).
type Bounds = (Vector3<f64>, Vector3<f64>);

type Cells = HashMap<VoxelKey, Bounds, BuildHasherDefault<KeyHasher>>;

/// Accumulates points into voxels of edge `voxel`.
#[derive(Clone, Debug)]
pub struct VoxelBounds {
    voxel: f64,
    cells: Cells,
}

impl VoxelBounds {
    /// An empty accumulator with voxels of edge `voxel` (m).
    pub fn new(voxel: f64) -> Self {
        Self {
            voxel,
            cells: Cells::default(),
        }
    }

    /// Adds a point.
    #[inline]
    pub fn add(&mut self, p: Vector3<f64>) {
        let v = self.voxel;
        let key = (
            (p.x / v).floor() as i64,
            (p.y / v).floor() as i64,
            (p.z / v).floor() as i64,
        );
        let cell = self.cells.entry(key).or_insert((p, p));
        cell.0 = cell.0.inf(&p);
        cell.1 = cell.1.sup(&p);
    }

    /// The voxels in key order.
    fn sorted(self) -> Vec<(VoxelKey, Bounds)> {
        let mut cells: Vec<_> = self.cells.into_iter().collect();
        cells.sort_unstable_by_key(|(k, _)| *k);
        cells
    }

    /// Number of occupied voxels.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no point was added.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Boxes covering every voxel's point bounds (grown by `margin`), neighbouring voxels merged
    /// where that adds little. Along an axis where a voxel's points span all but `gap` of it, its
    /// bounds become the voxel's faces. Voxels are then merged along z, the runs along y, then x,
    /// when the gap between them along that axis is at most `gap` and, on the other two axes,
    /// each bound is within `tolerance` of the run's first box. Every merged box contains the
    /// boxes it replaces (the result is conservative) and exceeds their union by at most `gap`
    /// per side and 2 × `tolerance` across thin (surface-normal) directions. A seen wall becomes a few boxes
    /// instead of thousands, which is what makes a collider of a depth image quick to build.
    pub fn into_merged_boxes(self, margin: f64, gap: f64, tolerance: f64) -> Vec<OrientedBox> {
        // (voxel key, lo, hi); keys give the run structure, bounds the geometry.
        let voxel = self.voxel;
        let mut boxes: Vec<(VoxelKey, Vector3<f64>, Vector3<f64>)> = self
            .sorted()
            .into_iter()
            .map(|(k, (mut lo, mut hi))| {
                // Along an axis the points span (nearly) the whole voxel, take the voxel's faces:
                // neighbours then share faces exactly, whatever the pixel sampling.
                for (a, key) in [k.0, k.1, k.2].into_iter().enumerate() {
                    if hi[a] - lo[a] >= voxel - gap {
                        lo[a] = key as f64 * voxel;
                        hi[a] = lo[a] + voxel;
                    }
                }
                (k, lo, hi)
            })
            .collect();
        for axis in [2usize, 1, 0] {
            // Sort so that neighbours along `axis` are consecutive: the other two keys first.
            let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
            let key_of = |k: &VoxelKey| [k.0, k.1, k.2];
            boxes.sort_by(|a, b| {
                let (ka, kb) = (key_of(&a.0), key_of(&b.0));
                (ka[others[0]], ka[others[1]], ka[axis]).cmp(&(
                    kb[others[0]],
                    kb[others[1]],
                    kb[axis],
                ))
            });
            let mut merged: Vec<(VoxelKey, Vector3<f64>, Vector3<f64>)> =
                Vec::with_capacity(boxes.len());
            // The run's first box (reference for the cross-axis tolerance) and last key along `axis`.
            let mut reference: Option<(Vector3<f64>, Vector3<f64>, i64)> = None;
            for (k, lo, hi) in boxes {
                let kk = key_of(&k);
                if let (Some(last), Some((rlo, rhi, last_key))) =
                    (merged.last_mut(), reference.as_mut())
                {
                    let lk = key_of(&last.0);
                    let same_line =
                        lk[others[0]] == kk[others[0]] && lk[others[1]] == kk[others[1]];
                    let adjacent = kk[axis] == *last_key + 1 && lo[axis] - last.2[axis] <= gap;
                    let aligned = others.iter().all(|&a| {
                        (lo[a] - rlo[a]).abs() <= tolerance && (hi[a] - rhi[a]).abs() <= tolerance
                    });
                    if same_line && adjacent && aligned {
                        last.1 = last.1.inf(&lo);
                        last.2 = last.2.sup(&hi);
                        *last_key = kk[axis];
                        continue;
                    }
                }
                reference = Some((lo, hi, kk[axis]));
                merged.push((k, lo, hi));
            }
            boxes = merged;
        }
        let m = Vector3::repeat(margin);
        boxes
            .into_iter()
            .map(|(_, lo, hi)| OrientedBox::from_min_max(lo - m, hi + m))
            .collect()
    }

    /// One box per occupied voxel: its points' bounds grown by `margin`, in voxel order.
    pub fn into_boxes(self, margin: f64) -> impl Iterator<Item = OrientedBox> {
        let m = Vector3::repeat(margin);
        self.sorted()
            .into_iter()
            .map(move |(_, (lo, hi))| OrientedBox::from_min_max(lo - m, hi + m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contains(b: &OrientedBox, p: &Vector3<f64>) -> bool {
        b.signed_distance(p) <= 1e-12
    }

    /// Points of two perpendicular walls (x = 0 plane and y = 0 plane) meeting at a corner,
    /// sampled every 6 mm like a depth image at 1.5 m.
    fn corner_points() -> Vec<Vector3<f64>> {
        let mut pts = Vec::new();
        for i in 0..100 {
            for j in 0..100 {
                let (a, b) = (i as f64 * 0.006 + 0.001, j as f64 * 0.006 + 0.001);
                pts.push(Vector3::new(0.0013, a, b));
                pts.push(Vector3::new(a, 0.0013, b));
            }
        }
        pts
    }

    #[test]
    fn merged_boxes_cover_every_voxel_and_are_few() {
        let mut v = VoxelBounds::new(0.02);
        for p in corner_points() {
            v.add(p);
        }
        let single: Vec<OrientedBox> = v.clone().into_boxes(0.0).collect();
        let merged = v.into_merged_boxes(0.0, 0.01, 0.003);
        assert!(
            merged.len() * 50 < single.len(),
            "{} vs {}",
            merged.len(),
            single.len()
        );
        for b in &single {
            for c in b.corners() {
                assert!(
                    merged.iter().any(|m| contains(m, &c)),
                    "corner {c:?} uncovered"
                );
            }
        }
    }

    #[test]
    fn merging_does_not_fill_the_corner() {
        let mut v = VoxelBounds::new(0.02);
        for p in corner_points() {
            v.add(p);
        }
        let merged = v.into_merged_boxes(0.0, 0.01, 0.003);
        // Points beyond the corner voxel, in front of both walls, stay free.
        for i in 0..30 {
            for j in 0..30 {
                let p = Vector3::new(0.025 + i as f64 * 0.019, 0.025 + j as f64 * 0.019, 0.3);
                assert!(!merged.iter().any(|m| contains(m, &p)), "{p:?} filled");
            }
        }
    }

    #[test]
    fn with_a_whole_voxel_gap_the_boxes_are_exactly_the_occupied_cubes() {
        let mut v = VoxelBounds::new(0.02);
        for p in corner_points() {
            v.add(p);
        }
        let occupied: std::collections::BTreeSet<VoxelKey> = v.cells.keys().copied().collect();
        let merged = v.into_merged_boxes(0.0, 0.02, 1e-9);
        let volume: f64 = merged
            .iter()
            .map(|b| 8.0 * b.half_extents.x * b.half_extents.y * b.half_extents.z)
            .sum();
        assert!(
            (volume - occupied.len() as f64 * 8e-6).abs() < 1e-9,
            "{volume}"
        );
        for b in &merged {
            let c = b.center;
            let key = (
                (c.x / 0.02).floor() as i64,
                (c.y / 0.02).floor() as i64,
                (c.z / 0.02).floor() as i64,
            );
            assert!(occupied.contains(&key));
        }
    }
}
