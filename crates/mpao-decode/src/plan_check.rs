//! The world-free half of the paper's plan metric (§V-A): densify the joint trajectory, measure
//! every state's deviation from the task path and the goal error, and ask a per-state validity
//! hook (collision checking, supplied by the world) about each state.

use mpao_robot::{KinematicsData, SerialChain};

use crate::densify::for_each_densified_state;
use crate::task_path::TaskPath;

/// Thresholds of the metric; the defaults are the paper's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanTolerances {
    /// Largest joint move between consecutive densified states (rad).
    pub max_joint_step: f64,
    /// Largest allowed distance of any state from the task path (m).
    pub path_translation: f64,
    /// Largest allowed rotation of any state from the task path (rad).
    pub path_rotation: f64,
    /// Largest allowed distance of the last state from the goal pose (m).
    pub goal_translation: f64,
    /// Largest allowed rotation of the last state from the goal pose (rad).
    pub goal_rotation: f64,
}

impl Default for PlanTolerances {
    fn default() -> Self {
        Self {
            max_joint_step: 0.01,
            path_translation: 0.01,
            path_rotation: 0.01,
            goal_translation: 0.01,
            goal_rotation: 0.01,
        }
    }
}

/// What a validity hook found wrong with a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StateViolation {
    /// Two non-adjacent robot links overlap.
    SelfCollision,
    /// The robot overlaps the static scene.
    SceneCollision,
    /// The robot overlaps the articulated part anywhere but the grasp.
    MovingPartCollision,
    /// The mobile base overlaps the scene.
    BaseCollision,
}

impl StateViolation {
    /// snake_case name, as written in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::SelfCollision => "self_collision",
            Self::SceneCollision => "scene_collision",
            Self::MovingPartCollision => "moving_part_collision",
            Self::BaseCollision => "base_collision",
        }
    }
}

/// Per-state validity hook: collision checks live in the world, not here.
pub trait StateValidator {
    /// Checks densified state `index` with joint values `q`, whose forward kinematics the
    /// checker has just computed into `kinematics` (reuse it rather than redoing FK), with the
    /// part at articulation value `articulation` (the task-path parameter closest to the state's
    /// end effector).
    fn check_state(
        &mut self,
        index: usize,
        q: &[f64],
        kinematics: &KinematicsData,
        articulation: f64,
    ) -> Result<(), StateViolation>;
}

/// A validator that accepts every state (free space).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoCollisions;

impl StateValidator for NoCollisions {
    fn check_state(
        &mut self,
        _: usize,
        _: &[f64],
        _: &KinematicsData,
        _: f64,
    ) -> Result<(), StateViolation> {
        Ok(())
    }
}

/// The first reason a plan fails the metric.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlanFailure {
    /// A densified state leaves the task path by more than the tolerance.
    PathDeviation {
        /// Densified state index.
        state: usize,
        /// Its translational deviation (m).
        translation: f64,
        /// Its rotational deviation (rad).
        rotation: f64,
    },
    /// A densified state fails the validity hook.
    InvalidState {
        /// Densified state index.
        state: usize,
        /// What the hook found.
        violation: StateViolation,
    },
    /// The last state is not at the goal.
    GoalNotReached {
        /// Goal position error (m).
        translation: f64,
        /// Goal rotation error (rad).
        rotation: f64,
    },
}

/// The metric's verdict on one plan.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanEvaluation {
    /// Densified states examined (all of them unless the check stopped at a failure).
    pub states: usize,
    /// Largest translational deviation over the examined states (m).
    pub max_translation_deviation: f64,
    /// Largest rotational deviation over the examined states (rad).
    pub max_rotation_deviation: f64,
    /// Position error of the last state from the goal (m; NaN if not reached by the check).
    pub goal_translation_error: f64,
    /// Rotation error of the last state from the goal (rad; NaN if not reached by the check).
    pub goal_rotation_error: f64,
    /// `None` when the plan passes.
    pub failure: Option<PlanFailure>,
}

impl PlanEvaluation {
    /// Whether the plan passes every part of the metric.
    pub fn is_success(&self) -> bool {
        self.failure.is_none()
    }
}

/// Whether to stop at the first failure (fast, for search) or examine every state (for reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckMode {
    /// Stop at the first failing state.
    FirstFailure,
    /// Measure every state; the failure reported is still the first one.
    Exhaustive,
}

/// Reusable workspace that runs the metric for one chain (FK data and a state buffer).
#[derive(Clone, Debug)]
pub struct PlanChecker<'a> {
    chain: &'a SerialChain,
    tolerances: PlanTolerances,
    data: KinematicsData,
    scratch: Vec<f64>,
}

impl<'a> PlanChecker<'a> {
    /// A checker for `chain` with the metric's `tolerances`.
    pub fn new(chain: &'a SerialChain, tolerances: PlanTolerances) -> Self {
        Self {
            chain,
            tolerances,
            data: KinematicsData::new(chain),
            scratch: vec![0.0; chain.dof()],
        }
    }

    /// The thresholds this checker applies.
    pub fn tolerances(&self) -> &PlanTolerances {
        &self.tolerances
    }

    /// Runs the metric on a joint trajectory (row-major, `states × dof`) against `path` (in the
    /// chain's base frame), calling `validator` on every densified state that is on the path.
    pub fn check(
        &mut self,
        trajectory: &[f64],
        path: &TaskPath,
        validator: &mut impl StateValidator,
        mode: CheckMode,
    ) -> PlanEvaluation {
        let (chain, data, scratch, tolerances) = (
            self.chain,
            &mut self.data,
            &mut self.scratch[..],
            &self.tolerances,
        );

        let dof = chain.dof();
        let mut eval = PlanEvaluation {
            states: 0,
            max_translation_deviation: 0.0,
            max_rotation_deviation: 0.0,
            goal_translation_error: f64::NAN,
            goal_rotation_error: f64::NAN,
            failure: None,
        };
        let total_states = trajectory.len() / dof;
        if total_states == 0 {
            eval.failure = Some(PlanFailure::GoalNotReached {
                translation: f64::INFINITY,
                rotation: f64::INFINITY,
            });
            return eval;
        }
        let goal = path.pose_at(path.end());
        let last_input = total_states - 1;
        let mut stopped = false;
        let visited = for_each_densified_state(
            trajectory,
            dof,
            tolerances.max_joint_step,
            scratch,
            |i, q| {
                chain.forward_kinematics(data, q);
                let d = path.deviation(data.tip());
                eval.max_translation_deviation = eval.max_translation_deviation.max(d.translation);
                eval.max_rotation_deviation = eval.max_rotation_deviation.max(d.rotation);
                if d.translation > tolerances.path_translation
                    || d.rotation > tolerances.path_rotation
                {
                    eval.failure.get_or_insert(PlanFailure::PathDeviation {
                        state: i,
                        translation: d.translation,
                        rotation: d.rotation,
                    });
                    if mode == CheckMode::FirstFailure {
                        stopped = true;
                        return false;
                    }
                }
                if eval.failure.is_none() || mode == CheckMode::Exhaustive {
                    if let Err(violation) = validator.check_state(i, q, data, d.parameter) {
                        eval.failure.get_or_insert(PlanFailure::InvalidState {
                            state: i,
                            violation,
                        });
                        if mode == CheckMode::FirstFailure {
                            stopped = true;
                            return false;
                        }
                    }
                }
                true
            },
        );
        eval.states = visited;
        if !stopped {
            let last = &trajectory[last_input * dof..];
            chain.forward_kinematics(data, last);
            let goal_error = crate::ik::pose_error(data.tip(), &goal);
            eval.goal_translation_error = goal_error.fixed_rows::<3>(0).norm();
            eval.goal_rotation_error = goal_error.fixed_rows::<3>(3).norm();
            if eval.goal_translation_error > tolerances.goal_translation
                || eval.goal_rotation_error > tolerances.goal_rotation
            {
                eval.failure.get_or_insert(PlanFailure::GoalNotReached {
                    translation: eval.goal_translation_error,
                    rotation: eval.goal_rotation_error,
                });
            }
        }
        eval
    }
}
