//! Lifting a 2D annotation to a 3D articulated object (paper §III): robust plane fit to the
//! masked depth points (RANSAC, then least squares), the face rectangle from the annotated
//! corners on that plane, the handle projected onto it, the axis from the articulation type.
//!
//! Annotation JSON (pixels of the view the depth and camera belong to):
//! ```json
//! {"category": "drawer", "articulation": "prismatic" | "vertical_hinge" | "down_hinge" | "up_hinge",
//!  "hinge_side": "left" | "right",            // vertical hinges, as seen facing the face
//!  "face_polygon": [[u, v], …],                // the face outline, 4 corners or more
//!  "handle": [u, v],                           // the handle (toilet lids: the lid tip)
//!  "axis": [[u, v], [u, v]]}                   // toilet lids: the hinge line on the lid
//! ```

use mpao_world::{
    ArticulatedObject, ArticulationType, Axis, Category, Face, Handle, HingeSide, PartShape,
};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::camera::Camera;

/// A 2D annotation of one articulated object in one image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Annotation {
    /// Object category.
    pub category: Category,
    /// Articulation type.
    pub articulation: ArticulationType,
    /// For vertical hinges: the hinge edge as seen facing the face.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_side: Option<HingeSide>,
    /// Face outline in pixels.
    pub face_polygon: Vec<[f64; 2]>,
    /// Handle pixel (the lid tip for toilet lids).
    pub handle: [f64; 2],
    /// Hinge line on a toilet lid, two pixels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[[f64; 2]; 2]>,
}

/// Why an annotation cannot be lifted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LiftError {
    /// A field is malformed.
    #[error("annotation field `{field}`: {reason}")]
    Field {
        /// Field name.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// Too few valid depth pixels inside the polygon.
    #[error("only {0} valid depth pixels inside face_polygon (need 30): is the depth image of this view?")]
    TooFewPoints(usize),
}

/// A plane `n·p = d` with unit normal.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    /// Unit normal `n`.
    pub normal: Vector3<f64>,
    /// Offset `d`.
    pub offset: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane (positive on the normal's side).
    pub fn height(&self, p: &Vector3<f64>) -> f64 {
        self.normal.dot(p) - self.offset
    }

    /// The plane with its normal turned toward `eye` (a camera's position).
    pub fn facing(self, eye: &Vector3<f64>) -> Self {
        if self.height(eye) < 0.0 {
            Self {
                normal: -self.normal,
                offset: -self.offset,
            }
        } else {
            self
        }
    }
}

fn inside_polygon(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

/// RANSAC (deterministic, 300 draws, 1 cm inlier band) then a least-squares refit on the inliers;
/// `points` must not be empty.
pub fn fit_plane(points: &[Vector3<f64>]) -> Plane {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut best = (
        0usize,
        Plane {
            normal: Vector3::z(),
            offset: 0.0,
        },
    );
    for _ in 0..300 {
        let (a, b, c) = (
            points[rng.random_range(0..points.len())],
            points[rng.random_range(0..points.len())],
            points[rng.random_range(0..points.len())],
        );
        let Some(n) = (b - a).cross(&(c - a)).try_normalize(1e-9) else {
            continue;
        };
        let d = n.dot(&a);
        let count = points
            .iter()
            .filter(|p| (n.dot(p) - d).abs() < 0.01)
            .count();
        if count > best.0 {
            best = (
                count,
                Plane {
                    normal: n,
                    offset: d,
                },
            );
        }
    }
    let inliers: Vec<&Vector3<f64>> = points
        .iter()
        .filter(|p| (best.1.normal.dot(p) - best.1.offset).abs() < 0.01)
        .collect();
    let mean = inliers.iter().copied().sum::<Vector3<f64>>() / inliers.len().max(1) as f64;
    let mut cov = Matrix3::zeros();
    for p in &inliers {
        let d = *p - mean;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let k = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(k).into_owned().normalize();
    Plane {
        normal,
        offset: normal.dot(&mean),
    }
}

/// Where the ray through pixel position `px` meets `plane` (`None`: parallel or behind).
pub fn ray_plane(camera: &Camera, px: [f64; 2], plane: &Plane) -> Option<Vector3<f64>> {
    let d = Vector3::new(
        (px[0] - camera.cx) / camera.fx,
        (px[1] - camera.cy) / camera.fy,
        1.0,
    );
    let dir = camera.scene_from_camera.rotation * d;
    let o = camera.scene_from_camera.translation.vector;
    let denom = plane.normal.dot(&dir);
    if denom.abs() < 1e-9 {
        return None;
    }
    let t = (plane.offset - plane.normal.dot(&o)) / denom;
    (t > 0.0).then(|| o + dir * t)
}

/// Back-projects pixel `px` with depth `z` (m, camera-frame) to the scene.
fn back_project(camera: &Camera, px: [f64; 2], z: f64) -> Vector3<f64> {
    let c = Vector3::new(
        (px[0] - camera.cx) / camera.fx * z,
        (px[1] - camera.cy) / camera.fy * z,
        z,
    );
    camera.scene_from_camera.transform_point(&c.into()).coords
}

/// Lifts `annotation` with the view's metric `depth` (row-major, m; non-finite or 0 = invalid).
pub fn lift(
    annotation: &Annotation,
    depth: &[f32],
    camera: &Camera,
    id: &str,
) -> Result<ArticulatedObject, LiftError> {
    check_annotation(annotation, depth, camera)?;
    let poly = &annotation.face_polygon;
    let points = face_points(poly, depth, camera);
    if points.len() < 30 {
        return Err(LiftError::TooFewPoints(points.len()));
    }
    let plane = fit_plane(&points).facing(&camera.scene_from_camera.translation.vector);
    let n = plane.normal;
    let corners: Vec<Vector3<f64>> = poly
        .iter()
        .map(|p| {
            ray_plane(camera, *p, &plane).ok_or(LiftError::Field {
                field: "face_polygon",
                reason: "a corner's ray misses the fitted plane".into(),
            })
        })
        .collect::<Result<_, _>>()?;
    let handle_on_plane = match handle_point(annotation, depth, camera, &plane) {
        Some(p) => p - n * (n.dot(&p) - plane.offset),
        None => ray_plane(camera, annotation.handle, &plane).ok_or(LiftError::Field {
            field: "handle",
            reason: "the handle's ray misses the plane".into(),
        })?,
    };
    let axis_points = axis_points(annotation, camera, &plane)?;
    let up = in_plane_up(axis_points, &handle_on_plane, &n)?;
    let right = up.cross(&n);
    let face = face_rectangle(&corners, &n, &up, &right);
    let defaults = annotation.category.defaults();
    let direction = match (annotation.articulation, annotation.category) {
        (_, Category::ToiletLid) => right,
        (ArticulationType::VerticalHinge, _) => up,
        _ => right,
    };
    let mut object = ArticulatedObject {
        id: id.to_string(),
        category: annotation.category,
        articulation: annotation.articulation,
        hinge_side: annotation.hinge_side,
        // A hinge sits where the category's hinges sit (behind and beyond the face's edge), as in
        // the generated worlds; an annotated axis line replaces it below.
        hinge_offset: annotation
            .articulation
            .is_hinge()
            .then_some(defaults.hinge_offset),
        direction: None,
        face,
        handle: Handle {
            position: handle_on_plane + n * defaults.handle_standoff,
            direction,
        },
        axis: None,
        range: defaults.range,
        part: PartShape::Box {
            depth: defaults.part_depth,
        },
    };
    if let Some((Some(a), Some(b))) = axis_points {
        object.axis = Some(axis_of_line(&a, &b, &handle_on_plane, &n));
        object.hinge_offset = None;
    }
    Ok(object)
}

/// Checks the annotation's fields and that `depth` has one value per pixel of `camera`.
fn check_annotation(
    annotation: &Annotation,
    depth: &[f32],
    camera: &Camera,
) -> Result<(), LiftError> {
    let poly = &annotation.face_polygon;
    if poly.len() < 4 {
        return Err(LiftError::Field {
            field: "face_polygon",
            reason: format!("needs at least 4 corners, got {}", poly.len()),
        });
    }
    if poly
        .iter()
        .flatten()
        .chain(annotation.handle.iter())
        .any(|v| !v.is_finite())
    {
        return Err(LiftError::Field {
            field: "face_polygon/handle",
            reason: "pixel coordinates must be finite".into(),
        });
    }
    if !category_allows(annotation) {
        return Err(LiftError::Field {
            field: "articulation",
            reason: format!(
                "{} cannot be {}",
                annotation.category.as_str(),
                annotation.articulation.as_str()
            ),
        });
    }
    let (w, h) = (camera.width as usize, camera.height as usize);
    if depth.len() != w * h {
        return Err(LiftError::Field {
            field: "depth",
            reason: format!("{} pixels for a {w} × {h} camera", depth.len()),
        });
    }
    Ok(())
}

/// The scene points of the valid depth pixels whose centres lie inside `poly`, row by row.
fn face_points(poly: &[[f64; 2]], depth: &[f32], camera: &Camera) -> Vec<Vector3<f64>> {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in poly {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let mut points = Vec::new();
    for v in (lo[1].floor().max(0.0) as usize)..(hi[1].ceil() as usize).min(h) {
        for u in (lo[0].floor().max(0.0) as usize)..(hi[0].ceil() as usize).min(w) {
            let (x, y) = (u as f64 + 0.5, v as f64 + 0.5);
            let z = f64::from(depth[v * w + u]);
            if z.is_finite() && z > 0.0 && inside_polygon(poly, x, y) {
                points.push(back_project(camera, [x, y], z));
            }
        }
    }
    points
}

/// The handle's scene point: the centre of the bar's points near the annotated pixel (1–8 cm in
/// front of `plane`, within 8 px); without any (a flush handle, a lid tip), the pixel's own
/// point; `None` where that pixel has no valid depth either.
fn handle_point(
    annotation: &Annotation,
    depth: &[f32],
    camera: &Camera,
    plane: &Plane,
) -> Option<Vector3<f64>> {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let n = plane.normal;
    let (hu, hv) = (
        annotation.handle[0].clamp(0.0, w as f64 - 1.0),
        annotation.handle[1].clamp(0.0, h as f64 - 1.0),
    );
    let mut bar = Vector3::zeros();
    let mut bar_count = 0usize;
    for v in (hv as i64 - 8).max(0)..=(hv as i64 + 8).min(h as i64 - 1) {
        for u in (hu as i64 - 8).max(0)..=(hu as i64 + 8).min(w as i64 - 1) {
            let z = f64::from(depth[v as usize * w + u as usize]);
            if !(z.is_finite() && z > 0.0)
                || (u as f64 - hu).powi(2) + (v as f64 - hv).powi(2) > 64.0
            {
                continue;
            }
            let p = back_project(camera, [u as f64 + 0.5, v as f64 + 0.5], z);
            let height = n.dot(&p) - plane.offset;
            if (0.01..0.08).contains(&height) {
                bar += p;
                bar_count += 1;
            }
        }
    }
    let hz = f64::from(depth[hv as usize * w + hu as usize]);
    if bar_count >= 3 {
        Some(bar / bar_count as f64)
    } else if hz.is_finite() && hz > 0.0 {
        Some(back_project(camera, [hu, hv], hz))
    } else {
        None
    }
}

/// Where the rays of an annotated axis line's two pixels meet the plane (`None` for a pixel
/// whose ray misses it); `None` without an axis line.
type AxisPoints = Option<(Option<Vector3<f64>>, Option<Vector3<f64>>)>;

/// The annotated axis line's points on `plane` (toilet lids need the line).
fn axis_points(
    annotation: &Annotation,
    camera: &Camera,
    plane: &Plane,
) -> Result<AxisPoints, LiftError> {
    match (&annotation.axis, annotation.category) {
        (Some(a), _) => Ok(Some((
            ray_plane(camera, a[0], plane),
            ray_plane(camera, a[1], plane),
        ))),
        (None, Category::ToiletLid) => Err(LiftError::Field {
            field: "axis",
            reason: "toilet lids need the hinge line".into(),
        }),
        _ => Ok(None),
    }
}

/// The face's in-plane up (on the plane with normal `n`): from the axis line toward the handle
/// where one is annotated (a horizontal lid), else world up projected onto the plane.
fn in_plane_up(
    axis_points: AxisPoints,
    handle_on_plane: &Vector3<f64>,
    n: &Vector3<f64>,
) -> Result<Vector3<f64>, LiftError> {
    match axis_points {
        Some((Some(a), Some(b))) => {
            let along = (b - a).normalize();
            let lever = handle_on_plane - a;
            Ok((lever - along * lever.dot(&along)).normalize())
        }
        Some(_) => Err(LiftError::Field {
            field: "axis",
            reason: "an axis pixel's ray misses the plane".into(),
        }),
        None => {
            let z = Vector3::z();
            Ok((z - n * z.dot(n))
                .try_normalize(1e-6)
                .unwrap_or_else(|| n.cross(&Vector3::x()).normalize()))
        }
    }
}

/// The rectangle in the plane (normal `n`, in-plane `up` and `right`) that bounds `corners`.
fn face_rectangle(
    corners: &[Vector3<f64>],
    n: &Vector3<f64>,
    up: &Vector3<f64>,
    right: &Vector3<f64>,
) -> Face {
    let origin = corners.iter().sum::<Vector3<f64>>() / corners.len() as f64;
    let (mut rlo, mut rhi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for c in corners {
        let q = [(c - origin).dot(right), (c - origin).dot(up)];
        for k in 0..2 {
            rlo[k] = rlo[k].min(q[k]);
            rhi[k] = rhi[k].max(q[k]);
        }
    }
    let center = origin + right * ((rlo[0] + rhi[0]) / 2.0) + up * ((rlo[1] + rhi[1]) / 2.0);
    Face {
        center,
        width: rhi[0] - rlo[0],
        height: rhi[1] - rlo[1],
        normal: *n,
        up: *up,
    }
}

/// The hinge axis along the annotated line from `a` to `b`, through the handle's foot on it,
/// directed so that a positive turn about it moves the handle along the face normal `n`.
fn axis_of_line(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    handle_on_plane: &Vector3<f64>,
    n: &Vector3<f64>,
) -> Axis {
    let along = (b - a).normalize();
    let point = a + along * (handle_on_plane - a).dot(&along);
    let lever = handle_on_plane - point;
    let direction = if along.cross(&lever).dot(n) >= 0.0 {
        along
    } else {
        -along
    };
    Axis { point, direction }
}

fn category_allows(a: &Annotation) -> bool {
    a.category.allows(a.articulation)
        && (a.articulation != ArticulationType::VerticalHinge || a.hinge_side.is_some())
}
