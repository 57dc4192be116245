//! Binary glTF (GLB, as HM3D ships): every mesh's triangles placed by its node transforms, with
//! the node hierarchy's depth and size bounded.

use std::path::Path;

use nalgebra::Vector3;

use crate::mesh::MAX_TRIANGLES;
use crate::WorldError;

/// Deepest glTF node hierarchy read (levels below a scene's root nodes).
pub const MAX_GLB_DEPTH: usize = 64;
/// Most glTF nodes placed (a node used under several parents counts each time).
pub const MAX_GLB_NODE_VISITS: usize = 100_000;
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
