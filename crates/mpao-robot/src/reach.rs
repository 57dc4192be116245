//! How far a chain's tip can get: a sphere it cannot leave, from the joints' offsets alone
//! (what IK's "unreachable" and the labeller's early rejection test against).

use nalgebra::Vector3;

use crate::{JointKind, SerialChain};

/// A sphere (centre in the base frame, radius) the tip cannot leave: centred on the first joint's
/// origin — or on the second's when it lies on the first (revolute) joint's axis, as the Panda's
/// shoulder does — with the sum of the offsets after it as radius (triangle inequality).
pub fn reach_bound(chain: &SerialChain) -> (Vector3<f64>, f64) {
    let joints = chain.joints();
    let Some(first) = joints.first() else {
        return (Vector3::zeros(), 0.0);
    };
    let mut anchor = first.previous_from_joint;
    let mut rest = 1;
    if let Some(second) = joints.get(1) {
        let offset = second.previous_from_joint.translation.vector;
        if first.kind == JointKind::Revolute && offset.cross(&first.axis).norm() < 1e-12 {
            anchor *= second.previous_from_joint;
            rest = 2;
        }
    }
    let mut reach: f64 = joints[rest..]
        .iter()
        .map(|j| j.previous_from_joint.translation.vector.norm())
        .sum();
    for j in &joints[rest.saturating_sub(1)..] {
        if j.kind == JointKind::Prismatic {
            reach += j.lower.abs().max(j.upper.abs());
        }
    }
    let tip = chain
        .frames()
        .iter()
        .find(|f| f.name == chain.tip_link)
        .map_or(0.0, |f| f.joint_from_frame.translation.vector.norm());
    (anchor.translation.vector, reach + tip)
}
