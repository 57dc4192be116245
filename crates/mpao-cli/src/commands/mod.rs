//! One module per `mpao` subcommand.

pub mod annotate;
pub mod baseline;
pub mod check;
pub mod demo;
mod demo_paper;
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
pub mod view;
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

/// A flag parser for a finite number in `lo..=hi` (NaN and ∞ refused), stating the bound.
pub(crate) fn finite_in(
    lo: f64,
    hi: f64,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is outside {lo}..={hi}")),
        Err(_) => Err(format!("{text:?} is not a number")),
    }
}

/// A flag parser for a whole number in `lo..=hi`, stating the bound: counts that size work or
/// memory are bounded.
pub(crate) fn count_in(
    lo: usize,
    hi: usize,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |text| match text.trim().parse::<usize>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is outside {lo}..={hi}")),
        Err(_) => Err(format!("{text:?} is not a whole number in {lo}..={hi}")),
    }
}

/// [`count_in`] for pixel sizes.
pub(crate) fn pixels_in(
    lo: u32,
    hi: u32,
) -> impl Fn(&str) -> Result<u32, String> + Clone + Send + Sync + 'static {
    move |text| match text.trim().parse::<u32>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} pixels is outside {lo}..={hi}")),
        Err(_) => Err(format!(
            "{text:?} is not a whole number of pixels in {lo}..={hi}"
        )),
    }
}
