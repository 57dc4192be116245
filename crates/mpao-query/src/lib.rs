//! One MPAO query (paper §IV-B), between the learned ranking and the evaluation: a view of the
//! target, f's ranking of Θ, the partial observation the depth image gives, decoding in ranking
//! order until a plan passes it, and the returned plan judged in the full scene.
//!
//! - [`observation`]: the scene as one view shows it, and the decode-in-order loop;
//! - [`query`]: [`query::run_query`] — settings in, [`query::QueryRun`] out (tries, times, plan);
//! - [`frame`]: [`frame::plan_frame`] — a camera frame alone, no world: detected, planned, unjudged;
//! - [`judge`]: the full-scene check every returned plan gets.

pub mod frame;
pub mod judge;
pub mod observation;
pub mod query;

pub use frame::{detect_frame, plan_frame, FramePlanOutput, FrameRun, FrameSettings};
pub use observation::{first_passing_plan, Observation, QueryPlan};
pub use query::{
    run_query, run_query_on_view, PlanCore, PlanOutput, QueryRun, QuerySettings, QueryTimes,
};

use std::path::PathBuf;

/// Why a query could not run.
#[derive(Debug, thiserror::Error)]
pub enum QueryError {
    /// The world has no object of this id.
    #[error("object {0:?}: no such object in the world")]
    NoSuchObject(String),
    /// The view index is beyond the object's valid views.
    #[error("view {view}: object {object} has fewer valid views")]
    TooFewViews {
        /// The view asked for.
        view: usize,
        /// The object.
        object: String,
    },
    /// A view-files prefix without a file stem.
    #[error("{0}: no file stem (expected DIR/STEM, e.g. p/view)")]
    NoStem(PathBuf),
    /// The view's files could not be read.
    #[error("reading the view files {prefix}_*", prefix = prefix.display())]
    ViewFiles {
        /// `DIR/STEM`.
        prefix: PathBuf,
        /// What failed, naming the file.
        #[source]
        source: mpao_render::view_files::ViewFileError,
    },
    /// The robot model could not be built.
    #[error("the robot model")]
    Robot(#[from] mpao_robot::RobotError),
    /// The collision model could not be built.
    #[error("the collision model")]
    Check(#[from] mpao_check::CheckError),
    /// The model's Θ is for another robot.
    #[error("the robot")]
    OtherRobot(#[source] Box<mpao_search::dataset::DatasetError>),
    /// A frame with no target pixel given and none recorded in its camera file.
    #[error("no target pixel: give one (`--pixel U,V`, `pixel`), or record `handle_pixel` in the camera's JSON")]
    NoTargetPixel,
    /// The view's depth image holds no measurement at all.
    #[error("the view's depth holds no valid value in any of its {pixels} pixels (all 0, non-finite or behind the camera): a plan is checked against what the depth shows, so none can be checked; give a depth image of the scene")]
    NoDepth {
        /// Pixels in the view.
        pixels: usize,
    },
    /// The view's depth image shows nothing around the target.
    #[error("the view's depth holds no valid value within {radius:.0} px of the target pixel ({u:.1}, {v:.1}): the target's surroundings are unseen, so no plan can be checked; give a depth image that sees the target, or the right target pixel", u = pixel[0], v = pixel[1])]
    NoDepthNearTarget {
        /// The target pixel (u, v).
        pixel: [f64; 2],
        /// The radius searched (pixels).
        radius: f64,
    },
    /// The robot's fingers cannot close around the target's handle: no candidate is tried.
    #[error(transparent)]
    HandDoesNotFit(#[from] mpao_check::HandMisfit),
    /// Planning from a detection, nothing was detected.
    #[error("detecting the target")]
    Detect(#[from] mpao_perceive::DetectError),
}
