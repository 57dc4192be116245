//! A mesh file of any format mpao reads (GLB, OBJ, PLY or STL, by extension) as triangles: what
//! `mpao world import` and `mpao robot import` read.

use std::path::Path;

use crate::mesh::Triangle;
use crate::mesh_glb::read_glb;
use crate::mesh_obj::parse_obj;
use crate::mesh_ply::read_ply;
use crate::WorldError;

/// Reads a mesh file's triangles (GLB, OBJ, PLY or STL, by extension).
pub fn read_mesh(path: &Path) -> Result<Vec<Triangle>, WorldError> {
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
