//! One MPAO query on one object: the view (rendered, or read from a camera's files), f's ranking
//! of Θ, the partial observation, decoding in ranking order until a plan passes it, and that plan
//! judged in the full scene. What `mpao plan` prints and the Python API returns.

use std::path::{Path, PathBuf};
use std::time::Instant;

use mpao_check::{Candidate, Robot};
use mpao_decode::whole_body::BaseMotion;
use mpao_decode::PlanTolerances;
use mpao_rank::data::{input_of_view, view_seed};
use mpao_rank::metrics::ranking;
use mpao_rank::ranker::Ranker;
use mpao_render::rgbd::{RenderScene, OBJECT_ID_BASE};
use mpao_render::view_files::{mark_pixels_near, read_view};
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_search::search::TargetScene;
use mpao_search::theta::ThetaSet;
use mpao_world::{ArticulatedObject, Scene, World};
use serde::Serialize;

use crate::judge::judge;
use crate::observation::{first_passing_plan, require_depth, Observation};
use crate::QueryError;

/// How one query runs: which view, and how it checks plans.
#[derive(Clone, Copy, Debug)]
pub struct QuerySettings<'a> {
    /// View index (views are drawn deterministically from `seed` and the object's split).
    pub view: usize,
    /// Read the view from these files instead (`DIR/STEM`: `STEM_camera.json`, `_rgb.png`,
    /// `_depth.png`, optional `_ids.png`).
    pub view_files: Option<&'a Path>,
    /// Seed of the views.
    pub seed: u64,
    /// Tries before giving up.
    pub max_tries: usize,
    /// Whether the internal check assumes the base support (`mpao_render::support`).
    pub base_support: bool,
    /// Plan from what this detector finds at the view's marker pixel instead of the world's
    /// annotation of the target (the world then only judges the plan).
    pub detect: Option<&'a mpao_perceive::Detector>,
    /// The robot (`None`: the built-in Panda); it must be the one the model's Θ is for.
    pub robot: Option<&'a Robot>,
}

impl Default for QuerySettings<'_> {
    /// `mpao plan`'s defaults: the first rendered view of seed 0, 100 tries, the base support.
    fn default() -> Self {
        Self {
            view: 0,
            view_files: None,
            seed: 0,
            max_tries: 100,
            base_support: true,
            detect: None,
            robot: None,
        }
    }
}

/// Timings of one query (s).
#[derive(Clone, Debug, Serialize)]
pub struct QueryTimes {
    /// Network forward pass.
    pub rank: f64,
    /// Partial observation from the depth image.
    pub observe: f64,
    /// Decoding and checking candidates.
    pub decode: f64,
    /// All of it.
    pub total: f64,
}

/// What a query's plan is, with or without a world to judge it: the fields `mpao plan --json`
/// shares with a plan from a camera frame alone.
#[derive(Clone, Debug, Serialize)]
pub struct PlanCore {
    /// Whether a plan passed the internal check within the tries.
    pub found: bool,
    /// Candidates decoded (the query's tries).
    pub tries: usize,
    /// Candidates looked at, counting those ruled out before decoding (a waypoint out of the
    /// arm's reach, a base column the observation refuses).
    pub examined: usize,
    /// Index into Θ of the returned plan's θ0.
    pub candidate_index: Option<usize>,
    /// Base of the returned plan: x, y, height (m), heading (rad).
    pub base: Option<[f64; 4]>,
    /// Its initial arm configuration θ0.
    pub arm: Option<Vec<f64>>,
    /// The plan: one 7-joint configuration per SeqIK target (the waypoints and the substeps
    /// between them); with base motion, one `[dx, dy, dheading, q1…q7]` state per target, the
    /// base's move in θ0's base frame first.
    pub trajectory: Vec<Vec<f64>>,
    /// `fixed` or `holonomic`: whether the base moves during the plan (the model's labels').
    pub base_motion: BaseMotion,
    /// SeqIK's IK solves per interval between waypoints: every `substeps`-th state of
    /// `trajectory` sits at a waypoint.
    pub substeps: usize,
    /// Whether the internal check assumed the base support.
    pub base_support: bool,
    /// Timings.
    pub seconds: QueryTimes,
}

/// A query's outcome (the JSON of `mpao plan --json`).
#[derive(Clone, Debug, Serialize)]
pub struct PlanOutput {
    /// Object id.
    pub object: String,
    /// View index.
    pub view: usize,
    /// The view's files, when it was read from files (`--rgbd`).
    pub view_files: Option<String>,
    /// Whether the target's pixels came from its annotated geometry (view files without ids).
    pub target_from_annotation: bool,
    /// The plan.
    #[serde(flatten)]
    pub plan: PlanCore,
    /// Whether the returned plan is feasible in the full simulator.
    pub full_check_feasible: Option<bool>,
    /// The full check's first failure, if any.
    pub full_check_failure: Option<serde_json::Value>,
    /// Max translational deviation of the plan in the full check (m).
    pub max_translation_deviation_m: Option<f64>,
    /// Max rotational deviation (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// `max_translation_deviation_m` under its old name, kept for one release (deprecated).
    pub max_translation_deviation: Option<f64>,
    /// `max_rotation_deviation_rad` under its old name, kept for one release (deprecated).
    pub max_rotation_deviation: Option<f64>,
    /// What the detector found, when the plan was made from a detection (`--detect`).
    pub detection: Option<DetectionSummary>,
    /// How wide the fingers can open at the plan's first state, free of the full scene (m,
    /// between their inner surfaces; at most the hand's stroke, `None` for a hand of unknown
    /// stroke): the plans hold the fingers closed on the bar, a hand arriving open needs this.
    pub finger_opening_m: Option<f64>,
}

/// The detection a query planned from, against the world's annotation.
#[derive(Clone, Debug, Serialize)]
pub struct DetectionSummary {
    /// The detector (`geometric` or `learned`).
    pub detector: &'static str,
    /// The detected category.
    pub category: mpao_world::Category,
    /// The detected articulation type.
    pub articulation: mpao_world::ArticulationType,
    /// The detector's confidence, 0–1.
    pub confidence: f64,
    /// Mean distance of its waypoints from the world's (m).
    pub waypoint_error_m: f64,
    /// How far the part was taken to open (m or rad), the detection's.
    pub range: f64,
    /// Where that range came from (`category_default`).
    pub range_source: mpao_perceive::detection::RangeSource,
    /// Mean rotation of its waypoints from the world's (rad).
    pub waypoint_rotation_error_rad: f64,
}

/// One query's result with what pictures of it need.
pub struct QueryRun {
    /// The outcome.
    pub output: PlanOutput,
    /// The view the query saw.
    pub view: View,
    /// The network's logits, shifted by the task prior (candidate order).
    pub scores: Vec<f32>,
    /// The returned plan's candidate.
    pub candidate: Option<Candidate>,
    /// The partial observation the plans were checked against.
    pub observation: Observation,
}

/// Runs one MPAO query on `object_id` of `world` as `settings` say, ranking `theta` with
/// `ranker` and decoding with the SeqIK its labels were made with, and judges the returned plan
/// in the full scene.
pub fn run_query(
    world: &World,
    theta: &ThetaSet,
    ranker: &Ranker,
    object_id: &str,
    settings: QuerySettings<'_>,
) -> Result<QueryRun, QueryError> {
    let (scene, index) = locate(world, object_id)?;
    let object = &scene.objects[index];
    let (view, target_from_annotation) = acquire_view(scene, index, object, &settings)?;
    query_view(
        scene,
        index,
        theta,
        ranker,
        view,
        target_from_annotation,
        settings,
    )
}

/// The scene holding object `object_id` and its index there.
fn locate<'w>(world: &'w World, object_id: &str) -> Result<(&'w Scene, usize), QueryError> {
    world
        .object_index(object_id)
        .ok_or_else(|| QueryError::NoSuchObject(object_id.to_string()))
}

/// [`run_query`] on a given view (a camera frame posed in the world's frame): its `ids` mark the
/// target's pixels, or, with `has_ids` false, the pixels within 2 cm of the target's annotated
/// closed geometry are taken as the target's.
pub fn run_query_on_view(
    world: &World,
    theta: &ThetaSet,
    ranker: &Ranker,
    object_id: &str,
    mut view: View,
    has_ids: bool,
    settings: QuerySettings<'_>,
) -> Result<QueryRun, QueryError> {
    let (scene, index) = locate(world, object_id)?;
    if !has_ids {
        mark_target(&mut view, index, &scene.objects[index]);
    }
    query_view(scene, index, theta, ranker, view, !has_ids, settings)
}

/// Gives the target's id to the pixels within 2 cm of its annotated closed geometry.
pub(crate) fn mark_target(view: &mut View, index: usize, object: &ArticulatedObject) {
    let id = OBJECT_ID_BASE + index as u16;
    mark_pixels_near(view, &object.closed_boxes(), 0.02, id);
}

/// The query of object `index` of `scene` from `view`, judged in the full scene.
fn query_view(
    scene: &Scene,
    index: usize,
    theta: &ThetaSet,
    ranker: &Ranker,
    mut view: View,
    target_from_annotation: bool,
    settings: QuerySettings<'_>,
) -> Result<QueryRun, QueryError> {
    let builtin;
    let robot = match settings.robot {
        Some(r) => r,
        None => {
            builtin = Robot::panda()?;
            &builtin
        }
    };
    let start = Instant::now();
    // With detection the query knows the target only as the detector found it: the ranking's
    // task prior, the waypoints and Θ's bases come from the detected object.
    let (planned, detection) = planned_scene(scene, index, &view, settings.detect)?;
    if settings.detect.is_some() && target_from_annotation {
        // A frame without ids: its target pixels come from the detected part, not the world's.
        view.image.ids.fill(mpao_render::rgbd::NO_HIT);
        mark_target(&mut view, index, &planned.objects[index]);
    }
    let decoded = decode_in_order(
        &planned,
        index,
        theta,
        ranker,
        &view,
        DecodeSettings {
            robot,
            max_tries: settings.max_tries,
            base_support: settings.base_support,
            start,
        },
    )?;
    let mut output = PlanOutput {
        object: scene.objects[index].id.clone(),
        view: settings.view,
        view_files: settings.view_files.map(|p| p.display().to_string()),
        target_from_annotation,
        plan: decoded.core,
        full_check_feasible: None,
        full_check_failure: None,
        max_translation_deviation_m: None,
        max_rotation_deviation_rad: None,
        max_translation_deviation: None,
        max_rotation_deviation: None,
        detection,
        finger_opening_m: None,
    };
    if let Some(c) = &decoded.candidate {
        let target = TargetScene::new(scene, index);
        let verdict = judge(
            &robot.chain,
            decoded.whole_body.as_ref(),
            &robot.spheres,
            &target,
            c,
            &decoded.flat_trajectory,
            PlanTolerances::default(),
        );
        output.finger_opening_m = robot.finger_stroke_m().map(|stroke| {
            // A whole-body state starts with the base's offsets, zero at the first state.
            let skip = decoded
                .whole_body
                .as_ref()
                .map_or(0, |w| w.dof() - robot.chain.dof());
            mpao_check::finger_opening::widest_free_opening(
                &robot.chain,
                &robot.spheres,
                &target.collider,
                c,
                &decoded.flat_trajectory[skip..skip + robot.chain.dof()],
                stroke,
            )
        });
        output.full_check_feasible = Some(verdict.failure.is_none());
        output.full_check_failure = verdict
            .failure
            .map(|f| serde_json::to_value(f).unwrap_or_default());
        output.max_translation_deviation_m =
            verdict.evaluation.map(|e| e.max_translation_deviation);
        output.max_rotation_deviation_rad = verdict.evaluation.map(|e| e.max_rotation_deviation);
        output.max_translation_deviation = output.max_translation_deviation_m;
        output.max_rotation_deviation = output.max_rotation_deviation_rad;
    }
    Ok(QueryRun {
        output,
        view,
        scores: decoded.scores,
        candidate: decoded.candidate,
        observation: decoded.observation,
    })
}

/// How [`decode_in_order`] decodes: with which robot, how many tries, which check, and when the
/// query's clock started.
#[derive(Clone, Copy)]
pub(crate) struct DecodeSettings<'a> {
    /// The robot; it must be the one `theta` is for.
    pub robot: &'a Robot,
    /// Tries before giving up.
    pub max_tries: usize,
    /// Whether the internal check assumes the base support.
    pub base_support: bool,
    /// When the query began (its total time counts from here).
    pub start: Instant,
}

/// What [`decode_in_order`] found.
pub(crate) struct Decoded {
    /// The plan's fields.
    pub core: PlanCore,
    /// f's logits, shifted by the task prior.
    pub scores: Vec<f32>,
    /// The observation the plans were checked against.
    pub observation: Observation,
    /// The returned plan's candidate.
    pub candidate: Option<Candidate>,
    /// Its trajectory, state after state.
    pub flat_trajectory: Vec<f64>,
    /// The whole-body chain, when the base moves.
    pub whole_body: Option<mpao_robot::SerialChain>,
}

/// Ranks `theta` for object `index` of `planned` from `view`'s RGB, builds the partial
/// observation from its depth (the target's pixels left out) and decodes in ranking order until
/// a plan passes it.
pub(crate) fn decode_in_order(
    planned: &Scene,
    index: usize,
    theta: &ThetaSet,
    ranker: &Ranker,
    view: &View,
    settings: DecodeSettings<'_>,
) -> Result<Decoded, QueryError> {
    let robot = settings.robot;
    theta
        .check_robot(Path::new("the model's theta.json"), robot)
        .map_err(|e| QueryError::OtherRobot(Box::new(e)))?;
    require_depth(view)?;
    let (chain, model) = (&robot.chain, &robot.spheres);
    let planned_object = &planned.objects[index];
    mpao_check::HandFit::of(robot).check(planned_object)?;
    let (scores, rank) = ranker.query_scores(&input_of_view(view, ranker.config()), planned_object);
    let order = ranking(&scores);
    let t = Instant::now();
    let observation = Observation::from_view_with(planned, index, view, settings.base_support);
    let observe = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let substeps = ranker.info().options.seqik_substeps;
    let base_motion = ranker.info().options.base_motion;
    let whole_body = robot.whole_body(base_motion)?;
    let mut labeler = observation.labeler(chain, model, index, theta);
    labeler.substeps = substeps;
    labeler.whole_body = whole_body.as_ref();
    let (plan, tries) = first_passing_plan(&labeler, &order, settings.max_tries);
    let decode = t.elapsed().as_secs_f64();
    let mut core = PlanCore {
        found: plan.is_some(),
        tries: tries.decoded,
        examined: tries.examined,
        candidate_index: None,
        base: None,
        arm: None,
        trajectory: Vec::new(),
        substeps,
        base_motion,
        base_support: settings.base_support,
        seconds: QueryTimes {
            rank,
            observe,
            decode,
            total: settings.start.elapsed().as_secs_f64(),
        },
    };
    let mut candidate = None;
    let mut flat_trajectory = Vec::new();
    if let Some(p) = plan {
        let c = theta.candidate(planned_object, p.candidate);
        core.candidate_index = Some(p.candidate);
        core.base = Some([c.x, c.y, c.height, c.yaw]);
        core.trajectory = p
            .outcome
            .trajectory
            .chunks(whole_body.as_ref().unwrap_or(chain).dof())
            .map(<[f64]>::to_vec)
            .collect();
        core.arm = Some(c.arm.clone());
        flat_trajectory = p.outcome.trajectory;
        candidate = Some(c);
    }
    Ok(Decoded {
        core,
        scores,
        observation,
        candidate,
        flat_trajectory,
        whole_body,
    })
}

/// The scene the query plans in: `scene` itself, or with a detector the scene whose target is
/// what it finds at the view's marker pixel (keeping the target's id), and that detection against
/// the world's annotation.
fn planned_scene<'s>(
    scene: &'s Scene,
    index: usize,
    view: &View,
    detect: Option<&mpao_perceive::Detector>,
) -> Result<(std::borrow::Cow<'s, Scene>, Option<DetectionSummary>), QueryError> {
    let Some(detector) = detect else {
        return Ok((std::borrow::Cow::Borrowed(scene), None));
    };
    let truth = &scene.objects[index];
    let found = detector.detect(
        &mpao_perceive::Frame::of_view(view),
        view.handle_pixel,
        &truth.id,
    )?;
    let error = mpao_perceive::eval::waypoint_error(&found.object, truth);
    let summary = DetectionSummary {
        detector: found.detector,
        category: found.object.category,
        articulation: found.object.articulation,
        confidence: found.confidence,
        waypoint_error_m: error.translation_m,
        waypoint_rotation_error_rad: error.rotation_rad,
        range: found.range,
        range_source: found.range_source,
    };
    let mut planned = scene.clone();
    planned.objects[index] = found.object;
    Ok((std::borrow::Cow::Owned(planned), Some(summary)))
}

/// The query's view of object `index`: read from `settings.view_files` (the target's pixels,
/// without an ids file, are those within 2 cm of its annotated closed geometry: then `true`), or
/// rendered.
fn acquire_view(
    scene: &Scene,
    index: usize,
    object: &ArticulatedObject,
    settings: &QuerySettings<'_>,
) -> Result<(View, bool), QueryError> {
    if let Some(prefix) = settings.view_files {
        let (dir, stem) = split_prefix(prefix)?;
        let read = read_view(dir, stem, &object.handle.position).map_err(|source| {
            QueryError::ViewFiles {
                prefix: prefix.to_path_buf(),
                source,
            }
        })?;
        let mut view = read.view;
        if !read.has_ids {
            mark_target(&mut view, index, object);
        }
        return Ok((view, !read.has_ids));
    }
    let views = sample_views(
        scene,
        &RenderScene::new(scene),
        index,
        settings.view + 1,
        view_seed(settings.seed, scene.split),
        ViewSettings::default(),
    );
    let view = views
        .into_iter()
        .nth(settings.view)
        .ok_or_else(|| QueryError::TooFewViews {
            view: settings.view,
            object: object.id.clone(),
        })?;
    Ok((view, false))
}

/// `DIR/STEM` as its directory (`.` when none) and file stem.
pub fn split_prefix(prefix: &Path) -> Result<(&Path, &str), QueryError> {
    let stem = prefix
        .file_name()
        .and_then(|s| s.to_str())
        .ok_or_else(|| QueryError::NoStem(PathBuf::from(prefix)))?;
    let dir = prefix
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok((dir, stem))
}
