//! `mpao seqik < problem.json`: decode θ0 along waypoints and check the plan against its path.
//!
//! Input (one JSON document; lengths in metres, angles in radians, poses in the robot base frame):
//! ```json
//! {"theta0": [7 numbers],
//!  "path": {"kind": "line", "start": {"translation": […], "rotation": [[…],[…],[…]]},
//!           "direction": [x,y,z], "length": 0.3}
//!       | {"kind": "arc", "start": {…}, "axis_point": […], "axis_direction": […], "angle": 1.57},
//!  "waypoints": [{"translation": …, "rotation": …}, …],   // optional: default samples the path
//!  "num_waypoints": 10,                                    // used when waypoints are absent
//!  "substeps": 3,                                          // optional: IK solves per interval (1: the paper's SeqIK)
//!  "tolerances": {"max_joint_step": 0.01, "path_translation": 0.01, …}}   // optional
//! ```

use std::io::Read;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_check::report::{plan_failure_json, seqik_failure_json};
use mpao_decode::{
    PathSpec, PlanEvaluation, PlanTolerances, SeqIkFailure, SeqIkParams, SeqikProblem, TaskPath,
};
use mpao_robot::SerialChain;
use serde::Serialize;

use crate::json_input::JsonObject;
use crate::robot_arg::RobotArgs;

/// Arguments of `mpao seqik`.
#[derive(Args, Debug)]
pub struct SeqikArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Whether the base moves during execution (holonomic: whole-body SeqIK; each state of the
    /// trajectory is then `[dx, dy, dheading, q1…qn]`, the base's move in θ0's base frame, and
    /// the metric bounds the base's steps by 0.01 m / 0.01 rad as it bounds the joints').
    #[arg(long, value_enum, default_value_t)]
    base_motion: super::BaseMotionArg,
}

/// The JSON written by `mpao seqik` (also used by `mpao demo --json`).
#[derive(Serialize)]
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
    pub failure: Option<serde_json::Value>,
    /// Wall time of decoding plus checking (µs).
    pub micros: f64,
    /// `fixed` or `holonomic`.
    pub base_motion: mpao_decode::whole_body::BaseMotion,
}

/// Runs `mpao seqik`.
pub fn run(args: SeqikArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .context("reading the problem from stdin")?;
    let value: serde_json::Value =
        serde_json::from_str(&text).context("stdin: the problem is not valid JSON")?;
    let problem = parse_problem(&value, &chain)?;
    let whole_body = args
        .robot
        .load_whole_body(args.base_motion.motion(), &chain)?;
    let output = decode_and_check_with(&chain, whole_body.as_ref(), &problem);
    println!("{}", serde_json::to_string(&output)?);
    Ok(())
}

/// Decodes a problem with SeqIK and runs the world-free metric on the result.
pub fn decode_and_check(chain: &SerialChain, problem: &SeqikProblem) -> SeqikOutput {
    decode_and_check_with(chain, None, problem)
}

/// [`decode_and_check`], with whole-body SeqIK when `whole_body` is given.
pub fn decode_and_check_with(
    chain: &SerialChain,
    whole_body: Option<&SerialChain>,
    problem: &SeqikProblem,
) -> SeqikOutput {
    let decoded = problem.decode_and_check_with(chain, whole_body);
    let mut output = output_of(
        whole_body.unwrap_or(chain).dof(),
        problem.waypoints.len(),
        problem.substeps,
        decoded.trajectory,
        decoded.seqik_failure,
        decoded.evaluation,
        decoded.micros,
    );
    if whole_body.is_some() {
        output.base_motion = mpao_decode::whole_body::BaseMotion::Holonomic;
    }
    output
}

fn output_of(
    dof: usize,
    waypoints: usize,
    substeps: usize,
    trajectory: Vec<f64>,
    seqik_failure: Option<SeqIkFailure>,
    eval: Option<PlanEvaluation>,
    micros: f64,
) -> SeqikOutput {
    let failure = match (&seqik_failure, &eval) {
        (Some(f), _) => Some(seqik_failure_json(f)),
        (None, Some(e)) => e.failure.map(plan_failure_json),
        (None, None) => None,
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    SeqikOutput {
        success: failure.is_none(),
        trajectory: trajectory.chunks(dof).map(<[f64]>::to_vec).collect(),
        waypoints,
        substeps,
        densified_states: eval.map_or(0, |e| e.states),
        max_translation_deviation_m: eval.map_or(f64::NAN, |e| e.max_translation_deviation),
        max_rotation_deviation_rad: eval.map_or(f64::NAN, |e| e.max_rotation_deviation),
        goal_translation_error_m: eval.and_then(|e| finite(e.goal_translation_error)),
        goal_rotation_error_rad: eval.and_then(|e| finite(e.goal_rotation_error)),
        failure,
        micros,
        base_motion: mpao_decode::whole_body::BaseMotion::Fixed,
    }
}

/// Parses and validates a SeqIK problem document.
pub fn parse_problem(value: &serde_json::Value, chain: &SerialChain) -> Result<SeqikProblem> {
    let doc = JsonObject::new(value, "problem")?;
    doc.only(&[
        "theta0",
        "path",
        "waypoints",
        "num_waypoints",
        "tolerances",
        "substeps",
    ])?;
    let theta0 = doc.numbers("theta0", Some(chain.dof()))?;
    let path_obj = doc.object("path")?;
    let spec = match path_obj.string("kind")? {
        "line" => {
            path_obj.only(&["kind", "start", "direction", "length"])?;
            PathSpec::Line {
                start: path_obj.object("start")?.pose_spec()?,
                direction: path_obj.vector3("direction")?,
                length: path_obj.number("length")?,
            }
        }
        "arc" => {
            path_obj.only(&["kind", "start", "axis_point", "axis_direction", "angle"])?;
            PathSpec::Arc {
                start: path_obj.object("start")?.pose_spec()?,
                axis_point: path_obj.vector3("axis_point")?,
                axis_direction: path_obj.vector3("axis_direction")?,
                angle: path_obj.number("angle")?,
            }
        }
        other => {
            return Err(path_obj.error("kind", format!("{other:?} is not \"line\" or \"arc\"")))
        }
    };
    let path = spec.to_task_path("problem.path")?;
    let waypoints = waypoints_of(&doc, &path)?;
    let tolerances = tolerances_of(&doc)?;
    let substeps = substeps_of(&doc)?;
    Ok(SeqikProblem {
        theta0,
        path,
        waypoints,
        tolerances,
        substeps,
    })
}

/// The problem's `waypoints`, or `num_waypoints` (default 10) evenly spaced along `path`.
fn waypoints_of(doc: &JsonObject<'_>, path: &TaskPath) -> Result<Vec<mpao_robot::Pose>> {
    Ok(match doc.get("waypoints") {
        Some(list) => {
            let items = list
                .as_array()
                .ok_or_else(|| doc.error("waypoints", "expected an array of poses"))?;
            if items.is_empty() {
                bail!("problem: field `waypoints`: empty");
            }
            items
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    JsonObject::new(w, format!("problem.waypoints[{i}]"))?
                        .only(&["translation", "rotation"])?
                        .pose()
                })
                .collect::<Result<Vec<_>>>()?
        }
        None => {
            let n = match doc.get("num_waypoints") {
                Some(_) => doc.number("num_waypoints")?,
                None => 10.0,
            };
            if n < 2.0 || n.fract() != 0.0 || n > 10_000.0 {
                return Err(doc.error(
                    "num_waypoints",
                    format!("{n} must be an integer in 2..=10000"),
                ));
            }
            path.waypoints(n as usize)
        }
    })
}

/// The metric's tolerances, the paper's unless `tolerances` overrides some, each bounded.
fn tolerances_of(doc: &JsonObject<'_>) -> Result<PlanTolerances> {
    let mut tolerances = PlanTolerances::default();
    if let Some(t) = doc.get("tolerances") {
        let t = JsonObject::new(t, "problem.tolerances")?;
        // The densified state count grows as 1 / max_joint_step: its floor bounds the work.
        let fields = [
            (
                "max_joint_step",
                &mut tolerances.max_joint_step,
                1e-3..=0.5,
                "rad",
            ),
            (
                "path_translation",
                &mut tolerances.path_translation,
                1e-6..=1.0,
                "m",
            ),
            (
                "path_rotation",
                &mut tolerances.path_rotation,
                1e-6..=1.0,
                "rad",
            ),
            (
                "goal_translation",
                &mut tolerances.goal_translation,
                1e-6..=1.0,
                "m",
            ),
            (
                "goal_rotation",
                &mut tolerances.goal_rotation,
                1e-6..=1.0,
                "rad",
            ),
        ];
        let known: Vec<&str> = fields.iter().map(|f| f.0).collect();
        t.only(&known)?;
        for (field, slot, range, unit) in fields {
            if t.get(field).is_some() {
                *slot = t.number_in(field, range, unit)?;
            }
        }
    }
    Ok(tolerances)
}

/// SeqIK's solves per interval: `substeps`, or the default.
fn substeps_of(doc: &JsonObject<'_>) -> Result<usize> {
    Ok(match doc.get("substeps") {
        Some(_) => {
            let n = doc.number("substeps")?;
            let range = mpao_decode::SUBSTEPS_RANGE;
            if n.fract() != 0.0 || !(*range.start() as f64..=*range.end() as f64).contains(&n) {
                return Err(doc.error("substeps", format!("{n} must be an integer in {range:?}")));
            }
            n as usize
        }
        None => SeqIkParams::default().substeps,
    })
}
