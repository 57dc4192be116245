//! A complete Cartesian-path planner in the ladder-graph family (ROS-Industrial's Descartes,
//! `descartes_light`): the ceiling that SeqIK+θ0 is measured against.
//!
//! Three parts kept apart, each testable on its own:
//! - [`rungs`]: the poses along the task path where vertices are sampled;
//! - [`sampler`]: IK solutions per rung, spread over the arm's redundancy, and continuations of
//!   the vertices reached;
//! - [`graph`]: the cheapest path in joint motion through the layers, edges tested lazily.
//!
//! [`base_ladder`] runs them along one task path from one base, over any world's checks
//! ([`LadderChecks`]); [`planner`] puts them together on one object over Θ's base placements (or
//! a finer grid, [`settings`]), the edge test being the metric's own per-state check of the
//! densified chord (`FeasibilityChecker::chord_failure`) and the returned plan judged like any
//! SeqIK+θ0 plan; [`split`] runs many objects in parallel and summarises them per type;
//! [`free_space`] plans a task path with no collisions at all (the cross-check problems).

pub mod base_ladder;
pub mod free_space;
pub mod graph;
pub mod planner;
pub mod rungs;
pub mod sampler;
pub mod settings;
pub mod split;

pub use base_ladder::{LadderChecks, LadderFailure};
pub use planner::{plan_object, LadderResult, SeqIkVerdict};
pub use settings::{BaseGrid, LadderSettings};
pub use split::{plan_objects, summarize, TypeSummaries, TypeSummary};
