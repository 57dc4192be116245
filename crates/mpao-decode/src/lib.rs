//! Decoding for mpao: turning a strategy θ0 and end-effector waypoints into a joint trajectory
//! (SeqIK, paper §IV-A), and the world-free half of the paper's plan metric.
//!
//! - [`ik`]: damped least-squares IK with joint limits and restarts;
//! - [`seqik`]: IK per waypoint (and per substep on the path between waypoints), warm-started
//!   from the previous solution;
//! - [`densify`]: interpolation to ≤ 0.01 rad joint steps;
//! - [`task_path`]: the continuous end-effector path (line or arc) a part imposes;
//! - [`plan_check`]: deviation, goal error and a per-state validity hook for collisions;
//! - [`path_spec`]: the one JSON form of poses and task paths that files and requests carry;
//! - [`problem`]: one SeqIK problem decoded and checked (no collisions);
//! - [`problem_json`]: `mpao seqik`'s problem document, read field by field ([`json_fields`]);
//! - [`whole_body`]: SeqIK over the base's planar motion and the arm together.

pub mod builtin;
pub mod densify;
pub mod ik;
pub mod json_fields;
pub mod path_spec;
pub mod plan_check;
pub mod problem;
pub mod problem_json;
pub mod seqik;
pub mod task_path;
pub mod whole_body;

pub use ik::{IkFailure, IkParams, IkReport, IkSolver};
pub use path_spec::{PathSpec, PoseSpec, SpecError};
pub use plan_check::{
    CheckMode, NoCollisions, PlanChecker, PlanEvaluation, PlanFailure, PlanTolerances,
    StateValidator, StateViolation,
};
pub use problem::{Decoded, SeqikProblem};
pub use seqik::{
    paper_substeps, seqik, seqik_with, waypoint_states, SeqIkFailure, SeqIkParams,
    DEFAULT_SUBSTEPS, SUBSTEPS_RANGE,
};
pub use task_path::{PathDeviation, TaskPath};
pub use whole_body::BaseMotion;
