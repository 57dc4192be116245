//! The ladder's vertex sampler: IK solutions at one rung, spread over the arm's redundancy.
//!
//! For an arm with more than six joints, one joint (the redundancy joint, the Panda's seventh as
//! in its analytic IK) is locked at each of evenly spaced values across its range and the other
//! joints are solved numerically from random seeds; each locked value picks out a few points of
//! the self-motion manifold. For six joints the random seeds find the discrete branches. Rungs
//! after the first are also reached by continuing every reachable vertex of the rung before:
//! free (SeqIK's warm-started step) and with the redundancy joint shifted both ways, so that a
//! path can slide along the self-motion manifold as it goes.

use mpao_decode::{IkParams, IkSolver};
use mpao_robot::pose::Pose;
use mpao_robot::SerialChain;
use rand::Rng;

/// Which joint spreads the solutions and at which values.
#[derive(Clone, Debug, PartialEq)]
pub struct RedundancySweep {
    /// The locked joint's index.
    pub joint: usize,
    /// The values it is locked at (rad or m), evenly spaced inside its limits.
    pub values: Vec<f64>,
}

impl RedundancySweep {
    /// The sweep of `chain`'s last joint at `steps` values, or `None` for arms of six joints or
    /// fewer (no redundancy: random seeds alone find the branches).
    pub fn for_chain(chain: &SerialChain, steps: usize) -> Option<Self> {
        let dof = chain.dof();
        if dof <= 6 || steps == 0 {
            return None;
        }
        let joint = dof - 1;
        let (lo, hi) = chain.joints()[joint].sampling_range().into_inner();
        let values = (0..steps)
            .map(|k| lo + (hi - lo) * (k as f64 + 0.5) / steps as f64)
            .collect();
        Some(Self { joint, values })
    }
}

/// Appends `q` to `out` unless a configuration within `tolerance` of it (largest joint
/// difference) is there already; whether it was appended.
pub fn push_distinct(out: &mut Vec<Vec<f64>>, q: &[f64], tolerance: f64) -> bool {
    let close = |p: &Vec<f64>| p.iter().zip(q).all(|(a, b)| (a - b).abs() <= tolerance);
    if out.iter().any(close) {
        return false;
    }
    out.push(q.to_vec());
    true
}

/// IK solutions at `pose` from random seeds: for each locked value of `sweep` (or once, with
/// none) `attempts` random seeds; every converged solution is passed to `keep`.
pub fn sample_sweep<R: Rng>(
    solver: &mut IkSolver<'_>,
    pose: &Pose,
    sweep: Option<&RedundancySweep>,
    attempts: usize,
    rng: &mut R,
    keep: &mut dyn FnMut(&[f64]),
) {
    let saved = *solver.params();
    solver.set_params(IkParams {
        restarts: 0,
        max_iterations: 100,
        ..saved
    });
    let unlocked = [f64::NAN];
    let values: &[f64] = sweep.map_or(&unlocked, |s| &s.values);
    for &value in values {
        if let Some(s) = sweep {
            solver.narrow_bounds(s.joint, value, value);
        }
        for _ in 0..attempts.max(1) {
            if solver.solve_cold(pose, rng).converged() {
                keep(solver.solution());
            }
        }
    }
    solver.reset_bounds();
    solver.set_params(saved);
}

/// IK solutions at `pose` continued from `from` (a vertex of the rung before): SeqIK's free
/// warm-started step, then, with a sweep, the redundancy joint locked `shift` either side of its
/// value in `from`; every converged solution is passed to `keep`.
pub fn continue_vertex<R: Rng>(
    solver: &mut IkSolver<'_>,
    pose: &Pose,
    from: &[f64],
    sweep: Option<&RedundancySweep>,
    shift: f64,
    rng: &mut R,
    keep: &mut dyn FnMut(&[f64]),
) {
    let saved = *solver.params();
    solver.set_params(IkParams {
        restarts: 0,
        ..saved
    });
    if solver.solve(pose, from, rng).converged() {
        keep(solver.solution());
    }
    if let Some(s) = sweep {
        for delta in [-shift, shift] {
            let value = from[s.joint] + delta;
            let joint = &solver.chain().joints()[s.joint];
            if value < joint.lower || value > joint.upper {
                continue;
            }
            solver.narrow_bounds(s.joint, value, value);
            if solver.solve(pose, from, rng).converged() {
                keep(solver.solution());
            }
            solver.reset_bounds();
        }
    }
    solver.set_params(saved);
}
