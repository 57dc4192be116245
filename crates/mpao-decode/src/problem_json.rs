//! `mpao seqik`'s problem document read field by field: θ0, the task path, its waypoints (given,
//! or evenly spaced), the metric's tolerances and SeqIK's substeps, each checked and bounded.
//!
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

use crate::json_fields::{JsonObject, Result};
use crate::{PathSpec, PlanTolerances, SeqIkParams, SeqikProblem, TaskPath};

/// Parses and validates a SeqIK problem document.
pub fn parse_problem(value: &serde_json::Value, dof: usize) -> Result<SeqikProblem> {
    let doc = JsonObject::new(value, "problem")?;
    doc.only(&[
        "theta0",
        "path",
        "waypoints",
        "num_waypoints",
        "tolerances",
        "substeps",
    ])?;
    let theta0 = doc.numbers("theta0", Some(dof))?;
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
                return Err(doc.error("waypoints", "empty"));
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
            let range = crate::SUBSTEPS_RANGE;
            if n.fract() != 0.0 || !(*range.start() as f64..=*range.end() as f64).contains(&n) {
                return Err(doc.error("substeps", format!("{n} must be an integer in {range:?}")));
            }
            n as usize
        }
        None => SeqIkParams::default().substeps,
    })
}
