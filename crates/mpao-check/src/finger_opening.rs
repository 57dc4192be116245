//! How wide the hand can open as it arrives: the plans hold the fingers closed on the bar, but a
//! real hand comes in with them open and closes at the first state. At that state each grasp
//! link's spheres are moved apart along the grasp frame's y axis (the fingers' closing
//! direction) to a given opening and checked against the static scene; the widest free opening
//! up to the hand's stroke is what the plan records.

use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{Point3, Vector3};

use crate::{Candidate, SceneCollider, SphereModel};

/// The Panda hand's stroke: its fingers open to 8 cm apart (m).
pub const PANDA_FINGER_STROKE_M: f64 = 0.08;
/// Openings between the closed fingers and the stroke are tried in steps of this (m).
pub const OPENING_STEP_M: f64 = 0.002;

/// The grasp links' spheres at one state, in the scene frame, with the grasp frame's y axis.
struct FingerSpheres {
    /// Centre (scene frame), radius and side (+1 along the grasp frame's y axis, −1 against it).
    spheres: Vec<(Vector3<f64>, f64, f64)>,
    /// The grasp frame's y axis in the scene frame.
    closing: Vector3<f64>,
    /// How far apart the fingers' inner surfaces are as modelled, closed on the bar (m).
    closed_width: f64,
}

impl FingerSpheres {
    /// The grasp links' spheres of `spheres` with the arm at `q` on `candidate`'s base.
    fn at(chain: &SerialChain, spheres: &SphereModel, candidate: &Candidate, q: &[f64]) -> Self {
        let mut data = KinematicsData::new(chain);
        chain.forward_kinematics(&mut data, q);
        let scene_from_base = candidate.scene_from_base();
        let tip = scene_from_base * data.tip();
        let tip_inverse = tip.inverse();
        let closing = tip.rotation * Vector3::y();
        let mut out = Vec::new();
        let mut closed_width = f64::INFINITY;
        for link in spheres.links.iter().filter(|l| l.touches_part) {
            let carrier = scene_from_base
                * link
                    .joint
                    .map_or_else(mpao_robot::Pose::identity, |j| *data.joint_pose(j));
            for (c, &r) in link.centers_in_joint.iter().zip(&link.radii) {
                let centre = (carrier * Point3::from(*c)).coords;
                let y = (tip_inverse * Point3::from(centre)).y;
                closed_width = closed_width.min(2.0 * (y.abs() - r));
                out.push((centre, r, y.signum()));
            }
        }
        Self {
            spheres: out,
            closing,
            closed_width: closed_width.max(0.0),
        }
    }

    /// Whether the fingers opened to `width` apart are free of `collider`.
    fn free_at(&self, width: f64, collider: &SceneCollider) -> bool {
        let shift = (width - self.closed_width).max(0.0) / 2.0;
        self.spheres
            .iter()
            .all(|(c, r, side)| !collider.sphere_collides(&(c + self.closing * (side * shift)), *r))
    }
}

/// The widest opening of the fingers (m, between their inner surfaces), from the closed width
/// of the sphere model up to `stroke`, in [`OPENING_STEP_M`] steps, at which the grasp links are
/// free of `collider` with the arm at `q` (the plan's first state) on `candidate`'s base; the
/// closed width when no wider opening is free.
pub fn widest_free_opening(
    chain: &SerialChain,
    spheres: &SphereModel,
    collider: &SceneCollider,
    candidate: &Candidate,
    q: &[f64],
    stroke: f64,
) -> f64 {
    let fingers = FingerSpheres::at(chain, spheres, candidate, q);
    let steps = ((stroke - fingers.closed_width) / OPENING_STEP_M)
        .floor()
        .max(0.0) as usize;
    (0..=steps)
        .rev()
        .map(|k| (fingers.closed_width + k as f64 * OPENING_STEP_M).min(stroke))
        .find(|&w| fingers.free_at(w, collider))
        .unwrap_or(fingers.closed_width)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_robot::panda;
    use mpao_world::OrientedBox;

    /// A wall beside the hand: with the grasp frame's y axis horizontal, the widest free
    /// opening is the one whose outer finger surface just reaches the wall, to within a step.
    #[test]
    fn a_wall_beside_the_fingers_bounds_the_opening() {
        let chain = panda::chain(panda::TCP_LINK).unwrap();
        let model = SphereModel::panda(&chain).unwrap();
        let q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, std::f64::consts::FRAC_PI_4];
        let candidate = Candidate {
            x: 0.0,
            y: 0.0,
            height: 0.5,
            yaw: 0.0,
            arm: q.to_vec(),
        };
        let fingers = FingerSpheres::at(&chain, &model, &candidate, &q);
        assert!(
            (0.0..0.03).contains(&fingers.closed_width),
            "{}",
            fingers.closed_width
        );
        let nothing = SceneCollider::new(&[]);
        assert_eq!(
            widest_free_opening(&chain, &model, &nothing, &candidate, &q, 0.08),
            fingers.closed_width
                + ((0.08 - fingers.closed_width) / OPENING_STEP_M).floor() * OPENING_STEP_M
        );
        // The outermost point of the +y finger, closed; a wall 2 cm beyond it along +y.
        let outer = fingers
            .spheres
            .iter()
            .filter(|s| s.2 > 0.0)
            .map(|(c, r, _)| c.dot(&fingers.closing) + r)
            .fold(f64::NEG_INFINITY, f64::max);
        let d = fingers.closing;
        let centre_along = outer + 0.02 + 0.5;
        let tip = candidate.scene_from_base() * {
            let mut data = KinematicsData::new(&chain);
            chain.forward_kinematics(&mut data, &q);
            *data.tip()
        };
        let p = tip.translation.vector;
        let centre = p + d * (centre_along - p.dot(&d));
        let wall = OrientedBox {
            center: centre,
            half_extents: Vector3::new(0.5, 0.5, 2.0),
            yaw: d.y.atan2(d.x),
        };
        assert!(
            d.z.abs() < 1e-9,
            "the closing axis is horizontal here: {d:?}"
        );
        let collider = SceneCollider::new(&[wall]);
        let w = widest_free_opening(&chain, &model, &collider, &candidate, &q, 0.08);
        // The +y finger moves (w − closed)/2 toward the wall, which stands 2 cm away.
        let expected = fingers.closed_width + 2.0 * 0.02;
        assert!(
            w <= expected + 1e-9 && w > expected - OPENING_STEP_M - 1e-9,
            "{w} vs {expected}"
        );
    }
}
