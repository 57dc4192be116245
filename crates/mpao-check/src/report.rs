//! Failures as the JSON every front end prints (`mpao seqik`, `mpao check`, the Python API):
//! `{"stage": …}` with the stage's own fields, in metres and radians.

use mpao_decode::{PlanFailure, SeqIkFailure};
use serde_json::{json, Value};

use crate::CandidateFailure;

/// A plan's failure of the metric: `path_deviation`, `collision` or `goal`.
pub fn plan_failure_json(failure: PlanFailure) -> Value {
    match failure {
        PlanFailure::PathDeviation {
            state,
            translation,
            rotation,
        } => json!({
            "stage": "path_deviation", "state": state,
            "translation_m": translation, "rotation_rad": rotation,
        }),
        PlanFailure::InvalidState { state, violation } => json!({
            "stage": "collision", "state": state, "reason": violation.as_str(),
        }),
        PlanFailure::GoalNotReached {
            translation,
            rotation,
        } => json!({
            "stage": "goal", "translation_m": translation, "rotation_rad": rotation,
        }),
    }
}

/// Where SeqIK stopped: stage `seqik`, the waypoint, the reason and the IK errors there.
pub fn seqik_failure_json(failure: &SeqIkFailure) -> Value {
    json!({
        "stage": "seqik", "waypoint": failure.waypoint, "reason": failure.reason.as_str(),
        "position_error_m": failure.position_error, "rotation_error_rad": failure.rotation_error,
    })
}

/// A candidate's first failure: `base_placement`, SeqIK's, or the plan's.
pub fn candidate_failure_json(failure: CandidateFailure) -> Value {
    match failure {
        CandidateFailure::BasePlacement => json!({"stage": "base_placement"}),
        CandidateFailure::Seqik(e) => seqik_failure_json(&e),
        CandidateFailure::Plan(p) => plan_failure_json(p),
    }
}
