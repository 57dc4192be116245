//! One query loop for every method (paper §V-B): for each object and view, a method proposes
//! candidates try by try; the first plan that passes the check against the view's partial
//! observation is returned and then judged in the full simulator. Success within k tries means
//! the returned plan came at try ≤ k and is feasible in the full scene.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use mpao_check::task::scene_task_path;
use mpao_query::judge::judge;
use mpao_query::observation::Observation;
use mpao_rank::data::{input_of_view, map_objects_in, objects_of, view_seed};
use mpao_rank::imitation::{waypoint_features, WAYPOINTS};
use mpao_rank::metrics::ranking;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_search::search::TargetScene;
use mpao_world::{ArticulationType, Split, World};
use rayon::prelude::*;
use serde::Serialize;

pub use crate::method::{loose_tolerances, EvalInputs, EvalSettings, Method};
use crate::proposers::{proposers, ObjectQuery, Proposals, Proposer, Rankings};

/// The outcome of one method on one object view.
#[derive(Clone, Debug, Serialize)]
pub struct QueryResult {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// The method.
    pub method: Method,
    /// Tries until a plan passed the internal check (`None`: none within the budget): candidates
    /// decoded, or plans checked; those ruled out before decoding are not tries.
    pub tries: Option<usize>,
    /// Candidates looked at until then, counting those ruled out before decoding (a waypoint out
    /// of the arm's reach, a base column the observation refuses): the tries if every candidate
    /// looked at counted, as sessions before 10 reported.
    pub examined: Option<usize>,
    /// Whether the returned plan is feasible in the full simulator.
    pub success: bool,
    /// Max translational deviation of the returned plan (m), when one was returned.
    pub max_translation_deviation_m: Option<f64>,
    /// Max rotational deviation of the returned plan (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// `max_translation_deviation_m` under its old name, kept for one release (deprecated).
    pub translation_deviation: Option<f64>,
    /// `max_rotation_deviation_rad` under its old name, kept for one release (deprecated).
    pub rotation_deviation: Option<f64>,
    /// Wall time of the query: observation, ranking and decoding (s).
    pub seconds: f64,
    /// Of which the network's forward pass (s; 0 for methods without one).
    pub rank_seconds: f64,
}

impl QueryResult {
    /// A query of `method` on `object` that returned no plan.
    fn failed(object: &mpao_world::ArticulatedObject, method: Method) -> Self {
        Self {
            object: object.id.clone(),
            articulation: object.articulation,
            method,
            tries: None,
            examined: None,
            success: false,
            max_translation_deviation_m: None,
            max_rotation_deviation_rad: None,
            translation_deviation: None,
            rotation_deviation: None,
            seconds: 0.0,
            rank_seconds: 0.0,
        }
    }

    /// Records the returned plan's deviations, under their names and the deprecated ones.
    fn set_deviations(&mut self, translation_m: Option<f64>, rotation_rad: Option<f64>) {
        self.max_translation_deviation_m = translation_m;
        self.max_rotation_deviation_rad = rotation_rad;
        self.translation_deviation = translation_m;
        self.rotation_deviation = rotation_rad;
    }
}

/// At most `n` objects of each articulation type of `split`, spread evenly over the type's
/// objects in world order (all of them where a type has `n` or fewer); in world order.
pub fn sample_per_type(world: &World, split: Split, n: usize) -> Vec<(usize, usize)> {
    let all = objects_of(world, split);
    let mut keep = vec![false; all.len()];
    for articulation in ArticulationType::ALL {
        let of_type: Vec<usize> = (0..all.len())
            .filter(|&k| {
                let (si, oi) = all[k];
                world.scenes[si].objects[oi].articulation == articulation
            })
            .collect();
        let m = of_type.len();
        for j in 0..n.min(m) {
            // The middle of the j-th of n equal stretches.
            keep[of_type[(2 * j + 1) * m / (2 * n.min(m))]] = true;
        }
    }
    all.into_iter()
        .zip(keep)
        .filter_map(|(o, k)| k.then_some(o))
        .collect()
}

/// The full-information search's verdict for one object (all of Θ in the fixed order).
#[derive(Clone, Debug, Serialize)]
pub struct FullSearch {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// Whether any candidate of Θ is feasible.
    pub feasible: bool,
}

/// Objects evaluated together: views rendered in parallel, then ranked one at a time, then
/// queried in parallel; a stop request is honoured between objects.
const CHUNK: usize = 16;

/// Runs every method on one view of every object of `split`; results in world order, then method
/// order, identical for any thread count. `progress` is called once per object with its id.
/// Once `stop` is set, the objects not yet started are skipped and the call returns `None`.
pub fn evaluate_split(
    world: &World,
    split: Split,
    inputs: &EvalInputs<'_>,
    settings: &EvalSettings,
    progress: &(dyn Fn(&str) + Sync),
    stop: &AtomicBool,
) -> Option<(Vec<QueryResult>, Vec<FullSearch>)> {
    let objects = match settings.per_type {
        Some(n) => sample_per_type(world, split, n),
        None => objects_of(world, split),
    };
    let prior_order = inputs.prior.map(|p| {
        let scores: Vec<f32> = p.iter().map(|&v| v as f32).collect();
        ranking(&scores)
    });
    let mut results = Vec::new();
    let mut full = Vec::new();
    for chunk in objects.chunks(CHUNK) {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let views = views_of(world, split, chunk, settings.seed);
        let rankings = rankings_of(world, chunk, &views, inputs, settings);
        let proposals = proposals_of(world, chunk, &views, inputs);
        let proposers = proposers(
            &settings.methods,
            &rankings,
            prior_order.as_deref(),
            &proposals,
        );
        let per_object: Vec<Option<(Vec<QueryResult>, FullSearch)>> = chunk
            .par_iter()
            .enumerate()
            .map(|(k, &(si, oi))| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let query = PreparedQuery {
                    world,
                    inputs,
                    settings,
                    proposers: &proposers,
                    view: views[k].as_ref(),
                    position: k,
                };
                let evaluated = query.evaluate(si, oi);
                progress(&world.scenes[si].objects[oi].id);
                Some(evaluated)
            })
            .collect();
        for evaluated in per_object {
            let (r, f) = evaluated?;
            results.extend(r);
            full.push(f);
        }
    }
    Some((results, full))
}

/// One view of each object (rendered in parallel; `None` where no valid view exists).
fn views_of(
    world: &World,
    split: Split,
    objects: &[(usize, usize)],
    seed: u64,
) -> Vec<Option<View>> {
    map_objects_in(world, objects, &|scene, render_scene, i| {
        sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(seed, split),
            ViewSettings::default(),
        )
        .into_iter()
        .next()
    })
}

/// The network's rankings of each view, scored one image at a time as a query would (conditioned
/// on the task prior, and f's logits alone when that method runs) with the forward pass's time.
fn rankings_of(
    world: &World,
    objects: &[(usize, usize)],
    views: &[Option<View>],
    inputs: &EvalInputs<'_>,
    settings: &EvalSettings,
) -> Vec<Option<Rankings>> {
    let image_only_runs = settings.methods.contains(&Method::MpaoImageOnly);
    views
        .iter()
        .zip(objects)
        .map(|(v, &(si, oi))| {
            let (ranker, v) = (inputs.ranker?, v.as_ref()?);
            let object = &world.scenes[si].objects[oi];
            let (scores, seconds) = ranker.scores(&input_of_view(v, ranker.config()));
            let image_only = if image_only_runs {
                ranking(&scores)
            } else {
                Vec::new()
            };
            let mut conditioned = scores;
            ranker.condition(&mut conditioned, object);
            Some((ranking(&conditioned), image_only, seconds))
        })
        .collect()
}

/// The imitation network's plans for each view (clamped to the joint limits), with its time.
fn proposals_of(
    world: &World,
    objects: &[(usize, usize)],
    views: &[Option<View>],
    inputs: &EvalInputs<'_>,
) -> Vec<Option<Proposals>> {
    objects
        .iter()
        .zip(views)
        .map(|(&(si, oi), v)| {
            let (imitator, v) = (inputs.imitator?, v.as_ref()?);
            let object = &world.scenes[si].objects[oi];
            let start = Instant::now();
            let waypoints = scene_task_path(object).waypoints(WAYPOINTS);
            let mut plans = imitator.propose(
                object,
                &input_of_view(v, imitator.config()),
                waypoint_features(&waypoints, &v.camera),
            );
            for (_, trajectory) in &mut plans {
                for q in trajectory.chunks_mut(inputs.robot.chain.dof()) {
                    inputs.robot.chain.clamp_to_limits(q);
                }
            }
            Some((plans, start.elapsed().as_secs_f64()))
        })
        .collect()
}

/// What one object's queries share: the inputs, the methods and the object's view.
struct PreparedQuery<'a> {
    world: &'a World,
    inputs: &'a EvalInputs<'a>,
    settings: &'a EvalSettings,
    proposers: &'a [Box<dyn Proposer + 'a>],
    view: Option<&'a View>,
    position: usize,
}

impl PreparedQuery<'_> {
    /// Every method's query on the object, each judged in the full simulator, and the full
    /// search's verdict.
    fn evaluate(&self, si: usize, oi: usize) -> (Vec<QueryResult>, FullSearch) {
        let (inputs, settings) = (self.inputs, self.settings);
        let scene = &self.world.scenes[si];
        let object = &scene.objects[oi];
        let target = TargetScene::new(scene, oi);
        let mut full_labeler =
            target.labeler(&inputs.robot.chain, &inputs.robot.spheres, inputs.theta);
        full_labeler.substeps = settings.substeps;
        full_labeler.whole_body = inputs.whole_body;
        let feasible = full_labeler
            .first_feasible(&mpao_search::search::fixed_order(settings.seed))
            .0
            .is_some();
        let full = FullSearch {
            object: object.id.clone(),
            articulation: object.articulation,
            feasible,
        };
        let Some(view) = self.view else {
            // No valid view of this object: every method's query fails.
            let failed = settings
                .methods
                .iter()
                .map(|&method| QueryResult::failed(object, method))
                .collect();
            return (failed, full);
        };
        let t0 = Instant::now();
        let observation = Observation::from_view_with(scene, oi, view, settings.base_support);
        let observe_seconds = t0.elapsed().as_secs_f64();
        let query = ObjectQuery {
            inputs,
            settings,
            observation: &observation,
            index: oi,
            object,
            position: self.position,
        };
        let mut results = Vec::new();
        for proposer in self.proposers {
            let t = Instant::now();
            let Some(attempt) = proposer.attempt(&query) else {
                continue;
            };
            let mut result = QueryResult::failed(object, proposer.method());
            if let Some((spent, candidate, trajectory)) = attempt.returned {
                let whole_body = inputs.whole_body.filter(|_| proposer.follows_base_motion());
                let verdict = judge(
                    &inputs.robot.chain,
                    whole_body,
                    &inputs.robot.spheres,
                    &target,
                    &candidate,
                    &trajectory,
                    proposer.judge_tolerances(),
                );
                let e = verdict.evaluation;
                result.tries = Some(spent.decoded);
                result.examined = Some(spent.examined);
                result.success = verdict.failure.is_none();
                result.set_deviations(
                    e.map(|e| e.max_translation_deviation),
                    e.map(|e| e.max_rotation_deviation),
                );
            }
            result.seconds = observe_seconds + attempt.rank_seconds + t.elapsed().as_secs_f64();
            result.rank_seconds = attempt.rank_seconds;
            results.push(result);
        }
        (results, full)
    }
}
