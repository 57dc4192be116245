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

/// Parses `--seqik-substeps`: SeqIK's IK solves per interval between waypoints, within
/// [`mpao_decode::SUBSTEPS_RANGE`] (1: the paper's SeqIK).
pub(crate) fn parse_substeps(text: &str) -> Result<usize, String> {
    let range = mpao_decode::SUBSTEPS_RANGE;
    match text.parse::<usize>() {
        Ok(n) if range.contains(&n) => Ok(n),
        _ => Err(format!("{text:?} is not an integer in {range:?}")),
    }
}
