//! What a demo run is asked for, what it reports while it runs, and why it can fail.

use std::path::{Path, PathBuf};

use mpao_eval::EvalEvent;
use mpao_rank::train::TrainEvent;
use mpao_search::job::LabelEvent;
use mpao_view::PlanSummary;

/// The most random θ0 per built-in problem a run accepts.
pub const MAX_RANDOM_THETA0: usize = 1_000_000;
/// The most training epochs a run accepts.
pub const MAX_EPOCHS: usize = 10_000;
/// The most training views per object a run accepts.
pub const MAX_TRAIN_VIEWS: usize = 64;
/// The most test objects per type the paper-scale part accepts.
pub const MAX_PER_TYPE: usize = 10_000;

/// The settings of one demo run (`mpao demo`'s flags).
#[derive(Clone, Debug)]
pub struct DemoSettings {
    /// Random θ0 decoded per built-in problem, to show how often a random strategy works.
    pub random_theta0: usize,
    /// Seed of the random θ0.
    pub seed: u64,
    /// Where the worlds and the reports go.
    pub out: PathBuf,
    /// Seed of the generated `small` world.
    pub world_seed: u64,
    /// Only the built-in problems (no world, no search).
    pub builtin_only: bool,
    /// Epochs of the short training of the ranking network.
    pub epochs: usize,
    /// Training views per object.
    pub train_views: usize,
    /// Only the built-in problems and the `small` world (no paper-scale part).
    pub quick: bool,
    /// Test objects per articulation type in the paper-scale part.
    pub per_type: usize,
}

impl Default for DemoSettings {
    fn default() -> Self {
        Self {
            random_theta0: 1000,
            seed: 1,
            out: PathBuf::from("mpao-demo"),
            world_seed: 0,
            builtin_only: false,
            epochs: 8,
            train_views: 6,
            quick: false,
            per_type: 20,
        }
    }
}

/// What a demo run reports while it runs.
pub enum DemoEvent<'a> {
    /// A line worth showing (a file written, a note of Θ's choice).
    Note(&'a str),
    /// Progress of the labelling of the `small` world.
    Label(LabelEvent<'a>),
    /// Progress of the ranking network's training.
    Train(TrainEvent<'a>),
    /// Progress of an evaluation (the `small` world's, then the paper-scale one's).
    Eval(EvalEvent<'a>),
    /// A plan's 3D view was written into `dir`, in `millis`.
    ViewWritten {
        /// The directory of `plan.glb` and `plan.html`.
        dir: &'a Path,
        /// What the view shows.
        summary: &'a PlanSummary,
        /// How long writing it took (ms).
        millis: f64,
    },
}

/// Why a demo run stopped.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// A step of the pipeline failed.
    #[error("demo: {step}")]
    Step {
        /// The step, in words.
        step: String,
        /// What failed.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The stop flag was set; the run stopped after the step in hand.
    #[error("demo: stopped")]
    Interrupted,
}

/// Names the demo step a library result belongs to, as [`DemoError::Step`].
pub trait InStep<T> {
    /// The result, its error the failure of `step`.
    fn in_step(self, step: impl Into<String>) -> Result<T, DemoError>;
}

impl<T, E: std::error::Error + Send + Sync + 'static> InStep<T> for Result<T, E> {
    fn in_step(self, step: impl Into<String>) -> Result<T, DemoError> {
        self.map_err(|e| DemoError::Step {
            step: step.into(),
            source: Box::new(e),
        })
    }
}
