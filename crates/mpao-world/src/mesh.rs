//! What every mesh reader shares: the triangle type and the limit on a mesh's size. The readers
//! are `mesh_obj`, `mesh_ply`, `mesh_stl` and `mesh_glb`; `mesh_file` picks one by extension.

use nalgebra::Vector3;

/// A triangle's three corners (m).
pub type Triangle = [Vector3<f64>; 3];

/// Most triangles a scan may have (about 0.5 GB as f64 triangles).
pub const MAX_TRIANGLES: usize = 8_000_000;
