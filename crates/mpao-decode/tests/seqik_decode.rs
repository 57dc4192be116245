//! SeqIK and the world-free plan metric on a drawer pull and a door swing.

use mpao_decode::builtin::{panda_door, panda_drawer, DecodeProblem};
use mpao_decode::{
    seqik, waypoint_states, CheckMode, IkParams, IkSolver, NoCollisions, PlanChecker, PlanFailure,
    PlanTolerances, SeqIkParams, StateValidator, StateViolation, TaskPath, DEFAULT_SUBSTEPS,
};
use mpao_robot::{panda, KinematicsData, SerialChain};

fn decode(chain: &SerialChain, problem: &DecodeProblem) -> Vec<f64> {
    decode_with(chain, problem, SeqIkParams::default())
}

fn decode_with(chain: &SerialChain, problem: &DecodeProblem, params: SeqIkParams) -> Vec<f64> {
    let mut solver = IkSolver::new(chain, IkParams::default());
    let mut trajectory = Vec::new();
    let waypoints = problem.path.waypoints(problem.waypoints);
    seqik(
        &mut solver,
        &params,
        &problem.theta0,
        &waypoints,
        &mut trajectory,
    )
    .expect("SeqIK from the built-in θ0 decodes");
    trajectory
}

fn evaluate(
    chain: &SerialChain,
    trajectory: &[f64],
    path: &TaskPath,
    v: &mut impl StateValidator,
) -> mpao_decode::PlanEvaluation {
    PlanChecker::new(chain, PlanTolerances::default()).check(
        trajectory,
        path,
        v,
        CheckMode::Exhaustive,
    )
}

#[test]
fn drawer_and_door_decode_into_plans_that_pass_the_metric() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    for problem in [panda_drawer(), panda_door()] {
        let path = problem.path.clone();
        let trajectory = decode(&chain, &problem);
        assert_eq!(trajectory.len(), (9 * DEFAULT_SUBSTEPS + 1) * 7);
        let eval = evaluate(&chain, &trajectory, &path, &mut NoCollisions);
        assert!(eval.is_success(), "{eval:?}");
        assert!(eval.states > 10);
        assert!(eval.max_translation_deviation < 0.01 && eval.goal_translation_error < 1e-5);
        // Every decoded state, substeps included, sits on the task path at its own parameter
        // (the substep targets are on the path, and IK converges to 1e-5 m / 1e-5 rad).
        let mut data = KinematicsData::new(&chain);
        let states = trajectory.len() / 7;
        for (i, q) in trajectory.chunks(7).enumerate() {
            chain.forward_kinematics(&mut data, q);
            let want = path.pose_at(path.end() * i as f64 / (states - 1) as f64);
            let got = data.tip();
            assert!(
                (got.translation.vector - want.translation.vector).norm() < 2e-5,
                "state {i}"
            );
            let turn = mpao_robot::pose::rotation_angle_between(
                got.rotation.matrix(),
                want.rotation.matrix(),
            );
            assert!(turn < 2e-5, "state {i}: {turn:e} rad");
        }
        // The states picked out at the waypoints reach the waypoints themselves.
        let at_waypoints = waypoint_states(&trajectory, 7, DEFAULT_SUBSTEPS);
        assert_eq!(at_waypoints.len(), 10 * 7);
        for (k, (q, want)) in at_waypoints
            .chunks(7)
            .zip(problem.path.waypoints(10))
            .enumerate()
        {
            chain.forward_kinematics(&mut data, q);
            let got = data.tip();
            assert!(
                (got.translation.vector - want.translation.vector).norm() < 2e-5,
                "waypoint {k}"
            );
        }
    }
}

#[test]
fn substeps_bring_a_door_plan_closer_to_its_arc() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let problem = panda_door();
    let deviation = |substeps: usize| {
        let params = SeqIkParams {
            substeps,
            ..SeqIkParams::default()
        };
        let trajectory = decode_with(&chain, &problem, params);
        assert_eq!(trajectory.len(), (9 * substeps + 1) * 7);
        let eval = evaluate(&chain, &trajectory, &problem.path, &mut NoCollisions);
        eval.max_translation_deviation
            .max(eval.max_rotation_deviation)
    };
    let (plain, sub3) = (deviation(1), deviation(3));
    // Joint-space chords deviate quadratically in their length: a third of the step, about a
    // ninth of the deviation (allow for the IK's own 1e-5 and the nonlinearity).
    assert!(sub3 < plain / 4.0, "substeps 1: {plain}, 3: {sub3}");
}

#[test]
fn interpolation_that_leaves_the_path_fails_with_the_state_index() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let problem = panda_drawer();
    let path = problem.path.clone();
    let trajectory = decode(&chain, &problem);
    // Keep only the first and last waypoints: the straight joint-space line between them bows off
    // the drawer's line.
    let mut sparse = trajectory[..7].to_vec();
    sparse.extend_from_slice(&trajectory[trajectory.len() - 7..]);
    let eval = evaluate(&chain, &sparse, &path, &mut NoCollisions);
    match eval.failure {
        Some(PlanFailure::PathDeviation {
            state, translation, ..
        }) => {
            assert!(state > 0);
            assert!(translation > 0.01 || eval.max_rotation_deviation > 0.01);
        }
        other => panic!("expected a path deviation, got {other:?}"),
    }
    assert!(
        eval.goal_translation_error < 1e-5,
        "the goal itself is still reached"
    );
}

/// Rejects states whose joint 1 exceeds a threshold: a stand-in obstacle.
struct Joint1Wall(f64);
impl StateValidator for Joint1Wall {
    fn check_state(
        &mut self,
        _: usize,
        q: &[f64],
        _: &mpao_robot::KinematicsData,
        _: f64,
    ) -> Result<(), StateViolation> {
        if q[0] > self.0 {
            Err(StateViolation::SceneCollision)
        } else {
            Ok(())
        }
    }
}

#[test]
fn validity_hook_failures_are_reported_with_the_first_state() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let problem = panda_door();
    let path = problem.path.clone();
    let trajectory = decode(&chain, &problem);
    let q1: Vec<f64> = trajectory.chunks(7).map(|q| q[0]).collect();
    let mid = (q1.iter().cloned().fold(f64::MIN, f64::max)
        + q1.iter().cloned().fold(f64::MAX, f64::min))
        / 2.0;
    let wall = if q1[0] < mid { mid } else { f64::MAX };
    let eval = evaluate(&chain, &trajectory, &path, &mut Joint1Wall(wall));
    if wall < f64::MAX {
        assert!(
            matches!(eval.failure, Some(PlanFailure::InvalidState { violation: StateViolation::SceneCollision, state }) if state > 0),
            "{eval:?}"
        );
    }
    let eval = evaluate(&chain, &trajectory, &path, &mut Joint1Wall(-10.0));
    assert!(
        matches!(
            eval.failure,
            Some(PlanFailure::InvalidState { state: 0, .. })
        ),
        "{eval:?}"
    );
}

#[test]
fn seqik_reports_the_first_unreachable_waypoint() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    // A drawer pulled 2 m: the far waypoints are out of reach.
    let path = match panda_drawer().path {
        TaskPath::Line {
            start, direction, ..
        } => TaskPath::Line {
            start,
            direction: -direction,
            length: 2.0,
        },
        _ => unreachable!(),
    };
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut trajectory = Vec::new();
    let theta0 = mpao_decode::builtin::PANDA_REACH_FORWARD;
    let err = seqik(
        &mut solver,
        &SeqIkParams::default(),
        &theta0,
        &path.waypoints(10),
        &mut trajectory,
    )
    .unwrap_err();
    assert!(err.waypoint > 0 && err.waypoint < 10, "{err:?}");
    // Every waypoint before it was reached, with its substeps; the failing interval stopped early.
    let states = trajectory.len() / 7;
    let reached = 1 + (err.waypoint - 1) * DEFAULT_SUBSTEPS;
    assert!(
        states >= reached && states < reached + DEFAULT_SUBSTEPS,
        "{states} states"
    );
    assert!(err.position_error > 1e-5);
}
