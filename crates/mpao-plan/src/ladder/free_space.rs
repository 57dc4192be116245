//! The ladder on a task path in free space (no collision checks of any kind): the problems of the
//! cross-check against other planners (`tools/descartes_crosscheck.py`).

use std::time::Instant;

use mpao_decode::{
    CheckMode, IkParams, IkSolver, NoCollisions, PlanChecker, PlanFailure, PlanTolerances, TaskPath,
};
use mpao_robot::SerialChain;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::base_ladder::{BaseLadder, LadderChecks, Stall};
use super::sampler::RedundancySweep;
use super::settings::LadderSettings;

/// Free-space checks against a task path in the arm's base frame: every configuration is free,
/// a chord passes when its densified states stay within the metric's tolerances of the path.
pub struct FreeSpace<'a> {
    plan: PlanChecker<'a>,
    path: TaskPath,
    chord: Vec<f64>,
}

impl<'a> FreeSpace<'a> {
    /// Checks for `chain` along `path` (base frame) with the paper's tolerances.
    pub fn new(chain: &'a SerialChain, path: TaskPath) -> Self {
        Self {
            plan: PlanChecker::new(chain, PlanTolerances::default()),
            path,
            chord: Vec::with_capacity(2 * chain.dof()),
        }
    }
}

impl LadderChecks for FreeSpace<'_> {
    fn vertex_is_free(&mut self, _q: &[f64]) -> bool {
        true
    }

    fn chord_is_valid(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.chord.clear();
        self.chord.extend_from_slice(a);
        self.chord.extend_from_slice(b);
        let eval = self.plan.check(
            &self.chord,
            &self.path,
            &mut NoCollisions,
            CheckMode::FirstFailure,
        );
        !matches!(
            eval.failure,
            Some(PlanFailure::PathDeviation { .. } | PlanFailure::InvalidState { .. })
        )
    }
}

/// Plans `path` (base frame) with the ladder from `start` (the first rung's only vertex, also
/// SeqIK's seed), by `deadline`: the plan, one state per rung, or where it stalled.
pub fn plan_free_space(
    chain: &SerialChain,
    path: &TaskPath,
    start: &[f64],
    settings: &LadderSettings,
    seed: u64,
    deadline: Instant,
) -> Result<Vec<Vec<f64>>, Stall> {
    let mut checks = FreeSpace::new(chain, path.clone());
    let mut solver = IkSolver::new(chain, IkParams::default());
    let sweep = RedundancySweep::for_chain(chain, settings.redundancy_steps);
    let mut ladder = BaseLadder {
        checks: &mut checks,
        solver: &mut solver,
        sweep: sweep.as_ref(),
        settings,
        rng: ChaCha8Rng::seed_from_u64(seed),
        vertices: 0,
        edges_tested: 0,
    };
    let waypoints = path.waypoints(10);
    ladder
        .run(&waypoints, &[start.to_vec()], Some(start), deadline)
        .map(|(states, _)| states)
}
