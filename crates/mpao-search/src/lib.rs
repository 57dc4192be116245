//! Search over the candidate set Θ for mpao: full-information search (paper §V-A, Table II,
//! Fig. 5) and label generation (§IV-B).
//!
//! - [`theta`]: Θ's grid, heights and arm configurations, and their selection;
//! - [`label`]: decoding and checking every candidate of one object, with early rejection;
//! - [`dataset`]: the on-disk label format, atomic per-object files, resume and shards;
//! - [`search`]: first-feasible search per object and its Table II / Fig. 5 aggregates.

pub mod dataset;
pub mod label;
pub mod search;
pub mod theta;
