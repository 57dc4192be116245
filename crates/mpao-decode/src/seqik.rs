//! SeqIK (paper §IV-A): IK for each end-effector waypoint, warm-started from the previous solution,
//! with optional IK substeps on the task path between waypoints.

use mpao_robot::pose::{Pose, ScrewMotion};
use rand::SeedableRng;

use crate::ik::{IkFailure, IkParams, IkReport, IkSolver};

/// Settings of a SeqIK decode.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeqIkParams {
    /// IK settings for waypoints 2…T (warm-started from the previous solution).
    pub ik: IkParams,
    /// Iteration cap for the first waypoint, solved from θ0 (usually further away).
    pub first_max_iterations: usize,
    /// IK solves per interval between consecutive waypoints: the `substeps − 1` extra targets lie
    /// on the screw motion from one waypoint to the next (exactly on a hinge's arc or a slide's
    /// line) and their solutions are kept as plan states. 1 is the paper's SeqIK.
    #[serde(default = "paper_substeps")]
    pub substeps: usize,
}

/// Substeps of [`SeqIkParams::default`]. Between waypoints 10° of a door apart, the straight
/// joint-space line of the paper's SeqIK leaves the task path by about its 0.01 rad tolerance; a
/// third of the step leaves it about a ninth as far (`docs/search.md` has the label counts).
pub const DEFAULT_SUBSTEPS: usize = 3;

/// The substeps files and command lines may ask for: 1 (the paper's SeqIK) to 100 IK solves per
/// interval (100 already puts the states 0.1° of a door apart).
pub const SUBSTEPS_RANGE: std::ops::RangeInclusive<usize> = 1..=100;

/// Substeps of the paper's SeqIK (one IK solve per waypoint); also what serialized settings and
/// label sets that predate [`SeqIkParams::substeps`] were decoded with.
pub fn paper_substeps() -> usize {
    1
}

impl Default for SeqIkParams {
    fn default() -> Self {
        Self {
            ik: IkParams::default(),
            first_max_iterations: 200,
            substeps: DEFAULT_SUBSTEPS,
        }
    }
}

/// Why SeqIK stopped early.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeqIkFailure {
    /// Index (0-based) of the first waypoint not reached: the waypoint whose IK did not converge,
    /// or the one the failing substep was heading to.
    pub waypoint: usize,
    /// Why that IK failed.
    pub reason: IkFailure,
    /// Position error left at that waypoint (m).
    pub position_error: f64,
    /// Rotation error left at that waypoint (rad).
    pub rotation_error: f64,
}

/// Decodes θ0 into a joint trajectory: one configuration per waypoint and per substep between
/// waypoints, `(T − 1) · substeps + 1` states for `T` waypoints.
///
/// `trajectory` is cleared and refilled (row-major, states × dof) so a caller can reuse it across
/// decodes; [`waypoint_states`] picks out the states at the waypoints. SeqIK is deterministic: no
/// restarts, no randomness. The solver's own parameters are left as they were.
pub fn seqik(
    solver: &mut IkSolver<'_>,
    params: &SeqIkParams,
    theta0: &[f64],
    base_from_waypoints: &[Pose],
    trajectory: &mut Vec<f64>,
) -> Result<(), SeqIkFailure> {
    seqik_with(
        solver,
        params,
        theta0,
        base_from_waypoints,
        trajectory,
        &mut |_, _| {},
    )
}

/// [`seqik`] with `before_target(solver, start)` called before every IK solve, `start` the
/// state it starts from (θ0 for the first waypoint, else `None`: the solver's last solution):
/// where a caller narrows the solver's bounds per step (the whole-body decoder's base speed
/// bounds). The solver's bounds are reset when it returns.
pub fn seqik_with(
    solver: &mut IkSolver<'_>,
    params: &SeqIkParams,
    theta0: &[f64],
    base_from_waypoints: &[Pose],
    trajectory: &mut Vec<f64>,
    before_target: &mut dyn FnMut(&mut IkSolver<'_>, Option<&[f64]>),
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
    let substeps = params.substeps.max(1);
    // Keeps a converged solution as the next state, or says why waypoint `t` was not reached.
    let keep = |report: IkReport, t: usize, solver: &IkSolver<'_>, trajectory: &mut Vec<f64>| {
        if let Some(reason) = report.failure {
            return Err(SeqIkFailure {
                waypoint: t,
                reason,
                position_error: report.position_error,
                rotation_error: report.rotation_error,
            });
        }
        trajectory.extend_from_slice(solver.solution());
        Ok(())
    };
    let mut decode = || {
        let Some(first_waypoint) = base_from_waypoints.first() else {
            return Ok(());
        };
        solver.set_params(first);
        before_target(solver, Some(theta0));
        let report = solver.solve(first_waypoint, theta0, &mut rng);
        keep(report, 0, solver, trajectory)?;
        solver.set_params(warm);
        for (t, pair) in base_from_waypoints.windows(2).enumerate() {
            // The screw from the previous waypoint, set up once for this interval's substeps.
            let screw = (substeps > 1).then(|| ScrewMotion::between(&pair[0], &pair[1]));
            for step in 1..=substeps {
                before_target(solver, None);
                let report = match &screw {
                    Some(screw) if step < substeps => {
                        solver.solve_from_last(&screw.at(step as f64 / substeps as f64), &mut rng)
                    }
                    _ => solver.solve_from_last(&pair[1], &mut rng),
                };
                keep(report, t + 1, solver, trajectory)?;
            }
        }
        Ok(())
    };
    let result = decode();
    solver.set_params(saved);
    solver.reset_bounds();
    result
}

/// The states of a [`seqik`] trajectory that sit at the waypoints (every `substeps`-th state from
/// the first), row-major like the trajectory.
pub fn waypoint_states(trajectory: &[f64], dof: usize, substeps: usize) -> Vec<f64> {
    trajectory
        .chunks(dof)
        .step_by(substeps.max(1))
        .flatten()
        .copied()
        .collect()
}
