//! Planning baselines (paper §V-A): unconstrained RRT-Connect in joint space, between IK solutions
//! of the first and last waypoints or through all ten, checked with the same collision world and
//! metric as SeqIK+θ0.
//!
//! - [`rrt`]: RRT-Connect with shortcutting over any validity predicate;
//! - [`baseline`]: the per-object baseline and its Table II row.

pub mod baseline;
pub mod rrt;
