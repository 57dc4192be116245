//! The articulated part as collision geometry, placed at an articulation value.

use mpao_robot::pose::Pose;
use mpao_world::{ArticulatedObject, PartShape};
use nalgebra::{Matrix3, Vector3};

/// The moving part of one object, ready for sphere queries at any articulation value.
#[derive(Clone, Debug)]
pub struct PartCollider {
    object: ArticulatedObject,
    /// How the part moves (its hinge rotation or its translation).
    motion: mpao_world::Motion,
    scene_from_face: Pose,
    /// Half extents in the face frame of the part's bounding box, and its centre.
    half: Vector3<f64>,
    center: Vector3<f64>,
    /// Outline edges (prisms): unit outward normals and offsets, `n·p ≤ d` inside.
    edges: Vec<([f64; 2], f64)>,
    /// Current placement: rows map scene points into the face frame.
    face_from_scene_rot: Matrix3<f64>,
    face_from_scene_t: Vector3<f64>,
    /// Current world bounding sphere of the part.
    pub bound: (Vector3<f64>, f64),
    /// A sphere containing the part at every articulation value.
    swept: (Vector3<f64>, f64),
}

impl PartCollider {
    /// Prepares `object`'s part (closed).
    pub fn new(object: &ArticulatedObject) -> Self {
        let f = &object.face;
        let depth = object.part.depth();
        let (half, center, edges) = match &object.part {
            PartShape::Box { .. } => (
                Vector3::new(f.width / 2.0, f.height / 2.0, depth / 2.0),
                Vector3::new(0.0, 0.0, -depth / 2.0),
                Vec::new(),
            ),
            PartShape::Prism { outline, .. } => {
                let n = outline.len();
                let edges = (0..n)
                    .map(|k| {
                        let (a, b) = (outline[k], outline[(k + 1) % n]);
                        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                        let len = (ex * ex + ey * ey).sqrt().max(1e-12);
                        let normal = [ey / len, -ex / len];
                        (normal, normal[0] * a[0] + normal[1] * a[1])
                    })
                    .collect();
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for v in outline {
                    for k in 0..2 {
                        lo[k] = lo[k].min(v[k]);
                        hi[k] = hi[k].max(v[k]);
                    }
                }
                (
                    Vector3::new((hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0, depth / 2.0),
                    Vector3::new((hi[0] + lo[0]) / 2.0, (hi[1] + lo[1]) / 2.0, -depth / 2.0),
                    edges,
                )
            }
        };
        let scene_from_face = object.scene_from_face();
        let mut me = Self {
            object: object.clone(),
            motion: object.motion(),
            scene_from_face,
            half,
            center,
            edges,
            face_from_scene_rot: Matrix3::identity(),
            face_from_scene_t: Vector3::zeros(),
            bound: (Vector3::zeros(), half.norm()),
            swept: (Vector3::zeros(), 0.0),
        };
        me.swept = me.sweep();
        me.set_articulation(0.0);
        me
    }

    /// A sphere around the part's bounding spheres over its whole range (41 samples; the arc
    /// between samples bulges by under 0.1 mm for these ranges, covered by a 1 cm margin).
    fn sweep(&mut self) -> (Vector3<f64>, f64) {
        let samples: Vec<Vector3<f64>> = (0..=40)
            .map(|k| {
                self.set_articulation(self.object.range * k as f64 / 40.0);
                self.bound.0
            })
            .collect();
        let mid = samples.iter().sum::<Vector3<f64>>() / samples.len() as f64;
        let reach = samples.iter().map(|p| (p - mid).norm()).fold(0.0, f64::max);
        (mid, reach + self.half.norm() + 0.01)
    }

    /// The sphere containing the part at every articulation value.
    pub fn swept_bound(&self) -> (Vector3<f64>, f64) {
        self.swept
    }

    /// Places the part at articulation value `value` (m or rad).
    #[inline]
    pub fn set_articulation(&mut self, value: f64) {
        // The object's own `part_motion`, with its motion looked up once.
        let scene_from_part = self.motion.pose_at(value) * self.scene_from_face;
        let inv = scene_from_part.inverse();
        self.face_from_scene_rot = *inv.rotation.matrix();
        self.face_from_scene_t = inv.translation.vector;
        self.bound = (
            scene_from_part.transform_point(&self.center.into()).coords,
            self.half.norm(),
        );
    }

    /// The part's pose in the scene at the current articulation (face frame).
    pub fn scene_from_part(&self) -> Pose {
        Pose::from_parts(
            self.face_from_scene_t.into(),
            nalgebra::Rotation3::from_matrix_unchecked(self.face_from_scene_rot),
        )
        .inverse()
    }

    /// Half extents and centre (face frame) of the part's bounding box.
    pub fn local_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.center, self.half)
    }

    /// The face frame at the current articulation: rotation and translation mapping scene
    /// points into it (the part's geometry is fixed in this frame).
    #[inline]
    pub fn face_from_scene(&self) -> (&Matrix3<f64>, &Vector3<f64>) {
        (&self.face_from_scene_rot, &self.face_from_scene_t)
    }

    /// `None` when the sphere overlaps the part at its current placement (exactly when
    /// [`PartCollider::sphere_collides`] says so); otherwise a lower bound on the gap (m).
    #[inline]
    pub fn sphere_clearance(&self, center: &Vector3<f64>, radius: f64) -> Option<f64> {
        let to_bound = (center - self.bound.0).norm();
        if to_bound >= self.bound.1 + radius {
            return Some(to_bound - self.bound.1 - radius);
        }
        let d_sq = self.distance_sq(center);
        (d_sq >= radius * radius).then(|| d_sq.sqrt() - radius)
    }

    /// Squared distance from a scene point to the part at its current placement.
    #[inline]
    fn distance_sq(&self, center: &Vector3<f64>) -> f64 {
        let p = self.face_from_scene_rot * center + self.face_from_scene_t - self.center;
        let dz = (p.z.abs() - self.half.z).max(0.0);
        let dxy_sq = if self.edges.is_empty() {
            let dx = (p.x.abs() - self.half.x).max(0.0);
            let dy = (p.y.abs() - self.half.y).max(0.0);
            dx * dx + dy * dy
        } else {
            polygon_distance_sq(&self.edges, p.x + self.center.x, p.y + self.center.y)
        };
        dxy_sq + dz * dz
    }

    /// Whether a sphere overlaps the part at its current placement.
    #[inline]
    pub fn sphere_collides(&self, center: &Vector3<f64>, radius: f64) -> bool {
        let reach = self.bound.1 + radius;
        if (center - self.bound.0).norm_squared() >= reach * reach {
            return false;
        }
        self.distance_sq(center) < radius * radius
    }
}

/// Squared distance from (x, y) to a convex polygon given by its edge half-planes (0 inside).
///
/// Exact: outside, the nearest feature is an edge or a vertex; the largest violated half-plane
/// distance is exact in an edge's region, and at vertices both adjacent violations combine.
fn polygon_distance_sq(edges: &[([f64; 2], f64)], x: f64, y: f64) -> f64 {
    let n = edges.len();
    let mut best = f64::NEG_INFINITY;
    let mut arg = 0;
    for (k, (normal, d)) in edges.iter().enumerate() {
        let s = normal[0] * x + normal[1] * y - d;
        if s > best {
            best = s;
            arg = k;
        }
    }
    if best <= 0.0 {
        return 0.0;
    }
    // Check the neighbouring edges: if the point is also outside one, the nearest point is their
    // shared vertex (or the point projects onto the other edge); take the exact minimum over the
    // three candidate segments.
    let mut d_min = f64::INFINITY;
    for k in [(arg + n - 1) % n, arg, (arg + 1) % n] {
        d_min = d_min.min(segment_distance_sq(edges, k, x, y));
    }
    d_min
}

/// Squared distance from (x, y) to edge `k`'s segment, recovering its endpoints from the
/// neighbouring half-planes' intersections.
fn segment_distance_sq(edges: &[([f64; 2], f64)], k: usize, x: f64, y: f64) -> f64 {
    let n = edges.len();
    let a = intersect(edges[(k + n - 1) % n], edges[k]);
    let b = intersect(edges[k], edges[(k + 1) % n]);
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len_sq = (ex * ex + ey * ey).max(1e-24);
    let t = (((x - a[0]) * ex + (y - a[1]) * ey) / len_sq).clamp(0.0, 1.0);
    let (px, py) = (a[0] + t * ex - x, a[1] + t * ey - y);
    px * px + py * py
}

fn intersect(e1: ([f64; 2], f64), e2: ([f64; 2], f64)) -> [f64; 2] {
    let ([a1, b1], c1) = e1;
    let ([a2, b2], c2) = e2;
    let det = a1 * b2 - a2 * b1;
    if det.abs() < 1e-15 {
        return [f64::NAN, f64::NAN];
    }
    [(c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_distance_matches_closed_form_for_a_square() {
        // Unit square [0,1]² counter-clockwise.
        let outline = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let edges: Vec<([f64; 2], f64)> = (0..4)
            .map(|k| {
                let (a, b): ([f64; 2], [f64; 2]) = (outline[k], outline[(k + 1) % 4]);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let normal = [ey, -ex];
                (normal, normal[0] * a[0] + normal[1] * a[1])
            })
            .collect();
        assert_eq!(polygon_distance_sq(&edges, 0.5, 0.5), 0.0);
        assert!((polygon_distance_sq(&edges, 1.5, 0.5) - 0.25).abs() < 1e-12);
        assert!((polygon_distance_sq(&edges, 2.0, 2.0) - 2.0).abs() < 1e-12);
        assert!((polygon_distance_sq(&edges, -0.3, 0.5) - 0.09).abs() < 1e-12);
    }
}
