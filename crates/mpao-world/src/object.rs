//! Articulated objects: a face rectangle, a handle, an articulation (type, axis, range) and the
//! geometry of the part that moves, with the kinematics that place the part and the grasp at any
//! articulation value.

use mpao_robot::pose::Pose;
use nalgebra::{Rotation3, Translation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

pub use crate::articulation::{ArticulationType, Axis, HingeOffset, HingeSide, Motion};
use crate::category::Category;

/// The front face of the part, closed: a rectangle in 3D.
///
/// Its frame: `normal` points out of the face toward a person facing it, `up` lies in the face
/// (for vertical faces: world up; for a toilet lid: from the hinge toward the tip), and
/// `right = up × normal` is their right-hand side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Face {
    /// Centre of the rectangle (m, scene frame).
    pub center: Vector3<f64>,
    /// Extent along `right` (m).
    pub width: f64,
    /// Extent along `up` (m).
    pub height: f64,
    /// Unit outward normal.
    pub normal: Vector3<f64>,
    /// Unit in-plane up direction, perpendicular to `normal`.
    pub up: Vector3<f64>,
}

impl Face {
    /// Unit right direction (`up × normal`).
    pub fn right(&self) -> Vector3<f64> {
        self.up.cross(&self.normal)
    }

    /// A point of the face plane from face coordinates (`x` along right, `y` along up, from the centre).
    pub fn point(&self, x: f64, y: f64) -> Vector3<f64> {
        self.center + self.right() * x + self.up * y
    }

    /// The four corners, counter-clockwise seen from outside, starting bottom-left.
    pub fn corners(&self) -> [Vector3<f64>; 4] {
        let (w, h) = (self.width / 2.0, self.height / 2.0);
        [
            self.point(-w, -h),
            self.point(w, -h),
            self.point(w, h),
            self.point(-w, h),
        ]
    }
}

/// Where the gripper takes hold.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Handle {
    /// Grasp point on the handle (m, scene frame); the lid tip for toilet lids.
    pub position: Vector3<f64>,
    /// Unit direction of the handle bar; the fingers close across it.
    pub direction: Vector3<f64>,
}

/// Geometry of the moving part in the face frame (x right, y up, z normal; origin at the face
/// centre); the outer face is the plane z = 0 and the part extends to z = −depth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[serde(deny_unknown_fields)]
pub enum PartShape {
    /// A box of the face's width and height (a drawer: depth = drawer depth; a door: its thickness).
    Box {
        /// Extent behind the face (m).
        depth: f64,
    },
    /// A convex outline in face coordinates (m), extruded by `depth` (toilet lids).
    Prism {
        /// Outline vertices, counter-clockwise seen from outside.
        outline: Vec<[f64; 2]>,
        /// Extent behind the face (m).
        depth: f64,
    },
}

impl PartShape {
    /// Extent behind the face (m).
    pub fn depth(&self) -> f64 {
        match self {
            Self::Box { depth } | Self::Prism { depth, .. } => *depth,
        }
    }
}

/// One articulated object instance of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArticulatedObject {
    /// World-unique id, `<scene>_o<k>`.
    pub id: String,
    /// Object category (one of ten).
    pub category: Category,
    /// Articulation type.
    pub articulation: ArticulationType,
    /// For vertical hinges: which edge the hinge is on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_side: Option<HingeSide>,
    /// For hinges without an explicit `axis`: where the pivot sits relative to the face edge
    /// (default: on the edge itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_offset: Option<HingeOffset>,
    /// For prismatic parts: the unit direction of the pull (default: the face normal); for
    /// sliding panels: the unit direction they slide in, in the face plane (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<Vector3<f64>>,
    /// The closed front face.
    pub face: Face,
    /// The grasp point.
    pub handle: Handle,
    /// Hinge axis: explicit for toilet lids (or any hinge), otherwise derived from the face edge
    /// and `hinge_offset` (see [`ArticulatedObject::hinge_axis`]). Only hinges have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// Full range: pull distance (m) for prismatic parts, opening angle (rad) for hinges.
    pub range: f64,
    /// Geometry of the moving part.
    pub part: PartShape,
}

impl ArticulatedObject {
    /// The hinge axis (for hinged parts): the explicit one, or the face edge the type implies
    /// moved by `hinge_offset`, oriented so that positive angles swing the part out toward the
    /// normal.
    pub fn hinge_axis(&self) -> Option<Axis> {
        if !self.articulation.is_hinge() {
            return None;
        }
        if let Some(axis) = self.axis {
            return Some(axis);
        }
        let f = &self.face;
        let (w, h) = (f.width / 2.0, f.height / 2.0);
        // The edge's midpoint, the edge direction, and the in-plane direction away from the face.
        let (edge, along, away) = match self.articulation {
            ArticulationType::VerticalHinge => match self.hinge_side.unwrap_or(HingeSide::Left) {
                HingeSide::Left => (f.point(-w, 0.0), f.up, -f.right()),
                HingeSide::Right => (f.point(w, 0.0), f.up, f.right()),
            },
            ArticulationType::DownHinge => (f.point(0.0, -h), f.right(), -f.up),
            _ => (f.point(0.0, h), f.right(), f.up),
        };
        let offset = self.hinge_offset.unwrap_or_default();
        let point = edge - f.normal * offset.behind + away * offset.beyond_edge;
        Some(Axis {
            point,
            direction: opening_direction(point, along, &self.handle.position, &f.normal),
        })
    }

    /// Unit direction a translating part moves in: the explicit `direction`, or the face normal
    /// for a prismatic part without one; `None` for hinges.
    pub fn travel_direction(&self) -> Option<Vector3<f64>> {
        match self.articulation {
            ArticulationType::Prismatic => Some(self.direction.unwrap_or(self.face.normal)),
            ArticulationType::Sliding => self.direction,
            _ => None,
        }
    }

    /// How the part moves: about its hinge axis, or along its travel direction. A sliding panel
    /// without a direction (refused by validation) stays put.
    pub fn motion(&self) -> Motion {
        match (self.hinge_axis(), self.travel_direction()) {
            (Some(axis), _) => Motion::Rotation {
                point: axis.point,
                direction: Unit::new_normalize(axis.direction),
            },
            (None, direction) => Motion::Translation {
                direction: Unit::new_normalize(direction.unwrap_or(self.face.normal)),
            },
        }
    }

    /// Horizontal unit direction out of the object toward where a robot or camera would stand:
    /// the face normal on the floor plane, or for a horizontal face (a toilet lid) its `up`.
    pub fn outward(&self) -> Vector3<f64> {
        let n = self.face.normal;
        let flat = Vector3::new(n.x, n.y, 0.0);
        if flat.norm() > 0.5 {
            return flat.normalize();
        }
        let up = self.face.up;
        Vector3::new(up.x, up.y, 0.0)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x)
    }

    /// Placement of the moving part at articulation `value` relative to closed (scene frame).
    pub fn part_motion(&self, value: f64) -> Pose {
        self.motion().pose_at(value)
    }

    /// Pose of the closed part's face frame in the scene (x right, y up, z normal).
    pub fn scene_from_face(&self) -> Pose {
        let f = &self.face;
        let rotation = Rotation3::from_basis_unchecked(&[f.right(), f.up, f.normal]);
        Pose::from_parts(Translation3::from(f.center), rotation)
    }

    /// The grasp frame on the closed part: TCP z along −normal (approaching the face), x along the
    /// handle bar (fingers close across it), at the handle point. A toilet lid has no handle: the
    /// gripper pinches its tip edge, approaching along −up (toward the hinge), so the hand stays on
    /// the user's side of the lid as it rises.
    pub fn scene_from_grasp(&self) -> Pose {
        let z = if self.category == Category::ToiletLid {
            -self.face.up
        } else {
            -self.face.normal
        };
        let bar = self.handle.direction;
        let x = (bar - z * bar.dot(&z)).normalize();
        let y = z.cross(&x);
        Pose::from_parts(
            Translation3::from(self.handle.position),
            Rotation3::from_basis_unchecked(&[x, y, z]),
        )
    }

    /// The grasp frame at articulation `value` (it stays fixed to the moving part).
    pub fn scene_from_grasp_at(&self, value: f64) -> Pose {
        self.part_motion(value) * self.scene_from_grasp()
    }

    /// `n` grasp poses evenly spaced from closed to the full range (the paper uses 10).
    pub fn waypoints(&self, n: usize) -> Vec<Pose> {
        let denominator = (n.max(2) - 1) as f64;
        (0..n)
            .map(|i| self.scene_from_grasp_at(self.range * i as f64 / denominator))
            .collect()
    }
}

/// Orients `along` (±) so that rotating `handle` about the line through `point` moves it toward `normal`.
fn opening_direction(
    point: Vector3<f64>,
    along: Vector3<f64>,
    handle: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> Vector3<f64> {
    let lever = handle - point;
    if along.cross(&lever).dot(normal) >= 0.0 {
        along
    } else {
        -along
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// A door facing −x (toward a robot at the origin), 0.5 m wide, left hinge.
    fn door(side: HingeSide) -> ArticulatedObject {
        let face = Face {
            center: Vector3::new(1.0, 0.0, 1.0),
            width: 0.5,
            height: 0.7,
            normal: -Vector3::x(),
            up: Vector3::z(),
        };
        let handle_x = match side {
            HingeSide::Left => 0.2,
            HingeSide::Right => -0.2,
        };
        ArticulatedObject {
            id: "t_o0".into(),
            category: Category::BaseCabinetDoor,
            articulation: ArticulationType::VerticalHinge,
            hinge_side: Some(side),
            hinge_offset: None,
            direction: None,
            handle: Handle {
                position: face.point(handle_x, 0.0) + face.normal * 0.03,
                direction: Vector3::z(),
            },
            face,
            axis: None,
            range: FRAC_PI_2,
            part: PartShape::Box { depth: 0.02 },
        }
    }

    #[test]
    fn face_right_is_the_viewers_right() {
        let d = door(HingeSide::Left);
        // Facing +x from the origin, the right-hand side is −y.
        assert!((d.face.right() - (-Vector3::y())).norm() < 1e-15);
    }

    #[test]
    fn doors_swing_out_toward_the_viewer_on_either_hinge() {
        for side in [HingeSide::Left, HingeSide::Right] {
            let d = door(side);
            let axis = d.hinge_axis().unwrap();
            // The axis lies on the hinge edge of the face.
            let edge_x = if side == HingeSide::Left { -0.25 } else { 0.25 };
            assert!((axis.point - d.face.point(edge_x, 0.0)).norm() < 1e-15);
            // Opened 90°, the handle has moved toward the viewer (−x) and the grasp turned with it.
            let open = d.scene_from_grasp_at(FRAC_PI_2);
            assert!(
                open.translation.x < d.handle.position.x - 0.15,
                "{side:?}: {open:?}"
            );
            let approach = open.rotation * Vector3::z();
            assert!(
                approach.x.abs() < 1e-12,
                "approach turned by 90°: {approach:?}"
            );
        }
    }

    #[test]
    fn drawer_pulls_along_the_normal_and_down_hinge_lowers_the_top() {
        let mut d = door(HingeSide::Left);
        d.articulation = ArticulationType::Prismatic;
        d.range = 0.4;
        let wps = d.waypoints(10);
        assert_eq!(wps.len(), 10);
        assert!(
            (wps[9].translation.vector - (d.handle.position + d.face.normal * 0.4)).norm() < 1e-15
        );
        let mut oven = door(HingeSide::Left);
        oven.articulation = ArticulationType::DownHinge;
        oven.handle.position = oven.face.point(0.0, 0.3) + oven.face.normal * 0.03;
        let axis = oven.hinge_axis().unwrap();
        assert!((axis.point.z - 0.65).abs() < 1e-15, "bottom edge");
        let open = oven.scene_from_grasp_at(FRAC_PI_2);
        // Lowered flat: the handle is now in front of the hinge, at about its height.
        assert!(
            open.translation.x < 1.0 - 0.3 && (open.translation.z - 0.65).abs() < 0.05,
            "{open:?}"
        );
    }

    #[test]
    fn up_hinge_lifts_the_bottom_toward_the_viewer() {
        let mut flip = door(HingeSide::Left);
        flip.articulation = ArticulationType::UpHinge;
        flip.handle.position = flip.face.point(0.0, -0.3) + flip.face.normal * 0.03;
        let open = flip.scene_from_grasp_at(FRAC_PI_2);
        assert!(open.translation.z > 1.3, "{open:?}");
    }
}
