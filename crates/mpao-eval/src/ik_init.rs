//! The "IK initialization" baseline (paper §V-B): solve IK for the base position, heading and arm
//! configuration that reach the first waypoint, then run SeqIK from that arm configuration with
//! the base fixed. Each try is one IK solve from a random seed.
//!
//! The base is modelled as a planar chain in front of the robot's arm — prismatic x, prismatic y
//! (±1.5 m around the handle) and a heading joint — mounted at one of Θ's heights, drawn per try.

use mpao_check::{Candidate, Robot};
use mpao_decode::{IkParams, IkSolver};
use mpao_robot::{Pose, RobotError, SerialChain};
use mpao_world::ArticulatedObject;
use nalgebra::{Translation3, Vector3};
use rand::Rng;

/// Half-width of the base's x/y range around the handle (m).
pub const BASE_RANGE: f64 = 1.5;

/// `robot`'s URDF with a planar mobile base (x, y, heading) under its chain's root, mounted at
/// `height`.
// The heading limit is the URDF's 3.14159265 that the baseline's results were made with, not π.
#[allow(clippy::approx_constant)]
pub fn mobile_urdf(robot: &Robot, height: f64) -> Result<String, RobotError> {
    mpao_robot::mobile::with_planar_base(
        &robot.urdf,
        &robot.file.root,
        mpao_robot::mobile::BaseNames {
            root: "mobile_world",
            prefix: "mobile",
        },
        mpao_robot::mobile::BaseRange {
            translation: BASE_RANGE,
            heading: 3.14159265,
            mount_height: height,
        },
    )
}

/// IK over base and arm for one object.
pub struct MobileIk {
    chains: Vec<SerialChain>,
    heights: [f64; 4],
    handle: Vector3<f64>,
    /// The first waypoint relative to the point on the floor under the handle.
    first: Pose,
}

impl MobileIk {
    /// Prepares `robot`'s mobile chains (one per height of Θ, `heights`) for `object`, whose
    /// first waypoint in the scene frame is `first_waypoint`.
    pub fn new(
        robot: &Robot,
        heights: [f64; 4],
        object: &ArticulatedObject,
        first_waypoint: &Pose,
    ) -> Result<Self, RobotError> {
        let chains = heights
            .iter()
            .map(|&h| {
                SerialChain::from_urdf_str(
                    &mobile_urdf(robot, h)?,
                    Some("mobile_world"),
                    &robot.file.tip,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let handle = Vector3::new(object.handle.position.x, object.handle.position.y, 0.0);
        Ok(Self {
            chains,
            heights,
            handle,
            first: Translation3::from(-handle) * first_waypoint,
        })
    }

    /// One try: a random height and a random seed; the candidate if IK converged.
    pub fn propose(&self, rng: &mut impl Rng) -> Option<Candidate> {
        let h = rng.random_range(0..self.heights.len());
        let chain = &self.chains[h];
        let mut solver = IkSolver::new(
            chain,
            IkParams {
                restarts: 0,
                ..IkParams::default()
            },
        );
        let report = solver.solve_cold(&self.first, rng);
        if !report.converged() {
            return None;
        }
        let q = solver.solution();
        Some(Candidate {
            x: self.handle.x + q[0],
            y: self.handle.y + q[1],
            height: self.heights[h],
            yaw: q[2],
            arm: q[3..].to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mobile_chain_reaches_what_the_candidate_reaches() {
        // FK of the mobile chain at (x, y, heading, arm) equals the Panda's FK from that base.
        let robot = Robot::panda().unwrap();
        let chain = SerialChain::from_urdf_str(
            &mobile_urdf(&robot, 0.5).unwrap(),
            Some("mobile_world"),
            &robot.file.tip,
        )
        .unwrap();
        let arm_chain = robot.chain.clone();
        assert_eq!(chain.dof(), 10);
        let q = [0.3, -0.4, 0.7, 0.1, -0.5, 0.2, -2.0, 0.3, 1.6, 0.4];
        let mut data = mpao_robot::KinematicsData::new(&chain);
        chain.forward_kinematics(&mut data, &q);
        let mut arm = mpao_robot::KinematicsData::new(&arm_chain);
        arm_chain.forward_kinematics(&mut arm, &q[3..]);
        let c = Candidate {
            x: 0.3,
            y: -0.4,
            height: 0.5,
            yaw: 0.7,
            arm: q[3..].to_vec(),
        };
        let expect = c.scene_from_base() * arm.tip();
        let got = data.tip();
        assert!((got.translation.vector - expect.translation.vector).norm() < 1e-12);
        assert!((got.rotation.matrix() - expect.rotation.matrix()).norm() < 1e-12);
    }
}

#[cfg(test)]
mod propose_tests {
    use super::*;
    use mpao_world::{ArticulationType, Category, Face, Handle, PartShape};
    use rand::SeedableRng;

    #[test]
    fn proposals_reach_the_first_waypoint_from_their_base() {
        let face = Face {
            center: Vector3::new(1.4, 0.2, 0.7),
            width: 0.5,
            height: 0.2,
            normal: -Vector3::x(),
            up: Vector3::z(),
        };
        let object = ArticulatedObject {
            id: "t_o000".into(),
            category: Category::Drawer,
            articulation: ArticulationType::Prismatic,
            hinge_side: None,
            hinge_offset: None,
            direction: None,
            handle: Handle {
                position: face.center + face.normal * 0.035,
                direction: face.right(),
            },
            face,
            axis: None,
            range: 0.35,
            part: PartShape::Box { depth: 0.45 },
        };
        let first = object.scene_from_grasp();
        let robot = Robot::panda().unwrap();
        let heights = robot.file.mount_heights_m;
        let ik = MobileIk::new(&robot, heights, &object, &first).unwrap();
        let arm = robot.chain.clone();
        let mut data = mpao_robot::KinematicsData::new(&arm);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let found: Vec<Candidate> = (0..20).filter_map(|_| ik.propose(&mut rng)).collect();
        assert!(
            found.len() >= 5,
            "only {} of 20 IK solves converged",
            found.len()
        );
        for c in &found {
            assert!(heights.contains(&c.height));
            assert!(arm.within_limits(&c.arm));
            arm.forward_kinematics(&mut data, &c.arm);
            let tip = c.scene_from_base() * data.tip();
            assert!((tip.translation.vector - first.translation.vector).norm() < 1e-4);
        }
    }
}
