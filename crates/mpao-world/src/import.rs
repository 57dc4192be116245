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

use crate::mesh_obj::parse_obj;
use crate::mesh_ply::read_ply;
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

/// Reads a mesh file's triangles (GLB, OBJ, PLY or STL, by extension).
pub fn read_mesh(path: &Path) -> Result<Vec<[Vector3<f64>; 3]>, WorldError> {
    let bytes = std::fs::read(path).map_err(|e| WorldError::io(path, e))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let (vertices, triangles) = match ext.as_str() {
        "obj" => {
            let text = String::from_utf8(bytes).map_err(|_| WorldError::Mesh {
                path: path.to_path_buf(),
                reason: "not UTF-8 text".into(),
            })?;
            let mesh = parse_obj(&text, path)?;
            (
                mesh.vertices,
                mesh.triangles.into_iter().map(|(t, _)| t).collect(),
            )
        }
        "ply" => read_ply(&bytes, path)?,
        "glb" => return read_glb(&bytes, path),
        "stl" => return crate::mesh_stl::read_stl(&bytes, path),
        "dae" => {
            return Err(WorldError::Mesh {
                path: path.to_path_buf(),
                reason: "COLLADA (.dae) meshes are not read: convert them to STL or GLB \
                         (tools/convert_dae.py does, with trimesh)"
                    .into(),
            })
        }
        other => {
            return Err(WorldError::Mesh {
                path: path.to_path_buf(),
                reason: format!("`.{other}` meshes are not read; use GLB, OBJ, PLY or STL"),
            })
        }
    };
    Ok(triangles
        .into_iter()
        .map(|t| t.map(|i| vertices[i]))
        .collect())
}

/// Deepest glTF node hierarchy read (levels below a scene's root nodes).
pub const MAX_GLB_DEPTH: usize = 64;
/// Most glTF nodes placed (a node used under several parents counts each time).
pub const MAX_GLB_NODE_VISITS: usize = 100_000;
/// Most triangles a scan may have (about 0.5 GB as f64 triangles).
pub const MAX_TRIANGLES: usize = 8_000_000;

/// Refuses a primitive whose POSITION attribute names an accessor that does not exist:
/// gltf-json 1.4's validation indexes the accessors with it unchecked and panics (found by the
/// fuzz target `glb_scans`), so this is checked before the file is handed to it.
fn check_position_accessors(bytes: &[u8], path: &Path) -> Result<(), WorldError> {
    use gltf::json::mesh::Semantic;
    use gltf::json::validation::Checked;
    let bad = |reason: String| WorldError::Mesh {
        path: path.to_path_buf(),
        reason: format!("not a readable glTF/GLB: {reason}"),
    };
    let unreadable = |e: Box<dyn std::error::Error + Send + Sync>| WorldError::MeshFormat {
        path: path.to_path_buf(),
        source: e,
    };
    let glb = gltf::Glb::from_slice(bytes).map_err(|e| unreadable(e.into()))?;
    let root: gltf::json::Root =
        serde_json::from_slice(&glb.json).map_err(|e| unreadable(e.into()))?;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
            {
                if index.value() >= root.accessors.len() {
                    return Err(bad(format!(
                        "mesh {m}, primitive {p}: POSITION is accessor {}, but the file has {}",
                        index.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Triangles of a binary glTF (GLB, as HM3D ships), every mesh placed by its node transforms.
/// Buffers must be embedded (the GLB's BIN chunk); coordinates are taken as metres.
pub fn read_glb(bytes: &[u8], path: &Path) -> Result<Vec<[Vector3<f64>; 3]>, WorldError> {
    let bad = |reason: String| WorldError::Mesh {
        path: path.to_path_buf(),
        reason,
    };
    check_position_accessors(bytes, path)?;
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| WorldError::MeshFormat {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    let blob = gltf.blob.as_deref();
    let mut out = Vec::new();
    let mut stack: Vec<(gltf::Node<'_>, nalgebra::Matrix4<f64>, usize)> = gltf
        .scenes()
        .flat_map(|s| s.nodes())
        .map(|n| (n, nalgebra::Matrix4::identity(), 1))
        .collect();
    let mut visits = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        // A node hierarchy with a cycle would be walked forever: depth and visits are bounded.
        visits += 1;
        if depth > MAX_GLB_DEPTH || visits > MAX_GLB_NODE_VISITS {
            return Err(bad(format!(
                "node {}: the node hierarchy is deeper than {MAX_GLB_DEPTH} levels or has more than \
                 {MAX_GLB_NODE_VISITS} placed nodes (a cycle of children?)",
                node.index()
            )));
        }
        let local = nalgebra::Matrix4::from_fn(|r, c| f64::from(node.transform().matrix()[c][r]));
        let transform = parent * local;
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                if primitive.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let reader = primitive.reader(|buffer| match buffer.source() {
                    gltf::buffer::Source::Bin => blob,
                    gltf::buffer::Source::Uri(_) => None,
                });
                let positions: Vec<Vector3<f64>> = reader
                    .read_positions()
                    .ok_or_else(|| bad(format!("mesh {}: positions missing or in an external buffer (embed buffers in the GLB)", mesh.index())))?
                    .map(|p| (transform * nalgebra::Vector4::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]), 1.0)).xyz())
                    .collect();
                let indices: Vec<usize> = match reader.read_indices() {
                    Some(i) => i.into_u32().map(|v| v as usize).collect(),
                    None => (0..positions.len()).collect(),
                };
                for t in indices.chunks_exact(3) {
                    let tri = [t[0], t[1], t[2]].map(|i| positions.get(i).copied());
                    match tri {
                        [Some(a), Some(b), Some(c)] => out.push([a, b, c]),
                        _ => {
                            return Err(bad(format!(
                                "mesh {}: an index is beyond its {} positions",
                                mesh.index(),
                                positions.len()
                            )))
                        }
                    }
                }
            }
        }
        if out.len() > MAX_TRIANGLES {
            return Err(bad(format!(
                "more than {MAX_TRIANGLES} triangles: decimate the scan first"
            )));
        }
        stack.extend(node.children().map(|c| (c, transform, depth + 1)));
    }
    if out.is_empty() {
        return Err(bad("no triangles".into()));
    }
    Ok(out)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal GLB: one triangle, its node translated by (1, 2, 3).
    fn one_triangle_glb() -> Vec<u8> {
        let mut bin = Vec::new();
        for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let json = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
            "nodes":[{"mesh":0,"translation":[1,2,3]}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
            "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
            "bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36}]}"#;
        let mut json = json.as_bytes().to_vec();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    #[test]
    fn glb_triangles_are_placed_by_their_node() {
        let tris = read_glb(&one_triangle_glb(), Path::new("t.glb")).unwrap();
        assert_eq!(tris.len(), 1);
        assert_eq!(tris[0][1], Vector3::new(2.0, 2.0, 3.0));
        let err = read_glb(b"glTF....", Path::new("bad.glb")).unwrap_err();
        assert!(err.to_string().contains("bad.glb"), "{err}");
    }
}
