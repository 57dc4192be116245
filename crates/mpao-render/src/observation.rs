//! The partial observation (paper Fig. 3): the collision geometry a robot knows at test time from
//! one depth image — the points it sees, as 2 cm occupied voxels — for the same feasibility check
//! as the full scene.
//!
//! Each occupied voxel becomes the bounding box of the points that fell into it, grown by 3 mm,
//! so a seen plane stays a thin slab where it is instead of a 2 cm-thick layer of cubes.
//!
//! Unseen space is treated as free (the paper checks plans "against the geometry visible in the
//! depth image"). The articulated object's own pixels are left out: its part comes from the
//! articulation model, as in the paper. The floor plane (z < 2 cm) is known and left out too, so
//! the base column can stand on it.

use std::collections::BTreeMap;

use mpao_world::{ElementKind, OrientedBox, Scene, StaticElement};
use nalgebra::Vector3;

use crate::camera::Camera;
use crate::rgbd::RgbdImage;

/// Voxel edge of the observed occupancy (m).
pub const VOXEL: f64 = 0.02;
/// Points farther than this from the camera are ignored (m).
pub const MAX_RANGE: f64 = 5.0;
/// Growth of each voxel's point bounds (m).
pub const MARGIN: f64 = 0.003;

/// Integer voxel coordinates.
type VoxelKey = (i64, i64, i64);
/// Min and max corner of the points that fell into a voxel.
type PointBounds = (Vector3<f64>, Vector3<f64>);

/// Occupied voxels of the points seen in `image`, except pixels with an id in `exclude_ids`.
pub fn observed_voxels(
    image: &RgbdImage,
    camera: &Camera,
    exclude_ids: &[u16],
) -> Vec<OrientedBox> {
    let mut cells: BTreeMap<VoxelKey, PointBounds> = BTreeMap::new();
    let forward = camera.forward();
    for v in 0..image.height {
        for u in 0..image.width {
            let i = (v * image.width + u) as usize;
            let d = f64::from(image.depth[i]);
            if !d.is_finite() || d > MAX_RANGE || exclude_ids.contains(&image.ids[i]) {
                continue;
            }
            let (o, dir) = camera.ray(u, v);
            let p = o + dir * (d / dir.dot(&forward));
            if p.z < VOXEL {
                continue;
            }
            let key = (
                (p.x / VOXEL).floor() as i64,
                (p.y / VOXEL).floor() as i64,
                (p.z / VOXEL).floor() as i64,
            );
            let cell = cells.entry(key).or_insert((p, p));
            cell.0 = cell.0.inf(&p);
            cell.1 = cell.1.sup(&p);
        }
    }
    cells
        .into_values()
        .map(|(lo, hi)| {
            OrientedBox::from_min_max(lo - Vector3::repeat(MARGIN), hi + Vector3::repeat(MARGIN))
        })
        .collect()
}

/// The scene as the robot knows it from one view: observed voxels as static geometry, and the
/// same articulated objects (their parts come from the articulation model).
pub fn observed_scene(
    scene: &Scene,
    image: &RgbdImage,
    camera: &Camera,
    exclude_ids: &[u16],
) -> Scene {
    let static_elements = observed_voxels(image, camera, exclude_ids)
        .into_iter()
        .enumerate()
        .map(|(k, shape)| StaticElement {
            name: format!("voxel_{k}"),
            kind: ElementKind::Clutter,
            material: "observed".into(),
            shape,
        })
        .collect();
    Scene {
        id: format!("{}_observed", scene.id),
        split: scene.split,
        rooms: scene.rooms.clone(),
        static_elements,
        objects: scene.objects.clone(),
    }
}
