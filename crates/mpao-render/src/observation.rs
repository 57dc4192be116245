//! The partial observation (paper Fig. 3): the collision geometry a robot knows at test time from
//! one depth image — the points it sees, gathered in 2 cm voxels — for the same feasibility check
//! as the full scene.
//!
//! Each voxel keeps the bounds of its points; along an axis the points span nearly the whole
//! voxel (all but [`SNAP_GAP`]), the bounds become the voxel's faces, so neighbours share faces
//! and a seen surface has no holes. A surface seen face-on therefore stays a thin slab where it
//! was seen instead of a 2 cm layer of cubes: with whole cubes, the gripper at a handle under a
//! counter lip or the base beside a cabinet collided with up to 2 cm of geometry that is not
//! there, and some objects lost every feasible candidate. Runs of slabs whose bounds agree within
//! [`MERGE_TOLERANCE`] merge into one box (conservative: each merged box contains the ones it
//! replaces), so a depth image of a `paper` test scene gives a few thousand boxes (4080 on average)
//! and its collider builds in ~15 ms.
//!
//! Unseen space is treated as free (the paper checks plans "against the geometry visible in the
//! depth image"), except that the base column may not stand under a surface seen from above
//! ([`crate::support`]). The articulated object's own pixels are left out: its part comes from the
//! articulation model, as in the paper. The floor plane (z < 2 cm) is known and left out too, so
//! the base column can stand on it.

use mpao_world::{ElementKind, OrientedBox, Scene, StaticElement};

use crate::camera::Camera;
use crate::rgbd::RgbdImage;

/// Voxel edge of the observed occupancy (m).
pub const VOXEL: f64 = 0.02;
/// Points farther than this from the camera are ignored (m).
pub const MAX_RANGE: f64 = 5.0;
/// Growth of the occupied voxels' boxes (m): none, the boxes already contain their points.
pub const MARGIN: f64 = 0.0;
/// Along an axis a voxel's points span all but this much of (m), its box takes the voxel's faces.
pub const SNAP_GAP: f64 = VOXEL * 0.5;
/// Neighbouring voxel boxes whose bounds agree within this much merge into one (m).
pub const MERGE_TOLERANCE: f64 = VOXEL * 0.5;

/// Where observed points matter: within `radius` (horizontally) of `center` and below `top`.
/// Points farther away cannot touch a robot whose base stands within reach of the object, and
/// leaving them out keeps the observation's collider small.
#[derive(Clone, Copy, Debug)]
pub struct Region {
    /// Centre (scene frame; only x and y are used).
    pub center: nalgebra::Vector3<f64>,
    /// Horizontal radius (m).
    pub radius: f64,
    /// Height above which points are ignored (m).
    pub top: f64,
}

/// The points one depth image shows, per pixel (row-major; `None` where the pixel shows nothing,
/// the floor, an excluded id or a point outside the region), and the camera's height: what the
/// observed voxels and the base support ([`crate::support`]) are built from.
/// Built by [`observed_points`] only, so every point lies within [`MAX_RANGE`] of the camera.
#[derive(Clone, Debug)]
pub struct ObservedPoints {
    /// Image width (pixels).
    pub(crate) width: usize,
    /// Scene-frame point of each pixel.
    pub(crate) points: Vec<Option<nalgebra::Vector3<f64>>>,
    /// Height of the camera above the floor (m).
    pub(crate) eye_height: f64,
}

/// The points seen in `image`, except pixels with an id in `exclude_ids`, the floor and, with a
/// `region`, points outside it.
pub fn observed_points(
    image: &RgbdImage,
    camera: &Camera,
    exclude_ids: &[u16],
    region: Option<Region>,
) -> ObservedPoints {
    let forward = camera.forward();
    let mut points = vec![None; image.width as usize * image.height as usize];
    for v in 0..image.height {
        for u in 0..image.width {
            let i = (v * image.width + u) as usize;
            let d = f64::from(image.depth[i]);
            if !d.is_finite() || d > MAX_RANGE || exclude_ids.contains(&image.ids[i]) {
                continue;
            }
            // `Camera::pixel_point`, with the optical axis computed once per image instead of
            // once per pixel: measured 11 % of the observation's build (12.6–12.9 against
            // 14.0–14.3 ms, two A/B runs each).
            let (o, dir) = camera.ray(u, v);
            let p = o + dir * (d / dir.dot(&forward));
            if p.z < VOXEL {
                continue;
            }
            if let Some(r) = &region {
                let (dx, dy) = (p.x - r.center.x, p.y - r.center.y);
                if p.z > r.top || dx * dx + dy * dy > r.radius * r.radius {
                    continue;
                }
            }
            points[i] = Some(p);
        }
    }
    ObservedPoints {
        width: image.width as usize,
        points,
        eye_height: camera.scene_from_camera.translation.vector.z,
    }
}

impl ObservedPoints {
    /// The kept points (scene frame), in pixel order.
    pub fn points(&self) -> impl Iterator<Item = &nalgebra::Vector3<f64>> {
        self.points.iter().flatten()
    }

    /// Occupied voxels of the points, as merged boxes (see the module documentation).
    pub fn voxels(&self) -> Vec<OrientedBox> {
        let mut voxels = mpao_world::voxels::VoxelBounds::new(VOXEL);
        for p in self.points() {
            voxels.add(*p);
        }
        voxels.into_merged_boxes(MARGIN, SNAP_GAP, MERGE_TOLERANCE)
    }
}

/// Occupied voxels of the points seen in `image`, except pixels with an id in `exclude_ids` and,
/// with a `region`, points outside it.
pub fn observed_voxels(
    image: &RgbdImage,
    camera: &Camera,
    exclude_ids: &[u16],
    region: Option<Region>,
) -> Vec<OrientedBox> {
    observed_points(image, camera, exclude_ids, region).voxels()
}

/// The scene as the robot knows it from one view: observed voxels (within `region`, if given) as
/// static geometry, and the same articulated objects (their parts come from the articulation model).
pub fn observed_scene(
    scene: &Scene,
    image: &RgbdImage,
    camera: &Camera,
    exclude_ids: &[u16],
    region: Option<Region>,
) -> Scene {
    voxel_scene(scene, observed_voxels(image, camera, exclude_ids, region))
}

/// `scene` with its static geometry replaced by observed `voxels` (its articulated objects kept).
pub fn voxel_scene(scene: &Scene, voxels: Vec<OrientedBox>) -> Scene {
    let static_elements = voxels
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
