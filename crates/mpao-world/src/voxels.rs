//! Points gathered into voxels, each voxel keeping the bounds of its points: how scans and depth
//! images become box geometry (a seen plane stays a thin slab, not a layer of cubes).

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::scene::OrientedBox;

/// Integer voxel coordinates.
type VoxelKey = (i64, i64, i64);

/// Accumulates points into voxels of edge `voxel`.
#[derive(Clone, Debug)]
pub struct VoxelBounds {
    voxel: f64,
    cells: BTreeMap<VoxelKey, (Vector3<f64>, Vector3<f64>)>,
}

impl VoxelBounds {
    /// An empty accumulator with voxels of edge `voxel` (m).
    pub fn new(voxel: f64) -> Self {
        Self {
            voxel,
            cells: BTreeMap::new(),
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

    /// Number of occupied voxels.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no point was added.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// One box per occupied voxel: its points' bounds grown by `margin`, in voxel order.
    pub fn into_boxes(self, margin: f64) -> impl Iterator<Item = OrientedBox> {
        let m = Vector3::repeat(margin);
        self.cells
            .into_values()
            .map(move |(lo, hi)| OrientedBox::from_min_max(lo - m, hi + m))
    }
}
