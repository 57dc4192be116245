//! Forward kinematics and the geometric Jacobian: `chain.algorithm(&mut data, q)`.

use nalgebra::{Matrix6xX, Rotation3, Unit, Vector3};

use crate::chain::{JointKind, SerialChain};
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
        let mut parent = Pose::identity();
        for (i, joint) in self.joints.iter().enumerate() {
            let mut pose = parent * joint.previous_from_joint;
            let value = q[i];
            match joint.kind {
                JointKind::Revolute if joint.axis_is_z => {
                    // Post-multiplying by Rz(q) only mixes the first two columns: 12 multiplies
                    // instead of a full 3×3 product (FK is the innermost loop of every IK solve).
                    let (s, c) = value.sin_cos();
                    let m = pose.rotation.matrix_mut_unchecked();
                    for r in 0..3 {
                        let x = m[(r, 0)];
                        let y = m[(r, 1)];
                        m[(r, 0)] = c * x + s * y;
                        m[(r, 1)] = c * y - s * x;
                    }
                }
                JointKind::Revolute => {
                    let axis = Unit::new_unchecked(joint.axis);
                    pose.rotation *= Rotation3::from_axis_angle(&axis, value);
                }
                JointKind::Prismatic => {
                    pose.translation.vector += pose.rotation * (joint.axis * value);
                }
            }
            data.joint_poses[i] = pose;
            parent = pose;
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
                JointKind::Revolute => (
                    axis.cross(&(tip_position - pose.translation.vector)),
                    axis,
                ),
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
