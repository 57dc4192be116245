//! Importing a real scan: a user's triangle mesh (GLB, OBJ, PLY or STL, metres) and their lifted articulated
//! objects become an ArtObjSim scene that runs through the whole pipeline.
//!
//! The mesh's surface is sampled and gathered into voxels (default 4 cm); each voxel becomes the
//! bounding box of its samples grown by 3 mm — static geometry the collision check, the renderer
//! and the base placement use like a generated scene's. Voxels below 2 cm are the floor. Voxels
//! inside an object's closed part (grown by 2 cm) are dropped: the part comes from the
//! articulation model.

use std::path::Path;

use nalgebra::{Rotation3, Vector3};

use crate::scene::{ElementKind, Room, RoomKind, Scene, Split, StaticElement};
use crate::validate::validate_object;
use crate::voxels::VoxelBounds;
use crate::{ArticulatedObject, WorldError};

/// Settings of an import.
#[derive(Clone, Copy, Debug)]
pub struct ImportSettings {
    /// Voxel edge (m).
    pub voxel: f64,
    /// The mesh is y-up (as glTF and HM3D are): rotate it to z-up.
    pub y_up: bool,
}

impl Default for ImportSettings {
    fn default() -> Self {
        Self {
            voxel: 0.04,
            y_up: false,
        }
    }
}

/// Refuses an import with neither geometry nor objects: it would be an empty world.
fn refuse_empty(
    triangles: &[[Vector3<f64>; 3]],
    objects: &[ArticulatedObject],
    mesh_path: &Path,
) -> Result<(), WorldError> {
    if triangles.is_empty() && objects.is_empty() {
        return Err(WorldError::Mesh {
            path: mesh_path.to_path_buf(),
            reason: "no triangles and no objects: the import would be an empty world; give a mesh \
                     with geometry, or objects to plan (--objects)"
                .into(),
        });
    }
    Ok(())
}

/// Builds a scene from mesh triangles (scene frame, metres) and lifted objects.
pub fn scene_from_scan(
    id: &str,
    split: Split,
    triangles: &[[Vector3<f64>; 3]],
    objects: Vec<ArticulatedObject>,
    settings: ImportSettings,
    mesh_path: &Path,
) -> Result<Scene, WorldError> {
    let rot = if settings.y_up {
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
    } else {
        Rotation3::identity()
    };
    refuse_empty(triangles, &objects, mesh_path)?;
    let v = settings.voxel;
    if !(0.005..=0.5).contains(&v) {
        return Err(WorldError::invalid(
            mesh_path,
            "voxel",
            format!("{v} m is not a voxel size in 0.005–0.5 m"),
        ));
    }
    let (voxels, lo, hi) = sample_triangles(triangles, &rot, v, mesh_path)?;
    let extent = hi - lo;
    if extent.max() > 200.0 {
        return Err(WorldError::Mesh {
            path: mesh_path.to_path_buf(),
            reason: format!(
                "the mesh spans {:.0} m: scans must be in metres",
                extent.max()
            ),
        });
    }
    for (i, o) in objects.iter().enumerate() {
        validate_object(o, &format!("objects[{i}]"), mesh_path)?;
    }
    let static_elements = scan_elements(voxels, &objects);
    let objects = objects
        .into_iter()
        .enumerate()
        .map(|(k, mut o)| {
            o.id = format!("{id}_o{k:03}");
            o
        })
        .collect();
    Ok(Scene {
        id: id.to_string(),
        split,
        rooms: vec![Room {
            kind: RoomKind::Kitchen,
            min: [lo.x, lo.y],
            max: [hi.x, hi.y],
            height: hi.z,
            layout: "scan".into(),
        }],
        static_elements,
        objects,
    })
}

/// The triangles, turned by `rot`, sampled into voxels of edge `v`, and the bounds of their
/// vertices (a vertex that is not finite is an error).
fn sample_triangles(
    triangles: &[[Vector3<f64>; 3]],
    rot: &Rotation3<f64>,
    v: f64,
    mesh_path: &Path,
) -> Result<(VoxelBounds, Vector3<f64>, Vector3<f64>), WorldError> {
    let mut voxels = VoxelBounds::new(v);
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for tri in triangles {
        let t = tri.map(|p| rot * p);
        for p in &t {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(WorldError::Mesh {
                    path: mesh_path.to_path_buf(),
                    reason: "a vertex is NaN or infinite".into(),
                });
            }
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Samples at most v/2 apart on the triangle.
        let longest = (t[1] - t[0])
            .norm()
            .max((t[2] - t[0]).norm())
            .max((t[2] - t[1]).norm());
        let n = ((longest / (v / 2.0)).ceil() as usize).clamp(1, 400);
        for i in 0..=n {
            for j in 0..=n - i {
                voxels.add(
                    t[0] + (t[1] - t[0]) * (i as f64 / n as f64)
                        + (t[2] - t[0]) * (j as f64 / n as f64),
                );
            }
        }
    }
    Ok((voxels, lo, hi))
}

/// The voxels' boxes (grown by 3 mm) as static elements, floor below 2 cm, less those inside
/// an object's closed part (grown by 2 cm).
fn scan_elements(voxels: VoxelBounds, objects: &[ArticulatedObject]) -> Vec<StaticElement> {
    let inside_part = |p: &Vector3<f64>| {
        objects.iter().any(|o| {
            let f = &o.face;
            let d = p - f.center;
            (d.dot(&f.right())).abs() <= f.width / 2.0 + 0.02
                && (d.dot(&f.up)).abs() <= f.height / 2.0 + 0.02
                && (-o.part.depth() - 0.02..=0.06).contains(&d.dot(&f.normal))
        })
    };
    let mut static_elements = Vec::new();
    for shape in voxels.into_boxes(0.003) {
        if inside_part(&shape.center) {
            continue;
        }
        let top = shape.center.z + shape.half_extents.z;
        let kind = if top < 0.02 + 0.003 {
            ElementKind::Floor
        } else {
            ElementKind::Carcass
        };
        static_elements.push(StaticElement {
            name: format!("scan_{}", static_elements.len()),
            kind,
            material: "scan".into(),
            shape,
        });
    }
    static_elements
}
