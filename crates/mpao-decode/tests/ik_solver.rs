//! IK against closed-form ground truth: targets are FK of random in-limit configurations.

mod common;

use mpao_decode::{IkFailure, IkParams, IkSolver};
use mpao_robot::pose::Pose;
use mpao_robot::{panda, KinematicsData};
use nalgebra::{Rotation3, Translation3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn targets(n: usize, seed: u64) -> Vec<Pose> {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut data = KinematicsData::new(&chain);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            chain.forward_kinematics(&mut data, &common::random_config(&chain, &mut rng));
            *data.tip()
        })
        .collect()
}

#[test]
fn cold_ik_converges_on_random_reachable_poses_within_limits() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let params = IkParams {
        restarts: 50,
        ..IkParams::default()
    };
    let mut solver = IkSolver::new(&chain, params);
    let mut data = KinematicsData::new(&chain);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let goals = targets(300, 2);
    let mut converged = 0;
    for goal in &goals {
        let report = solver.solve_cold(goal, &mut rng);
        if report.converged() {
            converged += 1;
            assert!(chain.within_limits(solver.solution()));
            // Independent re-check of the returned configuration.
            chain.forward_kinematics(&mut data, solver.solution());
            let dp = (data.tip().translation.vector - goal.translation.vector).norm();
            let dr = mpao_robot::pose::rotation_angle_between(
                data.tip().rotation.matrix(),
                goal.rotation.matrix(),
            );
            assert!(dp <= 1e-5 && dr <= 1e-5, "{dp:e} {dr:e}");
            assert!((report.position_error - dp).abs() < 1e-12);
        }
    }
    // The full 1000-pose figure is measured by `cargo bench -p mpao-decode`; 300 keeps tests quick.
    assert!(converged >= 299, "{converged}/300 converged");
}

#[test]
fn warm_ik_from_a_nearby_seed_converges_in_few_iterations() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut data = KinematicsData::new(&chain);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..100 {
        let mut q = common::random_config(&chain, &mut rng);
        // Keep away from the limits so the 0.05 rad offset stays inside them.
        for (v, j) in q.iter_mut().zip(chain.joints()) {
            *v = v.clamp(j.lower + 0.1, j.upper - 0.1);
        }
        chain.forward_kinematics(&mut data, &q);
        let goal = *data.tip();
        let seed: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
        let report = solver.solve(&goal, &seed, &mut rng);
        assert!(report.converged(), "{report:?}");
        assert!(report.iterations <= 10, "{report:?}");
    }
}

#[test]
fn unreachable_pose_fails_with_a_reason_and_never_leaves_the_limits() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut solver = IkSolver::new(
        &chain,
        IkParams {
            restarts: 3,
            ..IkParams::default()
        },
    );
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let far = Pose::from_parts(Translation3::new(2.0, 0.0, 0.5), Rotation3::identity());
    let report = solver.solve_cold(&far, &mut rng);
    assert!(!report.converged());
    assert!(report.position_error > 0.9, "{report:?}");
    // 2 m out is beyond the sphere the Panda's tip cannot leave: named so, not iterated.
    assert_eq!(report.failure, Some(IkFailure::Unreachable));
    assert!(chain.within_limits(solver.solution()));
}

#[test]
fn non_finite_input_is_reported_not_solved() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut nan_target = Pose::identity();
    nan_target.translation.x = f64::NAN;
    let report = solver.solve(&nan_target, &panda::READY, &mut rng);
    assert_eq!(report.failure, Some(IkFailure::NonFiniteInput));
    let mut seed = panda::READY;
    seed[3] = f64::INFINITY;
    let report = solver.solve(&Pose::identity(), &seed, &mut rng);
    assert_eq!(report.failure, Some(IkFailure::NonFiniteInput));
}

#[test]
fn same_rng_seed_gives_the_same_cold_solution() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let goal = targets(1, 9)[0];
    let solve = || {
        let mut solver = IkSolver::new(
            &chain,
            IkParams {
                restarts: 20,
                ..IkParams::default()
            },
        );
        let mut rng = ChaCha8Rng::seed_from_u64(77);
        solver.solve_cold(&goal, &mut rng);
        solver.solution().to_vec()
    };
    assert_eq!(solve(), solve());
}

/// Σ ((q − mid) / half-range)² over the joints: 0 at the middle of every range, 7 at the limits.
fn limit_cost(chain: &mpao_robot::SerialChain, q: &[f64]) -> f64 {
    chain
        .joints()
        .iter()
        .zip(q)
        .map(|(j, v)| {
            let half = 0.5 * (j.upper - j.lower);
            ((v - 0.5 * (j.upper + j.lower)) / half).powi(2)
        })
        .sum()
}

#[test]
fn joint_centering_keeps_the_pose_primary_and_moves_the_redundancy_toward_the_middle() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut plain = IkSolver::new(&chain, IkParams::default());
    let mut centred = IkSolver::new(&chain, IkParams::default());
    centred.set_joint_centering(0.2);
    let mut zero = IkSolver::new(&chain, IkParams::default());
    zero.set_joint_centering(0.0);
    let mut data = KinematicsData::new(&chain);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut both, mut lower) = (0, 0);
    for _ in 0..200 {
        // A seed near the limits, a target a few centimetres from the seed's own pose: the
        // plain step stays near the seed's joints, the centred one drifts inward.
        let seed = common::random_config(&chain, &mut rng);
        chain.forward_kinematics(&mut data, &seed);
        let target = Translation3::new(0.03, -0.02, 0.02) * *data.tip();
        let a = plain.solve(&target, &seed, &mut rng);
        let b = centred.solve(&target, &seed, &mut rng);
        let c = zero.solve(&target, &seed, &mut rng);
        // Gain 0 is the plain step, bit for bit.
        assert_eq!(c, a);
        assert_eq!(zero.solution(), plain.solution());
        if a.converged() && b.converged() {
            both += 1;
            assert!(chain.within_limits(centred.solution()));
            chain.forward_kinematics(&mut data, centred.solution());
            let dp = (data.tip().translation.vector - target.translation.vector).norm();
            assert!(dp <= 1e-5, "{dp:e}");
            if limit_cost(&chain, centred.solution()) < limit_cost(&chain, plain.solution()) {
                lower += 1;
            }
        }
    }
    assert!(both >= 150, "{both}/200 converged both ways");
    assert!(
        lower * 10 >= both * 9,
        "centred nearer the middle in {lower}/{both}"
    );
}

#[test]
fn a_target_beyond_the_chains_reach_is_called_unreachable_without_iterating() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let (centre, radius) = mpao_robot::reach::reach_bound(&chain);
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut far = Pose::identity();
    far.translation = Translation3::new(3.0, 0.0, 0.5);
    let report = solver.solve_cold(&far, &mut rng);
    assert_eq!(report.failure, Some(IkFailure::Unreachable));
    assert_eq!(report.iterations, 0);
    // The error reported is the gap between the target and the reach sphere.
    let gap = (far.translation.vector - centre).norm() - radius;
    assert!(
        (report.position_error - gap).abs() < 1e-12 && gap > 1.0,
        "{report:?}"
    );
    // Every reachable pose lies inside the sphere, so none is called unreachable.
    for t in targets(200, 9) {
        let r = solver.solve_cold(&t, &mut rng);
        assert_ne!(r.failure, Some(IkFailure::Unreachable));
    }
}
