//! The task constraint: the continuous end-effector path an articulated part forces on the hand.

use mpao_robot::pose::{rotation_angle_between, Pose};
use nalgebra::{Rotation3, Translation3, Unit, Vector3};

/// A parametric SE(3) curve `pose(s)`, `s ∈ [0, end]`, that the end effector must follow.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskPath {
    /// Prismatic part: the grasp translates along `direction` by `s` metres, orientation fixed.
    Line {
        /// Grasp pose at `s = 0` (part closed).
        start: Pose,
        /// Unit direction of travel.
        direction: Unit<Vector3<f64>>,
        /// Travel at full range (m).
        length: f64,
    },
    /// Hinged part: the grasp turns by `s` radians about the axis, orientation turning with it.
    Arc {
        /// Grasp pose at `s = 0` (part closed).
        start: Pose,
        /// A point on the hinge axis.
        axis_point: Vector3<f64>,
        /// Unit axis direction; positive `s` turns right-handed about it.
        axis_direction: Unit<Vector3<f64>>,
        /// Opening angle at full range (rad, > 0).
        angle: f64,
    },
}

/// How far an end-effector pose is from a task path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathDeviation {
    /// Path parameter of the closest point (m or rad).
    pub parameter: f64,
    /// Distance from the closest path point (m).
    pub translation: f64,
    /// Rotation angle between the pose and the path orientation at that point (rad).
    pub rotation: f64,
}

impl TaskPath {
    /// The parameter at full range (`length` or `angle`).
    pub fn end(&self) -> f64 {
        match self {
            Self::Line { length, .. } => *length,
            Self::Arc { angle, .. } => *angle,
        }
    }

    /// The path pose at parameter `s` (not clamped).
    pub fn pose_at(&self, s: f64) -> Pose {
        match self {
            Self::Line {
                start, direction, ..
            } => Translation3::from(direction.into_inner() * s) * start,
            Self::Arc {
                start,
                axis_point,
                axis_direction,
                ..
            } => arc_motion(axis_point, axis_direction, s) * start,
        }
    }

    /// `n` poses at evenly spaced parameters from 0 to the full range (the paper's waypoints).
    pub fn waypoints(&self, n: usize) -> Vec<Pose> {
        let end = self.end();
        let denominator = (n.max(2) - 1) as f64;
        (0..n)
            .map(|i| self.pose_at(end * i as f64 / denominator))
            .collect()
    }

    /// The same path expressed in another frame: `new_from_old * path`.
    pub fn transformed(&self, new_from_old: &Pose) -> Self {
        match self {
            Self::Line {
                start,
                direction,
                length,
            } => Self::Line {
                start: new_from_old * start,
                direction: Unit::new_unchecked(new_from_old.rotation * direction.into_inner()),
                length: *length,
            },
            Self::Arc {
                start,
                axis_point,
                axis_direction,
                angle,
            } => Self::Arc {
                start: new_from_old * start,
                axis_point: new_from_old.transform_point(&(*axis_point).into()).coords,
                axis_direction: Unit::new_unchecked(
                    new_from_old.rotation * axis_direction.into_inner(),
                ),
                angle: *angle,
            },
        }
    }

    /// The same path with the grasp turned half a turn about its approach axis (the TCP's own
    /// z): every pose `pose_at(s)` becomes `pose_at(s) · Rz(π)`. A hand whose fingers are the same
    /// under that turn (the Panda's) can follow either.
    pub fn with_grasp_turned(&self) -> Self {
        let turn = Pose::from_parts(
            Translation3::identity(),
            Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        );
        let mut turned = self.clone();
        match &mut turned {
            Self::Line { start, .. } | Self::Arc { start, .. } => *start *= turn,
        }
        turned
    }

    /// Deviation of `pose` from the closest point of the path (parameter clamped to [0, end]).
    ///
    /// "Closest" is in SE(3) with 1 m weighted like 1 rad (the paper's tolerances are 0.01 m and
    /// 0.01 rad): for a line the orientation is constant, so it is the nearest point; for an arc
    /// the parameter trades the positional estimate (nearest point on the circle, moving at the
    /// radius r per radian) against the orientation's twist about the hinge axis, weighted
    /// r² : 1, which is the minimiser of the quadratic model of |Δp|² + |Δθ|². The deviations
    /// are then measured exactly at that parameter, so they never understate the true distance.
    #[inline]
    pub fn deviation(&self, pose: &Pose) -> PathDeviation {
        let p = pose.translation.vector;
        let parameter = match self {
            Self::Line {
                start,
                direction,
                length,
            } => (p - start.translation.vector)
                .dot(direction)
                .clamp(0.0, *length),
            Self::Arc {
                start,
                axis_point,
                axis_direction,
                angle,
            } => {
                let by_position =
                    closest_arc_parameter(&p, start, axis_point, axis_direction, *angle);
                let by_orientation = twist_about(
                    &(pose.rotation.matrix() * start.rotation.matrix().transpose()),
                    axis_direction,
                );
                let radial = start.translation.vector - axis_point;
                let r_sq = (radial - axis_direction.into_inner() * radial.dot(axis_direction))
                    .norm_squared();
                ((r_sq * by_position + by_orientation) / (r_sq + 1.0)).clamp(0.0, *angle)
            }
        };
        let on_path = self.pose_at(parameter);
        PathDeviation {
            parameter,
            translation: (p - on_path.translation.vector).norm(),
            rotation: rotation_angle_between(on_path.rotation.matrix(), pose.rotation.matrix()),
        }
    }
}

/// Angle of the rotation about `axis` nearest to `r` (the twist of its swing–twist split).
///
/// With `r`'s quaternion (w, v): twist = 2·atan2(v·axis, w); the skew part of `r` is 4 w v and
/// 1 + tr(r) is 4 w², which gives the expression below without forming the quaternion.
#[inline]
fn twist_about(r: &nalgebra::Matrix3<f64>, axis: &Unit<Vector3<f64>>) -> f64 {
    let skew = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    2.0 * skew.dot(axis).atan2(1.0 + r.trace())
}

/// Rotation by `angle` about the line through `point` along `axis`.
fn arc_motion(point: &Vector3<f64>, axis: &Unit<Vector3<f64>>, angle: f64) -> Pose {
    let rotation = Rotation3::from_axis_angle(axis, angle);
    let translation = point - rotation * point;
    Pose::from_parts(translation.into(), rotation)
}

/// The angle in [0, angle] whose arc point is closest to `p`.
fn closest_arc_parameter(
    p: &Vector3<f64>,
    start: &Pose,
    axis_point: &Vector3<f64>,
    axis: &Unit<Vector3<f64>>,
    angle: f64,
) -> f64 {
    let radial = |v: Vector3<f64>| v - axis.into_inner() * v.dot(axis);
    let v0 = radial(start.translation.vector - axis_point);
    let v = radial(p - axis_point);
    if v.norm_squared() < 1e-24 || v0.norm_squared() < 1e-24 {
        return 0.0;
    }
    // Signed angle from v0 to v about the axis, in (−π, π].
    let phi = axis.dot(&v0.cross(&v)).atan2(v0.dot(&v));
    if (0.0..=angle).contains(&phi) {
        return phi;
    }
    // Outside the range: the nearer endpoint by angular distance on the circle.
    let wrap = |x: f64| {
        let y = x.rem_euclid(std::f64::consts::TAU);
        y.min(std::f64::consts::TAU - y)
    };
    if wrap(phi) <= wrap(phi - angle) {
        0.0
    } else {
        angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn door() -> TaskPath {
        // Handle 0.5 m from a vertical hinge at the origin, grasp facing −y.
        let start = Pose::from_parts(
            Translation3::new(0.5, 0.0, 1.0),
            Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
        );
        TaskPath::Arc {
            start,
            axis_point: Vector3::zeros(),
            axis_direction: Vector3::z_axis(),
            angle: FRAC_PI_2,
        }
    }

    #[test]
    fn arc_end_pose_is_the_start_turned_about_the_hinge() {
        let end = door().pose_at(FRAC_PI_2);
        assert!((end.translation.vector - Vector3::new(0.0, 0.5, 1.0)).norm() < 1e-15);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
        assert!((end.rotation.matrix() - expected.matrix()).norm() < 1e-15);
    }

    #[test]
    fn arc_deviation_is_radial_and_axial_distance_in_closed_form() {
        let path = door();
        // A point at 45°, 2 cm outside the circle and 1 cm above, with the path's orientation.
        let on = path.pose_at(FRAC_PI_2 / 2.0);
        let mut pose = on;
        let radial = on.translation.vector.xy().normalize() * 0.02;
        pose.translation.vector += Vector3::new(radial.x, radial.y, 0.01);
        let d = path.deviation(&pose);
        assert!((d.parameter - FRAC_PI_2 / 2.0).abs() < 1e-12);
        assert!((d.translation - (0.02f64.powi(2) + 0.01f64.powi(2)).sqrt()).abs() < 1e-12);
        assert!(d.rotation < 1e-12);
        // Beyond the range: clamps to the end and measures from there.
        let past = path.pose_at(FRAC_PI_2 + 0.1);
        let d = path.deviation(&past);
        assert_eq!(d.parameter, FRAC_PI_2);
        assert!((d.translation - 2.0 * 0.5 * (0.05f64).sin()).abs() < 1e-12);
        assert!((d.rotation - 0.1).abs() < 1e-12);
    }

    #[test]
    fn arc_parameter_balances_position_and_twist() {
        let path = door();
        // Position at 0.4 rad, orientation at 0.5 rad: the parameter lands between, weighted
        // r² : 1 with r = 0.5 m, and the deviations are measured exactly there.
        let at_position = path.pose_at(0.4);
        let at_orientation = path.pose_at(0.5);
        let pose = Pose::from_parts(at_position.translation, at_orientation.rotation);
        let d = path.deviation(&pose);
        let expected = (0.25 * 0.4 + 0.5) / 1.25;
        assert!((d.parameter - expected).abs() < 1e-12, "{d:?}");
        assert!((d.rotation - (0.5 - expected)).abs() < 1e-12);
        assert!((d.translation - 2.0 * 0.5 * ((expected - 0.4) / 2.0).sin()).abs() < 1e-12);
        // The twist alone is recovered exactly.
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.0);
        assert!((twist_about(r.matrix(), &Vector3::z_axis()) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn line_deviation_and_waypoints() {
        let start = Pose::from_parts(Translation3::new(1.0, 0.0, 0.5), Rotation3::identity());
        let path = TaskPath::Line {
            start,
            direction: Vector3::x_axis(),
            length: 0.4,
        };
        let wps = path.waypoints(10);
        assert_eq!(wps.len(), 10);
        assert!((wps[9].translation.x - 1.4).abs() < 1e-15);
        let mut pose = path.pose_at(0.2);
        pose.translation.y += 0.03;
        pose.rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.02);
        let d = path.deviation(&pose);
        assert!((d.parameter - 0.2).abs() < 1e-15);
        assert!((d.translation - 0.03).abs() < 1e-15);
        assert!((d.rotation - 0.02).abs() < 1e-12);
    }

    #[test]
    fn transformed_path_deviates_the_same_in_either_frame() {
        let path = door();
        let new_from_old = Pose::from_parts(
            Translation3::new(0.3, -1.0, 0.2),
            Rotation3::from_euler_angles(0.1, -0.4, 2.0),
        );
        let moved = path.transformed(&new_from_old);
        let mut pose = path.pose_at(0.7);
        pose.translation.vector += Vector3::new(0.01, -0.02, 0.005);
        let a = path.deviation(&pose);
        let b = moved.deviation(&(new_from_old * pose));
        assert!((a.translation - b.translation).abs() < 1e-12);
        assert!((a.rotation - b.rotation).abs() < 1e-12);
        assert!((a.parameter - b.parameter).abs() < 1e-12);
    }
    #[test]
    fn a_turned_grasp_keeps_the_positions_and_turns_the_hand_half_a_turn() {
        let start = Pose::from_parts(
            Translation3::new(0.7, 0.1, 0.8),
            Rotation3::from_axis_angle(&Vector3::y_axis(), 1.2),
        );
        let path = TaskPath::Arc {
            start,
            axis_point: Vector3::new(0.9, -0.3, 0.0),
            axis_direction: Vector3::z_axis(),
            angle: 1.5,
        };
        let turned = path.with_grasp_turned();
        for s in [0.0, 0.4, 1.5] {
            let (a, b) = (path.pose_at(s), turned.pose_at(s));
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
            let relative = a.rotation.inverse() * b.rotation;
            let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
            assert!((relative.matrix() - expected.matrix()).norm() < 1e-12);
            // On the turned path itself the turned pose deviates by nothing; from the original
            // by about the half turn (the closest point may trade a little of it for position).
            assert!(turned.deviation(&b).rotation < 1e-9);
            assert!(
                path.deviation(&b).rotation > 2.5,
                "{}",
                path.deviation(&b).rotation
            );
        }
    }
}
