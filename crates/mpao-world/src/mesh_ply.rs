//! PLY meshes (ASCII and binary little-endian): vertex x, y, z and polygon faces, the subset that
//! scans are exported with; other properties are skipped.

use std::path::Path;

use nalgebra::Vector3;

use crate::WorldError;

fn err(path: &Path, reason: impl Into<String>) -> WorldError {
    WorldError::Mesh {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Size in bytes of a PLY scalar type.
fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "int32" | "uint32" | "float" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

fn read_scalar(bytes: &[u8], t: &str) -> f64 {
    match t {
        "char" | "int8" => bytes[0] as i8 as f64,
        "uchar" | "uint8" => bytes[0] as f64,
        "short" | "int16" => i16::from_le_bytes([bytes[0], bytes[1]]) as f64,
        "ushort" | "uint16" => u16::from_le_bytes([bytes[0], bytes[1]]) as f64,
        "int" | "int32" => i32::from_le_bytes(bytes[..4].try_into().expect("4 bytes")) as f64,
        "uint" | "uint32" => u32::from_le_bytes(bytes[..4].try_into().expect("4 bytes")) as f64,
        "float" | "float32" => f32::from_le_bytes(bytes[..4].try_into().expect("4 bytes")) as f64,
        _ => f64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")),
    }
}

/// Vertices and triangles (vertex indices) of a mesh.
pub type TriangleMesh = (Vec<Vector3<f64>>, Vec<[usize; 3]>);

/// One property of a PLY element: name, scalar type, and the count type for lists.
type Property = (String, String, Option<String>);

/// Reads a PLY file into vertices and triangles (polygons fanned).
pub fn read_ply(bytes: &[u8], path: &Path) -> Result<TriangleMesh, WorldError> {
    let header = read_header(bytes, path)?;
    check_counts(&header.elements, bytes.len() - header.end, path)?;
    let (vertices, triangles) = read_body(bytes, path, &header)?;
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i >= vertices.len()))
    {
        return Err(err(
            path,
            format!(
                "a face refers to vertex {} of {}",
                t.iter().max().unwrap_or(&0),
                vertices.len()
            ),
        ));
    }
    if triangles.is_empty() {
        return Err(err(path, "no faces"));
    }
    Ok((vertices, triangles))
}

/// A PLY element: name, record count and properties.
type Element = (String, usize, Vec<Property>);

/// What a PLY header says.
struct PlyHeader {
    /// Where the body starts (just past `end_header\n`).
    end: usize,
    /// Whether the body is binary little-endian (else ASCII).
    binary: bool,
    /// The elements, in the body's order.
    elements: Vec<Element>,
}

/// Parses the header of the PLY file `bytes`: its end, its format and its elements.
fn read_header(bytes: &[u8], path: &Path) -> Result<PlyHeader, WorldError> {
    let header_end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .ok_or_else(|| err(path, "no `end_header` line: not a PLY file"))?
        + 11;
    let header = std::str::from_utf8(&bytes[..header_end])
        .map_err(|_| err(path, "the header is not text"))?;
    let mut lines = header.lines();
    if lines.next() != Some("ply") {
        return Err(err(path, "does not start with `ply`"));
    }
    let mut format = "";
    // (element name, count, properties as (name, type, list count type))
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let parts: Vec<&str> = line.split_whitespace().collect();
        match parts.as_slice() {
            ["format", f, _] => format = f,
            ["element", name, n] => elements.push((
                name.to_string(),
                n.parse().map_err(|_| {
                    err(path, format!("element {name}: count {n:?} is not a number"))
                })?,
                Vec::new(),
            )),
            ["property", "list", ct, t, name] => elements
                .last_mut()
                .ok_or_else(|| err(path, "property before element"))?
                .2
                .push((name.to_string(), t.to_string(), Some(ct.to_string()))),
            ["property", t, name] => elements
                .last_mut()
                .ok_or_else(|| err(path, "property before element"))?
                .2
                .push((name.to_string(), t.to_string(), None)),
            _ => {}
        }
    }
    let binary = match format {
        "ascii" => false,
        "binary_little_endian" => true,
        other => {
            return Err(err(
                path,
                format!("format {other:?} is not supported (ascii or binary_little_endian)"),
            ))
        }
    };
    Ok(PlyHeader {
        end: header_end,
        binary,
        elements,
    })
}

/// Refuses element counts a body of `body` bytes cannot hold.
fn check_counts(elements: &[Element], body: usize, path: &Path) -> Result<(), WorldError> {
    // Every record takes at least one byte of the body: a count beyond that is a lie that would
    // loop (or allocate) for nothing.
    for (name, count, props) in elements {
        if *count > 0 && (props.is_empty() || *count > body) {
            return Err(err(
                path,
                format!(
                    "element {name}: {count} records with {} properties in a body of {body} bytes",
                    props.len()
                ),
            ));
        }
    }
    Ok(())
}

/// The scalars of a PLY body, read in order: little-endian values from `bytes` at `at` when
/// binary, else the body's ASCII tokens.
struct BodyReader<'a> {
    bytes: &'a [u8],
    path: &'a Path,
    binary: bool,
    at: usize,
    tokens: Option<std::str::SplitAsciiWhitespace<'a>>,
}

impl BodyReader<'_> {
    /// The next scalar, of PLY type `t`, in element `name`.
    fn scalar(&mut self, t: &str, name: &str) -> Result<f64, WorldError> {
        let path = self.path;
        if self.binary {
            let size =
                type_size(t).ok_or_else(|| err(path, format!("property type {t:?} unknown")))?;
            let v = self
                .bytes
                .get(self.at..self.at + size)
                .ok_or_else(|| err(path, format!("truncated in element {name}")))?;
            self.at += size;
            Ok(read_scalar(v, t))
        } else {
            let tok = self
                .tokens
                .as_mut()
                .and_then(|t| t.next())
                .ok_or_else(|| err(path, format!("truncated in element {name}")))?;
            tok.parse()
                .map_err(|_| err(path, format!("{tok:?} is not a number in element {name}")))
        }
    }
}

/// Reads the body's records: the vertices' x, y, z and the faces' polygons, fanned.
fn read_body(bytes: &[u8], path: &Path, header: &PlyHeader) -> Result<TriangleMesh, WorldError> {
    let binary = header.binary;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut reader = BodyReader {
        bytes,
        path,
        binary,
        at: header.end,
        tokens: std::str::from_utf8(&bytes[header.end..])
            .ok()
            .filter(|_| !binary)
            .map(|s| s.split_ascii_whitespace()),
    };
    for (name, count, props) in &header.elements {
        for _ in 0..*count {
            let mut xyz = [0.0; 3];
            for (pname, t, list) in props {
                match list {
                    Some(ct) => read_list(&mut reader, ct, t, name, pname, &mut triangles)?,
                    None => {
                        let v = reader.scalar(t, name)?;
                        if name == "vertex" {
                            match pname.as_str() {
                                "x" => xyz[0] = v,
                                "y" => xyz[1] = v,
                                "z" => xyz[2] = v,
                                _ => {}
                            }
                        }
                    }
                }
            }
            if name == "vertex" {
                vertices.push(Vector3::from(xyz));
            }
        }
    }
    Ok((vertices, triangles))
}

/// Reads list property `pname` (count type `ct`, entries of type `t`) of a record of element
/// `name`; a face's vertex indices are fanned into `triangles`.
fn read_list(
    reader: &mut BodyReader<'_>,
    ct: &str,
    t: &str,
    name: &str,
    pname: &str,
    triangles: &mut Vec<[usize; 3]>,
) -> Result<(), WorldError> {
    let path = reader.path;
    let whole = |v: f64, what: &str| -> Result<usize, WorldError> {
        if v.is_finite() && v >= 0.0 && v.fract() == 0.0 {
            Ok(v as usize)
        } else {
            Err(err(
                path,
                format!("element {name}: {what} {v} is not a whole number ≥ 0"),
            ))
        }
    };
    let n = whole(reader.scalar(ct, name)?, "list length")?;
    if n > MAX_POLYGON {
        return Err(err(
            path,
            format!("element {name}: a list of {n} entries (at most {MAX_POLYGON})"),
        ));
    }
    let idx: Vec<usize> = (0..n)
        .map(|_| {
            reader
                .scalar(t, name)
                .and_then(|v| whole(v, "vertex index"))
        })
        .collect::<Result<_, _>>()?;
    if name == "face" && pname.starts_with("vertex_ind") {
        for k in 1..n.saturating_sub(1) {
            triangles.push([idx[0], idx[k], idx[k + 1]]);
        }
    }
    Ok(())
}

/// Most vertices of one PLY face (polygons are fanned into triangles).
const MAX_POLYGON: usize = 256;

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

    #[test]
    fn ascii_and_binary_quads_read_the_same() {
        let ascii = format!(
            "ply\nformat ascii 1.0\n{HEADER}0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0.5 4\n4 0 1 2 3\n"
        );
        let (v, t) = read_ply(ascii.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(v.len(), 4);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(v[3], Vector3::new(0.0, 1.0, 0.5));
        let mut binary = format!("ply\nformat binary_little_endian 1.0\n{HEADER}").into_bytes();
        for (p, c) in [
            ([0.0f32, 0.0, 0.0], 1u8),
            ([1.0, 0.0, 0.0], 2),
            ([1.0, 1.0, 0.0], 3),
            ([0.0, 1.0, 0.5], 4),
        ] {
            for x in p {
                binary.extend_from_slice(&x.to_le_bytes());
            }
            binary.push(c);
        }
        binary.push(4);
        for i in [0i32, 1, 2, 3] {
            binary.extend_from_slice(&i.to_le_bytes());
        }
        let (vb, tb) = read_ply(&binary, Path::new("b.ply")).unwrap();
        assert_eq!((vb, tb), (v, t));
        let e = read_ply(&binary[..binary.len() - 3], Path::new("c.ply")).unwrap_err();
        assert!(
            e.to_string().contains("c.ply") && e.to_string().contains("truncated"),
            "{e}"
        );
    }

    #[test]
    fn negative_and_fractional_face_indices_are_refused() {
        for face in ["3 0 1 -1", "3 0 1 1.5", "-3 0 1 2"] {
            let text = format!(
                "ply\nformat ascii 1.0\n{HEADER}0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0.5 4\n{face}\n"
            );
            let e = read_ply(text.as_bytes(), Path::new("n.ply")).unwrap_err();
            assert!(e.to_string().contains("not a whole number"), "{face}: {e}");
        }
    }
}
