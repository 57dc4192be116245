//! One query loop for every method (paper §V-B): for each object and view, a method proposes
//! candidates try by try; the first plan that passes the check against the view's partial
//! observation is returned and then judged in the full simulator. Success within k tries means
//! the returned plan came at try ≤ k and is feasible in the full scene.

use std::time::Instant;

use mpao_check::task::scene_task_path;
use mpao_check::{Candidate, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_query::judge::judge;
use mpao_query::observation::{first_passing_plan, Observation};
use mpao_rank::data::{input_of_view, map_objects_in, objects_of, view_seed};
use mpao_rank::imitation::{waypoint_features, WAYPOINTS};
use mpao_rank::imitation_train::Imitator;
use mpao_rank::metrics::ranking;
use mpao_rank::ranker::Ranker;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_robot::SerialChain;
use mpao_search::label::Tries;
use mpao_search::search::TargetScene;
use mpao_search::theta::{ThetaSet, SIZE};
use mpao_world::{ArticulationType, Split, World};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use crate::ik_init::MobileIk;

/// A way of choosing the candidates to decode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The learned ranking (MPAO): f's logits shifted by the task prior when the model has one.
    Mpao,
    /// f's logits alone, as the paper ranks (no task prior).
    MpaoImageOnly,
    /// Θ ranked by training-split success, the same for every object ("MPAO (No NN)").
    NoNetwork,
    /// Θ in a random order per object.
    RandomOrder,
    /// IK for base and arm at the first waypoint, then SeqIK with the base fixed.
    IkInitialization,
    /// Imitation learning: 100 regressed plans, sorted by their predicted error.
    ImitationLearning,
    /// The same plans judged at the loose 0.10 m / 0.10 rad criterion the paper also reports.
    ImitationLearningLoose,
}

impl Method {
    /// Display name.
    pub fn label(self) -> &'static str {
        match self {
            Self::Mpao => "MPAO",
            Self::MpaoImageOnly => "MPAO (image only)",
            Self::NoNetwork => "MPAO (No NN)",
            Self::RandomOrder => "Random Order",
            Self::IkInitialization => "IK initialization",
            Self::ImitationLearning => "Imitation Learning",
            Self::ImitationLearningLoose => "Imitation Learning (0.10 m / 0.10 rad)",
        }
    }
}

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
    pub translation_deviation: Option<f64>,
    /// Max rotational deviation of the returned plan (rad).
    pub rotation_deviation: Option<f64>,
    /// Wall time of the query: observation, ranking and decoding (s).
    pub seconds: f64,
    /// Of which the network's forward pass (s; 0 for methods without one).
    pub rank_seconds: f64,
}

/// Evaluation settings.
#[derive(Clone, Debug)]
pub struct EvalSettings {
    /// Tries per query.
    pub max_tries: usize,
    /// Seed of views, random orders and IK seeds.
    pub seed: u64,
    /// Methods to run.
    pub methods: Vec<Method>,
    /// SeqIK's substeps for every method that decodes with SeqIK, and for the full search: the
    /// decoder the model was trained for (`TrainOptions::seqik_substeps`; 0 counts as 1).
    pub substeps: usize,
    /// Whether the internal check assumes the base support under seen horizontal surfaces
    /// (`mpao_render::support`; false: the paper's check, unseen space free everywhere).
    pub base_support: bool,
    /// Evaluate an even sample of at most this many objects per articulation type
    /// ([`sample_per_type`]); `None`: every object of the split.
    pub per_type: Option<usize>,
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

/// Everything the evaluation needs besides the world.
pub struct EvalInputs<'a> {
    /// The robot.
    pub chain: &'a SerialChain,
    /// Its spheres.
    pub model: &'a SphereModel,
    /// The candidate set.
    pub theta: &'a ThetaSet,
    /// The trained network (for [`Method::Mpao`]).
    pub ranker: Option<&'a Ranker>,
    /// Training-split success counts per candidate (for [`Method::NoNetwork`]).
    pub prior: Option<&'a [f64]>,
    /// The imitation network (for the imitation methods).
    pub imitator: Option<&'a Imitator>,
}

/// The loose criterion the paper also reports imitation learning at.
pub fn loose_tolerances() -> PlanTolerances {
    PlanTolerances {
        path_translation: 0.10,
        path_rotation: 0.10,
        goal_translation: 0.10,
        goal_rotation: 0.10,
        ..PlanTolerances::default()
    }
}

fn object_seed(seed: u64, id: &str) -> u64 {
    id.bytes().fold(seed ^ 0xA076_1D64_78BD_642F, |h, b| {
        h.wrapping_mul(0x100_0000_01B3).wrapping_add(u64::from(b))
    })
}

/// One object's orders from the network: MPAO's (with the task prior), f's own (empty unless
/// [`Method::MpaoImageOnly`] runs), and the forward pass's seconds.
type Rankings = (Vec<usize>, Vec<usize>, f64);

/// Runs every method on one view of every object of `split`; results in world order, then method
/// order, identical for any thread count. `progress` is called once per object.
pub fn evaluate_split(
    world: &World,
    split: Split,
    inputs: &EvalInputs<'_>,
    settings: &EvalSettings,
    progress: &(dyn Fn() + Sync),
) -> (Vec<QueryResult>, Vec<FullSearch>) {
    // Views (rendered in parallel); the network then scores them one image at a time, as a query would.
    let objects = match settings.per_type {
        Some(n) => sample_per_type(world, split, n),
        None => objects_of(world, split),
    };
    let views: Vec<Option<View>> = map_objects_in(world, &objects, &|scene, render_scene, i| {
        sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(settings.seed, split),
            ViewSettings::default(),
        )
        .into_iter()
        .next()
    });
    let image_only_runs = settings.methods.contains(&Method::MpaoImageOnly);
    let rankings: Vec<Option<Rankings>> = views
        .iter()
        .zip(&objects)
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
        .collect();
    let proposals: Vec<Option<Proposals>> = objects
        .iter()
        .zip(&views)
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
                for q in trajectory.chunks_mut(inputs.chain.dof()) {
                    inputs.chain.clamp_to_limits(q);
                }
            }
            Some((plans, start.elapsed().as_secs_f64()))
        })
        .collect();
    let prior_order = inputs.prior.map(|p| {
        let scores: Vec<f32> = p.iter().map(|&v| v as f32).collect();
        ranking(&scores)
    });
    let per_object: Vec<(Vec<QueryResult>, FullSearch)> = objects
        .par_iter()
        .enumerate()
        .map(|(k, &(si, oi))| {
            let scene = &world.scenes[si];
            let object = &scene.objects[oi];
            let target = TargetScene::new(scene, oi);
            let mut full_labeler = target.labeler(inputs.chain, inputs.model, inputs.theta);
            full_labeler.substeps = settings.substeps;
            let full = full_labeler
                .first_feasible(&mpao_search::search::fixed_order(settings.seed))
                .0
                .is_some();
            let mut results = Vec::new();
            if let Some(view) = &views[k] {
                let t0 = Instant::now();
                let observation =
                    Observation::from_view_with(scene, oi, view, settings.base_support);
                let observe_seconds = t0.elapsed().as_secs_f64();
                for &method in &settings.methods {
                    let t = Instant::now();
                    let mut rank_seconds = 0.0;
                    let returned: Option<(Tries, Candidate, Vec<f64>)> = match method {
                        Method::Mpao
                        | Method::MpaoImageOnly
                        | Method::NoNetwork
                        | Method::RandomOrder => {
                            let order: Vec<usize> = match method {
                                Method::Mpao | Method::MpaoImageOnly => match &rankings[k] {
                                    Some((conditioned, image_only, s)) => {
                                        rank_seconds = *s;
                                        if method == Method::Mpao {
                                            conditioned.clone()
                                        } else {
                                            image_only.clone()
                                        }
                                    }
                                    None => continue,
                                },
                                Method::NoNetwork => match &prior_order {
                                    Some(o) => o.clone(),
                                    None => continue,
                                },
                                _ => {
                                    let mut o: Vec<usize> = (0..SIZE).collect();
                                    o.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(
                                        object_seed(settings.seed, &object.id),
                                    ));
                                    o
                                }
                            };
                            let mut labeler =
                                observation.labeler(inputs.chain, inputs.model, oi, inputs.theta);
                            labeler.substeps = settings.substeps;
                            let (plan, tries) =
                                first_passing_plan(&labeler, &order, settings.max_tries);
                            plan.map(|p| {
                                (
                                    tries,
                                    inputs.theta.candidate(object, p.candidate),
                                    p.outcome.trajectory,
                                )
                            })
                        }
                        Method::IkInitialization => {
                            ik_initialization(inputs, &observation, oi, settings, &object.id)
                        }
                        Method::ImitationLearning | Method::ImitationLearningLoose => {
                            let Some((plans, seconds)) = &proposals[k] else {
                                continue;
                            };
                            rank_seconds = *seconds;
                            let tolerances = if method == Method::ImitationLearning {
                                PlanTolerances::default()
                            } else {
                                loose_tolerances()
                            };
                            first_passing_trajectory(
                                inputs,
                                &observation,
                                oi,
                                plans,
                                settings.max_tries,
                                tolerances,
                            )
                        }
                    };
                    let judge_tolerances = if method == Method::ImitationLearningLoose {
                        loose_tolerances()
                    } else {
                        PlanTolerances::default()
                    };
                    let (tries, success, t_dev, r_dev) = match returned {
                        Some((spent, candidate, trajectory)) => {
                            let verdict = judge(
                                inputs.chain,
                                inputs.model,
                                &target,
                                &candidate,
                                &trajectory,
                                judge_tolerances,
                            );
                            let e = verdict.evaluation;
                            (
                                Some(spent),
                                verdict.failure.is_none(),
                                e.map(|e| e.max_translation_deviation),
                                e.map(|e| e.max_rotation_deviation),
                            )
                        }
                        None => (None, false, None, None),
                    };
                    results.push(QueryResult {
                        object: object.id.clone(),
                        articulation: object.articulation,
                        method,
                        tries: tries.map(|t| t.decoded),
                        examined: tries.map(|t| t.examined),
                        success,
                        translation_deviation: t_dev,
                        rotation_deviation: r_dev,
                        seconds: observe_seconds + rank_seconds + t.elapsed().as_secs_f64(),
                        rank_seconds,
                    });
                }
            }
            if views[k].is_none() {
                // No valid view of this object: every method's query fails.
                for &method in &settings.methods {
                    results.push(QueryResult {
                        object: object.id.clone(),
                        articulation: object.articulation,
                        method,
                        tries: None,
                        examined: None,
                        success: false,
                        translation_deviation: None,
                        rotation_deviation: None,
                        seconds: 0.0,
                        rank_seconds: 0.0,
                    });
                }
            }
            progress();
            (
                results,
                FullSearch {
                    object: object.id.clone(),
                    articulation: object.articulation,
                    feasible: full,
                },
            )
        })
        .collect();
    let mut results = Vec::new();
    let mut full = Vec::new();
    for (r, f) in per_object {
        results.extend(r);
        full.push(f);
    }
    (results, full)
}

/// IK initialization: up to `max_tries` IK solves for base + arm, each decoded with SeqIK and
/// checked against the observation; the first that passes.
fn ik_initialization(
    inputs: &EvalInputs<'_>,
    observation: &Observation,
    index: usize,
    settings: &EvalSettings,
    id: &str,
) -> Option<(Tries, Candidate, Vec<f64>)> {
    let object = &observation.scene.objects[index];
    let mut checker =
        observation.checker(inputs.chain, inputs.model, index, PlanTolerances::default());
    checker.set_substeps(settings.substeps);
    let ik = MobileIk::new(object, &checker.scene_waypoints()[0]).ok()?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(object_seed(settings.seed ^ 0x1111, id));
    for tries in 1..=settings.max_tries {
        let Some(candidate) = ik.propose(&mut rng) else {
            continue;
        };
        let out = checker.check(&candidate);
        if out.is_feasible() {
            let tries = Tries {
                decoded: tries,
                examined: tries,
            };
            return Some((tries, candidate, out.trajectory));
        }
    }
    None
}

/// Regressed plans of one view (sorted) and the seconds the network took.
type Proposals = (Vec<(Candidate, Vec<f64>)>, f64);

/// Every (scene index, object index) of `split`, in world order.
/// The first of `plans` that passes the observation's check at `tolerances`, checking at most
/// `max_tries`; plans whose base column the observation refuses are skipped and not counted, as
/// the query skips such candidates before decoding.
fn first_passing_trajectory(
    inputs: &EvalInputs<'_>,
    observation: &Observation,
    index: usize,
    plans: &[(Candidate, Vec<f64>)],
    max_tries: usize,
    tolerances: PlanTolerances,
) -> Option<(Tries, Candidate, Vec<f64>)> {
    let (found, tries) = Tries::walk(
        &mut observation.checker(inputs.chain, inputs.model, index, tolerances),
        plans,
        max_tries,
        |checker, (c, _)| checker.base_refused(c),
        |checker, (c, t)| {
            let passes = checker.check_trajectory(c, t).is_feasible();
            passes.then(|| (c.clone(), t.clone()))
        },
    );
    found.map(|(c, t)| (tries, c, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_render::rgbd::RenderScene;
    use mpao_robot::panda;
    use mpao_search::search::fixed_order;
    use mpao_search::theta::random_arm_pool;
    use mpao_world::generate::{generate_world, Preset};

    /// Regressed plans are walked as the query walks Θ: a plan whose base column the observation
    /// refuses is looked at but not tried, and the budget counts the plans checked.
    #[test]
    fn plans_with_a_refused_base_are_skipped_without_a_try() {
        let chain = panda::chain(panda::TCP_LINK).unwrap();
        let model = SphereModel::panda(&chain).unwrap();
        let theta = ThetaSet {
            arms: random_arm_pool(&chain, 10, 3),
            provenance: "test".into(),
        };
        let inputs = EvalInputs {
            chain: &chain,
            model: &model,
            theta: &theta,
            ranker: None,
            prior: None,
            imitator: None,
        };
        let world = generate_world(Preset::Small, 2);
        let order = fixed_order(0);
        let mut checked = 0;
        for scene in &world.scenes {
            let render_scene = RenderScene::new(scene);
            for i in 0..scene.objects.len() {
                let Some(view) =
                    sample_views(scene, &render_scene, i, 1, 0, ViewSettings::default()).pop()
                else {
                    continue;
                };
                let observation = Observation::from_view(scene, i, &view);
                let object = &observation.scene.objects[i];
                let labeler = observation.labeler(&chain, &model, i, &theta);
                let (Some((good, outcome)), _) = labeler.first_feasible_decoding(&order, 7040)
                else {
                    continue;
                };
                let checker = observation.checker(&chain, &model, i, PlanTolerances::default());
                let Some(refused) = order
                    .iter()
                    .map(|&c| theta.candidate(object, c))
                    .find(|c| checker.base_refused(c))
                else {
                    continue;
                };
                let good = theta.candidate(object, good);
                let plans = vec![
                    (refused.clone(), outcome.trajectory.clone()),
                    (good.clone(), outcome.trajectory.clone()),
                ];
                let tolerances = PlanTolerances::default();
                let found =
                    first_passing_trajectory(&inputs, &observation, i, &plans, 1, tolerances);
                let (tries, returned, _) = found.expect("the second plan passes");
                assert_eq!(
                    tries,
                    Tries {
                        decoded: 1,
                        examined: 2
                    }
                );
                assert_eq!(returned, good);
                // The refused plan alone is never tried, whatever the budget.
                let alone = &plans[..1];
                assert!(
                    first_passing_trajectory(&inputs, &observation, i, alone, 5, tolerances)
                        .is_none()
                );
                checked += 1;
                if checked == 3 {
                    return;
                }
            }
        }
        panic!("only {checked} objects had both a refused base and a feasible plan");
    }
}
