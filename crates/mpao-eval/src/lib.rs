//! MPAO's evaluation (paper §V-B, Fig. 6): MPAO and its baselines in the same query loop on the
//! test split, success vs number of tries per articulation type.
//!
//! - [`evaluate`]: the query loop for every method, judged in the full simulator;
//! - [`method`]: the methods, the settings and the inputs an evaluation runs with;
//! - [`ik_init`]: the IK-initialization baseline (IK over base and arm, then SeqIK);
//! - [`proposers`]: each method as a [`proposers::Proposer`] of what to decode, try by try;
//! - [`report`]: curves, the markdown table, CSV and the Fig. 6 plots;
//! - [`detection`]: the detector on each object's view against the world's annotation (§V-C).

pub mod detection;
pub mod evaluate;
pub mod ik_init;
pub mod method;
pub mod proposers;
pub mod report;

pub use evaluate::{
    evaluate_split, sample_per_type, EvalInputs, EvalSettings, Method, QueryResult,
};
