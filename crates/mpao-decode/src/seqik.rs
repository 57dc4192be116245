//! SeqIK (paper §IV-A): IK for each end-effector waypoint, warm-started from the previous solution.

use mpao_robot::pose::Pose;
use rand::SeedableRng;

use crate::ik::{IkFailure, IkParams, IkReport, IkSolver};

/// Settings of a SeqIK decode.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeqIkParams {
    /// IK settings for waypoints 2…T (warm-started from the previous solution).
    pub ik: IkParams,
    /// Iteration cap for the first waypoint, solved from θ0 (usually further away).
    pub first_max_iterations: usize,
}

impl Default for SeqIkParams {
    fn default() -> Self {
        Self {
            ik: IkParams::default(),
            first_max_iterations: 200,
        }
    }
}

/// Why SeqIK stopped early.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeqIkFailure {
    /// Index (0-based) of the first waypoint whose IK did not converge.
    pub waypoint: usize,
    /// Why that IK failed.
    pub reason: IkFailure,
    /// Position error left at that waypoint (m).
    pub position_error: f64,
    /// Rotation error left at that waypoint (rad).
    pub rotation_error: f64,
}

/// Decodes θ0 into a joint trajectory, one configuration per waypoint.
///
/// `trajectory` is cleared and refilled (row-major, `waypoints.len() × dof`) so a caller can reuse
/// it across decodes. SeqIK is deterministic: no restarts, no randomness. The solver's own
/// parameters are left as they were.
pub fn seqik(
    solver: &mut IkSolver<'_>,
    params: &SeqIkParams,
    theta0: &[f64],
    base_from_waypoints: &[Pose],
    trajectory: &mut Vec<f64>,
) -> Result<(), SeqIkFailure> {
    trajectory.clear();
    let saved = *solver.params();
    // Restarts are off, so the generator is never drawn from; it only satisfies the signature.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let warm = IkParams {
        restarts: 0,
        ..params.ik
    };
    let first = IkParams {
        max_iterations: params.first_max_iterations,
        ..warm
    };
    let mut result = Ok(());
    for (t, waypoint) in base_from_waypoints.iter().enumerate() {
        let report: IkReport = if t == 0 {
            solver.set_params(first);
            solver.solve(waypoint, theta0, &mut rng)
        } else {
            solver.set_params(warm);
            solver.solve_from_last(waypoint, &mut rng)
        };
        if let Some(reason) = report.failure {
            result = Err(SeqIkFailure {
                waypoint: t,
                reason,
                position_error: report.position_error,
                rotation_error: report.rotation_error,
            });
            break;
        }
        trajectory.extend_from_slice(solver.solution());
    }
    solver.set_params(saved);
    result
}
