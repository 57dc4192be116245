//! STL meshes (binary or ASCII), the format most ROS robot packages ship collision meshes in.

use std::path::Path;

use nalgebra::Vector3;

use crate::mesh::MAX_TRIANGLES;
use crate::WorldError;

/// The triangles of an STL file's bytes, in the file's units: binary when its length is the one
/// its header's triangle count gives (many binary headers start with `solid` too), else ASCII
/// (`solid … facet … vertex …`, read by stl_io); at most [`MAX_TRIANGLES`].
pub fn read_stl(bytes: &[u8], path: &Path) -> Result<Vec<[Vector3<f64>; 3]>, WorldError> {
    let bad = |reason: String| WorldError::Mesh {
        path: path.to_path_buf(),
        reason,
    };
    let count = bytes
        .get(80..84)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let triangles = match count {
        Some(n) if 84 + 50 * n == bytes.len() => read_binary(&bytes[84..], n),
        _ if bytes.trim_ascii_start().starts_with(b"solid") => read_ascii(bytes, &bad)?,
        Some(n) => {
            return Err(bad(format!(
                "not an ASCII STL (no `solid`), and as a binary STL its header says {n} triangles ({} bytes) where the file has {} bytes",
                84 + 50 * n,
                bytes.len()
            )))
        }
        None => return Err(bad("not an STL file: shorter than a binary STL's 84-byte header".into())),
    };
    if triangles.len() > MAX_TRIANGLES {
        return Err(bad(format!("more than {MAX_TRIANGLES} triangles")));
    }
    if let Some(k) = triangles
        .iter()
        .position(|t| t.iter().any(|p| !p.iter().all(|c| c.is_finite())))
    {
        return Err(bad(format!("triangle {k}: a vertex is not finite")));
    }
    Ok(triangles)
}

/// `n` binary records: a normal and three vertices as little-endian f32, and a 2-byte attribute.
// By hand rather than through stl_io: its reader decides ASCII or binary from the header's first
// bytes, which binary files often fill with `solid`.
fn read_binary(records: &[u8], n: usize) -> Vec<[Vector3<f64>; 3]> {
    let f = |b: &[u8]| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    records
        .chunks_exact(50)
        .take(n.min(MAX_TRIANGLES + 1))
        .map(|r| {
            let v = |k: usize| {
                let o = 12 + 12 * k;
                Vector3::new(f(&r[o..]), f(&r[o + 4..]), f(&r[o + 8..]))
            };
            [v(0), v(1), v(2)]
        })
        .collect()
}

fn read_ascii(
    bytes: &[u8],
    bad: &dyn Fn(String) -> WorldError,
) -> Result<Vec<[Vector3<f64>; 3]>, WorldError> {
    let mut reader = std::io::Cursor::new(bytes);
    let triangles = stl_io::create_stl_reader(&mut reader)
        .map_err(|e| bad(format!("not a readable ASCII STL: {e}")))?;
    let mut out = Vec::new();
    for t in triangles {
        let t = t.map_err(|e| bad(format!("not a readable ASCII STL: {e}")))?;
        if out.len() > MAX_TRIANGLES {
            break;
        }
        out.push(
            t.vertices
                .map(|p| Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
        );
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
        // A binary header may start with `solid`: the length decides.
        binary[..6].copy_from_slice(b"solid ");
        assert_eq!(read_stl(&binary, p).unwrap(), a);
        // A header that promises more triangles than the file holds is refused before reading.
        binary[..6].copy_from_slice(b"binary");
        binary[80] = 200;
        let e = read_stl(&binary, p).unwrap_err().to_string();
        assert!(e.contains("t.stl") && e.contains("200 triangles"), "{e}");
    }
}
