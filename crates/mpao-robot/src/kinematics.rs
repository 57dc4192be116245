//! Forward kinematics and the geometric Jacobian: `chain.algorithm(&mut data, q)`.

use nalgebra::{Matrix6xX, Rotation3, Unit, Vector3};

use crate::chain::{Joint, JointKind, OriginRotation, SerialChain};
use crate::fast_trig;
use crate::pose::Pose;
use crate::RobotError;

/// Reusable per-thread workspace for kinematics queries on one [`SerialChain`].
#[derive(Clone, Debug)]
pub struct KinematicsData {
    /// Pose of every moving joint's frame (after its motion) in the base frame.
    joint_poses: Vec<Pose>,
    /// Pose of the tip in the base frame.
    tip: Pose,
    /// 6×n geometric Jacobian of the tip: rows vx vy vz ωx ωy ωz in base-frame axes, at the tip origin.
    jacobian: Matrix6xX<f64>,
}

impl KinematicsData {
    /// Allocates the workspace for `chain` (the only allocation kinematics ever makes).
    pub fn new(chain: &SerialChain) -> Self {
        Self {
            joint_poses: vec![Pose::identity(); chain.dof()],
            tip: Pose::identity(),
            jacobian: Matrix6xX::zeros(chain.dof()),
        }
    }

    /// Base-from-tip pose computed by the last FK call.
    pub fn tip(&self) -> &Pose {
        &self.tip
    }

    /// Base-from-joint pose of moving joint `i` computed by the last FK call.
    pub fn joint_pose(&self, i: usize) -> &Pose {
        &self.joint_poses[i]
    }

    /// The Jacobian computed by the last [`SerialChain::fk_and_jacobian`] call.
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian
    }
}

impl SerialChain {
    /// Checks that `q` has one finite value per joint (for configurations that come from users).
    pub fn validate_config(&self, q: &[f64]) -> Result<(), RobotError> {
        if q.len() != self.dof() {
            return Err(RobotError::InvalidJoint {
                joint: "*".into(),
                field: "q".into(),
                reason: format!("expected {} joint values, got {}", self.dof(), q.len()),
            });
        }
        if let Some((i, v)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(RobotError::InvalidJoint {
                joint: self.joints[i].name.clone(),
                field: format!("q[{i}]"),
                reason: format!("{v} is not a finite number"),
            });
        }
        Ok(())
    }

    /// Forward kinematics: fills every joint pose and the tip pose of `data` for configuration `q`.
    ///
    /// `q` must have [`SerialChain::dof`] values (check user input with
    /// [`SerialChain::validate_config`]); extra values are ignored.
    #[inline]
    pub fn forward_kinematics(&self, data: &mut KinematicsData, q: &[f64]) {
        debug_assert!(q.len() >= self.dof());
        // The running base-from-joint rotation (as columns) and translation live in registers;
        // nalgebra's generic products and dynamically indexed columns cost ~2× here (benched).
        let mut cols = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut t = [0.0f64; 3];
        for (i, joint) in self.joints.iter().enumerate() {
            let ot = joint.previous_from_joint.translation.vector;
            for r in 0..3 {
                t[r] += cols[0][r] * ot[0] + cols[1][r] * ot[1] + cols[2][r] * ot[2];
            }
            let value = q[i];
            match (joint.origin_rotation, joint.kind, joint.axis_is_z) {
                (OriginRotation::SignedPermutation { rows, signs }, JointKind::Revolute, true) => {
                    let (s, c) = fast_trig::sin_cos(value);
                    cols = match rows {
                        [0, 1, 2] => permute_then_rz::<0, 1, 2>(&cols, signs, s, c),
                        [0, 2, 1] => permute_then_rz::<0, 2, 1>(&cols, signs, s, c),
                        [1, 0, 2] => permute_then_rz::<1, 0, 2>(&cols, signs, s, c),
                        [1, 2, 0] => permute_then_rz::<1, 2, 0>(&cols, signs, s, c),
                        [2, 0, 1] => permute_then_rz::<2, 0, 1>(&cols, signs, s, c),
                        _ => permute_then_rz::<2, 1, 0>(&cols, signs, s, c),
                    };
                }
                _ => {
                    let mut pose = pose_from_columns(&cols, &t);
                    pose.rotation *= joint.previous_from_joint.rotation;
                    apply_joint_motion(&mut pose, joint, value);
                    t = pose.translation.vector.into();
                    let m = pose.rotation.matrix();
                    for (c, col) in cols.iter_mut().enumerate() {
                        *col = [m[(0, c)], m[(1, c)], m[(2, c)]];
                    }
                }
            }
            data.joint_poses[i] = pose_from_columns(&cols, &t);
        }
        data.tip = match self.tip_after_joint {
            Some(i) => data.joint_poses[i] * self.last_joint_from_tip,
            None => self.last_joint_from_tip,
        };
    }

    /// Forward kinematics followed by the tip's geometric Jacobian (see [`KinematicsData::jacobian`]).
    #[inline]
    pub fn fk_and_jacobian(&self, data: &mut KinematicsData, q: &[f64]) {
        self.forward_kinematics(data, q);
        self.jacobian_after_fk(data);
    }

    /// The geometric Jacobian at the configuration of the last [`SerialChain::forward_kinematics`]
    /// on `data`, from its joint frames (FK + this = [`SerialChain::fk_and_jacobian`]); lets IK
    /// skip the Jacobian of a step it rejects or that already converged.
    #[inline]
    pub fn jacobian_after_fk(&self, data: &mut KinematicsData) {
        let tip_position = data.tip.translation.vector;
        let active = self.tip_after_joint.map_or(0, |i| i + 1);
        for (i, joint) in self.joints.iter().enumerate() {
            let mut column = data.jacobian.column_mut(i);
            if i >= active {
                column.fill(0.0);
                continue;
            }
            let pose = &data.joint_poses[i];
            let axis: Vector3<f64> = if joint.axis_is_z {
                pose.rotation.matrix().column(2).into_owned()
            } else {
                pose.rotation * joint.axis
            };
            let (linear, angular) = match joint.kind {
                JointKind::Revolute => {
                    (axis.cross(&(tip_position - pose.translation.vector)), axis)
                }
                JointKind::Prismatic => (axis, Vector3::zeros()),
            };
            column.fixed_rows_mut::<3>(0).copy_from(&linear);
            column.fixed_rows_mut::<3>(3).copy_from(&angular);
        }
    }

    /// Base-from-link pose of chain frame `frame` (an index into [`SerialChain::frames`]) after FK.
    pub fn frame_pose(&self, data: &KinematicsData, frame: usize) -> Pose {
        let f = &self.frames[frame];
        match f.after_joint {
            Some(i) => data.joint_poses[i] * f.joint_from_frame,
            None => f.joint_from_frame,
        }
    }
}

/// `R·P·Rz(q)` for a signed permutation `P` (column `j` of `P` is `signs[j]·e_{A,B,Z}`):
/// `P` only picks and negates columns, `Rz` mixes the first two (12 multiplies in all).
#[inline(always)]
fn permute_then_rz<const A: usize, const B: usize, const Z: usize>(
    cols: &[[f64; 3]; 3],
    signs: [f64; 3],
    s: f64,
    c: f64,
) -> [[f64; 3]; 3] {
    let (a, b, z) = (cols[A], cols[B], cols[Z]);
    let (ca, sa) = (c * signs[0], s * signs[0]);
    let (cb, sb) = (c * signs[1], s * signs[1]);
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        out[0][r] = ca * a[r] + sb * b[r];
        out[1][r] = cb * b[r] - sa * a[r];
        out[2][r] = signs[2] * z[r];
    }
    out
}

/// A pose from rotation columns and a translation.
#[inline(always)]
fn pose_from_columns(cols: &[[f64; 3]; 3], t: &[f64; 3]) -> Pose {
    Pose::from_parts(
        (*t).into(),
        Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[
            cols[0].into(),
            cols[1].into(),
            cols[2].into(),
        ])),
    )
}

/// Applies a joint's own motion (rotation about or translation along its axis) to `pose`.
#[inline]
fn apply_joint_motion(pose: &mut Pose, joint: &Joint, value: f64) {
    match joint.kind {
        JointKind::Revolute => {
            let axis = Unit::new_unchecked(joint.axis);
            pose.rotation *= Rotation3::from_axis_angle(&axis, value);
        }
        JointKind::Prismatic => {
            pose.translation.vector += pose.rotation * (joint.axis * value);
        }
    }
}
