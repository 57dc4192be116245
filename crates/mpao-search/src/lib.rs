//! Search over the candidate set Θ for mpao: full-information search (paper §V-A, Table II,
//! Fig. 5) and label generation (§IV-B).
//!
//! - [`theta`]: Θ's grid, heights and arm configurations, and their selection;
//! - [`label`]: decoding and checking every candidate of one object, with early rejection;
//! - [`dataset`]: the on-disk label format, atomic per-object files, resume and shards;
//! - [`hash`]: the content hashes that tie labels and models to their world and Θ;
//! - [`label_stats`]: a dataset's verdicts per articulation type on a split;
//! - [`job`]: the resumable, shardable labelling job over a world;
//! - [`search`]: first-feasible search per object and its Table II / Fig. 5 aggregates;
//! - [`check_one`]: one candidate (or one given plan) checked in its full scene;
//! - [`plan_file`]: a returned plan read back from its file, checked against the robot.

pub mod check_one;
pub mod dataset;
mod error;
pub mod hash;
pub mod job;
pub mod label;
pub mod label_stats;
pub mod plan_file;
pub mod search;
pub mod theta;

pub use error::DatasetError;
