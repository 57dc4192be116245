//! `mpao eval`: MPAO and its baselines on one split, success vs number of tries (paper Fig. 6).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::Result;
use clap::Args;
use mpao_eval::{run_eval, EvalEvent, EvalReport, EvalRequest, Method};

use super::progress::bar;

/// Arguments of `mpao eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: PathBuf,
    /// Split to evaluate.
    #[arg(long, value_enum, default_value_t = SplitArg::Test)]
    pub(crate) split: SplitArg,
    /// Trained model directory (from `mpao train`); its prior.json ranks "MPAO (No NN)". Without
    /// it, methods that need a model use the one that ships with mpao (`paper` preset, seed 0).
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// Methods, comma-separated: mpao, mpao-image (f's logits without the task prior), no-nn,
    /// random, ik-init, il, il-loose (default: mpao, no-nn, random, ik-init, plus il and il-loose
    /// with --imitation).
    #[arg(long, value_delimiter = ',', value_parser = method_names())]
    pub(crate) methods: Option<Vec<Method>>,
    /// Trained imitation-learning model (from `mpao train --kind imitation`).
    #[arg(long)]
    pub(crate) imitation: Option<PathBuf>,
    /// Tries per query.
    #[arg(long, default_value_t = 100, value_parser = super::count_in(1, mpao_search::theta::SIZE))]
    pub(crate) max_tries: usize,
    /// Seed of views (must differ from training's only in split, which it does), orders and IK.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Where the report goes (fig6.md, fig6.csv, fig6_<type>.png, eval.json).
    #[arg(long, default_value = "mpao-eval")]
    pub(crate) out: PathBuf,
    /// Evaluate an even sample of at most N objects per articulation type of the split (spread
    /// over each type's objects in world order) instead of all of them.
    #[arg(long, value_name = "N", value_parser = super::count_in(1, 1_000_000))]
    pub(crate) per_type: Option<usize>,
    /// Print the curves as JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Check plans against the depth image's voxels alone, unseen space free everywhere (the
    /// paper's internal check), without the base support under surfaces seen from above.
    #[arg(long)]
    pub(crate) no_base_support: bool,
    /// Whether the base moves during execution: the model's labels decide (`mpao label
    /// --base-motion`); given with `--model`, it must agree with them; without `--model`, it
    /// picks the shipped model trained that way. The imitation baseline's base stays fixed.
    #[arg(long, value_enum)]
    pub(crate) base_motion: Option<super::BaseMotionArg>,
    /// The robot (a directory from `mpao robot import`; default: the built-in Panda).
    #[command(flatten)]
    pub(crate) robot: crate::robot_arg::RobotDirArg,
}

/// `--methods` values: [`Method::name`]'s names, listed by clap as its possible values.
fn method_names() -> impl clap::builder::TypedValueParser<Value = Method> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Method::ALL.map(Method::name))
        .try_map(|name| Method::from_name(&name).ok_or("not a method"))
}

/// `--split` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SplitArg {
    /// The training split.
    Train,
    /// The validation split.
    Val,
    /// The test split.
    Test,
}

impl SplitArg {
    /// The split it names.
    pub fn split(self) -> mpao_world::Split {
        match self {
            Self::Train => mpao_world::Split::Train,
            Self::Val => mpao_world::Split::Val,
            Self::Test => mpao_world::Split::Test,
        }
    }
}

impl EvalArgs {
    /// The library's request for these flags.
    fn request(&self) -> EvalRequest {
        EvalRequest {
            model: self.model.clone(),
            imitation: self.imitation.clone(),
            methods: self.methods.clone(),
            max_tries: self.max_tries,
            seed: self.seed,
            per_type: self.per_type,
            base_support: !self.no_base_support,
            base_motion: self.base_motion.map(super::BaseMotionArg::motion),
            ..EvalRequest::new(&self.world, self.split.split(), &self.out)
        }
    }
}

/// A progress bar on stderr that shows an evaluation's events.
pub(crate) struct EvalProgress(indicatif::ProgressBar);

/// A hidden-until-started evaluation progress bar.
pub(crate) fn eval_progress() -> EvalProgress {
    EvalProgress(bar(0, "evaluating"))
}

impl EvalProgress {
    /// Shows `event`.
    pub(crate) fn show(&self, event: EvalEvent<'_>) {
        let pb = &self.0;
        match event {
            EvalEvent::Note(note) => pb.suspend(|| eprintln!("{note}")),
            EvalEvent::ThetaObject => {
                pb.set_message("theta select: training objects");
                pb.set_length(mpao_search::search::THETA_SELECTION.sample_objects as u64);
                pb.inc(1);
            }
            EvalEvent::Start { objects } => {
                pb.set_message("evaluating");
                pb.set_position(0);
                pb.set_length(objects as u64);
            }
            EvalEvent::Evaluated { .. } => pb.inc(1),
        }
    }

    /// Clears the bar.
    pub(crate) fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// Evaluates `request` for the robot `robot` names, with progress bars on stderr.
pub fn evaluate_and_report(
    request: &EvalRequest,
    robot: &crate::robot_arg::RobotDirArg,
) -> Result<EvalReport> {
    let robot = robot.load()?;
    let progress = eval_progress();
    let report = run_eval(
        request,
        &robot,
        &|e| progress.show(e),
        &AtomicBool::new(false),
    );
    progress.finish();
    Ok(report?)
}

/// Runs `mpao eval`.
pub fn run(args: EvalArgs) -> Result<()> {
    let report = evaluate_and_report(&args.request(), &args.robot)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report.curves)?);
    } else {
        print!("{}", report.markdown);
        eprintln!(
            "{} queries in {:.1} s; report in {}",
            report.results.len(),
            report.seconds,
            args.out.display()
        );
    }
    Ok(())
}
