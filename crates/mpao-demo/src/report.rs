//! What a demo run found, part by part, in the form `mpao demo --json` prints.

use mpao_check::report::SeqikOutput;
use mpao_eval::report::Curve;
use mpao_query::query::DetectionSummary;
use mpao_search::search::TableTwoRow;
use serde::Serialize;

/// Everything a demo run found; a part it was told to skip is `None`.
#[derive(Debug, Serialize)]
pub struct DemoReport {
    /// The built-in drawer and door problems.
    pub problems: Vec<ProblemPart>,
    /// The `small` world and its full-information search.
    pub world: Option<WorldPart>,
    /// MPAO trained and evaluated on the `small` world.
    #[serde(rename = "mpao")]
    pub learned: Option<LearnedPart>,
    /// The shipped model at paper scale.
    pub paper_scale: Option<PaperPart>,
}

/// One built-in problem: its own θ0, then random θ0.
#[derive(Debug, Serialize)]
pub struct ProblemPart {
    /// The problem's name.
    pub name: &'static str,
    /// The problem decoded from its built-in θ0.
    pub builtin_theta0: SeqikOutput,
    /// Random θ0 decoded.
    pub random_theta0_tried: usize,
    /// Of them, those that decoded into a passing plan.
    pub random_theta0_successes: usize,
    /// Median time of one random θ0's decode and check (µs).
    pub random_theta0_median_micros: f64,
}

/// The `small` world, Θ chosen and its test split searched.
#[derive(Debug, Serialize)]
pub struct WorldPart {
    /// Where the world was written.
    pub world_dir: String,
    /// Where the report was written.
    pub report_dir: String,
    /// Scenes in the world.
    pub scenes: usize,
    /// Objects in the world.
    pub objects: usize,
    /// Objects of the test split.
    pub test_objects: usize,
    /// Time of the search (s).
    pub search_seconds: f64,
    /// Table II of the search.
    pub table_ii: Vec<TableTwoRow>,
    /// Table II as markdown.
    #[serde(skip)]
    pub table_markdown: String,
}

/// MPAO on the `small` world: labels, a short training, every method's queries.
#[derive(Debug, Serialize)]
pub struct LearnedPart {
    /// Objects labelled.
    pub labelled_objects: usize,
    /// Where the model was written.
    pub model_dir: String,
    /// Where the report was written.
    pub report_dir: String,
    /// Time of the training (s).
    pub train_seconds: f64,
    /// Time of the evaluation (s).
    pub eval_seconds: f64,
    /// Success against tries, per method and type.
    pub curves: Vec<Curve>,
    /// The test object whose returned plan is drawn.
    pub pictured_object: Option<String>,
    /// One test drawer planned from the geometric detector's answer instead of the annotation.
    pub detected: Option<DetectedQuery>,
    /// One line per method and type (success within 1 / 10 / 100 tries).
    #[serde(skip)]
    pub summary: String,
}

/// The demo's query planned from a detection.
#[derive(Debug, Serialize)]
pub struct DetectedQuery {
    /// The queried object.
    pub object: String,
    /// What the detector found.
    pub detection: Option<DetectionSummary>,
    /// Whether a plan was returned.
    pub found: bool,
    /// Whether the returned plan passes in the full scene.
    pub full_check_feasible: Option<bool>,
    /// The returned plan's largest distance from the true task path (m).
    pub max_translation_deviation_m: Option<f64>,
    /// Why the detector found nothing, when it did not.
    pub detection_failure: Option<String>,
}

/// The shipped model against its ablation and a random order at paper scale.
#[derive(Debug, Serialize)]
pub struct PaperPart {
    /// Where the `paper` world was written.
    pub world_dir: String,
    /// Where the report was written.
    pub report_dir: String,
    /// Test objects per articulation type.
    pub per_type: usize,
    /// Test objects evaluated.
    pub objects: usize,
    /// Time of the evaluation (s).
    pub eval_seconds: f64,
    /// Success against tries, per method and type.
    pub curves: Vec<Curve>,
    /// The door query drawn.
    pub pictured_object: Option<String>,
}
