//! The sphere model placed at one robot state, and self-collision between its links.
//!
//! Placing is lazy: [`PosedSpheres::place_bounds`] places only each link's bounding sphere, in
//! the chain's base frame ([`PosedSpheres::bound`] gives it in the world); a link's own spheres
//! are placed on first use ([`PosedSpheres::link`]), so links far from everything cost one
//! transform per state. (Placing all ~74 spheres eagerly was most of the feasibility check's
//! time, measured in `benches/feasibility.rs`.) Self-collision pairs whose capsules were apart
//! keep that gap as a clearance and are skipped while they move less relative to each other.

use mpao_robot::pose::Pose;
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{Matrix3, Vector3};

use crate::sphere_model::SphereModel;

/// A rigid placement as a rotation matrix and a translation.
pub(crate) type Placement = (Matrix3<f64>, Vector3<f64>);

/// World positions of the spheres for one state (a reusable workspace).
#[derive(Clone, Debug)]
pub struct PosedSpheres {
    centers: Vec<Vector3<f64>>,
    radii: Vec<f64>,
    link_start: Vec<usize>,
    /// Each link's bounding sphere, centre in the chain's base frame.
    bounds_in_base: Vec<(Vector3<f64>, f64)>,
    /// Per link: base-from-joint rotation and translation of the current state.
    placements: Vec<Placement>,
    /// World-from-base rotation and translation of the current state.
    world_from_base: Placement,
    placed: Vec<bool>,
    /// Per link: the largest distance of a sphere centre, or of its bounding sphere's centre,
    /// from its joint origin (m).
    reach: Vec<f64>,
    /// Per self-collision pair (a, b) whose capsules were last found apart: b's placement in a's
    /// joint frame then, and the gap between the capsules (m). The pair is skipped while b has
    /// moved less than that in a's frame; reset by [`PosedSpheres::forget_clearances`].
    pair_reference: Vec<Option<(Placement, f64)>>,
}

/// An upper bound on how far any point within `reach` of a link's joint origin moved between
/// two placements: |Δt + ΔR c| ≤ |Δt| + ‖ΔR‖_F |c|.
#[inline]
pub(crate) fn moved_at_most(from: &Placement, to: &Placement, reach: f64) -> f64 {
    (to.1 - from.1).norm() + reach * (to.0 - from.0).norm()
}

impl PosedSpheres {
    /// A workspace for `model`.
    pub fn new(model: &SphereModel) -> Self {
        let mut link_start = vec![0];
        let mut radii = Vec::new();
        for l in &model.links {
            radii.extend_from_slice(&l.radii);
            link_start.push(radii.len());
        }
        let n = model.links.len();
        Self {
            centers: vec![Vector3::zeros(); radii.len()],
            radii,
            link_start,
            bounds_in_base: model.links.iter().map(|l| l.bound).collect(),
            placements: vec![(Matrix3::identity(), Vector3::zeros()); n],
            world_from_base: (Matrix3::identity(), Vector3::zeros()),
            placed: vec![false; n],
            reach: model
                .links
                .iter()
                .map(|l| {
                    l.centers_in_joint
                        .iter()
                        .map(|c| c.norm())
                        .fold(l.bound_in_joint.norm(), f64::max)
                })
                .collect(),
            pair_reference: vec![None; model.self_pairs.len()],
        }
    }

    /// Drops the self-collision pairs' clearance references (a new base placement or robot).
    pub fn forget_clearances(&mut self) {
        self.pair_reference.fill(None);
    }

    /// Link `i`'s bounding sphere in the world at the current state.
    #[inline]
    pub fn bound(&self, i: usize) -> (Vector3<f64>, f64) {
        let (c, r) = self.bounds_in_base[i];
        let (rb, tb) = &self.world_from_base;
        (rb * c + tb, r)
    }

    /// Places each link's bounding sphere for the state whose FK is in `kinematics`, the chain's
    /// base at `world_from_base`; the links' own spheres follow on demand.
    #[inline]
    pub fn place_bounds(
        &mut self,
        model: &SphereModel,
        kinematics: &KinematicsData,
        world_from_base: &Pose,
    ) {
        // Bounds stay in the base frame (self-collision needs no more; the world checks place
        // them on demand); points go base-from-joint, then world-from-base: two matrix–vector
        // products per point are cheaper than composing a world-from-joint matrix (benched).
        let (rb, tb) = (
            *world_from_base.rotation.matrix(),
            world_from_base.translation.vector,
        );
        self.world_from_base = (rb, tb);
        for (i, link) in model.links.iter().enumerate() {
            let (r, t) = match link.joint {
                Some(j) => {
                    let pose = kinematics.joint_pose(j);
                    (*pose.rotation.matrix(), pose.translation.vector)
                }
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            self.bounds_in_base[i].0 = r * link.bound_in_joint + t;
            self.placements[i] = (r, t);
            self.placed[i] = false;
        }
    }

    /// Places every sphere (eager; for tests and pictures).
    pub fn update(
        &mut self,
        model: &SphereModel,
        _chain: &SerialChain,
        kinematics: &KinematicsData,
        world_from_base: &Pose,
    ) {
        self.place_bounds(model, kinematics, world_from_base);
        for i in 0..model.links.len() {
            self.link(model, i);
        }
    }

    /// Link `i`'s base-from-joint rotation and translation at the current state.
    #[inline]
    pub(crate) fn placement(&self, i: usize) -> Placement {
        self.placements[i]
    }

    /// Link `i`'s sphere centres and radii, placing them first if needed.
    #[inline]
    pub fn link(&mut self, model: &SphereModel, i: usize) -> (&[Vector3<f64>], &[f64]) {
        let range = self.link_start[i]..self.link_start[i + 1];
        if !self.placed[i] {
            let (r, t) = self.placements[i];
            let (rb, tb) = self.world_from_base;
            for (out, c) in self.centers[range.clone()]
                .iter_mut()
                .zip(&model.links[i].centers_in_joint)
            {
                *out = rb * (r * c + t) + tb;
            }
            self.placed[i] = true;
        }
        (&self.centers[range.clone()], &self.radii[range])
    }

    /// Link `i`'s capsule (segment ends, radius) in the base frame for the current state.
    #[inline]
    fn capsule(&self, model: &SphereModel, i: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
        let (r, t) = &self.placements[i];
        let (a, b, radius) = model.links[i].capsule_in_joint;
        (r * a + t, r * b + t, radius)
    }

    /// Link `i`'s largest distance of a sphere centre (or its bound's) from its joint origin (m).
    #[inline]
    pub(crate) fn reach(&self, i: usize) -> f64 {
        self.reach[i]
    }

    /// The first pair of links (of `model.self_pairs`) whose spheres overlap, if any.
    #[inline]
    pub fn self_collision(&mut self, model: &SphereModel) -> Option<(usize, usize)> {
        for (k, &(a, b)) in model.self_pairs.iter().enumerate() {
            let ((ca, ra), (cb_base, rb)) = (self.bounds_in_base[a], self.bounds_in_base[b]);
            let reach = ra + rb;
            if (ca - cb_base).norm_squared() >= reach * reach {
                continue;
            }
            // b in a's frame: the pair's capsules keep the gap found at an earlier state while b
            // has moved less than it there (neighbouring links barely move relative to each
            // other between densified states).
            let (r_a, t_a) = &self.placements[a];
            let (r_b, t_b) = &self.placements[b];
            let relative = (r_a.transpose() * r_b, r_a.transpose() * (t_b - t_a));
            if let Some((placement, gap)) = &self.pair_reference[k] {
                if moved_at_most(placement, &relative, self.reach[b]) < *gap {
                    continue;
                }
            }
            // Long links: their capsules are much tighter than their bounding spheres.
            let (pa, qa, ra_c) = self.capsule(model, a);
            let (pb, qb, rb_c) = self.capsule(model, b);
            let gap = segments_distance(&pa, &qa, &pb, &qb) - ra_c - rb_c;
            if gap >= 0.0 {
                self.pair_reference[k] = Some((relative, gap));
                continue;
            }
            self.pair_reference[k] = None;
            let cb = self.bound(b).0;
            self.link(model, a);
            self.link(model, b);
            let (sa, sb) = (
                self.link_start[a]..self.link_start[a + 1],
                self.link_start[b]..self.link_start[b + 1],
            );
            for ia in sa {
                // Skip spheres of `a` that cannot reach `b`'s bound (most of them).
                let reach_b = self.radii[ia] + rb;
                if (self.centers[ia] - cb).norm_squared() >= reach_b * reach_b {
                    continue;
                }
                for ib in sb.clone() {
                    let reach = self.radii[ia] + self.radii[ib];
                    if (self.centers[ia] - self.centers[ib]).norm_squared() < reach * reach {
                        return Some((a, b));
                    }
                }
            }
        }
        None
    }
}

/// Distance between segments `p1`–`q1` and `p2`–`q2` (Ericson, Real-Time Collision Detection §5.1.9).
fn segments_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let (s, t) = if a <= 1e-18 && e <= 1e-18 {
        (0.0, 0.0)
    } else if a <= 1e-18 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= 1e-18 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 1e-18 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_closed_form() {
        let z = Vector3::zeros;
        // Crossing perpendicular segments 1 apart in z.
        assert!(
            (segments_distance(
                &Vector3::new(-1.0, 0.0, 0.0),
                &Vector3::new(1.0, 0.0, 0.0),
                &Vector3::new(0.0, -1.0, 1.0),
                &Vector3::new(0.0, 1.0, 1.0)
            ) - 1.0)
                .abs()
                < 1e-12
        );
        // Parallel, offset along their length: end to end.
        assert!(
            (segments_distance(
                &z(),
                &Vector3::new(1.0, 0.0, 0.0),
                &Vector3::new(3.0, 0.0, 0.0),
                &Vector3::new(4.0, 0.0, 0.0)
            ) - 2.0)
                .abs()
                < 1e-12
        );
        // A point against a segment.
        assert!(
            (segments_distance(
                &Vector3::new(0.5, 2.0, 0.0),
                &Vector3::new(0.5, 2.0, 0.0),
                &z(),
                &Vector3::new(1.0, 0.0, 0.0)
            ) - 2.0)
                .abs()
                < 1e-12
        );
    }
}
