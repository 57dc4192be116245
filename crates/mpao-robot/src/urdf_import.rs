//! Reading a serial chain out of a URDF: the path from a base link to a tip link, with fixed
//! joints folded into the constant transforms between moving joints.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::chain::{ChainFrame, Joint, JointKind, OriginRotation, SerialChain};
use crate::pose::{pose_from_xyz_rpy, Pose};
use crate::RobotError;

impl SerialChain {
    /// Reads the chain from `base_link` (default: the URDF's root link) to `tip_link` from a file.
    pub fn from_urdf_file(
        path: &Path,
        base_link: Option<&str>,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::UrdfFile {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_urdf_str_at(&text, path, base_link, tip_link)
    }

    /// Reads the chain from URDF text (see [`SerialChain::from_urdf_file`]).
    pub fn from_urdf_str(
        text: &str,
        base_link: Option<&str>,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        Self::from_urdf_str_at(text, Path::new("<string>"), base_link, tip_link)
    }

    fn from_urdf_str_at(
        text: &str,
        path: &Path,
        base_link: Option<&str>,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::Urdf {
            path: PathBuf::from(path),
            reason: match text.rfind("</robot>") {
                None => format!(
                    "truncated or not a URDF: no closing </robot> tag in its {} lines",
                    text.lines().count()
                ),
                Some(_) => "not valid URDF XML".to_string(),
            },
            source: e,
        })?;
        chain_from_robot(&robot, base_link, tip_link)
    }
}

fn chain_from_robot(
    robot: &urdf_rs::Robot,
    base_link: Option<&str>,
    tip_link: &str,
) -> Result<SerialChain, RobotError> {
    let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let not_found = |name: &str| RobotError::LinkNotFound {
        name: name.to_string(),
        robot: robot.name.clone(),
        available: link_names.join(", "),
    };
    let parent_joint = parent_joints(robot)?;
    if !link_names.contains(&tip_link) {
        return Err(not_found(tip_link));
    }
    let base = match base_link {
        Some(b) if link_names.contains(&b) => b.to_string(),
        Some(b) => return Err(not_found(b)),
        None => root_of(tip_link, &parent_joint, robot.joints.len())?.to_string(),
    };
    let path = joint_path(&parent_joint, &base, tip_link, robot.joints.len())?;
    let (joints, frames) = fold_fixed_joints(&path, &base)?;
    if joints.is_empty() {
        return Err(RobotError::NoMovingJoint {
            base,
            tip: tip_link.to_string(),
        });
    }
    SerialChain::new(
        robot.name.clone(),
        base,
        tip_link.to_string(),
        joints,
        frames,
    )
}

/// Each link's parent joint, by the link's name (a link with two is an error).
fn parent_joints(robot: &urdf_rs::Robot) -> Result<HashMap<&str, &urdf_rs::Joint>, RobotError> {
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for joint in &robot.joints {
        if parent_joint
            .insert(joint.child.link.as_str(), joint)
            .is_some()
        {
            return Err(RobotError::MalformedTree {
                reason: format!("link `{}` is the child of two joints", joint.child.link),
            });
        }
    }
    Ok(parent_joint)
}

/// The joints from `base` down to `tip_link`, in order (a cycle is found once the path is
/// longer than the robot's `joint_count` joints).
fn joint_path<'a>(
    parent_joint: &HashMap<&str, &'a urdf_rs::Joint>,
    base: &str,
    tip_link: &'a str,
    joint_count: usize,
) -> Result<Vec<&'a urdf_rs::Joint>, RobotError> {
    // Walk from the tip up to the base, then reverse.
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = tip_link;
    while link != base {
        let joint = parent_joint.get(link).ok_or_else(|| RobotError::NoChain {
            base: base.to_string(),
            tip: tip_link.to_string(),
        })?;
        path.push(joint);
        link = joint.parent.link.as_str();
        if path.len() > joint_count {
            return Err(RobotError::MalformedTree {
                reason: format!("cycle above link `{tip_link}`"),
            });
        }
    }
    path.reverse();
    Ok(path)
}

/// The moving joints along `path` and the frame of every link from `base` on, with the fixed
/// joints folded into the constant transforms between moving joints.
fn fold_fixed_joints(
    path: &[&urdf_rs::Joint],
    base: &str,
) -> Result<(Vec<Joint>, Vec<ChainFrame>), RobotError> {
    let mut joints = Vec::new();
    let mut frames = vec![ChainFrame {
        name: base.to_string(),
        after_joint: None,
        joint_from_frame: Pose::identity(),
    }];
    // Transform accumulated since the last moving joint (fixed joints folded in).
    let mut since_last = Pose::identity();
    for &urdf_joint in path {
        let origin = origin_pose(urdf_joint)?;
        match joint_kind(urdf_joint)? {
            None => since_last *= origin,
            Some(kind) => {
                if urdf_joint.mimic.is_some() {
                    return Err(RobotError::UnsupportedJoint {
                        joint: urdf_joint.name.clone(),
                        kind: "mimic".into(),
                    });
                }
                joints.push(moving_joint(urdf_joint, kind, since_last * origin)?);
                since_last = Pose::identity();
            }
        }
        frames.push(ChainFrame {
            name: urdf_joint.child.link.clone(),
            after_joint: joints.len().checked_sub(1),
            joint_from_frame: since_last,
        });
    }
    Ok((joints, frames))
}

/// How `urdf_joint` moves: `None` for a fixed joint; joint types other than revolute,
/// continuous and prismatic are errors.
fn joint_kind(urdf_joint: &urdf_rs::Joint) -> Result<Option<JointKind>, RobotError> {
    Ok(match urdf_joint.joint_type {
        urdf_rs::JointType::Fixed => None,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Some(JointKind::Revolute),
        urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
        ref other => {
            return Err(RobotError::UnsupportedJoint {
                joint: urdf_joint.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    })
}

fn root_of<'a>(
    link: &'a str,
    parent_joint: &HashMap<&str, &'a urdf_rs::Joint>,
    max_depth: usize,
) -> Result<&'a str, RobotError> {
    let mut current = link;
    for _ in 0..=max_depth {
        match parent_joint.get(current) {
            Some(j) => current = j.parent.link.as_str(),
            None => return Ok(current),
        }
    }
    Err(RobotError::MalformedTree {
        reason: format!("cycle above link `{link}`"),
    })
}

/// Largest joint origin coordinate accepted (m or rad): a robot is metres across, and larger
/// values overflow FK.
const MAX_ORIGIN: f64 = 1000.0;

fn origin_pose(joint: &urdf_rs::Joint) -> Result<Pose, RobotError> {
    let xyz = joint.origin.xyz.0;
    let rpy = joint.origin.rpy.0;
    for (field, values) in [("origin.xyz", xyz), ("origin.rpy", rpy)] {
        if values.iter().any(|v| !v.is_finite()) {
            return Err(invalid(joint, field, "not a finite number"));
        }
        if values.iter().any(|v| v.abs() > MAX_ORIGIN) {
            return Err(invalid(
                joint,
                field,
                &format!("{values:?} is beyond ±{MAX_ORIGIN} (metres and radians)"),
            ));
        }
    }
    Ok(pose_from_xyz_rpy(xyz, rpy))
}

fn moving_joint(
    joint: &urdf_rs::Joint,
    kind: JointKind,
    previous_from_joint: Pose,
) -> Result<Joint, RobotError> {
    let axis = Vector3::from(joint.axis.xyz.0);
    let norm = axis.norm();
    if !norm.is_finite() || norm < 1e-9 {
        return Err(invalid(
            joint,
            "axis.xyz",
            "must be a finite non-zero vector",
        ));
    }
    let axis = axis / norm;
    let (lower, upper) = if joint.joint_type == urdf_rs::JointType::Continuous {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (joint.limit.lower, joint.limit.upper)
    };
    if lower.is_nan() || upper.is_nan() {
        return Err(invalid(joint, "limit", "lower/upper is NaN"));
    }
    if joint.joint_type != urdf_rs::JointType::Continuous
        && !(lower.is_finite() && upper.is_finite())
    {
        return Err(invalid(
            joint,
            "limit",
            &format!(
                "lower {lower} / upper {upper} must be finite (an unlimited revolute joint is type \"continuous\")"
            ),
        ));
    }
    if lower > upper {
        return Err(invalid(
            joint,
            "limit",
            &format!("lower {lower} is above upper {upper}"),
        ));
    }
    let (origin_rotation, previous_from_joint) = OriginRotation::classify(previous_from_joint);
    Ok(Joint {
        name: joint.name.clone(),
        kind,
        previous_from_joint,
        origin_rotation,
        axis,
        lower,
        upper,
        max_velocity: if joint.limit.velocity.is_finite() {
            joint.limit.velocity
        } else {
            0.0
        },
        axis_is_z: axis == Vector3::z(),
    })
}

fn invalid(joint: &urdf_rs::Joint, field: &str, reason: &str) -> RobotError {
    RobotError::InvalidJoint {
        joint: joint.name.clone(),
        field: field.to_string(),
        reason: reason.to_string(),
    }
}
