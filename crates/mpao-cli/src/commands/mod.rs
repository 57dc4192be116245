//! One module per `mpao` subcommand.

pub mod annotate;
pub mod baseline;
pub mod check;
pub mod demo;
pub mod detect;
pub mod eval;
pub mod label;
pub mod ladder;
pub mod plan;
pub mod progress;
pub mod render;
pub mod robot;
pub mod robot_import;
pub mod search;
pub mod seqik;
pub mod serve;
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

/// `--base-motion`: whether the base moves during execution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum BaseMotionArg {
    /// The base stands still at θ0 (the paper).
    #[default]
    Fixed,
    /// Whole-body SeqIK: the base translates and turns in the plane with the arm.
    Holonomic,
}

/// `--base-model`: what the base is checked as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum BaseModelArg {
    /// A 0.6 m × 0.6 m column from the floor to the mount height.
    #[default]
    Column,
    /// No base body: the arm floats at its mount height (the paper's Table II's assumption).
    Floating,
}

impl BaseModelArg {
    /// The library's base model.
    pub fn model(self) -> mpao_check::BaseModel {
        match self {
            Self::Column => mpao_check::BaseModel::Column,
            Self::Floating => mpao_check::BaseModel::Floating,
        }
    }
}

impl BaseMotionArg {
    /// The library's base motion.
    pub fn motion(self) -> mpao_decode::whole_body::BaseMotion {
        match self {
            Self::Fixed => mpao_decode::whole_body::BaseMotion::Fixed,
            Self::Holonomic => mpao_decode::whole_body::BaseMotion::Holonomic,
        }
    }
}

/// The split `--split` names and the world in `dir`, each refused with the flag or the directory.
pub(crate) fn split_and_world(
    split: &str,
    dir: &std::path::Path,
) -> anyhow::Result<(mpao_world::Split, mpao_world::World)> {
    let Some(parsed) = mpao_world::Split::parse(split) else {
        anyhow::bail!("--split {split:?}: expected train, val or test");
    };
    let world = anyhow::Context::with_context(mpao_world::io::load_world(dir), || {
        format!("loading the world in {}", dir.display())
    })?;
    Ok((parsed, world))
}

/// Prints a library's notes (warnings, files written) on stderr.
pub(crate) fn print_notes(notes: &[String]) {
    for note in notes {
        eprintln!("{note}");
    }
}

/// The world's Θ for `robot`, selected first (with a progress bar) when it has none
/// (`mpao_rank::run_setup::world_theta`).
pub(crate) fn world_theta(
    robot: &mpao_check::Robot,
    world: &mpao_world::World,
    dir: &std::path::Path,
) -> anyhow::Result<mpao_search::theta::ThetaSet> {
    let pb = progress::bar(0, "theta select: training objects");
    pb.set_length(mpao_search::search::THETA_SELECTION.sample_objects as u64);
    let choice = mpao_rank::run_setup::world_theta(robot, world, dir, &|| pb.inc(1))?;
    pb.finish_and_clear();
    print_notes(&choice.notes);
    Ok(choice.theta)
}

/// The model `--model` and `--base-motion` name for `robot` (`mpao_rank::run_setup::query_model`),
/// its notes printed.
pub(crate) fn query_model(
    model: &Option<std::path::PathBuf>,
    base_motion: Option<BaseMotionArg>,
    world_dir: Option<&std::path::Path>,
    robot: &mpao_check::Robot,
) -> anyhow::Result<mpao_rank::run_setup::QueryModel> {
    let motion = base_motion.map(BaseMotionArg::motion);
    let model = mpao_rank::run_setup::query_model(model.as_deref(), motion, world_dir, robot)?;
    print_notes(&model.notes);
    Ok(model)
}

/// The whole-body chain of `robot`, when `motion` asks for one.
pub(crate) fn whole_body_chain(
    robot: &mpao_check::Robot,
    motion: BaseMotionArg,
) -> anyhow::Result<Option<mpao_robot::SerialChain>> {
    Ok(robot.whole_body(motion.motion())?)
}

/// `n` comma-separated finite numbers of flag `flag`.
pub(crate) fn numbers(text: &str, flag: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| {
            anyhow::Context::with_context(s.trim().parse::<f64>(), || {
                format!("{flag}: {s:?} is not a number")
            })
        })
        .collect::<anyhow::Result<_>>()?;
    if values.len() != n {
        anyhow::bail!(
            "{flag}: expected {n} comma-separated numbers, got {}",
            values.len()
        );
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        anyhow::bail!("{flag}: {v} is not a finite number");
    }
    Ok(values)
}

/// `mutex`'s guard, also when another thread panicked holding it (progress bars only).
pub(crate) fn lock<T>(mutex: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}
