//! One candidate θ0 (or one given plan) checked in its object's full scene, the other objects
//! closed and solid: `mpao check` and Python's `mpao.check` call [`check_candidate`] and show the
//! [`CheckOutput`] it returns.

use std::time::Instant;

use mpao_check::base::BaseModel;
use mpao_check::report::candidate_failure_json;
use mpao_check::{Candidate, CheckError, FeasibilityChecker, Robot};
use mpao_decode::whole_body::BaseMotion;
use mpao_decode::PlanTolerances;
use mpao_world::{ArticulatedObject, Scene};
use serde::Serialize;

use crate::search::TargetScene;

/// A candidate from a base given as `(x, y, height)` (facing the handle) or `(x, y, height,
/// yaw)`, or `(x, y, height)` and a separate `yaw`; refused when the heading is given twice or a
/// number is not finite, or `arm` has not `dof` joints.
pub fn candidate_from_base(
    object: &ArticulatedObject,
    base: &[f64],
    yaw: Option<f64>,
    arm: Vec<f64>,
    dof: usize,
) -> Result<Candidate, CheckError> {
    let bad = |field: &'static str, reason: &str| CheckError::Candidate {
        field,
        reason: reason.to_string(),
    };
    if !(base.len() == 3 || base.len() == 4) {
        return Err(bad(
            "base",
            &format!(
                "needs x, y, height and optionally the heading (3 or 4 numbers), got {}",
                base.len()
            ),
        ));
    }
    let mut candidate = Candidate::facing(object, base[0], base[1], base[2], arm);
    match (base.get(3), yaw) {
        (Some(_), Some(_)) => {
            return Err(bad(
                "yaw",
                "the base gives the heading as its fourth number; leave out the separate yaw",
            ))
        }
        (Some(&y), None) | (None, Some(y)) => candidate.yaw = y,
        (None, None) => {}
    }
    candidate.validate(dof)?;
    Ok(candidate)
}

/// How the check runs.
#[derive(Clone, Copy, Debug)]
pub struct CheckSettings {
    /// SeqIK's solves per interval between waypoints.
    pub substeps: usize,
    /// Whether the base moves during execution.
    pub base_motion: BaseMotion,
    /// What the base is checked as.
    pub base_model: BaseModel,
}

/// `mpao check --json`'s answer.
#[derive(Clone, Debug, Serialize)]
pub struct CheckOutput {
    /// Object id.
    pub object: String,
    /// Whether the plan passes the paper's full check.
    pub feasible: bool,
    /// x, y, height (m), heading (rad): the form `mpao plan` and `mpao search` print.
    pub base: [f64; 4],
    /// The heading again (kept for one release; `base[3]` holds it).
    pub yaw: f64,
    /// θ0's arm configuration.
    pub arm: Vec<f64>,
    /// The first failure, if any.
    pub failure: Option<serde_json::Value>,
    /// Densified states the metric examined.
    pub densified_states: usize,
    /// Largest distance of a densified state from the path (m).
    pub max_translation_deviation_m: Option<f64>,
    /// Largest rotation of a densified state from the path (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// Final state's distance from the goal (m).
    pub goal_translation_error_m: Option<f64>,
    /// Final state's rotation from the goal (rad).
    pub goal_rotation_error_rad: Option<f64>,
    /// The decoded (or given) states.
    pub trajectory: Vec<Vec<f64>>,
    /// SeqIK's solves per interval.
    pub substeps: usize,
    /// `fixed` or `holonomic`: with base motion each state is `[dx, dy, dheading, q…]`.
    pub base_motion: &'static str,
    /// `column` or `floating`.
    pub base_model: &'static str,
    /// Wall time of the check (µs).
    pub micros: f64,
    /// Wall time of building the scene's collider (µs), before the check.
    #[serde(skip)]
    pub build_micros: f64,
}

/// Checks `candidate` on object `index` of `scene` for `robot`: SeqIK from θ0 and the full check
/// of its plan, or, given `trajectory` (flat, the checker's state layout), that plan as it is.
pub fn check_candidate(
    robot: &Robot,
    scene: &Scene,
    index: usize,
    candidate: &Candidate,
    trajectory: Option<&[f64]>,
    settings: CheckSettings,
) -> Result<CheckOutput, mpao_robot::RobotError> {
    let object = &scene.objects[index];
    let whole_body = robot.whole_body(settings.base_motion)?;
    let start = Instant::now();
    let target = TargetScene::new(scene, index);
    let build_micros = start.elapsed().as_secs_f64() * 1e6;
    let mut checker = FeasibilityChecker::new(
        &robot.chain,
        &robot.spheres,
        &target.collider,
        &target.scene,
        object,
        PlanTolerances::default(),
    );
    checker.set_substeps(settings.substeps);
    checker.set_exhaustive(true);
    checker.set_whole_body(whole_body.as_ref());
    checker.set_base_model(settings.base_model);
    let start = Instant::now();
    let outcome = match trajectory {
        Some(states) => checker.check_trajectory(candidate, states),
        None => checker.check(candidate),
    };
    let micros = start.elapsed().as_secs_f64() * 1e6;
    let eval = outcome.evaluation;
    let finite = |v: f64| v.is_finite().then_some(v);
    Ok(CheckOutput {
        object: object.id.clone(),
        feasible: outcome.is_feasible(),
        base: [candidate.x, candidate.y, candidate.height, candidate.yaw],
        yaw: candidate.yaw,
        arm: candidate.arm.clone(),
        failure: outcome.failure.map(candidate_failure_json),
        densified_states: eval.map_or(0, |e| e.states),
        max_translation_deviation_m: eval.map(|e| e.max_translation_deviation),
        max_rotation_deviation_rad: eval.map(|e| e.max_rotation_deviation),
        goal_translation_error_m: eval.and_then(|e| finite(e.goal_translation_error)),
        goal_rotation_error_rad: eval.and_then(|e| finite(e.goal_rotation_error)),
        trajectory: outcome
            .trajectory
            .chunks(checker.state_dof())
            .map(<[f64]>::to_vec)
            .collect(),
        substeps: checker.substeps(),
        base_motion: if checker.base_moves() {
            "holonomic"
        } else {
            "fixed"
        },
        base_model: settings.base_model.as_str(),
        micros,
        build_micros,
    })
}
