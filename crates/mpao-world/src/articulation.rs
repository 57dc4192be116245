//! How a part moves: the articulation types (the paper's four, plus sliding panels), hinge axes
//! and edges, and the motion itself as a screw of zero pitch (a rotation about any axis or a
//! translation along any direction).

use mpao_robot::pose::Pose;
use nalgebra::{Rotation3, Translation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// How the part moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArticulationType {
    /// Pulled out of the face (drawers): along the face normal, or an explicit `direction`
    /// within 45° of it.
    Prismatic,
    /// Turns about a vertical edge of the face (cabinet, fridge, microwave doors).
    VerticalHinge,
    /// Turns about the bottom edge, top coming toward the robot (oven, dishwasher doors).
    DownHinge,
    /// Turns about the top edge or a lid's own axis, lifting up (toilet lids, flip-up cabinets).
    UpHinge,
    /// Slides in its own plane along an explicit `direction` (sliding cabinet doors, sliding
    /// window sashes); not one of the paper's types.
    Sliding,
}

impl ArticulationType {
    /// Every type, in report order: Table I's four, then sliding panels.
    pub const ALL: [Self; 5] = [
        Self::Prismatic,
        Self::VerticalHinge,
        Self::DownHinge,
        Self::UpHinge,
        Self::Sliding,
    ];

    /// The paper's four types (Table I, Table II, Fig. 6).
    pub const PAPER: [Self; 4] = [
        Self::Prismatic,
        Self::VerticalHinge,
        Self::DownHinge,
        Self::UpHinge,
    ];

    /// The types a report shows for objects of `types`: the paper's four always (so that tables
    /// keep their rows), sliding panels only when there are some.
    pub fn reported(types: impl IntoIterator<Item = Self>) -> &'static [Self] {
        if types.into_iter().any(|t| t == Self::Sliding) {
            &Self::ALL
        } else {
            &Self::PAPER
        }
    }

    /// snake_case name used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Prismatic => "prismatic",
            Self::VerticalHinge => "vertical_hinge",
            Self::DownHinge => "down_hinge",
            Self::UpHinge => "up_hinge",
            Self::Sliding => "sliding",
        }
    }

    /// Whether the part turns about a hinge (as opposed to translating).
    pub fn is_hinge(self) -> bool {
        matches!(self, Self::VerticalHinge | Self::DownHinge | Self::UpHinge)
    }
}

/// Which vertical edge a vertical hinge sits on, as seen by someone facing the closed face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeSide {
    /// The left edge.
    Left,
    /// The right edge.
    Right,
}

/// A rotation axis: a point on it and a unit direction. Positive angles open the part.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// A point on the axis (m, scene frame).
    pub point: Vector3<f64>,
    /// Unit direction, oriented so that a positive rotation opens the part (right-hand rule).
    pub direction: Vector3<f64>,
}

/// Where a real hinge's pivot sits relative to the face edge the articulation type names: real
/// cabinet hinges pivot behind the front face (at the door's back edge or inside the carcass)
/// and often a little beyond its edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeOffset {
    /// Distance of the pivot behind the face plane, along −normal (m).
    #[serde(default)]
    pub behind: f64,
    /// Distance of the pivot beyond the hinge edge, away from the face's centre (m).
    #[serde(default)]
    pub beyond_edge: f64,
}

/// The part's motion from closed: a rotation about an axis or a translation along a direction
/// (a screw of zero pitch), by the articulation value (rad or m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Turning about an axis by the value in radians.
    Rotation {
        /// A point on the axis (scene frame).
        point: Vector3<f64>,
        /// Unit direction (positive angles open the part).
        direction: Unit<Vector3<f64>>,
    },
    /// Moving along a unit direction by the value in metres.
    Translation {
        /// Unit direction of travel.
        direction: Unit<Vector3<f64>>,
    },
}

impl Motion {
    /// The placement of the moved part relative to closed at articulation `value`.
    pub fn pose_at(&self, value: f64) -> Pose {
        match self {
            Self::Translation { direction } => Pose::from_parts(
                Translation3::from(direction.into_inner() * value),
                Rotation3::identity(),
            ),
            Self::Rotation { point, direction } => {
                let rotation = Rotation3::from_axis_angle(direction, value);
                Pose::from_parts(Translation3::from(point - rotation * point), rotation)
            }
        }
    }

    /// Distance a point `p` travels when the part moves from closed to `range`: the chord for
    /// rotations.
    pub fn displacement(&self, p: &Vector3<f64>, range: f64) -> f64 {
        (self.pose_at(range).transform_point(&(*p).into()).coords - p).norm()
    }
}
