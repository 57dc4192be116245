//! A URDF's collision geometry as triangles per link, each expressed in the chain frame that
//! carries the link: boxes, cylinders, capsules and spheres tessellated finely, meshes read from
//! their files (STL, OBJ, PLY, GLB).

use std::path::{Path, PathBuf};

use mpao_robot::pose::{pose_from_xyz_rpy, Pose};
use mpao_robot::SerialChain;
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::error::ImportError;

/// Segments around a tessellated cylinder, capsule or sphere: the polygon lies within
/// r·(1 − cos(π/64)) ≈ 0.12 % of the radius inside the true surface.
const SEGMENTS: usize = 64;
/// Largest mesh file read (bytes).
pub const MAX_MESH_BYTES: u64 = 256 << 20;
/// Most links with collision geometry a robot may have.
pub const MAX_LINKS: usize = 512;
/// Largest distance (m) of collision geometry from its carrying frame, and of an origin's
/// coordinates: a robot's links are metres across.
pub const MAX_EXTENT: f64 = 100.0;

/// One link's collision surface, in the frame of the chain link that carries it.
#[derive(Clone, Debug)]
pub struct LinkGeometry {
    /// The URDF link.
    pub link: String,
    /// The chain frame the triangles are expressed in.
    pub frame: String,
    /// The triangles (m).
    pub triangles: Vec<[Vector3<f64>; 3]>,
}

/// What reading the geometry found besides it.
#[derive(Debug, Default)]
pub struct GeometryNotes {
    /// Notes for `robot.json`.
    pub notes: Vec<String>,
}

/// Every link with collision geometry that the chain carries, with its triangles; links the
/// chain does not carry (above its root) are noted and left out, joints off the chain are held
/// at 0 (clamped into their limits) and noted.
pub fn link_geometry(
    robot: &urdf_rs::Robot,
    chain: &SerialChain,
    urdf_path: &Path,
    notes: &mut GeometryNotes,
) -> Result<Vec<LinkGeometry>, ImportError> {
    let with_geometry: Vec<&urdf_rs::Link> = robot
        .links
        .iter()
        .filter(|l| !l.collision.is_empty())
        .collect();
    if with_geometry.len() > MAX_LINKS {
        return Err(ImportError::Geometry {
            link: robot.name.clone(),
            reason: format!(
                "{} links have collision geometry; at most {MAX_LINKS} are modelled",
                with_geometry.len()
            ),
        });
    }
    let mut out = Vec::new();
    let mut total = 0usize;
    for link in with_geometry {
        let Some((frame, frame_from_link)) = carrier(robot, chain, &link.name, notes) else {
            notes.notes.push(format!(
                "link {} is not carried by the chain {} → {}: its collision geometry is not modelled",
                link.name, chain.base_link, chain.tip_link
            ));
            continue;
        };
        let bad = |reason: String| ImportError::Geometry {
            link: link.name.clone(),
            reason,
        };
        let mut triangles = Vec::new();
        for (k, c) in link.collision.iter().enumerate() {
            check_origin(c.origin.xyz.0, c.origin.rpy.0)
                .map_err(|r| bad(format!("collision {k}: origin {r}")))?;
            let link_from_geometry = pose_from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0);
            let placed = frame_from_link * link_from_geometry;
            let shape = shape_triangles(&c.geometry, urdf_path, &link.name, k)?;
            if shape.is_empty() {
                return Err(bad(format!("collision {k}: the mesh has no triangles")));
            }
            total += shape.len();
            if total > mpao_world::mesh::MAX_TRIANGLES {
                return Err(bad(format!(
                    "the robot's collision meshes have more than {} triangles",
                    mpao_world::mesh::MAX_TRIANGLES
                )));
            }
            for t in shape {
                let t = t.map(|p| placed.transform_point(&p.into()).coords);
                if t.iter().any(|p| !(0.0..=MAX_EXTENT).contains(&p.norm())) {
                    return Err(bad(format!(
                        "collision {k}: a vertex lies {:.3e} m from the link's frame (at most {MAX_EXTENT} m; units are metres)",
                        t.iter().map(|p| p.norm()).fold(0.0, f64::max)
                    )));
                }
                triangles.push(t);
            }
        }
        out.push(LinkGeometry {
            link: link.name.clone(),
            frame,
            triangles,
        });
    }
    Ok(out)
}

/// The chain frame that carries `link` and the link's pose in it: the link itself when it is on
/// the chain, else the nearest chain link above it, through fixed joints and joints off the chain
/// held still.
fn carrier(
    robot: &urdf_rs::Robot,
    chain: &SerialChain,
    link: &str,
    notes: &mut GeometryNotes,
) -> Option<(String, Pose)> {
    let mut pose = Pose::identity();
    let mut current = link.to_string();
    for _ in 0..=robot.joints.len() {
        if chain.frame_index(&current).is_some() {
            return Some((current, pose));
        }
        let joint = robot.joints.iter().find(|j| j.child.link == current)?;
        check_origin(joint.origin.xyz.0, joint.origin.rpy.0).ok()?;
        let origin = pose_from_xyz_rpy(joint.origin.xyz.0, joint.origin.rpy.0);
        pose = origin * held_motion(joint, notes) * pose;
        current = joint.parent.link.clone();
    }
    None
}

/// The motion of a joint off the chain held at 0 clamped into its limits.
fn held_motion(joint: &urdf_rs::Joint, notes: &mut GeometryNotes) -> Pose {
    use urdf_rs::JointType as J;
    let axis = Vector3::from(joint.axis.xyz.0)
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::z);
    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
    let value = if lo <= hi { 0f64.clamp(lo, hi) } else { 0.0 };
    let motion = match joint.joint_type {
        J::Fixed => return Pose::identity(),
        J::Prismatic => Pose::from_parts(Translation3::from(axis * value), Default::default()),
        J::Revolute | J::Continuous => Pose::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(axis * value).to_rotation_matrix(),
        ),
        _ => Pose::identity(),
    };
    let note = format!(
        "joint {} is off the chain: its links are modelled with it held at {value}",
        joint.name
    );
    if !notes.notes.contains(&note) {
        notes.notes.push(note);
    }
    motion
}

/// Refuses an origin with a coordinate that is not finite or beyond [`MAX_EXTENT`].
fn check_origin(xyz: [f64; 3], rpy: [f64; 3]) -> Result<(), String> {
    match xyz
        .iter()
        .chain(&rpy)
        .find(|v| !(0.0..=MAX_EXTENT).contains(&v.abs()))
    {
        Some(v) => Err(format!(
            "{xyz:?} {rpy:?}: {v} is not finite or beyond ±{MAX_EXTENT}"
        )),
        None => Ok(()),
    }
}

fn check_size(value: f64, what: &str, link: &str, k: usize) -> Result<f64, ImportError> {
    if value.is_finite() && value > 0.0 && value <= 10.0 {
        Ok(value)
    } else {
        Err(ImportError::Geometry {
            link: link.to_string(),
            reason: format!("collision {k}: {what} {value} is not a length in (0, 10] m"),
        })
    }
}

/// The triangles of one collision shape in its own frame.
fn shape_triangles(
    geometry: &urdf_rs::Geometry,
    urdf_path: &Path,
    link: &str,
    k: usize,
) -> Result<Vec<[Vector3<f64>; 3]>, ImportError> {
    use urdf_rs::Geometry as G;
    Ok(match geometry {
        G::Box { size } => {
            let s = size.0;
            for (v, name) in s.iter().zip(["x", "y", "z"]) {
                check_size(*v, &format!("box size {name}"), link, k)?;
            }
            box_triangles(Vector3::new(s[0], s[1], s[2]) / 2.0)
        }
        G::Cylinder { radius, length } => {
            let (r, h) = (
                check_size(*radius, "cylinder radius", link, k)?,
                check_size(*length, "cylinder length", link, k)?,
            );
            revolved(&[(0.0, -h / 2.0), (r, -h / 2.0), (r, h / 2.0), (0.0, h / 2.0)])
        }
        G::Capsule { radius, length } => {
            let (r, h) = (
                check_size(*radius, "capsule radius", link, k)?,
                check_size(*length, "capsule length", link, k)?,
            );
            revolved(&arc_profile(r, h))
        }
        G::Sphere { radius } => {
            let r = check_size(*radius, "sphere radius", link, k)?;
            revolved(&arc_profile(r, 0.0))
        }
        G::Mesh { filename, scale } => {
            let path = resolve_mesh(filename, urdf_path).ok_or_else(|| ImportError::MeshPath {
                link: link.to_string(),
                filename: filename.clone(),
                urdf: urdf_path.to_path_buf(),
            })?;
            let scale = scale.map(|s| s.0).unwrap_or([1.0; 3]);
            for (v, name) in scale.iter().zip(["x", "y", "z"]) {
                if !(v.is_finite() && v.abs() > 0.0 && v.abs() <= 100.0) {
                    return Err(ImportError::Geometry {
                        link: link.to_string(),
                        reason: format!(
                            "collision {k}: mesh scale {name} {v} is not a factor of magnitude in (0, 100]"
                        ),
                    });
                }
            }
            read_scaled(&path, scale, link)?
        }
    })
}

fn read_scaled(
    path: &Path,
    scale: [f64; 3],
    link: &str,
) -> Result<Vec<[Vector3<f64>; 3]>, ImportError> {
    let meta = std::fs::metadata(path).map_err(|e| ImportError::Mesh {
        link: link.to_string(),
        source: Box::new(mpao_world::WorldError::io(path, e)),
    })?;
    if !meta.is_file() || meta.len() > MAX_MESH_BYTES {
        return Err(ImportError::Geometry {
            link: link.to_string(),
            reason: format!(
                "{}: expected a mesh file of at most {MAX_MESH_BYTES} bytes",
                path.display()
            ),
        });
    }
    let triangles = mpao_world::mesh_file::read_mesh(path).map_err(|source| ImportError::Mesh {
        link: link.to_string(),
        source: Box::new(source),
    })?;
    let s = Vector3::from(scale);
    Ok(triangles
        .into_iter()
        .map(|t| t.map(|p| p.component_mul(&s)))
        .collect())
}

/// A mesh filename of a URDF as a path: `package://PKG/REST` is looked for in the URDF's
/// directory and its ancestors (a directory named PKG, or one holding PKG), `file://` is
/// absolute, anything else is relative to the URDF's directory.
pub fn resolve_mesh(filename: &str, urdf_path: &Path) -> Option<PathBuf> {
    let urdf_dir = urdf_path.parent().unwrap_or(Path::new("."));
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/')?;
        for dir in urdf_dir.ancestors() {
            let candidates = [
                (dir.file_name().and_then(|n| n.to_str()) == Some(package))
                    .then(|| dir.join(inner)),
                Some(dir.join(package).join(inner)),
            ];
            if let Some(found) = candidates.into_iter().flatten().find(|p| p.is_file()) {
                return Some(found);
            }
        }
        return None;
    }
    let path = match filename.strip_prefix("file://") {
        Some(abs) => PathBuf::from(abs),
        None => urdf_dir.join(filename),
    };
    path.is_file().then_some(path)
}

/// The 12 triangles of a box of half extents `h` centred at the origin.
pub(crate) fn box_triangles(h: Vector3<f64>) -> Vec<[Vector3<f64>; 3]> {
    let corner = |i: usize| {
        Vector3::new(
            if i & 1 == 0 { -h.x } else { h.x },
            if i & 2 == 0 { -h.y } else { h.y },
            if i & 4 == 0 { -h.z } else { h.z },
        )
    };
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    faces
        .iter()
        .flat_map(|f| {
            [
                [corner(f[0]), corner(f[1]), corner(f[2])],
                [corner(f[0]), corner(f[2]), corner(f[3])],
            ]
        })
        .collect()
}

/// The profile (radius from the axis, height) of a capsule of radius `r` whose cylinder is `h`
/// long, from the bottom pole to the top pole (`h` = 0: a sphere).
fn arc_profile(r: f64, h: f64) -> Vec<(f64, f64)> {
    let quarter = SEGMENTS / 4;
    let point = |i: usize| {
        let a = std::f64::consts::FRAC_PI_2 * i as f64 / quarter as f64;
        (r * a.sin(), -r * a.cos())
    };
    let lower = (0..=quarter).map(|i| {
        let (x, z) = point(i);
        (x, z - h / 2.0)
    });
    let upper = (0..=quarter).rev().map(|i| {
        let (x, z) = point(i);
        (x, h / 2.0 - z)
    });
    lower.chain(upper).collect()
}

/// The surface made by turning `profile` (radius from the axis, height) about z.
fn revolved(profile: &[(f64, f64)]) -> Vec<[Vector3<f64>; 3]> {
    let point = |(r, z): (f64, f64), k: usize| {
        let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
        Vector3::new(r * a.cos(), r * a.sin(), z)
    };
    let mut out = Vec::new();
    for w in profile.windows(2) {
        for k in 0..SEGMENTS {
            let (a, b) = (point(w[0], k), point(w[0], k + 1));
            let (c, d) = (point(w[1], k + 1), point(w[1], k));
            out.push([a, b, c]);
            out.push([a, c, d]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extent(t: &[[Vector3<f64>; 3]]) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = -lo;
        for p in t.iter().flatten() {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        (lo, hi)
    }

    fn area(t: &[[Vector3<f64>; 3]]) -> f64 {
        t.iter()
            .map(|[a, b, c]| (b - a).cross(&(c - a)).norm() / 2.0)
            .sum()
    }

    #[test]
    fn primitives_have_their_closed_form_extents_and_areas() {
        let p = Path::new("r.urdf");
        let shape = |g| shape_triangles(&g, p, "l", 0).unwrap();
        let b = shape(urdf_rs::Geometry::Box {
            size: urdf_rs::Vec3([0.2, 0.4, 0.6]),
        });
        assert_eq!(
            extent(&b),
            (Vector3::new(-0.1, -0.2, -0.3), Vector3::new(0.1, 0.2, 0.3))
        );
        assert!((area(&b) - 2.0 * (0.08 + 0.12 + 0.24)).abs() < 1e-12);
        let (r, h) = (0.05, 0.3);
        let pi = std::f64::consts::PI;
        let c = shape(urdf_rs::Geometry::Cylinder {
            radius: r,
            length: h,
        });
        assert!((area(&c) - (2.0 * pi * r * h + 2.0 * pi * r * r)).abs() < 2e-3 * area(&c));
        let s = shape(urdf_rs::Geometry::Sphere { radius: r });
        assert!(
            (area(&s) - 4.0 * pi * r * r).abs() < 5e-3 * area(&s),
            "{}",
            area(&s) / (4.0 * pi * r * r)
        );
        let k = shape(urdf_rs::Geometry::Capsule {
            radius: r,
            length: h,
        });
        assert!((area(&k) - (2.0 * pi * r * h + 4.0 * pi * r * r)).abs() < 5e-3 * area(&k));
        assert!((extent(&k).1.z - (h / 2.0 + r)).abs() < 1e-9);
        let e = shape_triangles(&urdf_rs::Geometry::Sphere { radius: -1.0 }, p, "wrist", 2)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("wrist") && e.contains("collision 2") && e.contains("radius"),
            "{e}"
        );
    }

    #[test]
    fn package_paths_are_found_in_the_urdf_s_ancestors() {
        let root = std::env::temp_dir().join(format!("mpao_pkg_{}", std::process::id()));
        let mesh = root.join("my_robot/meshes/link.stl");
        std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
        std::fs::create_dir_all(root.join("my_robot/urdf")).unwrap();
        std::fs::write(&mesh, b"x").unwrap();
        let urdf = root.join("my_robot/urdf/r.urdf");
        assert_eq!(
            resolve_mesh("package://my_robot/meshes/link.stl", &urdf),
            Some(mesh.clone())
        );
        assert_eq!(
            resolve_mesh("../meshes/link.stl", &urdf),
            Some(urdf.parent().unwrap().join("../meshes/link.stl"))
        );
        assert_eq!(resolve_mesh("package://other/meshes/link.stl", &urdf), None);
        let _ = std::fs::remove_dir_all(&root);
    }
}
