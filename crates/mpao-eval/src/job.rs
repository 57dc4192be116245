//! One evaluation as a job: the Θ, models and base motion of the run settled
//! (`mpao_rank::run_setup`), every method evaluated on the split, the Fig. 6 report written.
//! `mpao eval`, Python's `mpao.eval` and the demo call [`run_eval`] and show what it returns.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use mpao_check::Robot;
use mpao_decode::whole_body::BaseMotion;
use mpao_rank::imitation_train::Imitator;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_rank::run_setup::{self, SetupError};
use mpao_rank::RankError;
use mpao_search::theta::ThetaSet;
use mpao_world::{Split, World};

use crate::evaluate::{evaluate_split, FullSearch, QueryResult};
use crate::method::{EvalInputs, EvalSettings, Method};
use crate::report::{curves, write_fig6, Curve, EvalRecord};
use crate::ReportError;

/// What to evaluate: `mpao eval`'s flags.
#[derive(Clone, Debug)]
pub struct EvalRequest {
    /// World directory.
    pub world_dir: PathBuf,
    /// The split evaluated.
    pub split: Split,
    /// Ranking model directory; `None`: the shipped model of the base motion asked for.
    pub model: Option<PathBuf>,
    /// Imitation model directory (for the imitation methods).
    pub imitation: Option<PathBuf>,
    /// Methods; `None`: [`Method::defaults`].
    pub methods: Option<Vec<Method>>,
    /// Tries per query (1 … 7040).
    pub max_tries: usize,
    /// Seed of views, orders and IK seeds.
    pub seed: u64,
    /// Where the report goes.
    pub out: PathBuf,
    /// An even sample of at most this many objects per type; `None`: every object.
    pub per_type: Option<usize>,
    /// Whether the internal check assumes the base support under surfaces seen from above.
    pub base_support: bool,
    /// The base motion asked for; `None`: the model's (fixed without a model).
    pub base_motion: Option<BaseMotion>,
}

impl EvalRequest {
    /// A request for `split` of the world in `world_dir` with `mpao eval`'s defaults.
    pub fn new(world_dir: impl Into<PathBuf>, split: Split, out: impl Into<PathBuf>) -> Self {
        Self {
            world_dir: world_dir.into(),
            split,
            model: None,
            imitation: None,
            methods: None,
            max_tries: 100,
            seed: 0,
            out: out.into(),
            per_type: None,
            base_support: true,
            base_motion: None,
        }
    }

    /// The methods it runs.
    pub fn methods(&self) -> Vec<Method> {
        self.methods
            .clone()
            .unwrap_or_else(|| Method::defaults(self.imitation.is_some()))
    }

    /// The `mpao eval` command line that reproduces it, decoding with `base_motion`.
    pub fn command(&self, base_motion: BaseMotion) -> String {
        let path = |flag: &str, p: &Option<PathBuf>| {
            p.as_ref()
                .map(|p| format!(" {flag} {}", p.display()))
                .unwrap_or_default()
        };
        let methods: Vec<&str> = self.methods().iter().map(|m| m.name()).collect();
        format!(
            "mpao eval --world {} --split {}{}{} --methods {} --max-tries {} --seed {}{}{}{}",
            self.world_dir.display(),
            self.split.as_str(),
            path("--model", &self.model),
            path("--imitation", &self.imitation),
            methods.join(","),
            self.max_tries,
            self.seed,
            self.per_type
                .map(|k| format!(" --per-type {k}"))
                .unwrap_or_default(),
            if self.base_support {
                ""
            } else {
                " --no-base-support"
            },
            if base_motion.is_fixed() {
                String::new()
            } else {
                format!(" --base-motion {}", base_motion.as_str())
            }
        )
    }
}

/// What an evaluation reports as it goes.
#[derive(Clone, Debug)]
pub enum EvalEvent<'a> {
    /// A note for the user (a Θ chosen first, a Θ the model does not rank).
    Note(&'a str),
    /// Θ's selection looked at one more training object (the world had no Θ).
    ThetaObject,
    /// The evaluation starts on this many objects.
    Start {
        /// Objects to evaluate.
        objects: usize,
    },
    /// Every method's query on one object is done.
    Evaluated {
        /// Its id.
        object: &'a str,
    },
}

/// What an evaluation produced.
#[derive(Clone, Debug)]
pub struct EvalReport {
    /// Success-vs-tries curves.
    pub curves: Vec<Curve>,
    /// The markdown report (`fig6.md`).
    pub markdown: String,
    /// Every query's outcome.
    pub results: Vec<QueryResult>,
    /// The full-information search's verdict per object.
    pub full: Vec<FullSearch>,
    /// The command line the report names.
    pub command: String,
    /// Wall time of the evaluation (s).
    pub seconds: f64,
    /// SeqIK's solves per interval, for every method.
    pub substeps: usize,
    /// Whether the base moved during the plans.
    pub base_motion: BaseMotion,
    /// Whether the internal check assumed the base support.
    pub base_support: bool,
}

impl EvalReport {
    /// Its record, as `eval.json` holds it.
    pub fn record(&self) -> EvalRecord<'_> {
        EvalRecord {
            command: &self.command,
            seconds: self.seconds,
            seqik_substeps: self.substeps,
            base_motion: self.base_motion,
            base_support: self.base_support,
            curves: &self.curves,
            results: &self.results,
            full_search: &self.full,
        }
    }
}

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// `max_tries` outside 1 … 7040.
    #[error("--max-tries {0}: expected 1 … {max}", max = mpao_search::theta::SIZE)]
    MaxTries(usize),
    /// An imitation method without an imitation model.
    #[error("methods il and il-loose need --imitation MODEL (from mpao train --kind imitation)")]
    NeedsImitation,
    /// No method named.
    #[error("--methods: no method named; expected some of {}", Method::ALL.map(Method::name).join(", "))]
    NoMethods,
    /// The world could not be loaded.
    #[error("loading the world in {}", dir.display())]
    World {
        /// The world directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: mpao_world::WorldError,
    },
    /// Θ, the model or the base motion could not be settled.
    #[error(transparent)]
    Setup(Box<SetupError>),
    /// A model could not be read.
    #[error(transparent)]
    Model(Box<RankError>),
    /// The robot has no whole-body chain for the base motion.
    #[error("the robot's whole-body chain")]
    Robot(#[from] mpao_robot::RobotError),
    /// The report could not be written.
    #[error("writing the report into {}", dir.display())]
    Report {
        /// The report directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: ReportError,
    },
    /// The run was asked to stop; nothing was written.
    #[error("stopped on request before every object was evaluated; no report was written")]
    Interrupted,
}

impl From<SetupError> for EvalError {
    fn from(e: SetupError) -> Self {
        Self::Setup(Box::new(e))
    }
}

impl From<RankError> for EvalError {
    fn from(e: RankError) -> Self {
        Self::Model(Box::new(e))
    }
}

/// The models a request's methods need, opened.
struct Models {
    dir: Option<ModelDir>,
    ranker: Option<Ranker>,
    imitator: Option<Imitator>,
    prior: Option<Vec<f64>>,
}

impl Models {
    /// Opens what `methods` need: without `request.model`, the shipped model of the base motion
    /// asked for.
    fn open(request: &EvalRequest, methods: &[Method]) -> Result<Self, EvalError> {
        let imitator = match (&request.imitation, methods.iter().any(|m| m.imitates())) {
            (Some(dir), true) => Some(Imitator::load(dir)?),
            (None, true) => return Err(EvalError::NeedsImitation),
            _ => None,
        };
        let dir = match (&request.model, methods.iter().any(|m| m.needs_model())) {
            (Some(dir), _) => Some(ModelDir::at(dir)),
            (None, true) => Some(ModelDir::shipped_for(
                request.base_motion.unwrap_or_default(),
            )),
            (None, false) => None,
        };
        let ranker = match (&dir, methods.iter().any(|m| m.ranks())) {
            (Some(dir), true) => Some(Ranker::open(dir)?),
            _ => None,
        };
        let prior = match (&dir, methods.contains(&Method::NoNetwork)) {
            (Some(dir), true) => Some(dir.prior()?),
            _ => None,
        };
        Ok(Self {
            dir,
            ranker,
            imitator,
            prior,
        })
    }

    /// The Θ the run ranks: the model's when it carries one, else the world's.
    fn theta(
        &self,
        request: &EvalRequest,
        world: &World,
        robot: &Robot,
        events: &(dyn Fn(EvalEvent<'_>) + Sync),
    ) -> Result<ThetaSet, EvalError> {
        let choice = match &self.dir {
            Some(dir) if dir.has("model.json") || dir.has(mpao_rank::store::THETA_FILE) => {
                run_setup::model_theta(Some(&request.world_dir), dir, robot)?
            }
            _ => run_setup::world_theta(robot, world, &request.world_dir, &|| {
                events(EvalEvent::ThetaObject)
            })?,
        };
        for note in &choice.notes {
            events(EvalEvent::Note(note));
        }
        Ok(choice.theta)
    }
}

/// Evaluates `request`'s methods for `robot` and writes the report into `request.out`;
/// `events` hears the progress. Once `stop` is set, it stops after the objects in hand and
/// returns [`EvalError::Interrupted`] without writing.
pub fn run_eval(
    request: &EvalRequest,
    robot: &Robot,
    events: &(dyn Fn(EvalEvent<'_>) + Sync),
    stop: &AtomicBool,
) -> Result<EvalReport, EvalError> {
    let world = load(&request.world_dir)?;
    run_eval_on(request, &world, robot, events, stop)
}

/// [`run_eval`] on `world`, already in memory (the world of `request.world_dir`, whose Θ and
/// labels the run may read).
pub fn run_eval_on(
    request: &EvalRequest,
    world: &World,
    robot: &Robot,
    events: &(dyn Fn(EvalEvent<'_>) + Sync),
    stop: &AtomicBool,
) -> Result<EvalReport, EvalError> {
    if !(1..=mpao_search::theta::SIZE).contains(&request.max_tries) {
        return Err(EvalError::MaxTries(request.max_tries));
    }
    let methods = request.methods();
    if methods.is_empty() {
        return Err(EvalError::NoMethods);
    }
    let models = Models::open(request, &methods)?;
    let theta = models.theta(request, world, robot, events)?;
    let base_motion = run_setup::base_motion_for(request.base_motion, models.dir.as_ref())?;
    let whole_body = robot.whole_body(base_motion)?;
    // Every method decodes with the SeqIK the model's labels were made with.
    let substeps = match &models.dir {
        Some(dir) => dir.substeps()?,
        None => mpao_decode::DEFAULT_SUBSTEPS,
    };
    let inputs = EvalInputs {
        robot,
        whole_body: whole_body.as_ref(),
        theta: &theta,
        ranker: models.ranker.as_ref(),
        prior: models.prior.as_deref(),
        imitator: models.imitator.as_ref(),
    };
    let settings = EvalSettings {
        max_tries: request.max_tries,
        seed: request.seed,
        methods: methods.clone(),
        substeps,
        base_support: request.base_support,
        per_type: request.per_type,
    };
    let objects = match request.per_type {
        Some(k) => crate::sample_per_type(world, request.split, k).len(),
        None => mpao_rank::data::objects_of(world, request.split).len(),
    };
    events(EvalEvent::Start { objects });
    let start = Instant::now();
    let progress = |object: &str| events(EvalEvent::Evaluated { object });
    let (results, full) = evaluate_split(world, request.split, &inputs, &settings, &progress, stop)
        .ok_or(EvalError::Interrupted)?;
    let seconds = start.elapsed().as_secs_f64();
    let curves = curves(&results, &methods, request.max_tries);
    let mut report = EvalReport {
        curves,
        markdown: String::new(),
        results,
        full,
        command: request.command(base_motion),
        seconds,
        substeps,
        base_motion,
        base_support: settings.base_support,
    };
    report.markdown =
        write_fig6(&request.out, &report.record()).map_err(|source| EvalError::Report {
            dir: request.out.clone(),
            source,
        })?;
    Ok(report)
}

/// The world in `dir`, refused with the directory.
fn load(dir: &Path) -> Result<World, EvalError> {
    mpao_world::io::load_world(dir).map_err(|source| EvalError::World {
        dir: dir.to_path_buf(),
        source,
    })
}
