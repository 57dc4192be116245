//! The sphere model placed at one robot state, and self-collision between its links.
//!
//! Placing is lazy: [`PosedSpheres::place_bounds`] puts only each link's bounding sphere in the
//! world; a link's own spheres are placed on first use ([`PosedSpheres::link`]), so links far from
//! everything cost one transform per state. (Placing all ~74 spheres eagerly was most of the
//! feasibility check's time, measured in `benches/feasibility.rs`.)

use mpao_robot::pose::Pose;
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{Matrix3, Vector3};

use crate::sphere_model::SphereModel;

/// World positions of the spheres for one state (a reusable workspace).
#[derive(Clone, Debug)]
pub struct PosedSpheres {
    centers: Vec<Vector3<f64>>,
    radii: Vec<f64>,
    link_start: Vec<usize>,
    /// Each link's bounding sphere in the world.
    pub bounds: Vec<(Vector3<f64>, f64)>,
    /// Per link: base-from-joint rotation and translation of the current state.
    placements: Vec<(Matrix3<f64>, Vector3<f64>)>,
    /// World-from-base rotation and translation of the current state.
    world_from_base: (Matrix3<f64>, Vector3<f64>),
    placed: Vec<bool>,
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
            bounds: model.links.iter().map(|l| l.bound).collect(),
            placements: vec![(Matrix3::identity(), Vector3::zeros()); n],
            world_from_base: (Matrix3::identity(), Vector3::zeros()),
            placed: vec![false; n],
        }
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
        // Points go base-from-joint, then world-from-base: two matrix–vector products per point
        // are cheaper than composing a world-from-joint matrix per link (benched).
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
            self.bounds[i].0 = rb * (r * link.bound_in_joint + t) + tb;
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

    /// The first pair of links (of `model.self_pairs`) whose spheres overlap, if any.
    #[inline]
    pub fn self_collision(&mut self, model: &SphereModel) -> Option<(usize, usize)> {
        for &(a, b) in &model.self_pairs {
            let ((ca, ra), (cb, rb)) = (self.bounds[a], self.bounds[b]);
            let reach = ra + rb;
            if (ca - cb).norm_squared() >= reach * reach {
                continue;
            }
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
