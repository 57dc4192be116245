//! The detection evaluation (paper §V-C): on the view each object's query sees, the detector's
//! answer at the target's marker pixel, against the world's annotation.

use mpao_perceive::eval::{
    summarise, waypoint_error, waypoint_error_at_true_range, PlanFigures, TargetResult, TypeSummary,
};
use mpao_perceive::{Detector, Frame};
use mpao_query::query::{run_query_on_view, QuerySettings};
use mpao_rank::data::{map_objects_in, objects_of, view_seed};
use mpao_rank::ranker::Ranker;
use mpao_render::views::View;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_search::theta::ThetaSet;
use mpao_world::ArticulatedObject;
use mpao_world::{ArticulationType, Split, World};
use serde::Serialize;

use crate::evaluate::sample_per_type;

/// The query on `view` of `object` (100 tries) planned from `detect`'s detection or from the
/// world's annotation, judged against the truth.
fn plan_on_view(
    world: &World,
    (theta, ranker): Planner<'_>,
    object: &ArticulatedObject,
    view: View,
    detect: Option<&Detector>,
) -> PlanFigures {
    let settings = QuerySettings {
        detect,
        ..QuerySettings::default()
    };
    match run_query_on_view(world, theta, ranker, &object.id, view, true, settings) {
        Ok(run) => PlanFigures {
            found: run.output.plan.found,
            max_translation_deviation_m: run.output.max_translation_deviation_m,
            full_metric_success: run.output.full_check_feasible == Some(true),
            tries: run.output.plan.tries,
        },
        Err(_) => PlanFigures::default(),
    }
}

/// Most tries a detection evaluation's query makes (the curves' last point).
pub const MAX_TRIES: usize = 100;

/// Fig. 6 with predicted waypoints beside known ones: per articulation type, the share of
/// targets (%) whose plan passes the full metric within k = 1…[`MAX_TRIES`] tries.
#[derive(Clone, Debug, Serialize)]
pub struct WaypointCurve {
    /// The articulation type.
    pub articulation: String,
    /// `detected` (planned from the detection) or `known` (from the world's annotation).
    pub waypoints: String,
    /// Success (%) within 1, 2, … tries.
    pub success_percent: Vec<f64>,
}

/// The curves of `results`, per type present, detected and known waypoints (empty without plans).
pub fn waypoint_curves(results: &[TargetResult]) -> Vec<WaypointCurve> {
    let mut out = Vec::new();
    for t in ArticulationType::ALL {
        let of: Vec<&TargetResult> = results.iter().filter(|r| r.articulation == t).collect();
        if of.is_empty() || of.iter().all(|r| r.known_plan.is_none()) {
            continue;
        }
        type PlanOf = fn(&TargetResult) -> Option<PlanFigures>;
        let pick: [(&str, PlanOf); 2] = [("detected", |r| r.plan), ("known", |r| r.known_plan)];
        for (name, plan) in pick {
            let success_percent = (1..=MAX_TRIES)
                .map(|k| {
                    let solved = of
                        .iter()
                        .filter_map(|r| plan(r))
                        .filter(|p| p.full_metric_success && p.tries <= k)
                        .count();
                    100.0 * solved as f64 / of.len() as f64
                })
                .collect();
            out.push(WaypointCurve {
                articulation: t.as_str().into(),
                waypoints: name.into(),
                success_percent,
            });
        }
    }
    out
}

/// `mpao detect eval --json`: the detector and its figures per articulation type.
#[derive(Clone, Debug, Serialize)]
pub struct DetectionReport {
    /// The detector evaluated (`geometric` or `learned`).
    pub detector: String,
    /// Per articulation type present in the split.
    pub types: std::collections::BTreeMap<String, TypeSummary>,
    /// Success within 1…100 tries from detected and from known waypoints, per type (when the
    /// evaluation plans).
    pub curves: Vec<WaypointCurve>,
    /// Every target.
    pub results: Vec<TargetResult>,
}

/// What plans from detections: the model's Θ and its ranker.
pub type Planner<'a> = (&'a ThetaSet, &'a Ranker);

/// Detects with `detector` every object of `split` (or `per_type` of each type) in the first
/// view its query sees (seed `seed`, as `mpao eval` draws it), at its marker pixel, and with a `planner` makes
/// the MPAO plan from each detection and from the world's annotation on the same view (100 tries
/// each); in world order, the same for any thread count. `progress` is called once per object.
pub fn evaluate_detection(
    detector: &Detector,
    world: &World,
    split: Split,
    seed: u64,
    per_type: Option<usize>,
    planner: Option<Planner<'_>>,
    progress: &(dyn Fn() + Sync),
) -> DetectionReport {
    let objects = match per_type {
        Some(n) => sample_per_type(world, split, n),
        None => objects_of(world, split),
    };
    let results: Vec<TargetResult> = map_objects_in(world, &objects, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let view = sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(seed, split),
            ViewSettings::default(),
        )
        .into_iter()
        .next();
        progress();
        let mut result = TargetResult {
            object: object.id.clone(),
            articulation: object.articulation,
            detected_articulation: None,
            error: None,
            error_at_true_range: None,
            confidence: None,
            failure: None,
            detected: None,
            plan: None,
            known_plan: None,
        };
        let Some(view) = view else {
            result.failure = Some("no view of the object".into());
            return result;
        };
        // Known waypoints on the same view: the reference, for every target with a view.
        result.known_plan = planner.map(|p| plan_on_view(world, p, object, view.clone(), None));
        match detector.detect(&Frame::of_view(&view), view.handle_pixel, "detected") {
            Ok(d) => {
                result.detected_articulation = Some(d.object.articulation);
                result.error = Some(waypoint_error(&d.object, object));
                result.error_at_true_range = Some(waypoint_error_at_true_range(&d.object, object));
                result.confidence = Some(d.confidence);
                result.detected = Some(d.object);
                result.plan = planner.map(|p| plan_on_view(world, p, object, view, Some(detector)));
            }
            Err(e) => result.failure = Some(mpao_world::error::with_causes(&e)),
        }
        result
    });
    let types = ArticulationType::ALL
        .iter()
        .filter_map(|t| {
            let of: Vec<&TargetResult> = results.iter().filter(|r| r.articulation == *t).collect();
            (!of.is_empty()).then(|| (t.as_str().to_string(), summarise(&of)))
        })
        .collect();
    DetectionReport {
        detector: detector.name().into(),
        types,
        curves: waypoint_curves(&results),
        results,
    }
}
