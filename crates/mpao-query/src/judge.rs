//! The judge of a returned plan: the paper's full feasibility check in the full simulator (every
//! static box, the other objects closed), which the query itself never sees.

use mpao_check::{Candidate, CandidateOutcome, FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_robot::SerialChain;
use mpao_search::search::TargetScene;

/// Checks `trajectory` from `candidate`'s base against the full scene of `target` at
/// `tolerances`: everything but SeqIK (the plan is judged as returned). With `whole_body`, the
/// trajectory's states are whole-body (`[dx, dy, dheading, q…]`) and the base column is checked
/// where the base moved.
pub fn judge(
    chain: &SerialChain,
    whole_body: Option<&SerialChain>,
    model: &SphereModel,
    target: &TargetScene,
    candidate: &Candidate,
    trajectory: &[f64],
    tolerances: PlanTolerances,
) -> CandidateOutcome {
    let object = &target.scene.objects[target.index];
    let mut checker = FeasibilityChecker::new(
        chain,
        model,
        &target.collider,
        &target.scene,
        object,
        tolerances,
    );
    checker.set_whole_body(whole_body);
    checker.check_trajectory(candidate, trajectory)
}
