//! Planning baselines (paper §V-A): unconstrained RRT-Connect in joint space, between IK solutions
//! of the first and last waypoints or through all ten, checked with the same collision world and
//! metric as SeqIK+θ0.
//!
//! - [`rrt`]: RRT-Connect with shortcutting over any validity predicate;
//! - [`constrained`]: RRT-Connect on the task manifold, projected or tangent-bundle (OMPL's constrained state spaces);
//! - [`baseline`]: the per-object baselines and their Table II rows;
//! - [`baseline_split`]: a baseline over a world's split, and its table;
//! - [`crosscheck`]: free-space drawer and door problems for the OMPL cross-check;
//! - [`crosscheck_run`]: those problems planned with mpao's planners, and their table;
//! - [`ladder`]: a complete Cartesian-path planner (ladder graph), the ceiling of what any plan
//!   following the task path can do.

pub mod baseline;
pub mod baseline_split;
pub mod constrained;
pub mod crosscheck;
pub mod crosscheck_run;
pub mod ladder;
pub mod rrt;
