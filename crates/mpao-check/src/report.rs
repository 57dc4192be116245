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

/// A decoded and checked SeqIK problem as `mpao seqik` prints it (and `mpao demo --json`).
#[derive(Debug, serde::Serialize)]
pub struct SeqikOutput {
    /// Whether SeqIK decoded every waypoint and the plan passed the metric.
    pub success: bool,
    /// One configuration per decoded IK target: the waypoints and `substeps − 1` states between
    /// consecutive ones, `(waypoints − 1) · substeps + 1` when every waypoint was reached.
    pub trajectory: Vec<Vec<f64>>,
    /// Number of waypoints in the problem.
    pub waypoints: usize,
    /// IK solves per interval between waypoints; the states at the waypoints are every
    /// `substeps`-th of `trajectory` from the first.
    pub substeps: usize,
    /// Densified states the metric examined.
    pub densified_states: usize,
    /// Largest distance of a densified state from the path (m).
    pub max_translation_deviation_m: f64,
    /// Largest rotation of a densified state from the path (rad).
    pub max_rotation_deviation_rad: f64,
    /// Final state's distance from the goal (m).
    pub goal_translation_error_m: Option<f64>,
    /// Final state's rotation from the goal (rad).
    pub goal_rotation_error_rad: Option<f64>,
    /// `null` on success, otherwise the first failure.
    pub failure: Option<Value>,
    /// Wall time of decoding plus checking (µs).
    pub micros: f64,
    /// `fixed` or `holonomic`.
    pub base_motion: mpao_decode::whole_body::BaseMotion,
}

/// Decodes `problem` with SeqIK on `chain` (whole-body SeqIK when `whole_body` is given) and
/// runs the world-free metric on the result.
pub fn decode_and_report(
    chain: &mpao_robot::SerialChain,
    whole_body: Option<&mpao_robot::SerialChain>,
    problem: &mpao_decode::SeqikProblem,
) -> SeqikOutput {
    let decoded = problem.decode_and_check_with(chain, whole_body);
    let eval = decoded.evaluation;
    let failure = match (&decoded.seqik_failure, &eval) {
        (Some(f), _) => Some(seqik_failure_json(f)),
        (None, Some(e)) => e.failure.map(plan_failure_json),
        (None, None) => None,
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    let dof = whole_body.unwrap_or(chain).dof();
    SeqikOutput {
        success: failure.is_none(),
        trajectory: decoded
            .trajectory
            .chunks(dof)
            .map(<[f64]>::to_vec)
            .collect(),
        waypoints: problem.waypoints.len(),
        substeps: problem.substeps,
        densified_states: eval.map_or(0, |e| e.states),
        max_translation_deviation_m: eval.map_or(f64::NAN, |e| e.max_translation_deviation),
        max_rotation_deviation_rad: eval.map_or(f64::NAN, |e| e.max_rotation_deviation),
        goal_translation_error_m: eval.and_then(|e| finite(e.goal_translation_error)),
        goal_rotation_error_rad: eval.and_then(|e| finite(e.goal_rotation_error)),
        failure,
        micros: decoded.micros,
        base_motion: match whole_body {
            Some(_) => mpao_decode::whole_body::BaseMotion::Holonomic,
            None => mpao_decode::whole_body::BaseMotion::Fixed,
        },
    }
}
