//! The sphere model placed at one robot state, and self-collision between its links.

use mpao_robot::pose::Pose;
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::Vector3;

use crate::sphere_model::SphereModel;

/// World positions of every sphere for one state (a reusable workspace).
#[derive(Clone, Debug)]
pub struct PosedSpheres {
    /// Sphere centres in the world, all links concatenated.
    pub centers: Vec<Vector3<f64>>,
    /// Radii, in the same order.
    pub radii: Vec<f64>,
    /// `link_start[i]..link_start[i + 1]` are link `i`'s spheres.
    pub link_start: Vec<usize>,
    /// Each link's bounding sphere in the world.
    pub bounds: Vec<(Vector3<f64>, f64)>,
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
        Self {
            centers: vec![Vector3::zeros(); radii.len()],
            radii,
            link_start,
            bounds: model.links.iter().map(|l| l.bound).collect(),
        }
    }

    /// Places every sphere for the state whose FK is in `kinematics`, the chain's base at `world_from_base`.
    #[inline]
    pub fn update(
        &mut self,
        model: &SphereModel,
        chain: &SerialChain,
        kinematics: &KinematicsData,
        world_from_base: &Pose,
    ) {
        for (i, link) in model.links.iter().enumerate() {
            let world_from_frame = world_from_base * chain.frame_pose(kinematics, link.frame);
            let (r, t) = (
                world_from_frame.rotation.matrix(),
                world_from_frame.translation.vector,
            );
            for (k, c) in link.centers.iter().enumerate() {
                self.centers[self.link_start[i] + k] = r * c + t;
            }
            self.bounds[i] = (r * link.bound.0 + t, link.bound.1);
        }
    }

    /// Link `i`'s sphere centres and radii.
    pub fn link(&self, i: usize) -> (&[Vector3<f64>], &[f64]) {
        let range = self.link_start[i]..self.link_start[i + 1];
        (&self.centers[range.clone()], &self.radii[range])
    }

    /// The first pair of links (of `model.self_pairs`) whose spheres overlap, if any.
    #[inline]
    pub fn self_collision(&self, model: &SphereModel) -> Option<(usize, usize)> {
        for &(a, b) in &model.self_pairs {
            let ((ca, ra), (cb, rb)) = (self.bounds[a], self.bounds[b]);
            let reach = ra + rb;
            if (ca - cb).norm_squared() >= reach * reach {
                continue;
            }
            let (centers_a, radii_a) = self.link(a);
            let (centers_b, radii_b) = self.link(b);
            for (pa, qa) in centers_a.iter().zip(radii_a) {
                for (pb, qb) in centers_b.iter().zip(radii_b) {
                    let reach = qa + qb;
                    if (pa - pb).norm_squared() < reach * reach {
                        return Some((a, b));
                    }
                }
            }
        }
        None
    }
}
