//! MPAO's evaluation (paper §V-B, Fig. 6): MPAO and its baselines in the same query loop on the
//! test split, success vs number of tries per articulation type.
//!
//! - [`job`]: one evaluation as a job ([`job::run_eval`]): models and Θ settled, the report written;
//! - [`evaluate`]: the query loop for every method, judged in the full simulator;
//! - [`method`]: the methods, the settings and the inputs an evaluation runs with;
//! - [`ik_init`]: the IK-initialization baseline (IK over base and arm, then SeqIK);
//! - [`proposers`]: each method as a [`proposers::Proposer`] of what to decode, try by try;
//! - [`report`]: curves, the markdown table, CSV and the Fig. 6 plots;
//! - [`table_two_report`]: Table II and Fig. 5 of a full-information search as files;
//! - [`detection`]: the detector on each object's view against the world's annotation (§V-C);
//! - [`detection_report`]: its table, curves, CSV and Fig. 6 with detected waypoints.

pub mod detection;
pub mod detection_report;
pub mod evaluate;
pub mod ik_init;
pub mod job;
pub mod method;
pub mod proposers;
pub mod report;
pub mod table_two_report;

pub use evaluate::{
    evaluate_split, sample_per_type, EvalInputs, EvalSettings, Method, QueryResult,
};
pub use job::{run_eval, run_eval_on, EvalError, EvalEvent, EvalReport, EvalRequest};

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("writing the report")]
    Write(#[from] mpao_world::WorldError),
    /// A chart could not be drawn.
    #[error("drawing the chart")]
    Plot(#[from] mpao_render::plot::PlotError),
    /// The JSON could not be made.
    #[error("the report's JSON")]
    Json(#[from] serde_json::Error),
}
