//! The immutable serial-chain model: moving joints with constant transforms between them.

use nalgebra::Vector3;

use crate::pose::Pose;
use crate::RobotError;

/// How a joint moves its child link.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis (URDF `revolute` or `continuous`), in radians.
    Revolute,
    /// Translation along the joint axis, in metres.
    Prismatic,
}

/// One moving joint of a serial chain.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the previous moving joint's frame (or the base), with every
    /// fixed joint in between folded in.
    pub previous_from_joint: Pose,
    /// Unit axis of motion in the joint frame.
    pub axis: Vector3<f64>,
    /// Lower position limit (−∞ for continuous joints).
    pub lower: f64,
    /// Upper position limit (+∞ for continuous joints).
    pub upper: f64,
    /// Velocity limit from the URDF (rad/s or m/s; 0 when the URDF gives none).
    pub max_velocity: f64,
    /// Whether the axis is exactly +z, which FK exploits (all Panda joints are).
    pub(crate) axis_is_z: bool,
    /// Structure of `previous_from_joint`'s rotation, which FK exploits.
    pub(crate) origin_rotation: OriginRotation,
}

impl Joint {
    /// The finite range random configurations are drawn from: the limits, or one turn
    /// (−π…π) for a continuous joint.
    pub fn sampling_range(&self) -> std::ops::RangeInclusive<f64> {
        let lo = if self.lower.is_finite() {
            self.lower
        } else {
            -std::f64::consts::PI
        };
        let hi = if self.upper.is_finite() {
            self.upper
        } else {
            std::f64::consts::PI
        };
        lo..=hi.max(lo)
    }
}

/// Structure of a joint origin's rotation matrix.
///
/// URDF origins are mostly multiples of π/2 (all of the Panda's are): then composing with the
/// parent only permutes and negates columns, with no multiplications at all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum OriginRotation {
    /// Column `j` of the rotation is `signs[j]` times unit vector `e_{rows[j]}`.
    SignedPermutation { rows: [usize; 3], signs: [f64; 3] },
    /// Anything else.
    General,
}

impl OriginRotation {
    /// Classifies `pose`'s rotation, snapping entries within 1e-15 of 0 or ±1 (the rounding of
    /// cos(π/2) in a URDF's `1.5707963267948966`), and returns the snapped pose.
    pub(crate) fn classify(pose: Pose) -> (Self, Pose) {
        let m = pose.rotation.matrix();
        let mut rows = [0usize; 3];
        let mut signs = [0.0f64; 3];
        for c in 0..3 {
            let mut found = None;
            for r in 0..3 {
                let v = m[(r, c)];
                if (v.abs() - 1.0).abs() <= 1e-15 {
                    if found.is_some() {
                        return (Self::General, pose);
                    }
                    found = Some((r, v.signum()));
                } else if v.abs() > 1e-15 {
                    return (Self::General, pose);
                }
            }
            match found {
                Some((r, sign)) => {
                    rows[c] = r;
                    signs[c] = sign;
                }
                None => return (Self::General, pose),
            }
        }
        let snapped = nalgebra::Matrix3::from_fn(|r, c| if rows[c] == r { signs[c] } else { 0.0 });
        let pose = Pose::from_parts(
            pose.translation,
            nalgebra::Rotation3::from_matrix_unchecked(snapped),
        );
        (Self::SignedPermutation { rows, signs }, pose)
    }
}

/// A named frame on the chain: a link, placed rigidly after some moving joint.
#[derive(Clone, Debug)]
pub struct ChainFrame {
    /// Link name.
    pub name: String,
    /// Index of the last moving joint before this link; `None` if it sits before the first joint.
    pub after_joint: Option<usize>,
    /// Constant pose of the link in that joint's frame (or in the base frame).
    pub joint_from_frame: Pose,
}

/// A serial kinematic chain from a base link to a tip link: the immutable half of the model.
#[derive(Clone, Debug)]
pub struct SerialChain {
    /// Robot name from the URDF.
    pub robot_name: String,
    /// Base link: the frame every pose is expressed in.
    pub base_link: String,
    /// Tip link: the frame FK and the Jacobian are computed for.
    pub tip_link: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) frames: Vec<ChainFrame>,
    /// Pose of the tip in the last moving joint's frame.
    pub(crate) last_joint_from_tip: Pose,
    /// Pose of the tip in the base when the chain has no moving joint before it.
    pub(crate) tip_after_joint: Option<usize>,
}

impl SerialChain {
    /// Builds a chain from joints and frames; `frames` must contain `tip_link`.
    pub(crate) fn new(
        robot_name: String,
        base_link: String,
        tip_link: String,
        joints: Vec<Joint>,
        frames: Vec<ChainFrame>,
    ) -> Result<Self, RobotError> {
        let tip = frames
            .iter()
            .find(|f| f.name == tip_link)
            .cloned()
            .ok_or_else(|| RobotError::NoChain {
                base: base_link.clone(),
                tip: tip_link.clone(),
            })?;
        Ok(Self {
            robot_name,
            base_link,
            tip_link,
            joints,
            frames,
            last_joint_from_tip: tip.joint_from_frame,
            tip_after_joint: tip.after_joint,
        })
    }

    /// Pose of the tip in the last moving joint's frame.
    pub fn last_joint_from_tip(&self) -> &Pose {
        &self.last_joint_from_tip
    }

    /// Number of moving joints (the length of a configuration).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The moving joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Every link on the chain, base to tip, with where it sits.
    pub fn frames(&self) -> &[ChainFrame] {
        &self.frames
    }

    /// Index of the link called `name` in [`SerialChain::frames`].
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Lower joint limits, base to tip.
    pub fn lower_limits(&self) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().map(|j| j.lower)
    }

    /// Upper joint limits, base to tip.
    pub fn upper_limits(&self) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().map(|j| j.upper)
    }

    /// Whether every joint value is finite and within its limits (inclusive).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.joints.len()
            && q.iter()
                .zip(&self.joints)
                .all(|(v, j)| v.is_finite() && *v >= j.lower && *v <= j.upper)
    }

    /// Clamps every joint value into its limits.
    pub fn clamp_to_limits(&self, q: &mut [f64]) {
        for (v, j) in q.iter_mut().zip(&self.joints) {
            *v = v.clamp(j.lower, j.upper);
        }
    }

    /// Returns the same chain ending at another link of it (e.g. `panda_link8` instead of the TCP).
    pub fn with_tip(&self, tip_link: &str) -> Result<Self, RobotError> {
        let names = self.frames.iter().map(|f| f.name.as_str());
        if self.frame_index(tip_link).is_none() {
            return Err(RobotError::LinkNotFound {
                name: tip_link.to_string(),
                robot: self.robot_name.clone(),
                available: names.collect::<Vec<_>>().join(", "),
            });
        }
        Self::new(
            self.robot_name.clone(),
            self.base_link.clone(),
            tip_link.to_string(),
            self.joints.clone(),
            self.frames.clone(),
        )
    }
}
