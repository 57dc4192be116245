//! One module per `mpao` subcommand.

pub mod annotate;
pub mod baseline;
pub mod check;
pub mod demo;
pub mod eval;
pub mod label;
pub mod plan;
pub mod plan_picture;
pub mod progress;
pub mod render;
pub mod robot;
pub mod search;
pub mod seqik;
pub mod train;
pub mod world;
