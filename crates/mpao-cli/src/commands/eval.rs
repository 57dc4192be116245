//! `mpao eval`: MPAO and its baselines on one split, success vs number of tries (paper Fig. 6).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_eval::report::curves;
use mpao_eval::{evaluate_split, EvalInputs, EvalSettings, Method};
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_world::io::load_world;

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
    #[arg(long, value_enum, value_delimiter = ',')]
    pub(crate) methods: Option<Vec<MethodArg>>,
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

/// `--methods` values: each a Fig. 6 method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// MPAO: f's logits shifted by the task prior.
    Mpao,
    /// f's logits alone.
    MpaoImage,
    /// Θ ranked by training-split success.
    NoNn,
    /// Θ in a random order per object.
    Random,
    /// IK for base and arm, then SeqIK.
    IkInit,
    /// Imitation learning.
    Il,
    /// Imitation learning judged at 0.10 m / 0.10 rad.
    IlLoose,
}

impl MethodArg {
    /// The method it names.
    fn method(self) -> Method {
        match self {
            Self::Mpao => Method::Mpao,
            Self::MpaoImage => Method::MpaoImageOnly,
            Self::NoNn => Method::NoNetwork,
            Self::Random => Method::RandomOrder,
            Self::IkInit => Method::IkInitialization,
            Self::Il => Method::ImitationLearning,
            Self::IlLoose => Method::ImitationLearningLoose,
        }
    }

    /// Its name on the command line.
    fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default()
    }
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

/// What an evaluation produced.
pub struct EvalReport {
    /// Success-vs-tries curves.
    pub curves: Vec<mpao_eval::report::Curve>,
    /// The markdown report.
    pub markdown: String,
    /// Every query's outcome.
    pub results: Vec<mpao_eval::QueryResult>,
    /// The full-information search's verdict per object.
    pub full: Vec<mpao_eval::evaluate::FullSearch>,
    /// The command line the report names.
    pub command: String,
    /// Number of queries.
    pub queries: usize,
    /// Wall time (s).
    pub seconds: f64,
}

/// The command line that reproduces `args`' evaluation.
fn eval_command(
    args: &EvalArgs,
    split: mpao_world::Split,
    method_list: &str,
    base_motion: mpao_decode::whole_body::BaseMotion,
) -> String {
    format!(
        "mpao eval --world {} --split {} {}{}--methods {} --max-tries {} --seed {}{}{}{}",
        args.world.display(),
        split.as_str(),
        args.model
            .as_ref()
            .map(|m| format!("--model {} ", m.display()))
            .unwrap_or_default(),
        args.imitation
            .as_ref()
            .map(|m| format!("--imitation {} ", m.display()))
            .unwrap_or_default(),
        method_list,
        args.max_tries,
        args.seed,
        args.per_type
            .map(|k| format!(" --per-type {k}"))
            .unwrap_or_default(),
        if args.no_base_support {
            " --no-base-support"
        } else {
            ""
        },
        if base_motion.is_fixed() {
            String::new()
        } else {
            format!(" --base-motion {}", base_motion.as_str())
        }
    )
}

/// Evaluates `args.methods` and writes the report under `args.out`.
pub fn evaluate_and_report(args: &EvalArgs) -> Result<EvalReport> {
    let method_args = args.methods.clone().unwrap_or_else(|| {
        use MethodArg::*;
        match args.imitation {
            Some(_) => vec![Mpao, NoNn, Random, IkInit, Il, IlLoose],
            None => vec![Mpao, NoNn, Random, IkInit],
        }
    });
    let method_list: Vec<String> = method_args.iter().map(|m| m.name()).collect();
    let method_list = method_list.join(",");
    let methods: Vec<Method> = method_args.iter().map(|m| m.method()).collect();
    let imitator = match (
        &args.imitation,
        methods.iter().any(|m| {
            matches!(
                m,
                Method::ImitationLearning | Method::ImitationLearningLoose
            )
        }),
    ) {
        (Some(dir), true) => Some(mpao_rank::imitation_train::Imitator::load(dir)?),
        (None, true) => bail!(
            "methods il and il-loose need --imitation MODEL (from mpao train --kind imitation)"
        ),
        _ => None,
    };
    if args.max_tries == 0 {
        bail!("--max-tries must be at least 1");
    }
    let split = args.split.split();
    let world = load_world(&args.world)
        .with_context(|| format!("loading the world in {}", args.world.display()))?;
    let needs_model = methods
        .iter()
        .any(|m| matches!(m, Method::Mpao | Method::MpaoImageOnly | Method::NoNetwork));
    let needs_ranker = methods
        .iter()
        .any(|m| matches!(m, Method::Mpao | Method::MpaoImageOnly));
    // Without --model, methods that rank use the shipped model of the base motion asked for;
    // the others rank nothing and take Θ from the world.
    let model_dir = match (&args.model, needs_model) {
        (Some(dir), _) => Some(ModelDir::at(dir)),
        (None, true) => Some(ModelDir::shipped_for(
            args.base_motion
                .map(super::BaseMotionArg::motion)
                .unwrap_or_default(),
        )),
        (None, false) => None,
    };
    let ranker = match (&model_dir, needs_ranker) {
        (Some(dir), true) => Some(Ranker::open(dir)?),
        _ => None,
    };
    let robot = args.robot.load()?;
    let theta = match &model_dir {
        Some(dir) if dir.has("model.json") || dir.has(mpao_rank::store::THETA_FILE) => {
            super::model_theta(Some(&args.world), dir, &robot)?
        }
        _ => super::world_theta(&robot, &world, &args.world)?,
    };
    let prior: Option<Vec<f64>> = match (&model_dir, methods.contains(&Method::NoNetwork)) {
        (Some(dir), true) => Some(dir.prior()?),
        _ => None,
    };
    let base_motion = super::model_base_motion(args.base_motion, model_dir.as_ref())?;
    let whole_body = robot.whole_body(base_motion)?;
    let n = match args.per_type {
        Some(k) => mpao_eval::sample_per_type(&world, split, k).len(),
        None => mpao_rank::data::objects_of(&world, split).len(),
    };
    let pb = bar(n as u64, "evaluating");
    let start = Instant::now();
    let inputs = EvalInputs {
        robot: &robot,
        whole_body: whole_body.as_ref(),
        theta: &theta,
        ranker: ranker.as_ref(),
        prior: prior.as_deref(),
        imitator: imitator.as_ref(),
    };
    // Every method decodes with the SeqIK the model's labels were made with.
    let substeps = match &model_dir {
        Some(dir) => dir.substeps()?,
        None => mpao_decode::DEFAULT_SUBSTEPS,
    };
    let settings = EvalSettings {
        max_tries: args.max_tries,
        seed: args.seed,
        methods: methods.clone(),
        substeps,
        base_support: !args.no_base_support,
        per_type: args.per_type,
    };
    let (results, full) = evaluate_split(&world, split, &inputs, &settings, &|| pb.inc(1));
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let curves = curves(&results, &methods, args.max_tries);
    let command = eval_command(args, split, &method_list, base_motion);
    let md = mpao_eval::report::write_fig6(
        &args.out,
        &mpao_eval::report::EvalRecord {
            command: &command,
            seconds,
            seqik_substeps: substeps,
            base_motion,
            base_support: settings.base_support,
            curves: &curves,
            results: &results,
            full_search: &full,
        },
    )
    .with_context(|| format!("writing the report into {}", args.out.display()))?;
    Ok(EvalReport {
        curves,
        markdown: md,
        queries: results.len(),
        results,
        full,
        command,
        seconds,
    })
}

/// Runs `mpao eval`.
pub fn run(args: EvalArgs) -> Result<()> {
    let report = evaluate_and_report(&args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report.curves)?);
    } else {
        print!("{}", report.markdown);
        eprintln!(
            "{} queries in {:.1} s; report in {}",
            report.queries,
            report.seconds,
            args.out.display()
        );
    }
    Ok(())
}
