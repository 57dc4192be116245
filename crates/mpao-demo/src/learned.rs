//! The demo's learning part on the `small` world: every object labelled, f trained briefly,
//! every method evaluated on the test split, one returned plan and one plan from a detection
//! drawn, and the report's README written.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use mpao_eval::{EvalRequest, Method};
use mpao_query::{run_query, QueryError, QuerySettings};
use mpao_rank::ranker::Ranker;
use mpao_rank::train_job::{train_ranking, JobEvent, RankingSettings};
use mpao_search::job::{LabelJob, LabelSettings, Shard};
use mpao_search::theta::ThetaSet;
use mpao_world::{ArticulationType, Split, World};

use crate::pictures::write_run_pictures;
use crate::readme::{curves_summary, small_world_readme};
use crate::report::{DetectedQuery, LearnedPart, WorldPart};
use crate::settings::{DemoError, DemoEvent, DemoSettings, InStep};

/// What the learning part needs from the world part.
pub struct SmallWorld<'a> {
    /// The generated world, as written into `part.world_dir`.
    pub world: &'a World,
    /// Its Θ, as written beside it.
    pub theta: &'a ThetaSet,
    /// The world part's report.
    pub part: &'a WorldPart,
}

/// Labels, trains, evaluates and draws on the `small` world, writing under `settings.out`.
pub fn learn(
    settings: &DemoSettings,
    small: &SmallWorld<'_>,
    robot: &mpao_check::Robot,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
    stop: &Arc<AtomicBool>,
) -> Result<LearnedPart, DemoError> {
    let world_dir = Path::new(&small.part.world_dir);
    let report_dir = Path::new(&small.part.report_dir);
    let labels_dir = settings.out.join("labels");
    let model_dir = settings.out.join("model");
    label_world(small, world_dir, &labels_dir, robot, events, stop)?;
    let t = Instant::now();
    train(
        settings,
        small.world,
        world_dir,
        &labels_dir,
        &model_dir,
        events,
        stop,
    )?;
    let train_seconds = t.elapsed().as_secs_f64();
    let request = EvalRequest {
        model: Some(model_dir.clone()),
        ..EvalRequest::new(world_dir, Split::Test, report_dir.join("eval"))
    };
    let report = mpao_eval::run_eval_on(
        &request,
        small.world,
        robot,
        &|e| events(DemoEvent::Eval(e)),
        stop,
    )
    .in_step("evaluating the small world's test split")?;
    let ranker = Ranker::load(&model_dir).in_step(format!("loading {}", model_dir.display()))?;
    // Picture one returned plan: the first test object MPAO solved.
    let pictured = report
        .results
        .iter()
        .find(|r| r.method == Method::Mpao && r.success)
        .map(|r| r.object.clone());
    if let Some(id) = &pictured {
        let run = run_query(
            small.world,
            small.theta,
            &ranker,
            id,
            QuerySettings::default(),
        )
        .in_step(format!("the query on {id}"))?;
        write_run_pictures(&run, robot, small.world, &report_dir.join("plan"), events)?;
    }
    let detected = detected_query(small, &ranker, robot, &report_dir.join("detected"), events)?;
    let md = small_world_readme(
        settings,
        small.part,
        &report,
        pictured.as_deref(),
        detected.as_ref(),
    );
    let readme = report_dir.join("README.md");
    mpao_world::io::write_atomic(&readme, md.as_bytes())
        .in_step(format!("writing {}", readme.display()))?;
    Ok(LearnedPart {
        labelled_objects: small.part.objects,
        model_dir: model_dir.display().to_string(),
        report_dir: report_dir.display().to_string(),
        train_seconds,
        eval_seconds: report.seconds,
        summary: curves_summary(&report.curves),
        curves: report.curves,
        pictured_object: pictured,
        detected,
    })
}

/// Labels every candidate of every object of the world in `world_dir` into `labels_dir`.
fn label_world(
    small: &SmallWorld<'_>,
    world_dir: &Path,
    labels_dir: &Path,
    robot: &mpao_check::Robot,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
    stop: &AtomicBool,
) -> Result<(), DemoError> {
    let settings = LabelSettings {
        substeps: mpao_decode::DEFAULT_SUBSTEPS,
        early_rejection: true,
        base_motion: mpao_decode::whole_body::BaseMotion::Fixed,
    };
    let step = || format!("labelling into {}", labels_dir.display());
    let job = LabelJob::prepare(
        small.world,
        world_dir,
        small.theta,
        labels_dir,
        Shard::ALL,
        settings,
    )
    .in_step(step())?;
    let whole = job
        .run_while(robot, |event| {
            events(DemoEvent::Label(event));
            !stop.load(std::sync::atomic::Ordering::Relaxed)
        })
        .in_step(step())?;
    if whole {
        Ok(())
    } else {
        Err(DemoError::Interrupted)
    }
}

/// Trains f briefly on the labels in `labels_dir` into `model_dir`.
fn train(
    settings: &DemoSettings,
    world: &World,
    world_dir: &Path,
    labels_dir: &Path,
    model_dir: &Path,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
    stop: &Arc<AtomicBool>,
) -> Result<(), DemoError> {
    let labels = mpao_search::dataset::LabelSet::open(labels_dir, world_dir)
        .in_step(format!("opening the labels in {}", labels_dir.display()))?;
    let ranking = RankingSettings {
        config: mpao_rank::model::RankNetConfig::cpu_default(),
        options: mpao_rank::train::TrainOptions {
            epochs: settings.epochs,
            // BCE alone: on the small preset's 20 training objects the listwise term pulls the
            // ranking away from the prior faster than the images can justify (drawers within
            // 10 tries: 1/3 with it, 3/3 without).
            listwise_weight: 0.0,
            ..mpao_rank::train::TrainOptions::default()
        },
        views: settings.train_views,
        init_weights: None,
        stop: Some(Arc::clone(stop)),
    };
    let mut report = |e: JobEvent<'_>| {
        if let JobEvent::Train(e) = e {
            events(DemoEvent::Train(e));
        }
    };
    train_ranking(
        world,
        &labels,
        labels_dir,
        model_dir,
        &ranking,
        &|| {},
        &mut report,
    )
    .in_step(format!("training into {}", model_dir.display()))?;
    Ok(())
}

/// The first test drawer planned from what the geometric detector finds at its marker: the
/// detection drawn over the view, the plan's pictures in `dir`.
fn detected_query(
    small: &SmallWorld<'_>,
    ranker: &Ranker,
    robot: &mpao_check::Robot,
    dir: &Path,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
) -> Result<Option<DetectedQuery>, DemoError> {
    let Some(object) = small
        .world
        .scenes
        .iter()
        .filter(|s| s.split == Split::Test)
        .flat_map(|s| &s.objects)
        .find(|o| o.articulation == ArticulationType::Prismatic)
    else {
        return Ok(None);
    };
    let settings = QuerySettings {
        detect: Some(&mpao_perceive::Detector::Geometric),
        ..QuerySettings::default()
    };
    let step = || format!("the query on {} from a detection", object.id);
    let run = match run_query(small.world, small.theta, ranker, &object.id, settings) {
        Err(QueryError::Detect(e)) => {
            return Ok(Some(DetectedQuery {
                object: object.id.clone(),
                detection: None,
                found: false,
                full_check_feasible: None,
                max_translation_deviation_m: None,
                detection_failure: Some(mpao_world::error::with_causes(&e)),
            }))
        }
        other => other.in_step(step())?,
    };
    write_run_pictures(&run, robot, small.world, dir, events)?;
    let frame = mpao_perceive::Frame::of_view(&run.view);
    let found = mpao_perceive::geometric::detect(&frame, run.view.handle_pixel, &object.id)
        .in_step(step())?;
    let picture = dir.join("detection.png");
    mpao_perceive::picture::write(&frame, &found, &picture)
        .in_step(format!("drawing {}", picture.display()))?;
    let out = run.output;
    Ok(Some(DetectedQuery {
        object: out.object,
        detection: out.detection,
        found: out.plan.found,
        full_check_feasible: out.full_check_feasible,
        max_translation_deviation_m: out.max_translation_deviation_m,
        detection_failure: None,
    }))
}
