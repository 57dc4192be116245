//! A complete Cartesian-path planner in the ladder-graph family (ROS-Industrial's Descartes,
//! `descartes_light`): the ceiling that SeqIK+θ0 is measured against.
//!
//! Three parts kept apart, each testable on its own:
//! - [`rungs`]: the poses along the task path where vertices are sampled;
//! - [`sampler`]: IK solutions per rung, spread over the arm's redundancy, and continuations of
//!   the vertices reached;
//! - [`graph`]: the cheapest path in joint motion through the layers, edges tested lazily.
//!
//! [`planner`] puts them together on one object over Θ's base placements (or a finer grid), the
//! edge test being the metric's own per-state check of the densified chord
//! (`FeasibilityChecker::chord_failure`) and the returned plan judged like any SeqIK+θ0 plan;
//! [`split`] runs many objects in parallel and summarises them per type.

pub mod graph;
pub mod planner;
pub mod rungs;
pub mod sampler;
pub mod split;

pub use planner::{
    plan_object, BaseGrid, LadderFailure, LadderResult, LadderSettings, SeqIkVerdict,
};
pub use split::{plan_objects, summarize, TypeSummaries, TypeSummary};
