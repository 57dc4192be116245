//! Whole-body SeqIK: the base's planar motion (x, y, heading) joins the arm's joints in the IK of
//! every waypoint and substep, so a plan may back the base up or turn it while the hand pulls.
//!
//! The whole-body chain's root is the arm's base frame at θ0 (at the mount height, which stays
//! fixed); its first three joints move the base in that frame (x forward, y left, heading about
//! z), then come the arm's joints. A state is `[dx, dy, dheading, q1 … qn]`, θ0 is
//! `[0, 0, 0, θ0_arm]`.
//!
//! **Weighting.** Each IK step is the weighted least-norm step: it minimises `Σ wᵢ Δqᵢ²` among
//! the steps that reduce the pose error, with weight 1 per rad² for the arm's joints,
//! [`BASE_TRANSLATION_WEIGHT`] per m² for the base's x and y and [`BASE_HEADING_WEIGHT`] per rad²
//! for its heading. A base move of 1 cm then costs what a 0.1 rad arm move costs, so the arm does
//! most of the work wherever it can (the base takes a small share of every step), and the base
//! takes over when arm joints are pinned at their limits or the hand would leave the arm's reach. Why weights and not a second stage (arm first, base when the
//! arm fails): the weighted step blends the two continuously, so the base never jumps and the
//! arm never has to reach its limit before the base helps.
//!
//! **Speed bounds.** Between consecutive IK targets (a waypoint or a substep) the base moves at
//! most [`MAX_BASE_STEP`] m along each axis of its start frame and [`MAX_HEADING_STEP`] rad in
//! heading: the IK keeps those joints in that interval around the previous state.

use mpao_robot::mobile::{with_planar_base, BaseNames, BaseRange};
use mpao_robot::{Pose, RobotError, SerialChain};
use nalgebra::{Rotation3, Translation3, Vector3};

use crate::ik::IkSolver;
use crate::seqik::{seqik_with, SeqIkFailure, SeqIkParams};

/// How the base moves during execution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseMotion {
    /// The base stands still at θ0 (the paper).
    #[default]
    Fixed,
    /// The base translates and turns freely in the plane (holonomic) as the weighting says.
    Holonomic,
}

impl BaseMotion {
    /// Whether this is the paper's fixed base (files omit the field then, so their bytes are
    /// those of files made before base motion existed).
    pub fn is_fixed(&self) -> bool {
        *self == Self::Fixed
    }

    /// The name files and command lines use.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Holonomic => "holonomic",
        }
    }
}

/// Joints the base adds in front of the arm.
pub const BASE_DOF: usize = 3;
/// Weight of the base's x and y motion in each IK step (per m², the arm's joints 1 per rad²).
pub const BASE_TRANSLATION_WEIGHT: f64 = 100.0;
/// Weight of the base's heading motion (per rad²).
pub const BASE_HEADING_WEIGHT: f64 = 25.0;
/// Largest base move along x or y between consecutive IK targets (m).
pub const MAX_BASE_STEP: f64 = 0.05;
/// Largest base turn between consecutive IK targets (rad).
pub const MAX_HEADING_STEP: f64 = 0.1;
/// How far the base may go from θ0's base over a whole plan, per axis (m).
pub const BASE_REACH: f64 = 1.5;

/// Names of the whole-body chain's root and base joints.
const NAMES: BaseNames = BaseNames {
    root: "whole_body_start",
    prefix: "whole_body_base",
};

/// The whole-body chain of an arm given by its URDF text, root link and tip link.
pub fn whole_body_chain(
    arm_urdf: &str,
    arm_root: &str,
    tip_link: &str,
) -> Result<SerialChain, RobotError> {
    let urdf = with_planar_base(
        arm_urdf,
        arm_root,
        NAMES,
        BaseRange {
            translation: BASE_REACH,
            heading: std::f64::consts::PI,
            mount_height: 0.0,
        },
    )?;
    SerialChain::from_urdf_str(&urdf, Some(NAMES.root), tip_link)
}

/// The whole-body chain of the built-in Panda when `motion` moves the base (`None`: fixed).
pub fn panda_chain(motion: BaseMotion) -> Result<Option<SerialChain>, RobotError> {
    match motion {
        BaseMotion::Fixed => Ok(None),
        BaseMotion::Holonomic => whole_body_chain(
            mpao_robot::panda::URDF,
            "panda_link0",
            mpao_robot::panda::TCP_LINK,
        )
        .map(Some),
    }
}

/// The step weights of a whole-body chain with `arm_dof` arm joints.
pub fn joint_weights(arm_dof: usize) -> Vec<f64> {
    let mut w = vec![
        BASE_TRANSLATION_WEIGHT,
        BASE_TRANSLATION_WEIGHT,
        BASE_HEADING_WEIGHT,
    ];
    w.resize(BASE_DOF + arm_dof, 1.0);
    w
}

/// Where the base of state `q` has moved, in θ0's base frame: `start_from_base`.
pub fn start_from_base(q: &[f64]) -> Pose {
    Pose::from_parts(
        Translation3::new(q[0], q[1], 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), q[2]),
    )
}

/// SeqIK over base and arm from θ0 (`theta0_arm`, the base at θ0's pose), with the weighting and
/// speed bounds above; `solver` must run on a [`whole_body_chain`] (its weights are set here).
/// `trajectory` receives whole-body states.
pub fn seqik_whole_body(
    solver: &mut IkSolver<'_>,
    params: &SeqIkParams,
    theta0_arm: &[f64],
    start_from_waypoints: &[Pose],
    trajectory: &mut Vec<f64>,
) -> Result<(), SeqIkFailure> {
    let dof = solver.chain().dof();
    solver.set_joint_weights(&joint_weights(dof - BASE_DOF));
    let mut theta0 = vec![0.0; BASE_DOF];
    theta0.extend_from_slice(theta0_arm);
    let steps = [MAX_BASE_STEP, MAX_BASE_STEP, MAX_HEADING_STEP];
    seqik_with(
        solver,
        params,
        &theta0,
        start_from_waypoints,
        trajectory,
        &mut |solver, start| {
            let from: [f64; BASE_DOF] = match start {
                Some(q) => [q[0], q[1], q[2]],
                None => {
                    let q = solver.solution();
                    [q[0], q[1], q[2]]
                }
            };
            for (i, (v, step)) in from.iter().zip(steps).enumerate() {
                solver.narrow_bounds(i, v - step, v + step);
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::IkParams;
    use crate::plan_check::{CheckMode, NoCollisions, PlanChecker, PlanTolerances};
    use crate::seqik::seqik;
    use crate::task_path::TaskPath;
    use mpao_robot::{panda, KinematicsData};

    fn chains() -> (SerialChain, SerialChain) {
        let arm = panda::chain(panda::TCP_LINK).unwrap();
        let body = whole_body_chain(panda::URDF, "panda_link0", panda::TCP_LINK).unwrap();
        (arm, body)
    }

    #[test]
    fn the_chain_is_the_arm_behind_a_planar_base() {
        let (arm, body) = chains();
        assert_eq!(body.dof(), arm.dof() + BASE_DOF);
        let q = [0.2, -0.3, 0.6, 0.1, -0.5, 0.2, -2.0, 0.3, 1.6, 0.4];
        let (mut a, mut b) = (KinematicsData::new(&arm), KinematicsData::new(&body));
        arm.forward_kinematics(&mut a, &q[3..]);
        body.forward_kinematics(&mut b, &q);
        let expect = start_from_base(&q) * a.tip();
        assert!((b.tip().translation.vector - expect.translation.vector).norm() < 1e-12);
        assert!((b.tip().rotation.matrix() - expect.rotation.matrix()).norm() < 1e-12);
    }

    /// The hand, at the ready pose's grasp, turns 90° about a vertical hinge 0.8 m to its left:
    /// at 90° the grasp is 1.1 m in front of the base, beyond the Panda's reach (0.855 m), so no
    /// fixed base opens it.
    fn wide_door(arm: &SerialChain) -> (TaskPath, Vec<f64>) {
        let ready = panda::READY.to_vec();
        let mut data = KinematicsData::new(arm);
        arm.forward_kinematics(&mut data, &ready);
        let start = *data.tip();
        let hinge = start.translation.vector + Vector3::new(0.0, 0.8, 0.0);
        let path = TaskPath::Arc {
            start,
            axis_point: hinge,
            axis_direction: Vector3::z_axis(),
            angle: std::f64::consts::FRAC_PI_2,
        };
        (path, ready)
    }

    #[test]
    fn a_door_beyond_the_arms_reach_opens_only_with_base_motion() {
        let (arm, body) = chains();
        let (path, ready) = wide_door(&arm);
        let waypoints = path.waypoints(10);
        let params = SeqIkParams::default();
        let mut fixed = IkSolver::new(&arm, IkParams::default());
        let mut trajectory = Vec::new();
        let result = seqik(&mut fixed, &params, &ready, &waypoints, &mut trajectory);
        assert!(result.is_err(), "a fixed base reached every waypoint");
        let mut solver = IkSolver::new(&body, IkParams::default());
        seqik_whole_body(&mut solver, &params, &ready, &waypoints, &mut trajectory)
            .expect("the whole body reaches every waypoint");
        let mut checker = PlanChecker::new(&body, PlanTolerances::default());
        let eval = checker.check(
            &trajectory,
            &path,
            &mut NoCollisions,
            CheckMode::FirstFailure,
        );
        assert!(eval.failure.is_none(), "{:?}", eval.failure);
        // The base moved, within the speed bounds between consecutive states.
        let states: Vec<&[f64]> = trajectory.chunks(body.dof()).collect();
        let last = states.last().unwrap();
        assert!(
            last[0].hypot(last[1]) > 0.1,
            "the base barely moved: {last:?}"
        );
        for pair in states.windows(2) {
            assert!((pair[1][0] - pair[0][0]).abs() <= MAX_BASE_STEP + 1e-12);
            assert!((pair[1][1] - pair[0][1]).abs() <= MAX_BASE_STEP + 1e-12);
            assert!((pair[1][2] - pair[0][2]).abs() <= MAX_HEADING_STEP + 1e-12);
        }
    }

    #[test]
    fn the_base_stays_still_where_the_arm_can_do_the_job() {
        // A 0.3 m drawer pull from the ready pose: well within reach, no joint near its limit.
        let (arm, body) = chains();
        let ready = panda::READY.to_vec();
        let mut data = KinematicsData::new(&arm);
        arm.forward_kinematics(&mut data, &ready);
        let start = *data.tip();
        let path = TaskPath::Line {
            start,
            direction: -Vector3::x_axis(),
            length: 0.2,
        };
        let mut solver = IkSolver::new(&body, IkParams::default());
        let mut trajectory = Vec::new();
        seqik_whole_body(
            &mut solver,
            &SeqIkParams::default(),
            &ready,
            &path.waypoints(10),
            &mut trajectory,
        )
        .unwrap();
        let base_travel: f64 = trajectory
            .chunks(body.dof())
            .map(|q| q[0].hypot(q[1]))
            .fold(0.0, f64::max);
        let heading: f64 = trajectory
            .chunks(body.dof())
            .map(|q| q[2].abs())
            .fold(0.0, f64::max);
        // The arm does most of a 0.2 m pull; the base takes the small share the weights give it.
        assert!(base_travel < 0.2 * 0.15, "the base moved {base_travel} m");
        assert!(heading < 0.01, "the base turned {heading} rad");
    }

    #[test]
    fn one_step_is_the_weighted_least_norm_step() {
        // From a bent configuration, a 1 mm target: one IK iteration must be the step of least
        // Σ wᵢ Δqᵢ² that reaches it, computed here independently with an SVD pseudo-inverse of
        // J W^-1/2 (closed form: Δq = W^-1/2 (J W^-1/2)⁺ e).
        let (_, body) = chains();
        let q0 = [0.0, 0.0, 0.0, 0.2, -0.4, 0.1, -2.1, 0.2, 1.8, 0.6];
        let mut data = KinematicsData::new(&body);
        body.fk_and_jacobian(&mut data, &q0);
        let target = Pose::from_parts(
            Translation3::from(data.tip().translation.vector + Vector3::new(-0.001, 0.0005, 0.0)),
            data.tip().rotation,
        );
        let e = crate::ik::pose_error(data.tip(), &target);
        let w = joint_weights(7);
        let mut scaled = data.jacobian().clone();
        for (i, mut column) in scaled.column_iter_mut().enumerate() {
            column /= w[i].sqrt();
        }
        let step = scaled.svd(true, true).pseudo_inverse(1e-12).unwrap() * e;
        let expected: Vec<f64> = step.iter().zip(&w).map(|(s, w)| s / w.sqrt()).collect();
        let mut solver = IkSolver::new(
            &body,
            IkParams {
                max_iterations: 1,
                ..IkParams::default()
            },
        );
        solver.set_joint_weights(&w);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        solver.solve(&target, &q0, &mut rng);
        let got: Vec<f64> = solver
            .solution()
            .iter()
            .zip(&q0)
            .map(|(a, b)| a - b)
            .collect();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let diff: Vec<f64> = got.iter().zip(&expected).map(|(a, b)| a - b).collect();
        assert!(
            norm(&diff) < 1e-2 * norm(&expected),
            "step {got:?}, closed form {expected:?}"
        );
        // The base's share is real but small: it moves, less than the hand.
        assert!(
            got[0].abs() > 1e-6 && got[0].hypot(got[1]) < 0.5e-3,
            "{got:?}"
        );
    }

    #[test]
    fn unit_weights_leave_ik_unchanged() {
        let arm = panda::chain(panda::TCP_LINK).unwrap();
        let (path, ready) = wide_door(&arm);
        let target = path.pose_at(0.3);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        let mut a = IkSolver::new(&arm, IkParams::default());
        let mut b = IkSolver::new(&arm, IkParams::default());
        b.set_joint_weights(&[1.0; 7]);
        let ra = a.solve(&target, &ready, &mut rng);
        let rb = b.solve(&target, &ready, &mut rng);
        assert_eq!(ra, rb);
        assert_eq!(a.solution(), b.solution());
    }
}
