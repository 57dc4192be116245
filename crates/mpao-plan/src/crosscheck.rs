//! Free-space problems for the OMPL cross-check (`tools/ompl_crosscheck.py`): drawers and doors
//! in front of a Panda with nothing but the task constraint — no scene, no base column, no
//! self-collision checks — and our constrained planner run on them with mpao's metric.
//!
//! The problem file is plain JSON that the Python side can evaluate without mpao: the base pose,
//! the joint limits, start and goal joint configurations (IK solutions of the first and last
//! waypoints, decoded by SeqIK so that both lie on one branch of the manifold) and the task path
//! as a line (start pose, direction, length) or an arc (start pose, hinge point, axis, angle).

use std::fmt;
use std::time::{Duration, Instant};

use mpao_decode::builtin::{grasp_rotation, panda_door, panda_drawer, PANDA_REACH_FORWARD};
use mpao_decode::{
    seqik, CheckMode, IkParams, IkSolver, NoCollisions, PlanChecker, PlanTolerances, SeqIkParams,
    SpecError, TaskPath,
};
pub use mpao_decode::{PathSpec, PoseSpec};
use mpao_robot::pose::Pose;
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{Rotation3, Translation3, Unit, Vector3};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::constrained::{constrained_rrt_connect, ConstrainedSettings, TaskManifold};

/// `format` field of a problem file.
pub const FORMAT: &str = "mpao-crosscheck-problems";
/// `version` field of a problem file (2: paths tagged `"kind"`, as every mpao file tags them;
/// version 1 tagged them `"type"`).
pub const VERSION: u32 = 2;

/// One free-space problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrosscheckProblem {
    /// Problem name (`drawer_0`, `door_2`, …).
    pub name: String,
    /// `drawer` or `door`.
    pub kind: String,
    /// What varies from the built-in problem, in words.
    pub description: String,
    /// `world_from_base` of the Panda.
    pub base_pose: PoseSpec,
    /// Start joints (IK solution of the first waypoint), path parameter 0.
    pub start: Vec<f64>,
    /// Goal joints (IK solution of the last waypoint), path parameter `goal_parameter`.
    pub goal: Vec<f64>,
    /// Path parameter at the goal (the full range: length in m or angle in rad).
    pub goal_parameter: f64,
    /// The task path, world frame.
    pub path: PathSpec,
}

/// A problem file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrosscheckProblems {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The end-effector frame of the constraint (mpao's and example-robot-data's `panda_hand_tcp`).
    pub tcp_frame: String,
    /// Joint names, in the order of `start` and `goal`.
    pub joints: Vec<String>,
    /// Lower joint limits (rad).
    pub lower: Vec<f64>,
    /// Upper joint limits (rad).
    pub upper: Vec<f64>,
    /// The constraint, in words, for readers of the file.
    pub constraint: String,
    /// The metric's thresholds.
    pub tolerances: PlanTolerances,
    /// The problems.
    pub problems: Vec<CrosscheckProblem>,
}

/// What is wrong with a problem file or a problem.
#[derive(Clone, Debug, PartialEq)]
pub enum CrosscheckError {
    /// A field has a bad value (the field's dotted path and why).
    Field {
        /// Dotted path of the field, e.g. `problems[2].path.direction`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Too few built-in variations could be decoded into start and goal configurations.
    NoIkSolution(String),
}

impl CrosscheckError {
    fn field(field: &str, message: impl Into<String>) -> Self {
        Self::Field {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

impl fmt::Display for CrosscheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Field { field, message } => write!(f, "{field}: {message}"),
            Self::NoIkSolution(what) => write!(f, "{what}: no SeqIK decode of the task path"),
        }
    }
}

impl std::error::Error for CrosscheckError {}

impl From<SpecError> for CrosscheckError {
    fn from(e: SpecError) -> Self {
        Self::Field {
            field: e.field,
            message: e.message,
        }
    }
}

/// A problem checked and put in the chain's base frame.
#[derive(Clone, Debug)]
pub struct PreparedProblem {
    /// Problem name.
    pub name: String,
    /// The task path in the base frame.
    pub path: TaskPath,
    /// Ambient start (q, 0).
    pub start: Vec<f64>,
    /// Ambient goal (q, end).
    pub goal: Vec<f64>,
}

impl CrosscheckProblems {
    /// A problem file of the first `count` built-in problems for `chain` (the Panda's), with its
    /// joints, limits and the constraint in words; refused for 0, or when the built-in variations
    /// run out before `count`.
    pub fn builtin(chain: &SerialChain, count: usize) -> Result<Self, CrosscheckError> {
        if count == 0 {
            return Err(CrosscheckError::field("--count", "0: nothing to export"));
        }
        let problems = builtin_problems(chain, count)?;
        Ok(Self {
            format: FORMAT.to_string(),
            version: VERSION,
            tcp_frame: mpao_robot::panda::TCP_LINK.to_string(),
            joints: chain.joints().iter().map(|j| j.name.clone()).collect(),
            lower: chain.lower_limits().collect(),
            upper: chain.upper_limits().collect(),
            constraint:
                "F(q, s) = (p_path(s) − p_tcp(q), log(R_path(s) R_tcp(q)ᵀ)) = 0 in the base \
                         frame; ambient state (q1…q7, s), s ∈ [0, goal_parameter]; free space: no \
                         collision checks of any kind"
                    .to_string(),
            tolerances: PlanTolerances::default(),
            problems,
        })
    }

    /// Checks the header and every problem against `chain`; errors name the field.
    pub fn prepare(&self, chain: &SerialChain) -> Result<Vec<PreparedProblem>, CrosscheckError> {
        if self.format != FORMAT {
            return Err(CrosscheckError::field(
                "format",
                format!("expected {FORMAT:?}, got {:?}", self.format),
            ));
        }
        if self.version != VERSION {
            return Err(CrosscheckError::field(
                "version",
                if self.version == 1 {
                    "1: version 1 files tag their paths \"type\"; re-export the problems with \
                     `mpao baseline crosscheck --export`, or rename each path's \"type\" to \"kind\" \
                     and set version 2"
                        .to_string()
                } else {
                    format!("expected {VERSION}, got {}", self.version)
                },
            ));
        }
        self.problems
            .iter()
            .enumerate()
            .map(|(i, p)| p.prepare(chain, &format!("problems[{i}]")))
            .collect()
    }
}

impl CrosscheckProblem {
    /// Checks the problem against `chain` (`field` prefixes error paths).
    pub fn prepare(
        &self,
        chain: &SerialChain,
        field: &str,
    ) -> Result<PreparedProblem, CrosscheckError> {
        let world_from_base = self.base_pose.to_pose(&format!("{field}.base_pose"))?;
        let path = self
            .path
            .to_task_path(&format!("{field}.path"))?
            .transformed(&world_from_base.inverse());
        if (self.goal_parameter - path.end()).abs() > 1e-9 {
            return Err(CrosscheckError::field(
                &format!("{field}.goal_parameter"),
                format!(
                    "{} is not the path's full range {}",
                    self.goal_parameter,
                    path.end()
                ),
            ));
        }
        let mut data = KinematicsData::new(chain);
        let mut ambient = |q: &[f64], s: f64, name: &str| -> Result<Vec<f64>, CrosscheckError> {
            let f = format!("{field}.{name}");
            if q.len() != chain.dof() {
                return Err(CrosscheckError::field(
                    &f,
                    format!("{} joint values, expected {}", q.len(), chain.dof()),
                ));
            }
            if q.iter().any(|v| !v.is_finite()) {
                return Err(CrosscheckError::field(&f, "non-finite joint value"));
            }
            for (k, (v, (lo, hi))) in q
                .iter()
                .zip(chain.lower_limits().zip(chain.upper_limits()))
                .enumerate()
            {
                if *v < lo - 1e-9 || *v > hi + 1e-9 {
                    return Err(CrosscheckError::field(
                        &f,
                        format!("joint {k} = {v} outside its limits [{lo}, {hi}]"),
                    ));
                }
            }
            chain.forward_kinematics(&mut data, q);
            let e = mpao_decode::ik::pose_error(data.tip(), &path.pose_at(s)).norm();
            if e > 1e-3 {
                return Err(CrosscheckError::field(
                    &f,
                    format!("FK is {e:.2e} from the path pose at s = {s} (> 1e-3)"),
                ));
            }
            let mut x = q.to_vec();
            x.push(s);
            Ok(x)
        };
        let start = ambient(&self.start, 0.0, "start")?;
        let goal = ambient(&self.goal, path.end(), "goal")?;
        Ok(PreparedProblem {
            name: self.name.clone(),
            path,
            start,
            goal,
        })
    }
}

/// A drawer facing the robot (normal −x) with a vertical handle at `handle`, pulled `length`.
fn drawer(handle: [f64; 3], length: f64) -> TaskPath {
    let rotation = grasp_rotation(&-Vector3::x(), &Vector3::z());
    TaskPath::Line {
        start: Pose::from_parts(Translation3::from(Vector3::from(handle)), rotation),
        direction: -Vector3::x_axis(),
        length,
    }
}

/// A door facing the robot, vertical hinge at (`hinge_x`, `hinge_y`), handle `radius` from it on
/// the `side` (−1: the hinge is on the door's left as the robot sees it, handle toward −y; +1:
/// mirrored) at height `z`, swung `angle` open toward the robot.
fn door(hinge_x: f64, hinge_y: f64, radius: f64, side: f64, z: f64, angle: f64) -> TaskPath {
    let rotation: Rotation3<f64> = grasp_rotation(&-Vector3::x(), &Vector3::z());
    TaskPath::Arc {
        start: Pose::from_parts(
            Translation3::new(hinge_x, hinge_y + side * radius, z),
            rotation,
        ),
        axis_point: Vector3::new(hinge_x, hinge_y, 0.0),
        axis_direction: Unit::new_unchecked(Vector3::z() * side),
        angle,
    }
}

/// The built-in free-space problems: `n` of them, alternating drawers and doors (3 + 3 for 6),
/// the built-in `panda_drawer` / `panda_door` first, then deterministic variations (pull
/// distance, handle position, door radius, hinge side and position, opening angle).
///
/// Start and goal are the first and last configurations of a SeqIK decode of ten waypoints, from
/// the built-in θ0 or, where that does not decode, from the first of a fixed sequence of random
/// θ0 (ChaCha8, seed 0) that does; the deterministic IK makes the file the same on every run.
pub fn builtin_problems(
    chain: &SerialChain,
    n: usize,
) -> Result<Vec<CrosscheckProblem>, CrosscheckError> {
    let drawers: Vec<(TaskPath, &str)> = vec![
        (
            panda_drawer().path,
            "built-in panda_drawer: handle (0.75, 0, 0.6), pulled 0.3 m",
        ),
        (
            drawer([0.7, 0.15, 0.45], 0.25),
            "handle (0.7, 0.15, 0.45), pulled 0.25 m",
        ),
        (
            drawer([0.8, -0.2, 0.75], 0.4),
            "handle (0.8, −0.2, 0.75), pulled 0.4 m",
        ),
        (
            drawer([0.65, 0.3, 0.3], 0.2),
            "handle (0.65, 0.3, 0.3), pulled 0.2 m",
        ),
    ];
    let doors: Vec<(TaskPath, &str)> = vec![
        (
            panda_door().path,
            "built-in panda_door: hinge (0.55, 0), radius 0.4 m, handle toward −y, 90°",
        ),
        (
            door(0.6, 0.0, 0.3, 1.0, 0.7, 75f64.to_radians()),
            "hinge (0.6, 0), radius 0.3 m, handle toward +y, z 0.7, 75°",
        ),
        (
            door(0.7, 0.05, 0.45, -1.0, 0.5, 80f64.to_radians()),
            "hinge (0.7, 0.05), radius 0.45 m, handle toward −y, z 0.5, 80°",
        ),
        (
            door(0.65, -0.1, 0.35, 1.0, 0.6, 60f64.to_radians()),
            "hinge (0.65, −0.1), radius 0.35 m, handle toward +y, z 0.6, 60°",
        ),
    ];
    let mut solver = IkSolver::new(chain, IkParams::default());
    let lower: Vec<f64> = chain.lower_limits().collect();
    let upper: Vec<f64> = chain.upper_limits().collect();
    let mut out = Vec::new();
    let (mut next_drawer, mut next_door) = (0, 0);
    for i in 0..n {
        let is_door = i % 2 == 1;
        let (list, k) = if is_door {
            (&doors, &mut next_door)
        } else {
            (&drawers, &mut next_drawer)
        };
        let theta0 = if is_door {
            panda_door().theta0
        } else {
            PANDA_REACH_FORWARD.to_vec()
        };
        let kind = if is_door { "door" } else { "drawer" };
        // The next variation that decodes (a fixed list, so the same ones every run).
        let mut found = None;
        while let Some((path, description)) = list.get(*k) {
            *k += 1;
            if let Some(traj) = decode(&mut solver, path, &theta0, &lower, &upper) {
                found = Some((path, description, traj));
                break;
            }
        }
        let Some((path, description, traj)) = found else {
            return Err(CrosscheckError::NoIkSolution(format!(
                "{kind} variation {} of {}",
                *k,
                list.len()
            )));
        };
        let index = *k - 1;
        let name = format!("{kind}_{index}");
        let dof = chain.dof();
        out.push(CrosscheckProblem {
            name,
            kind: kind.to_string(),
            description: description.to_string(),
            base_pose: PoseSpec::from_pose(&Pose::identity()),
            start: traj[..dof].to_vec(),
            goal: traj[traj.len() - dof..].to_vec(),
            goal_parameter: path.end(),
            path: PathSpec::from_task_path(path),
        });
    }
    Ok(out)
}

/// SeqIK over ten waypoints from `theta0`, then from up to 2000 fixed random θ0. One IK solve per
/// waypoint (the paper's SeqIK): only the first and last states are kept, and the committed
/// problems (`docs/results/ompl_crosscheck`) were made with it.
fn decode(
    solver: &mut IkSolver<'_>,
    path: &TaskPath,
    theta0: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> Option<Vec<f64>> {
    use rand::Rng;
    let waypoints = path.waypoints(10);
    let mut traj = Vec::new();
    let params = SeqIkParams {
        substeps: mpao_decode::paper_substeps(),
        ..SeqIkParams::default()
    };
    if seqik(solver, &params, theta0, &waypoints, &mut traj).is_ok() {
        return Some(traj);
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for _ in 0..2000 {
        let seed: Vec<f64> = lower
            .iter()
            .zip(upper)
            .map(|(l, u)| rng.random_range(*l..=*u))
            .collect();
        if seqik(solver, &params, &seed, &waypoints, &mut traj).is_ok() {
            return Some(traj);
        }
    }
    None
}

/// Our planner's outcome on one problem.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrosscheckOutcome {
    /// Problem name.
    pub problem: String,
    /// Run index (seed offset).
    pub run: usize,
    /// Whether the planner returned a path within the budget.
    pub planned: bool,
    /// Whether the path passes the metric (deviation, goal).
    pub success: bool,
    /// Largest translational deviation of the densified path (m).
    pub max_translation_deviation_m: Option<f64>,
    /// Largest rotational deviation of the densified path (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// Goal position error (m).
    pub goal_translation_error_m: Option<f64>,
    /// Goal rotation error (rad).
    pub goal_rotation_error_rad: Option<f64>,
    /// `max_translation_deviation_m` under its old name, kept for one release (deprecated).
    pub max_translation_deviation: Option<f64>,
    /// `max_rotation_deviation_rad` under its old name, kept for one release (deprecated).
    pub max_rotation_deviation: Option<f64>,
    /// `goal_translation_error_m` under its old name, kept for one release (deprecated).
    pub goal_translation_error: Option<f64>,
    /// `goal_rotation_error_rad` under its old name, kept for one release (deprecated).
    pub goal_rotation_error: Option<f64>,
    /// States of the returned path.
    pub path_states: usize,
    /// States after densifying to the metric's joint step.
    pub densified_states: usize,
    /// Planning wall time (s).
    pub seconds: f64,
}

/// Plans `problem` in free space (every state valid: no collision checks at all) within `budget`
/// and runs mpao's metric (densify to 0.01 rad, deviation ≤ 0.01 m / 0.01 rad, goal reached).
pub fn run_problem(
    chain: &SerialChain,
    problem: &PreparedProblem,
    settings: &ConstrainedSettings,
    budget: Duration,
    run: usize,
) -> CrosscheckOutcome {
    let seed = problem
        .name
        .bytes()
        .fold(11u64, |h, b| h.wrapping_mul(131).wrapping_add(u64::from(b)))
        .wrapping_add(run as u64 * 7919);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut manifold = TaskManifold::new(chain, &problem.path);
    let begin = Instant::now();
    let found = constrained_rrt_connect(
        &mut manifold,
        &problem.start,
        &problem.goal,
        &mut |_| true,
        settings,
        &mut rng,
        begin + budget,
    );
    let seconds = begin.elapsed().as_secs_f64();
    let dof = chain.dof();
    let states = found.map(|states| {
        states
            .into_iter()
            .map(|mut x| {
                x.truncate(dof);
                x
            })
            .collect()
    });
    measured(chain, problem, run, seconds, states)
}

/// Plans `problem` in free space with the ladder (`crate::ladder::free_space`) from its start
/// configuration within `budget`, measured with the metric as [`run_problem`]'s paths are.
pub fn run_ladder_problem(
    chain: &SerialChain,
    problem: &PreparedProblem,
    settings: &crate::ladder::LadderSettings,
    budget: Duration,
    run: usize,
) -> CrosscheckOutcome {
    let dof = chain.dof();
    let seed = problem
        .name
        .bytes()
        .fold(13u64, |h, b| h.wrapping_mul(131).wrapping_add(u64::from(b)))
        .wrapping_add(run as u64 * 7919);
    let begin = Instant::now();
    let found = crate::ladder::free_space::plan_free_space(
        chain,
        &problem.path,
        &problem.start[..dof],
        settings,
        seed,
        begin + budget,
    );
    let seconds = begin.elapsed().as_secs_f64();
    measured(chain, problem, run, seconds, found.ok())
}

/// The outcome of a planner's joint path (`None`: no path) measured with the metric in free space.
fn measured(
    chain: &SerialChain,
    problem: &PreparedProblem,
    run: usize,
    seconds: f64,
    states: Option<Vec<Vec<f64>>>,
) -> CrosscheckOutcome {
    let mut outcome = CrosscheckOutcome {
        problem: problem.name.clone(),
        run,
        planned: states.is_some(),
        success: false,
        max_translation_deviation_m: None,
        max_rotation_deviation_rad: None,
        goal_translation_error_m: None,
        goal_rotation_error_rad: None,
        max_translation_deviation: None,
        max_rotation_deviation: None,
        goal_translation_error: None,
        goal_rotation_error: None,
        path_states: 0,
        densified_states: 0,
        seconds,
    };
    if let Some(states) = states {
        let flat: Vec<f64> = states.iter().flatten().copied().collect();
        let mut checker = PlanChecker::new(chain, PlanTolerances::default());
        let eval = checker.check(
            &flat,
            &problem.path,
            &mut NoCollisions,
            CheckMode::Exhaustive,
        );
        outcome.success = eval.is_success();
        outcome.max_translation_deviation_m = Some(eval.max_translation_deviation);
        outcome.max_rotation_deviation_rad = Some(eval.max_rotation_deviation);
        outcome.goal_translation_error_m = Some(eval.goal_translation_error);
        outcome.goal_rotation_error_rad = Some(eval.goal_rotation_error);
        outcome.max_translation_deviation = outcome.max_translation_deviation_m;
        outcome.max_rotation_deviation = outcome.max_rotation_deviation_rad;
        outcome.goal_translation_error = outcome.goal_translation_error_m;
        outcome.goal_rotation_error = outcome.goal_rotation_error_rad;
        outcome.path_states = states.len();
        outcome.densified_states = eval.states;
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A problem file of the six built-in problems.
    fn builtin_file(chain: &SerialChain) -> CrosscheckProblems {
        CrosscheckProblems {
            format: FORMAT.into(),
            version: VERSION,
            tcp_frame: mpao_robot::panda::TCP_LINK.into(),
            joints: vec![],
            lower: vec![],
            upper: vec![],
            constraint: String::new(),
            tolerances: PlanTolerances::default(),
            problems: builtin_problems(chain, 6).unwrap(),
        }
    }

    #[test]
    fn builtin_problems_round_trip_and_prepare() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let file = builtin_file(&chain);
        let problems = &file.problems;
        assert_eq!(problems.len(), 6);
        assert_eq!(problems.iter().filter(|p| p.kind == "door").count(), 3);
        let prepared = file.prepare(&chain).unwrap();
        assert_eq!(prepared.len(), 6);
        // A bad field is named.
        let mut bad = file.clone();
        if let PathSpec::Line { direction, .. } = &mut bad.problems[0].path {
            *direction = [0.0, 0.0, 2.0];
        }
        let err = bad.prepare(&chain).unwrap_err().to_string();
        assert!(err.starts_with("problems[0].path.direction"), "{err}");
        // A version 1 file (paths tagged "type") is refused with how to convert it.
        let mut old = file.clone();
        old.version = 1;
        let err = old.prepare(&chain).unwrap_err().to_string();
        assert!(
            err.starts_with("version: 1:")
                && err.contains("rename each path's \"type\" to \"kind\""),
            "{err}"
        );
    }

    /// The free-space drawers and doors are solvable (each has a start and goal on its path):
    /// the ladder solves every one within the metric, its path one state per rung.
    #[test]
    fn the_ladder_solves_every_free_space_problem() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let file = builtin_file(&chain);
        let settings = crate::ladder::LadderSettings::default();
        for problem in file.prepare(&chain).unwrap() {
            let outcome =
                run_ladder_problem(&chain, &problem, &settings, Duration::from_secs(60), 0);
            assert!(outcome.success, "{}: {outcome:?}", problem.name);
            assert_eq!(outcome.path_states, 9 * settings.substeps + 1);
            assert!(outcome.max_translation_deviation_m.unwrap() <= 0.01);
        }
    }
}
