//! Wavefront OBJ for static geometry: one named object (`o name`) of triangles per element.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Vector3;

use crate::scene::OrientedBox;
use crate::WorldError;

/// Triangles of an oriented box as vertex indices into its [`OrientedBox::corners`], outward-facing.
pub const BOX_TRIANGLES: [[usize; 3]; 12] = [
    [0, 2, 3],
    [0, 3, 1], // −z
    [4, 5, 7],
    [4, 7, 6], // +z
    [0, 1, 5],
    [0, 5, 4], // −y
    [2, 6, 7],
    [2, 7, 3], // +y
    [0, 4, 6],
    [0, 6, 2], // −x
    [1, 3, 7],
    [1, 7, 5], // +x
];

/// Writes named boxes as one OBJ document (vertices rounded to 0.1 mm, which keeps files small).
pub fn boxes_to_obj<'a>(items: impl Iterator<Item = (&'a str, &'a OrientedBox)>) -> String {
    let mut out = String::from("# mpao static scene geometry, metres, z up\n");
    let mut base = 1;
    for (name, b) in items {
        let _ = writeln!(out, "o {name}");
        for c in b.corners() {
            let _ = writeln!(out, "v {:.4} {:.4} {:.4}", c.x, c.y, c.z);
        }
        for t in BOX_TRIANGLES {
            let _ = writeln!(out, "f {} {} {}", base + t[0], base + t[1], base + t[2]);
        }
        base += 8;
    }
    out
}

/// A triangle mesh read from OBJ, grouped by object name.
#[derive(Clone, Debug, Default)]
pub struct ObjMesh {
    /// All vertices (m).
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as 0-based vertex indices, with the object they belong to.
    pub triangles: Vec<([usize; 3], usize)>,
    /// Object names in file order; `triangles` index into it.
    pub objects: Vec<String>,
}

impl ObjMesh {
    /// Vertex indices used by each named object.
    pub fn vertices_by_object(&self) -> BTreeMap<&str, Vec<usize>> {
        let mut map: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (tri, obj) in &self.triangles {
            map.entry(self.objects[*obj].as_str())
                .or_default()
                .extend_from_slice(tri);
        }
        map
    }
}

/// Parses the subset of OBJ mpao reads: `v`, `f` (triangles or polygons, fanned; `v/vt/vn` forms
/// accepted), `o`/`g`; other statements are ignored.
pub fn parse_obj(text: &str, path: &Path) -> Result<ObjMesh, WorldError> {
    let mut mesh = ObjMesh::default();
    let err = |line: usize, reason: String| WorldError::Mesh {
        path: path.to_path_buf(),
        reason: format!("line {line}: {reason}"),
    };
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut parts = line.split_whitespace();
        match parts.next() {
            Some("v") => {
                let coords: Vec<f64> = parts
                    .take(3)
                    .map(|s| {
                        s.parse::<f64>().map_err(|_| {
                            err(line_no, format!("vertex coordinate {s:?} is not a number"))
                        })
                    })
                    .collect::<Result<_, _>>()?;
                if coords.len() != 3 || coords.iter().any(|v| !v.is_finite()) {
                    return Err(err(
                        line_no,
                        "a vertex needs three finite coordinates".into(),
                    ));
                }
                mesh.vertices
                    .push(Vector3::new(coords[0], coords[1], coords[2]));
            }
            Some("f") => {
                if mesh.objects.is_empty() {
                    mesh.objects.push("default".into());
                }
                let obj = mesh.objects.len() - 1;
                let idx: Vec<usize> = parts
                    .map(|s| {
                        let first = s.split('/').next().unwrap_or("");
                        let v: i64 = first.parse().map_err(|_| err(line_no, format!("face index {s:?} is not an integer")))?;
                        let n = mesh.vertices.len() as i64;
                        let resolved = if v < 0 { n + v } else { v - 1 };
                        if resolved < 0 || resolved >= n {
                            return Err(err(line_no, format!("face index {v} refers to a vertex that does not exist ({n} so far)")));
                        }
                        Ok(resolved as usize)
                    })
                    .collect::<Result<_, _>>()?;
                if idx.len() < 3 {
                    return Err(err(line_no, "a face needs at least three vertices".into()));
                }
                for k in 1..idx.len() - 1 {
                    mesh.triangles.push(([idx[0], idx[k], idx[k + 1]], obj));
                }
            }
            Some("o") | Some("g") => mesh.objects.push(parts.collect::<Vec<_>>().join(" ")),
            _ => {}
        }
    }
    if mesh.triangles.is_empty() {
        return Err(WorldError::Mesh {
            path: path.to_path_buf(),
            reason: "no triangles (empty or truncated mesh)".into(),
        });
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_round_trips_and_faces_point_outward() {
        let b = OrientedBox {
            center: Vector3::new(1.0, 2.0, 0.5),
            half_extents: Vector3::new(0.3, 0.2, 0.5),
            yaw: 0.4,
        };
        let text = boxes_to_obj([("counter", &b)].into_iter());
        let mesh = parse_obj(&text, Path::new("t.obj")).unwrap();
        assert_eq!(mesh.vertices.len(), 8);
        assert_eq!(mesh.triangles.len(), 12);
        assert_eq!(mesh.objects, vec!["counter".to_string()]);
        for ([a, bb, c], _) in &mesh.triangles {
            let (va, vb, vc) = (mesh.vertices[*a], mesh.vertices[*bb], mesh.vertices[*c]);
            let n = (vb - va).cross(&(vc - va));
            let centroid = (va + vb + vc) / 3.0;
            assert!(n.dot(&(centroid - b.center)) > 0.0, "outward winding");
        }
    }

    #[test]
    fn malformed_obj_names_the_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 9\n", Path::new("m.obj")).unwrap_err();
        assert!(
            e.to_string().contains("m.obj") && e.to_string().contains("line 3"),
            "{e}"
        );
        let e = parse_obj("v 0 zero 0\n", Path::new("m.obj")).unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = parse_obj("", Path::new("m.obj")).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
    }
}
