//! The mobile base and candidate strategies θ0 = (base position, mount height, arm configuration).

use mpao_robot::pose::Pose;
use mpao_world::{ArticulatedObject, OrientedBox};
use nalgebra::{Rotation3, Translation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::CheckError;

/// The paper's four mount heights (m): 0.25, 0.5, 1.0 and 1.5.
pub const PAPER_MOUNT_HEIGHTS: [f64; 4] = [0.25, 0.5, 1.0, 1.5];

/// The mobile base: a box from the floor to the mount height, centred under the arm's base.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseBox {
    /// Footprint along the base's forward axis (m).
    pub length: f64,
    /// Footprint across it (m).
    pub width: f64,
}

impl Default for BaseBox {
    /// A 0.6 m × 0.6 m column, the footprint of common mobile bases carrying a Panda.
    fn default() -> Self {
        Self {
            length: 0.6,
            width: 0.6,
        }
    }
}

/// What the base is checked as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseModel {
    /// The base column ([`BaseBox`]) stands on the floor under the arm: it must stand clear of
    /// the scene and of the part's sweep, and the arm must not hit it.
    #[default]
    Column,
    /// The arm floats at its mount height with no base body (what the paper's Table II appears
    /// to assume): only the arm is checked.
    Floating,
}

impl BaseModel {
    /// The name files and command lines use.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Column => "column",
            Self::Floating => "floating",
        }
    }
}

/// One strategy θ0: where the base stands, how high the arm is mounted, the initial arm configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    /// Base position in the scene (m): the point under the arm's base.
    pub x: f64,
    /// Base position in the scene (m).
    pub y: f64,
    /// Mount height of the arm's base above the floor (m; the paper uses 0.25, 0.5, 1.0, 1.5).
    pub height: f64,
    /// Heading of the base (rad, about z); see [`Candidate::facing`].
    pub yaw: f64,
    /// Initial arm configuration θ0 for SeqIK.
    pub arm: Vec<f64>,
}

impl Candidate {
    /// A candidate at (x, y, height) whose base faces the object's handle.
    pub fn facing(object: &ArticulatedObject, x: f64, y: f64, height: f64, arm: Vec<f64>) -> Self {
        let to_handle = object.handle.position - Vector3::new(x, y, 0.0);
        let yaw = to_handle.y.atan2(to_handle.x);
        Self {
            x,
            y,
            height,
            yaw,
            arm,
        }
    }

    /// Checks that every number is finite and the height is positive, with `dof` arm joints.
    pub fn validate(&self, dof: usize) -> Result<(), CheckError> {
        for (field, v) in [
            ("x", self.x),
            ("y", self.y),
            ("height", self.height),
            ("yaw", self.yaw),
        ] {
            if !v.is_finite() {
                return Err(CheckError::Candidate {
                    field,
                    reason: format!("{v} is not a finite number"),
                });
            }
        }
        if self.height <= 0.0 || self.height > 3.0 {
            return Err(CheckError::Candidate {
                field: "height",
                reason: format!("{} m is not a mount height in (0, 3] m", self.height),
            });
        }
        if self.arm.len() != dof || self.arm.iter().any(|v| !v.is_finite()) {
            return Err(CheckError::Candidate {
                field: "arm",
                reason: format!("needs {dof} finite joint values, got {:?}", self.arm),
            });
        }
        Ok(())
    }

    /// Pose of the arm's base frame in the scene.
    pub fn scene_from_base(&self) -> Pose {
        Pose::from_parts(
            Translation3::new(self.x, self.y, self.height),
            Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }

    /// The base column as an upright box.
    pub fn base_box(&self, base: &BaseBox) -> OrientedBox {
        OrientedBox {
            center: Vector3::new(self.x, self.y, self.height / 2.0),
            half_extents: Vector3::new(base.length / 2.0, base.width / 2.0, self.height / 2.0),
            yaw: self.yaw,
        }
    }

    /// Where the arm's base and the column are after the base moved by `start_from_base` (a
    /// planar move in θ0's base frame, as the whole-body decoder's base joints give it).
    pub fn moved(&self, start_from_base: &Pose, base: &BaseBox) -> (Pose, OrientedBox) {
        let scene_from_base = self.scene_from_base() * start_from_base;
        let t = scene_from_base.translation.vector;
        let turn = start_from_base.rotation.matrix();
        let column = OrientedBox {
            center: Vector3::new(t.x, t.y, self.height / 2.0),
            half_extents: Vector3::new(base.length / 2.0, base.width / 2.0, self.height / 2.0),
            yaw: self.yaw + turn[(1, 0)].atan2(turn[(0, 0)]),
        };
        (scene_from_base, column)
    }
}

/// Whether two upright boxes overlap (separating axes in the plane, intervals in z).
pub fn upright_boxes_overlap(a: &OrientedBox, b: &OrientedBox) -> bool {
    let (za, zb) = (
        (a.center.z - a.half_extents.z, a.center.z + a.half_extents.z),
        (b.center.z - b.half_extents.z, b.center.z + b.half_extents.z),
    );
    if za.1 <= zb.0 || zb.1 <= za.0 {
        return false;
    }
    let axes = |yaw: f64| [[yaw.cos(), yaw.sin()], [-yaw.sin(), yaw.cos()]];
    let (axes_a, axes_b) = (axes(a.yaw), axes(b.yaw));
    let d = [b.center.x - a.center.x, b.center.y - a.center.y];
    for axis in axes_a.iter().chain(&axes_b) {
        let project = |axes: &[[f64; 2]; 2], half: &Vector3<f64>| {
            half.x * (axes[0][0] * axis[0] + axes[0][1] * axis[1]).abs()
                + half.y * (axes[1][0] * axis[0] + axes[1][1] * axis[1]).abs()
        };
        let distance = (d[0] * axis[0] + d[1] * axis[1]).abs();
        if distance >= project(&axes_a, &a.half_extents) + project(&axes_b, &b.half_extents) {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upright_box_overlap_closed_form() {
        let a = OrientedBox {
            center: Vector3::new(0.0, 0.0, 0.5),
            half_extents: Vector3::new(0.5, 0.5, 0.5),
            yaw: 0.0,
        };
        let mut b = a;
        b.center.x = 1.05;
        assert!(!upright_boxes_overlap(&a, &b));
        // Turned 45°, its corner reaches 0.707 m: now they overlap.
        b.yaw = std::f64::consts::FRAC_PI_4;
        assert!(upright_boxes_overlap(&a, &b));
        b.center.z = 1.6;
        assert!(!upright_boxes_overlap(&a, &b), "stacked above");
    }
}
