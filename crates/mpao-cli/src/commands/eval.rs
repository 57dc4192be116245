//! `mpao eval`: MPAO and its baselines on one split, success vs number of tries (paper Fig. 6).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_check::SphereModel;
use mpao_eval::report::{csv, curves, markdown, plots};
use mpao_eval::{evaluate_split, EvalInputs, EvalSettings, Method};
use mpao_rank::ranker::Ranker;
use mpao_rank::store::read_info;
use mpao_robot::panda;
use mpao_world::io::load_world;

use super::progress::bar;
use super::search::{load_or_select_theta, theta_for_model};

/// Arguments of `mpao eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: PathBuf,
    /// Split to evaluate.
    #[arg(long, default_value = "test")]
    pub(crate) split: String,
    /// Trained model directory (from `mpao train`); its prior.json ranks "MPAO (No NN)".
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// Methods, comma-separated: mpao, mpao-image (f's logits without the task prior), no-nn,
    /// random, ik-init, il, il-loose (default: mpao, no-nn, random, ik-init, plus il and il-loose
    /// with --imitation).
    #[arg(long)]
    pub(crate) methods: Option<String>,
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
    /// Print the curves as JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Check plans against the depth image's voxels alone, unseen space free everywhere (the
    /// paper's internal check), without the base support under surfaces seen from above.
    #[arg(long)]
    pub(crate) no_base_support: bool,
}

fn parse_methods(s: &str) -> Result<Vec<Method>> {
    s.split(',')
        .map(|m| match m.trim() {
            "mpao" => Ok(Method::Mpao),
            "mpao-image" => Ok(Method::MpaoImageOnly),
            "no-nn" => Ok(Method::NoNetwork),
            "random" => Ok(Method::RandomOrder),
            "ik-init" => Ok(Method::IkInitialization),
            "il" => Ok(Method::ImitationLearning),
            "il-loose" => Ok(Method::ImitationLearningLoose),
            other => bail!(
                "--methods: unknown method {other:?} (mpao, mpao-image, no-nn, random, ik-init, il, il-loose)"
            ),
        })
        .collect()
}

/// What an evaluation produced.
pub struct EvalReport {
    /// Success-vs-tries curves.
    pub curves: Vec<mpao_eval::report::Curve>,
    /// The markdown report.
    pub markdown: String,
    /// Every query's outcome.
    pub results: Vec<mpao_eval::QueryResult>,
    /// Number of queries.
    pub queries: usize,
    /// Wall time (s).
    pub seconds: f64,
}

/// Evaluates `args.methods` and writes the report under `args.out`.
pub fn evaluate_and_report(args: &EvalArgs) -> Result<EvalReport> {
    let method_list = args.methods.clone().unwrap_or_else(|| {
        if args.imitation.is_some() {
            "mpao,no-nn,random,ik-init,il,il-loose".into()
        } else {
            "mpao,no-nn,random,ik-init".into()
        }
    });
    let methods = parse_methods(&method_list)?;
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
    let Some(split) = mpao_world::Split::parse(&args.split) else {
        bail!("--split {:?}: expected train, val or test", args.split);
    };
    let world = load_world(&args.world)
        .with_context(|| format!("loading the world in {}", args.world.display()))?;
    let theta = match &args.model {
        Some(dir) if dir.join("model.json").exists() || dir.join("theta.json").exists() => {
            theta_for_model(&args.world, dir)?
        }
        _ => load_or_select_theta(&world, &args.world)?,
    };
    let needs_model = methods
        .iter()
        .any(|m| matches!(m, Method::Mpao | Method::MpaoImageOnly | Method::NoNetwork));
    let needs_ranker = methods
        .iter()
        .any(|m| matches!(m, Method::Mpao | Method::MpaoImageOnly));
    let ranker = match (&args.model, needs_ranker) {
        (Some(dir), true) => Some(Ranker::load(dir)?),
        (None, _) if needs_model => {
            bail!("methods mpao, mpao-image and no-nn need --model MODEL (from mpao train)")
        }
        _ => None,
    };
    let prior: Option<Vec<f64>> = match (&args.model, methods.contains(&Method::NoNetwork)) {
        (Some(dir), true) => Some(read_prior(&dir.join("prior.json"))?),
        _ => None,
    };
    let chain = panda::chain(panda::TCP_LINK)?;
    let model = SphereModel::panda(&chain)?;
    let n: usize = world
        .scenes
        .iter()
        .filter(|s| s.split == split)
        .map(|s| s.objects.len())
        .sum();
    let pb = bar(n as u64, "evaluating");
    let start = Instant::now();
    let inputs = EvalInputs {
        chain: &chain,
        model: &model,
        theta: &theta,
        ranker: ranker.as_ref(),
        prior: prior.as_deref(),
        imitator: imitator.as_ref(),
    };
    // Every method decodes with the SeqIK the model's labels were made with (a directory with only
    // the priors, from `mpao train --priors-only`, has no model.json: the default decoder).
    let substeps = match (&ranker, &args.model) {
        (Some(r), _) => r.info().options.seqik_substeps,
        (None, Some(dir)) if dir.join("model.json").exists() => {
            read_info(dir)?.options.seqik_substeps
        }
        _ => mpao_decode::DEFAULT_SUBSTEPS,
    };
    let settings = EvalSettings {
        max_tries: args.max_tries,
        seed: args.seed,
        methods: methods.clone(),
        substeps,
        base_support: !args.no_base_support,
    };
    let (results, full) = evaluate_split(&world, split, &inputs, &settings, &|| pb.inc(1));
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let curves = curves(&results, &methods, args.max_tries);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let command = format!(
        "mpao eval --world {} --split {} {}{}--methods {} --max-tries {} --seed {}{}",
        args.world.display(),
        args.split,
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
        if args.no_base_support {
            " --no-base-support"
        } else {
            ""
        }
    );
    let md = markdown(&curves, &full, &command);
    let write = |name: &str, text: &str| -> Result<()> {
        let path = args.out.join(name);
        mpao_search::dataset::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    };
    write("fig6.md", &md)?;
    write("fig6.csv", &csv(&curves))?;
    write(
        "eval.json",
        &serde_json::to_string_pretty(&serde_json::json!({
            "command": command, "seconds": seconds, "seqik_substeps": substeps, "base_support": settings.base_support, "curves": curves, "results": results, "full_search": full,
        }))?,
    )?;
    plots(&curves, &full, &args.out)?;
    Ok(EvalReport {
        curves,
        markdown: md,
        queries: results.len(),
        results,
        seconds,
    })
}

/// Reads a model's `prior.json` (7040 training-split success counts).
pub fn read_prior(path: &std::path::Path) -> Result<Vec<f64>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let prior: Vec<f64> = serde_json::from_str(&text)
        .with_context(|| format!("{}: expected an array of 7040 numbers", path.display()))?;
    if prior.len() != mpao_search::theta::SIZE || prior.iter().any(|v| !v.is_finite()) {
        bail!(
            "{}: expected 7040 finite numbers, got {}",
            path.display(),
            prior.len()
        );
    }
    Ok(prior)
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
