//! Rigid transforms and the SO(3)/SE(3) helpers shared by kinematics and IK.
//!
//! Poses are `nalgebra::IsometryMatrix3<f64>` (rotation stored as a 3×3 matrix): composing matrices
//! is cheaper than composing quaternions and then rotating vectors, which is what FK does most.
//! Names follow `target_from_source`: `world_from_tcp = world_from_base * base_from_tcp`.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

/// A rigid transform with its rotation stored as a matrix.
pub type Pose = IsometryMatrix3<f64>;

/// Builds a pose from URDF `xyz` and `rpy` (fixed-axis roll, pitch, yaw: R = Rz(y)·Ry(p)·Rx(r)).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    let rotation = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    IsometryMatrix3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation)
}

/// Builds a pose from a translation and a row-major 3×3 rotation matrix (no orthonormality check).
pub fn pose_from_parts(translation: [f64; 3], rotation_rows: [[f64; 3]; 3]) -> Pose {
    let m = Matrix3::from_fn(|r, c| rotation_rows[r][c]);
    IsometryMatrix3::from_parts(
        Translation3::new(translation[0], translation[1], translation[2]),
        Rotation3::from_matrix_unchecked(m),
    )
}

/// Returns the rotation of a pose as row-major rows, the layout of mpao's JSON.
pub fn rotation_rows(pose: &Pose) -> [[f64; 3]; 3] {
    let m = pose.rotation.matrix();
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Logarithm map of SO(3): the rotation vector (axis · angle, angle in [0, π]) of `r`.
///
/// Accurate near 0 (Taylor series) and near π (axis taken from the symmetric part).
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let trace = r[(0, 0)] + r[(1, 1)] + r[(2, 2)];
    let cos = ((trace - 1.0) * 0.5).clamp(-1.0, 1.0);
    let skew = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    if cos > 0.999_999 {
        // θ/(2 sin θ) ≈ 1/2 + θ²/12, with θ² ≈ 2(1 - cos θ).
        let theta_sq = 2.0 * (1.0 - cos);
        return skew * (0.5 + theta_sq / 12.0);
    }
    let theta = cos.acos();
    if cos > -0.99 {
        return skew * (theta / (2.0 * theta.sin()));
    }
    // Near π the skew part vanishes; the symmetric part gives a aᵀ = (S − cos θ I) / (1 − cos θ).
    let outer = ((r + r.transpose()) * 0.5 - Matrix3::identity() * cos) / (1.0 - cos);
    let k = if outer[(0, 0)] >= outer[(1, 1)] && outer[(0, 0)] >= outer[(2, 2)] {
        0
    } else if outer[(1, 1)] >= outer[(2, 2)] {
        1
    } else {
        2
    };
    let mut axis = outer.column(k).into_owned() / outer[(k, k)].max(1e-300).sqrt();
    axis /= axis.norm();
    // Pick the sign that agrees with the skew part (it is small but meaningful off exactly π).
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    axis * theta
}

/// Angle in radians between two rotations: ‖log(Raᵀ Rb)‖.
pub fn rotation_angle_between(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let rel = a.transpose() * b;
    let cos = ((rel.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    if cos > 0.999_999 {
        // acos loses precision near 1; use the skew part instead.
        log_so3(&rel).norm()
    } else {
        cos.acos()
    }
}

/// The pose a fraction `alpha` of the way from `a` to `b` along the screw motion that takes `a` to
/// `b` (in the frame both are expressed in): `(b a⁻¹)^alpha · a`.
///
/// A screw motion is a rotation about a fixed line combined with a slide along it, so poses on a
/// hinge's arc or on a slide's line interpolate onto that arc or line exactly (Chasles' theorem).
/// `alpha = 0` gives `a`, `alpha = 1` gives `b`; the rotation taken is the shorter one (≤ π).
pub fn screw_interpolate(a: &Pose, b: &Pose, alpha: f64) -> Pose {
    ScrewMotion::between(a, b).at(alpha)
}

/// The screw motion from one pose to another, set up once for several [`ScrewMotion::at`] calls.
#[derive(Clone, Copy, Debug)]
pub enum ScrewMotion {
    /// No rotation: a slide by `translation` from `start`.
    Translation {
        /// The pose the motion starts from.
        start: Pose,
        /// The whole motion's translation.
        translation: Vector3<f64>,
    },
    /// A rotation by |`rotation_vector`| about the line along `axis` through `point`, with a
    /// slide of `slide` along it.
    Screw {
        /// The pose the motion starts from.
        start: Pose,
        /// Rotation axis times angle.
        rotation_vector: Vector3<f64>,
        /// Unit screw axis.
        axis: Vector3<f64>,
        /// The screw axis' point nearest the origin.
        point: Vector3<f64>,
        /// Slide along the axis over the whole motion (m).
        slide: f64,
    },
}

impl ScrewMotion {
    /// The screw motion that takes `a` to `b` (see [`screw_interpolate`]).
    pub fn between(a: &Pose, b: &Pose) -> Self {
        let motion = b * a.inverse();
        let rotation_vector = log_so3(motion.rotation.matrix());
        let angle = rotation_vector.norm();
        let t = motion.translation.vector;
        if angle < 1e-12 {
            return Self::Translation {
                start: *a,
                translation: t,
            };
        }
        let axis = rotation_vector / angle;
        let slide = t.dot(&axis);
        let across = t - axis * slide;
        // The point of the screw axis nearest the origin: p − R p = across, solved in closed form.
        let point = (across + axis.cross(&across) / (angle * 0.5).tan()) * 0.5;
        Self::Screw {
            start: *a,
            rotation_vector,
            axis,
            point,
            slide,
        }
    }

    /// The pose a fraction `alpha` of the way along the motion.
    pub fn at(&self, alpha: f64) -> Pose {
        match self {
            Self::Translation { start, translation } => {
                Translation3::from(translation * alpha) * start
            }
            Self::Screw {
                start,
                rotation_vector,
                axis,
                point,
                slide,
            } => {
                let partial = Rotation3::new(rotation_vector * alpha);
                let translation = point - partial * point + axis * (slide * alpha);
                Pose::from_parts(translation.into(), partial) * start
            }
        }
    }
}

/// Checks that every entry of a pose is finite.
pub fn is_finite(pose: &Pose) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.matrix().iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    #[test]
    fn log_so3_round_trips_axis_angle_across_the_range() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for &angle in &[
            0.0,
            1e-9,
            1e-4,
            0.3,
            1.5,
            2.9,
            3.1,
            std::f64::consts::PI - 1e-6,
        ] {
            let r = Rotation3::from_axis_angle(&axis, angle);
            let v = log_so3(r.matrix());
            assert!(
                (v - axis.into_inner() * angle).norm() < 1e-9,
                "angle {angle}: {v:?}"
            );
            assert!(
                (rotation_angle_between(&Matrix3::identity(), r.matrix()) - angle).abs() < 1e-9
            );
        }
    }

    #[test]
    fn screw_interpolation_follows_a_hinge_arc_and_a_slide_exactly() {
        let start = pose_from_xyz_rpy([0.4, 0.2, 0.9], [0.3, -0.2, 1.1]);
        let axis = Unit::new_normalize(Vector3::new(0.1, -0.2, 1.0));
        let pivot = Vector3::new(-0.3, 0.5, 0.0);
        // Rotation by s about the line through `pivot` along `axis`, plus a slide of h·s along it.
        let on_screw = |s: f64, h: f64| {
            let r = Rotation3::from_axis_angle(&axis, s);
            let t = pivot - r * pivot + axis.into_inner() * (h * s);
            Pose::from_parts(t.into(), r) * start
        };
        // (from, to, pitch, tolerance): near a zero turn the axis is ill-conditioned and near a
        // half turn the logarithm is, so those two cases get looser (still sub-µm) tolerances.
        for &(s0, s1, pitch, tolerance) in &[
            (0.0, 0.17, 0.0, 1e-12),
            (0.5, 1.6, 0.0, 1e-12),
            (0.2, -2.5, 0.3, 1e-12),
            (1.0, 1.0, 0.0, 1e-12),
            (0.3, 0.3 + 1e-7, 0.2, 1e-8),
            (0.0, 3.1, 0.1, 1e-9),
        ] {
            let (a, b) = (on_screw(s0, pitch), on_screw(s1, pitch));
            for &alpha in &[0.0, 1.0 / 3.0, 0.5, 1.0] {
                let got = screw_interpolate(&a, &b, alpha);
                let want = on_screw(s0 + alpha * (s1 - s0), pitch);
                let (dt, dr) = (
                    (got.translation.vector - want.translation.vector).norm(),
                    (got.rotation.matrix() - want.rotation.matrix()).norm(),
                );
                assert!(
                    dt < tolerance && dr < tolerance,
                    "s {s0}→{s1}, pitch {pitch}, alpha {alpha}: {dt:e} m, {dr:e}"
                );
            }
        }
        // A slide: positions on the segment, orientation fixed.
        let b = Translation3::new(0.1, -0.3, 0.05) * start;
        let mid = screw_interpolate(&start, &b, 0.25);
        let want = start.translation.vector + Vector3::new(0.025, -0.075, 0.0125);
        assert!((mid.translation.vector - want).norm() < 1e-15);
        assert!((mid.rotation.matrix() - start.rotation.matrix()).norm() < 1e-15);
    }

    #[test]
    fn rpy_matches_urdf_convention() {
        // URDF: rotation = Rz(yaw) * Ry(pitch) * Rx(roll).
        let p = pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.1, 0.2, 0.3]);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        assert!((p.rotation.matrix() - expected.matrix()).norm() < 1e-15);
        assert_eq!(p.translation.vector, Vector3::new(1.0, 2.0, 3.0));
    }
}
