//! The one JSON form of poses and task paths that files and requests carry (`mpao seqik`'s
//! problems, `mpao baseline crosscheck`'s problem files): a pose as a translation and a
//! row-major rotation matrix, a path as a line or an arc tagged by `"kind"`, each checked into
//! the library's types with errors that name the field.
//!
//! ```json
//! {"kind": "line", "start": {"translation": [x, y, z], "rotation": [[…], […], […]]},
//!  "direction": [x, y, z], "length": 0.3}
//! {"kind": "arc", "start": {…}, "axis_point": [x, y, z], "axis_direction": [x, y, z], "angle": 1.57}
//! ```

use mpao_robot::pose::{pose_from_parts, rotation_rows, Pose};
use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::TaskPath;

/// Farthest a translation may lie from the frame's origin (m): farther, it is not in metres.
pub const MAX_TRANSLATION_M: f64 = 100.0;

/// A field of a pose or path that cannot be used: its dotted path and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SpecError {
    /// Dotted path of the field, e.g. `problems[2].path.direction`.
    pub field: String,
    /// What is wrong, and what would be accepted.
    pub message: String,
}

impl SpecError {
    /// An error of `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A pose as written: translation (m) and row-major rotation matrix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    pub translation: [f64; 3],
    /// Rotation matrix, row-major.
    pub rotation: [[f64; 3]; 3],
}

impl PoseSpec {
    /// The written form of `pose`.
    pub fn from_pose(pose: &Pose) -> Self {
        let t = pose.translation.vector;
        Self {
            translation: [t.x, t.y, t.z],
            rotation: rotation_rows(pose),
        }
    }

    /// The pose, once its numbers are finite, its translation within [`MAX_TRANSLATION_M`] and
    /// its rotation orthonormal to 1e-6 with determinant +1 (`field` names it in errors).
    pub fn to_pose(&self, field: &str) -> Result<Pose, SpecError> {
        let t = self.translation;
        if !t.iter().all(|v| v.is_finite()) {
            return Err(SpecError::new(
                format!("{field}.translation"),
                format!("{t:?} has a NaN or infinite entry"),
            ));
        }
        if t.iter().any(|v| v.abs() > MAX_TRANSLATION_M) {
            return Err(SpecError::new(
                format!("{field}.translation"),
                format!("{t:?} is over 100 m from the base: translations are in metres"),
            ));
        }
        let m = nalgebra::Matrix3::from_fn(|r, c| self.rotation[r][c]);
        let orthogonality = (m.transpose() * m - nalgebra::Matrix3::identity()).norm();
        if !orthogonality.is_finite() || orthogonality > 1e-6 || m.determinant() < 0.0 {
            return Err(SpecError::new(
                format!("{field}.rotation"),
                format!(
                    "not a rotation matrix (‖RᵀR − I‖ = {orthogonality:.2e}, det = {:.3})",
                    m.determinant()
                ),
            ));
        }
        Ok(pose_from_parts(t, self.rotation))
    }
}

/// A task path as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// A slide: `pose(s) = translate(direction · s) · start`, `s ∈ [0, length]`.
    Line {
        /// Grasp pose at `s = 0`.
        start: PoseSpec,
        /// Unit direction of travel.
        direction: [f64; 3],
        /// Travel at full range (m).
        length: f64,
    },
    /// A hinge: `pose(s) = rotate(axis, s) about axis_point · start`, `s ∈ [0, angle]`.
    Arc {
        /// Grasp pose at `s = 0`; its distance from the axis is the radius.
        start: PoseSpec,
        /// A point on the hinge axis.
        axis_point: [f64; 3],
        /// Unit axis direction; positive `s` turns right-handed about it.
        axis_direction: [f64; 3],
        /// Opening angle at full range (rad).
        angle: f64,
    },
}

/// `v` as a unit vector, refused unless its norm is 1 to 1e-6: a file other programs read too
/// must mean the same path to all of them, so nothing is normalised silently.
fn direction(v: &[f64; 3], field: &str) -> Result<Unit<Vector3<f64>>, SpecError> {
    let v = Vector3::from(*v);
    if !v.iter().all(|x| x.is_finite()) || (v.norm() - 1.0).abs() > 1e-6 {
        return Err(SpecError::new(
            field,
            format!(
                "{:?} is not a unit vector (norm {:.6}): give the direction with norm 1",
                v.as_slice(),
                v.norm()
            ),
        ));
    }
    Ok(Unit::new_normalize(v))
}

impl PathSpec {
    /// The written form of `path`.
    pub fn from_task_path(path: &TaskPath) -> Self {
        match path {
            TaskPath::Line {
                start,
                direction,
                length,
            } => Self::Line {
                start: PoseSpec::from_pose(start),
                direction: [direction.x, direction.y, direction.z],
                length: *length,
            },
            TaskPath::Arc {
                start,
                axis_point,
                axis_direction,
                angle,
            } => Self::Arc {
                start: PoseSpec::from_pose(start),
                axis_point: [axis_point.x, axis_point.y, axis_point.z],
                axis_direction: [axis_direction.x, axis_direction.y, axis_direction.z],
                angle: *angle,
            },
        }
    }

    /// The task path, checked: a line's length positive and finite (m), an arc's angle in
    /// (0, 2π] (rad), points finite, directions unit vectors (`field` names it in errors).
    pub fn to_task_path(&self, field: &str) -> Result<TaskPath, SpecError> {
        match self {
            Self::Line {
                start,
                direction: d,
                length,
            } => {
                if !(length.is_finite() && *length > 0.0) {
                    return Err(SpecError::new(
                        format!("{field}.length"),
                        format!("{length} must be positive (metres)"),
                    ));
                }
                Ok(TaskPath::Line {
                    start: start.to_pose(&format!("{field}.start"))?,
                    direction: direction(d, &format!("{field}.direction"))?,
                    length: *length,
                })
            }
            Self::Arc {
                start,
                axis_point,
                axis_direction,
                angle,
            } => {
                if !(angle.is_finite() && *angle > 0.0 && *angle <= std::f64::consts::TAU) {
                    return Err(SpecError::new(
                        format!("{field}.angle"),
                        format!("{angle} must be in (0, 2π] radians"),
                    ));
                }
                if !axis_point.iter().all(|v| v.is_finite()) {
                    return Err(SpecError::new(
                        format!("{field}.axis_point"),
                        format!("{axis_point:?} has a NaN or infinite entry"),
                    ));
                }
                Ok(TaskPath::Arc {
                    start: start.to_pose(&format!("{field}.start"))?,
                    axis_point: Vector3::from(*axis_point),
                    axis_direction: direction(axis_direction, &format!("{field}.axis_direction"))?,
                    angle: *angle,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line and an arc written and read back give the same paths, bit for bit.
    #[test]
    fn paths_round_trip_through_their_written_form() {
        let start = pose_from_parts(
            [0.5, 0.1, 0.4],
            [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        );
        let paths = [
            TaskPath::Line {
                start,
                direction: Unit::new_normalize(Vector3::new(-1.0, 0.0, 0.0)),
                length: 0.3,
            },
            TaskPath::Arc {
                start,
                axis_point: Vector3::new(0.8, 0.4, 0.0),
                axis_direction: Unit::new_normalize(Vector3::z()),
                angle: 1.5,
            },
        ];
        for path in paths {
            let text = serde_json::to_string(&PathSpec::from_task_path(&path)).unwrap();
            let back: PathSpec = serde_json::from_str(&text).unwrap();
            let read = back.to_task_path("path").unwrap();
            assert_eq!(format!("{read:?}"), format!("{path:?}"), "{text}");
        }
    }

    /// Bad values are refused naming the field and what is accepted.
    #[test]
    fn bad_values_name_their_field() {
        let text = r#"{"kind":"arc","start":{"translation":[0,0,0],"rotation":[[2,0,0],[0,1,0],[0,0,1]]},
            "axis_point":[0,0,0],"axis_direction":[0,0,1],"angle":1}"#;
        let spec: PathSpec = serde_json::from_str(text).unwrap();
        let e = spec.to_task_path("problem.path").unwrap_err();
        assert_eq!(e.field, "problem.path.start.rotation");
        assert!(e.message.contains("not a rotation matrix"), "{e}");
        let text = r#"{"kind":"line","start":{"translation":[0,0,0],"rotation":[[1,0,0],[0,1,0],[0,0,1]]},
            "direction":[0,0,2],"length":-1}"#;
        let mut spec: PathSpec = serde_json::from_str(text).unwrap();
        assert_eq!(spec.to_task_path("p").unwrap_err().field, "p.length");
        if let PathSpec::Line { length, .. } = &mut spec {
            *length = 0.3;
        }
        let e = spec.to_task_path("p").unwrap_err();
        assert_eq!(e.field, "p.direction");
        assert!(
            e.message.contains("not a unit vector (norm 2.000000)"),
            "{e}"
        );
    }
}
