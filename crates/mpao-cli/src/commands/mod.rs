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

/// Parses `--seqik-substeps`: SeqIK's IK solves per interval between waypoints, 1 (the paper's
/// SeqIK) to 100.
pub(crate) fn parse_substeps(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=100).contains(&n) => Ok(n),
        _ => Err(format!("{text:?} is not an integer in 1..=100")),
    }
}
