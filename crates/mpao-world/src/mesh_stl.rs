//! STL meshes (binary or ASCII), the format most ROS robot packages ship collision meshes in.

use std::path::Path;

use nalgebra::Vector3;

use crate::import::MAX_TRIANGLES;
use crate::WorldError;

/// The triangles of an STL file's bytes, in the file's units. A binary file's header must give
/// the triangle count its length holds; at most [`MAX_TRIANGLES`] are read.
pub fn read_stl(bytes: &[u8], path: &Path) -> Result<Vec<[Vector3<f64>; 3]>, WorldError> {
    let bad = |reason: String| WorldError::Mesh {
        path: path.to_path_buf(),
        reason,
    };
    let ascii = bytes.trim_ascii_start().starts_with(b"solid")
        && bytes.windows(5).take(4096).any(|w| w == b"facet");
    if !ascii {
        // Binary: an 80-byte header, a little-endian u32 count, 50 bytes per triangle.
        let count = bytes
            .get(80..84)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| {
                bad("not an STL file: shorter than a binary STL's 84-byte header".into())
            })?;
        if 84 + 50 * count != bytes.len() {
            return Err(bad(format!(
                "binary STL header says {count} triangles ({} bytes), the file has {} bytes",
                84 + 50 * count,
                bytes.len()
            )));
        }
    }
    let mut reader = std::io::Cursor::new(bytes);
    let triangles = stl_io::create_stl_reader(&mut reader)
        .map_err(|e| bad(format!("not a readable STL: {e}")))?;
    let mut out = Vec::new();
    for t in triangles {
        let t = t.map_err(|e| bad(format!("not a readable STL: {e}")))?;
        if out.len() == MAX_TRIANGLES {
            return Err(bad(format!("more than {MAX_TRIANGLES} triangles")));
        }
        let v = t
            .vertices
            .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        if v.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(bad(format!(
                "triangle {}: a vertex is not finite",
                out.len()
            )));
        }
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_ascii_stl_give_the_same_triangle() {
        let mut binary = vec![0u8; 80];
        binary.extend_from_slice(&1u32.to_le_bytes());
        for v in [0f32, 0.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0] {
            binary.extend_from_slice(&v.to_le_bytes());
        }
        binary.extend_from_slice(&[0, 0]);
        let ascii = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 4 5 6\nvertex 7 8 9\nendloop\nendfacet\nendsolid t\n";
        let p = Path::new("t.stl");
        let (b, a) = (read_stl(&binary, p).unwrap(), read_stl(ascii, p).unwrap());
        assert_eq!(b, a);
        assert_eq!(b[0][2], Vector3::new(7.0, 8.0, 9.0));
        // A header that promises more triangles than the file holds is refused before reading.
        binary[80] = 200;
        let e = read_stl(&binary, p).unwrap_err().to_string();
        assert!(e.contains("t.stl") && e.contains("200 triangles"), "{e}");
    }
}
