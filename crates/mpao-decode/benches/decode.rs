//! IK and SeqIK speed: cold IK over random reachable Panda poses from random seeds, warm IK from
//! a seed 0.05 rad away, and SeqIK of the built-in 10-waypoint drawer pull and door swing (the
//! paper's one solve per waypoint, and the default 3 per interval).

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_decode::builtin::{panda_door, panda_drawer};
use mpao_decode::{
    seqik, CheckMode, IkParams, IkSolver, NoCollisions, PlanChecker, PlanTolerances, SeqIkParams,
    DEFAULT_SUBSTEPS,
};
use mpao_robot::pose::Pose;
use mpao_robot::{panda, KinematicsData, SerialChain};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn random_config(chain: &SerialChain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect()
}

/// 1000 reachable targets (FK of random in-limit configurations) with the configurations.
fn reachable_targets(chain: &SerialChain) -> Vec<(Pose, Vec<f64>)> {
    let mut data = KinematicsData::new(chain);
    let mut rng = ChaCha8Rng::seed_from_u64(1000);
    (0..1000)
        .map(|_| {
            let q = random_config(chain, &mut rng);
            chain.forward_kinematics(&mut data, &q);
            (*data.tip(), q)
        })
        .collect()
}

fn bench_ik(c: &mut Criterion) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let targets = reachable_targets(&chain);
    let cold = IkParams {
        restarts: 100,
        ..IkParams::default()
    };

    // One pass over all 1000 targets for the success rate and the per-solve median.
    let mut solver = IkSolver::new(&chain, cold);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut times = Vec::with_capacity(targets.len());
    let mut converged = 0;
    for (goal, _) in &targets {
        let start = std::time::Instant::now();
        let report = solver.solve_cold(goal, &mut rng);
        times.push(start.elapsed().as_secs_f64() * 1e6);
        if report.converged() && chain.within_limits(solver.solution()) {
            converged += 1;
        }
    }
    times.sort_by(f64::total_cmp);
    eprintln!(
        "cold IK over 1000 random reachable poses: {converged}/1000 converged to 1e-5 m / 1e-5 rad \
         within limits; median {:.1} µs, p90 {:.1} µs, p99 {:.1} µs",
        times[500], times[900], times[990]
    );

    let mut i = 0;
    c.bench_function("ik_cold_random_reachable", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(solver.solve_cold(&targets[i].0, &mut rng))
        })
    });

    let warm = IkParams::default();
    let mut warm_solver = IkSolver::new(&chain, warm);
    let seeds: Vec<Vec<f64>> = targets
        .iter()
        .map(|(_, q)| {
            let mut s: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
            chain.clamp_to_limits(&mut s);
            s
        })
        .collect();
    c.bench_function("ik_warm_seed_0.05rad", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(warm_solver.solve(&targets[i].0, &seeds[i], &mut rng))
        })
    });
}

fn bench_seqik(c: &mut Criterion) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut checker = PlanChecker::new(&chain, PlanTolerances::default());
    let mut trajectory = Vec::new();
    for problem in [panda_drawer(), panda_door()] {
        let waypoints = problem.path.waypoints(problem.waypoints);
        // The paper's SeqIK (one IK solve per waypoint), then the default with its substeps; the
        // plan checked below is the default's.
        for (label, substeps) in [("", 1), ("_substeps3", DEFAULT_SUBSTEPS)] {
            let params = SeqIkParams {
                substeps,
                ..SeqIkParams::default()
            };
            c.bench_function(
                &format!("seqik_{}_10_waypoints{label}", problem.name),
                |b| {
                    b.iter(|| {
                        seqik(
                            &mut solver,
                            &params,
                            &problem.theta0,
                            &waypoints,
                            &mut trajectory,
                        )
                        .unwrap();
                        black_box(trajectory.len())
                    })
                },
            );
        }
        c.bench_function(&format!("plan_check_world_free_{}", problem.name), |b| {
            b.iter(|| {
                black_box(checker.check(
                    &trajectory,
                    &problem.path,
                    &mut NoCollisions,
                    CheckMode::FirstFailure,
                ))
            })
        });
    }
}

criterion_group!(benches, bench_ik, bench_seqik);
criterion_main!(benches);
