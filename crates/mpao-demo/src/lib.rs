//! mpao's demo as one library pipeline, as `mpao demo` and Python's `mpao.demo` run it:
//!
//! - [`pipeline`]: [`run_demo`], each part in turn, the generated worlds kept in memory;
//! - [`builtin`]: the built-in drawer and door decoded from their θ0 and from random θ0;
//! - [`small_world`]: the `small` world generated, Θ chosen, its test split searched (Table II);
//! - [`learned`]: labels, a short training, every method's queries, a plan and a detection drawn;
//! - [`paper_scale`]: the shipped model at paper scale (Fig. 6 on an even sample);
//! - [`pictures`]: a query's pictures for the reports;
//! - [`readme`]: the reports' README files;
//! - [`report`]: what a run found ([`DemoReport`], `mpao demo --json`), and [`text`] in words;
//! - [`settings`]: what a run is asked for, its events and errors.

pub mod builtin;
pub mod learned;
pub mod paper_scale;
pub mod pictures;
pub mod pipeline;
pub mod readme;
pub mod report;
pub mod settings;
pub mod small_world;
pub mod text;

pub use pipeline::run_demo;
pub use report::DemoReport;
pub use settings::{DemoError, DemoEvent, DemoSettings};
