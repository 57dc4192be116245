//! The judge of a returned plan: the paper's full feasibility check in the full simulator (every
//! static box, the other objects closed), which the query itself never sees.

use mpao_check::{Candidate, CandidateOutcome, FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_robot::SerialChain;
use mpao_search::search::TargetScene;

/// Checks `trajectory` from `candidate`'s base against the full scene of `target` at
/// `tolerances`: everything but SeqIK (the plan is judged as returned).
pub fn judge(
    chain: &SerialChain,
    model: &SphereModel,
    target: &TargetScene,
    candidate: &Candidate,
    trajectory: &[f64],
    tolerances: PlanTolerances,
) -> CandidateOutcome {
    let object = &target.scene.objects[target.index];
    FeasibilityChecker::new(
        chain,
        model,
        &target.collider,
        &target.scene,
        object,
        tolerances,
    )
    .check_trajectory(candidate, trajectory)
}
