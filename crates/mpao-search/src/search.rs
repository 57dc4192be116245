//! Full-information search (paper §V-A): per object, try Θ in a fixed order and stop at the first
//! feasible plan; and the choice of Θ's arm configurations from training successes.

use std::time::Instant;

use mpao_check::{BaseModel, HandFit, HandMisfit, SceneCollider, SphereModel};
use mpao_robot::SerialChain;
use mpao_world::{ArticulationType, OrientedBox, Scene, Split, World};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use crate::label::{ObjectLabeler, Reason};
use crate::theta::{random_arm_pool, ThetaSet, ARMS, COLS, HEIGHTS, ROWS, SIZE};

/// The fixed order in which search tries Θ: one seeded permutation, the same for every object.
pub fn fixed_order(seed: u64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..SIZE).collect();
    order.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
    order
}

/// The static boxes of a scene as a collider.
pub fn scene_collider(scene: &Scene) -> SceneCollider {
    scene_collider_with_band(scene, mpao_check::scene_collider::BAND)
}

/// How far (m, horizontally) from its closed handle a plan for an object can reach: a plan grasps
/// the handle, so its shoulder stays within the arm's 1.1 m reach of the handle's path, and every
/// point of the arm or base column within another ~1.2 m of the shoulder; a door's handle travels
/// up to ~0.9 m from where it starts. 3.2 m covers all of it.
pub const PLAN_REACH: f64 = 3.2;

/// Refuses a robot whose arm could reach obstacles the full-scene checks leave out: a base on Θ's
/// farthest cell stands about 1.5 m from the handle, so the arm's reach sphere ([`reach_bound`]:
/// its centre's horizontal offset from the base, its radius) and the base column must stay within
/// [`PLAN_REACH`] of it.
pub fn check_plan_reach(robot: &mpao_check::Robot) -> Result<(), String> {
    use crate::theta::{COLS, FIRST_ROW, ROWS, SPACING};
    let out = FIRST_ROW + SPACING * (ROWS - 1) as f64;
    let across = SPACING * (COLS - 1) as f64 / 2.0;
    let farthest = out.hypot(across);
    let (centre, radius) = crate::label::reach_bound(&robot.chain);
    let arm = farthest + centre.xy().norm() + radius;
    let [l, w] = robot.file.base_footprint_m;
    let column = farthest + l.hypot(w) / 2.0;
    if arm.max(column) > PLAN_REACH {
        return Err(format!(
            "robot {}: its reach sphere (centre {:.2} m from the base, radius {radius:.2} m) and base column put it, from Θ's farthest base ({farthest:.2} m from the handle), {:.2} m from the handle, beyond the {PLAN_REACH} m the scenes' checks keep; mpao models robots whose reach ends at most {:.2} m from their base",
            robot.file.name,
            centre.xy().norm(),
            arm.max(column),
            PLAN_REACH - farthest
        ));
    }
    Ok(())
}

/// Object `index` of a scene as its plans meet it: the scene with every other object closed and
/// solid ([`Scene::for_target`]) and its collider. Every full-scene check is made against one.
pub struct TargetScene {
    /// The scene, the other objects' closed parts and handle bars among its static elements.
    pub scene: Scene,
    /// Its static boxes within [`PLAN_REACH`] of the target's handle as a collider (the others
    /// cannot be touched; leaving them out keeps the collider small and quick to build).
    pub collider: SceneCollider,
    /// Index of the target among the scene's objects.
    pub index: usize,
}

impl TargetScene {
    /// Object `index` of `scene` as its plans meet it.
    pub fn new(scene: &Scene, index: usize) -> Self {
        let scene = scene.for_target(index);
        let handle = scene.objects[index].handle.position;
        let near: Vec<OrientedBox> = scene
            .static_elements
            .iter()
            .map(|e| e.shape)
            .filter(|b| b.horizontal_distance(&handle) <= PLAN_REACH)
            .collect();
        let collider = SceneCollider::with_band(&near, mpao_check::scene_collider::BAND);
        Self {
            scene,
            collider,
            index,
        }
    }

    /// The target's labeller over `theta` in this scene (the full check).
    pub fn labeler<'a>(
        &'a self,
        chain: &'a SerialChain,
        model: &'a SphereModel,
        theta: &'a ThetaSet,
    ) -> ObjectLabeler<'a> {
        ObjectLabeler::new(
            chain,
            model,
            &self.collider,
            &self.scene,
            &self.scene.objects[self.index],
            theta,
        )
    }
}

/// The static boxes of a scene as a collider resolving clearances up to `band` (m).
pub fn scene_collider_with_band(scene: &Scene, band: f64) -> SceneCollider {
    SceneCollider::with_band(
        &scene
            .static_elements
            .iter()
            .map(|e| e.shape)
            .collect::<Vec<_>>(),
        band,
    )
}

/// The outcome of searching one object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectSearch {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// Index into Θ of the first feasible candidate, if any.
    pub found: Option<usize>,
    /// Candidates tried (including the successful one; all of Θ on failure).
    pub tries: usize,
    /// Max translational deviation of the found plan (m).
    pub max_translation_deviation_m: Option<f64>,
    /// Max rotational deviation of the found plan (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// `max_translation_deviation_m` under its old name, kept for one release (deprecated).
    pub translation_deviation: Option<f64>,
    /// `max_rotation_deviation_rad` under its old name, kept for one release (deprecated).
    pub rotation_deviation: Option<f64>,
    /// Wall time of this object's search (s).
    pub seconds: f64,
    /// Whether the found plan grasps the handle turned half a turn about the approach axis
    /// (only with [`Decoding::grasp_symmetry`]).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub grasp_turned: bool,
    /// Whether the found plan's base stands between Θ's cells (only with
    /// [`Decoding::fine_bases`]; `found` is then `SIZE` plus its index among those candidates).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub between_cells: bool,
    /// Why no candidate was tried: the hand's fingers cannot close around the handle
    /// ([`mpao_check::HandFit`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
    /// When nothing passed: the verdict most of Θ's candidates (grasp as stated) stopped at, in
    /// `mpao label stats`' names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_failure: Option<&'static str>,
}

/// How plans are decoded and checked: SeqIK's substeps, whether the base moves during execution,
/// what the base is checked as.
#[derive(Clone, Copy, Debug)]
pub struct Decoding<'a> {
    /// SeqIK's IK solves per interval between waypoints.
    pub substeps: usize,
    /// The whole-body chain when the base moves (`mpao_decode::whole_body`); `None`: fixed.
    pub whole_body: Option<&'a SerialChain>,
    /// The base as a column or not at all.
    pub base_model: BaseModel,
    /// Gain of SeqIK's null-space joint-limit avoidance (0: the paper's plain IK step).
    pub joint_centering: f64,
    /// Whether Θ is tried a second time with the grasp turned half a turn about the approach
    /// axis when no candidate passes with the grasp as stated (the Panda's fingers are the same
    /// under that turn); off: the paper's one grasp.
    pub grasp_symmetry: bool,
    /// Whether Θ's arms are also tried at the cells halfway between Θ's (5 cm) when none of Θ
    /// passes (a larger candidate set for full search; MPAO ranks Θ's own).
    pub fine_bases: bool,
}

impl Decoding<'_> {
    /// The default decoder (`substeps` per interval, fixed base, the column, the plain IK step).
    pub fn fixed(substeps: usize) -> Self {
        Self {
            substeps,
            whole_body: None,
            base_model: BaseModel::Column,
            joint_centering: 0.0,
            grasp_symmetry: false,
            fine_bases: false,
        }
    }
}

/// Searches every object of `split` in the candidate `order`, decoding as `decoding` says,
/// objects in parallel (results in world order, identical for any thread count); `progress` is
/// called once per finished object.
#[allow(clippy::too_many_arguments)]
pub fn search_split(
    chain: &SerialChain,
    model: &SphereModel,
    world: &World,
    split: Split,
    theta: &ThetaSet,
    order: &[usize],
    decoding: &Decoding,
    progress: &(dyn Fn() + Sync),
) -> Vec<ObjectSearch> {
    let scenes: Vec<&Scene> = world.scenes.iter().filter(|s| s.split == split).collect();
    let hand = HandFit::new(chain, model, "the hand's");
    scenes
        .par_iter()
        .flat_map_iter(|scene| {
            scene
                .objects
                .iter()
                .enumerate()
                .map(|(index, object)| {
                    let result = match hand.check(object) {
                        Err(misfit) => refused(object, misfit),
                        Ok(()) => {
                            search_object(chain, model, (scene, index), theta, order, decoding)
                        }
                    };
                    progress();
                    result
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The outcome of an object the hand cannot grasp: nothing tried.
fn refused(object: &mpao_world::ArticulatedObject, misfit: HandMisfit) -> ObjectSearch {
    ObjectSearch {
        object: object.id.clone(),
        articulation: object.articulation,
        found: None,
        tries: 0,
        max_translation_deviation_m: None,
        max_rotation_deviation_rad: None,
        translation_deviation: None,
        rotation_deviation: None,
        seconds: 0.0,
        grasp_turned: false,
        between_cells: false,
        refused: Some(misfit.to_string()),
        dominant_failure: None,
    }
}

/// Searches object `index` of `scene` as [`search_split`] says.
fn search_object(
    chain: &SerialChain,
    model: &SphereModel,
    (scene, index): (&Scene, usize),
    theta: &ThetaSet,
    order: &[usize],
    decoding: &Decoding,
) -> ObjectSearch {
    let object = &scene.objects[index];
    let target = TargetScene::new(scene, index);
    let start = Instant::now();
    let mut labeler = target.labeler(chain, model, theta);
    labeler.substeps = decoding.substeps;
    labeler.whole_body = decoding.whole_body;
    labeler.base_model = decoding.base_model;
    labeler.joint_centering = decoding.joint_centering;
    let (mut found, mut tries, tally) = labeler.first_feasible_tallied(order);
    let mut grasp_turned = false;
    if found.is_none() && decoding.grasp_symmetry {
        labeler.grasp_turned = true;
        let (again, more) = labeler.first_feasible(order);
        grasp_turned = again.is_some();
        (found, tries) = (again, tries + more);
    }
    let mut between_cells = false;
    if found.is_none() && decoding.fine_bases {
        let (again, more) = between_cells_search(&mut labeler, theta, object, decoding);
        (grasp_turned, between_cells) = (again.is_some() && labeler.grasp_turned, again.is_some());
        (found, tries) = (again, tries + more);
    }
    let eval = found.as_ref().and_then(|(_, o)| o.evaluation);
    let (translation, rotation) = (
        eval.map(|e| e.max_translation_deviation),
        eval.map(|e| e.max_rotation_deviation),
    );
    ObjectSearch {
        object: object.id.clone(),
        articulation: object.articulation,
        dominant_failure: found
            .is_none()
            .then(|| Reason::dominant(&tally).map(Reason::as_str))
            .flatten(),
        found: found.map(|(i, _)| i),
        tries,
        max_translation_deviation_m: translation,
        max_rotation_deviation_rad: rotation,
        translation_deviation: translation,
        rotation_deviation: rotation,
        seconds: start.elapsed().as_secs_f64(),
        grasp_turned,
        between_cells,
        refused: None,
    }
}

/// Θ's arms at the cells between Θ's, every height, with the grasp as stated and (with
/// `grasp_symmetry`) turned: the first that passes, as (`SIZE` + its index, outcome), and how many
/// were tried. Leaves `labeler.grasp_turned` at the grasp of the plan found.
fn between_cells_search(
    labeler: &mut crate::label::ObjectLabeler<'_>,
    theta: &ThetaSet,
    object: &mpao_world::ArticulatedObject,
    decoding: &Decoding,
) -> (Option<(usize, mpao_check::CandidateOutcome)>, usize) {
    let cells = crate::theta::cells_between();
    let candidates: Vec<mpao_check::Candidate> = (0..ARMS)
        .flat_map(|arm| (0..HEIGHTS.len()).map(move |h| (arm, h)))
        .flat_map(|(arm, h)| cells.iter().map(move |&c| (arm, h, c)))
        .map(|(arm, h, c)| theta.candidate_at(object, c, h, arm))
        .collect();
    let grasps: &[bool] = if decoding.grasp_symmetry {
        &[false, true]
    } else {
        &[false]
    };
    let mut tried = 0;
    for &turned in grasps {
        labeler.grasp_turned = turned;
        if let Some((i, out)) = labeler.first_feasible_among(candidates.iter().cloned()) {
            return (Some((SIZE + i, out)), tried + i + 1);
        }
        tried += candidates.len();
    }
    (None, tried)
}

/// One row of Table II.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableTwoRow {
    /// Articulation type.
    pub articulation: ArticulationType,
    /// Objects of this type.
    pub objects: usize,
    /// Share of objects with a feasible plan (%).
    pub success_rate_percent: f64,
    /// Mean max translational deviation of the successful plans (m).
    pub mean_translation_deviation_m: f64,
    /// Mean max rotational deviation of the successful plans (rad).
    pub mean_rotation_deviation_rad: f64,
    /// Median candidates tried until the first success, over successful objects.
    pub median_initializations: f64,
    /// Mean search time per object (s).
    pub mean_seconds: f64,
}

/// The median of `v` (the mean of the middle two for an even count; NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Table II from per-object search results.
pub fn table_two(results: &[ObjectSearch]) -> Vec<TableTwoRow> {
    ArticulationType::reported(results.iter().map(|r| r.articulation))
        .iter()
        .map(|&t| {
            let rows: Vec<&ObjectSearch> = results.iter().filter(|r| r.articulation == t).collect();
            let ok: Vec<&&ObjectSearch> = rows.iter().filter(|r| r.found.is_some()).collect();
            let mean = |f: &dyn Fn(&ObjectSearch) -> f64, v: &[&&ObjectSearch]| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().map(|r| f(r)).sum::<f64>() / v.len() as f64
                }
            };
            TableTwoRow {
                articulation: t,
                objects: rows.len(),
                success_rate_percent: if rows.is_empty() {
                    f64::NAN
                } else {
                    100.0 * ok.len() as f64 / rows.len() as f64
                },
                mean_translation_deviation_m: mean(
                    &|r| r.max_translation_deviation_m.unwrap_or(f64::NAN),
                    &ok,
                ),
                mean_rotation_deviation_rad: mean(
                    &|r| r.max_rotation_deviation_rad.unwrap_or(f64::NAN),
                    &ok,
                ),
                median_initializations: median(ok.iter().map(|r| r.tries as f64).collect()),
                mean_seconds: if rows.is_empty() {
                    f64::NAN
                } else {
                    rows.iter().map(|r| r.seconds).sum::<f64>() / rows.len() as f64
                },
            }
        })
        .collect()
}

/// Fig. 5: per type, the share of objects (%) whose found plan's max(translation, rotation)
/// deviation is within each threshold.
pub fn success_vs_threshold(
    results: &[ObjectSearch],
    thresholds: &[f64],
) -> Vec<(ArticulationType, Vec<f64>)> {
    ArticulationType::reported(results.iter().map(|r| r.articulation))
        .iter()
        .map(|&t| {
            let rows: Vec<&ObjectSearch> = results.iter().filter(|r| r.articulation == t).collect();
            let curve = thresholds
                .iter()
                .map(|&tau| {
                    let hits = rows
                        .iter()
                        .filter(|r| {
                            r.found.is_some()
                                && r.max_translation_deviation_m
                                    .unwrap_or(f64::INFINITY)
                                    .max(r.max_rotation_deviation_rad.unwrap_or(f64::INFINITY))
                                    <= tau
                        })
                        .count();
                    if rows.is_empty() {
                        f64::NAN
                    } else {
                        100.0 * hits as f64 / rows.len() as f64
                    }
                })
                .collect();
            (t, curve)
        })
        .collect()
}

/// `mpao theta select`'s defaults: random arm configurations drawn, training objects sampled,
/// seed. What a world's Θ is unless a user asks for another.
pub const THETA_SELECTION: ThetaSelection = ThetaSelection {
    pool: 20,
    sample_objects: 60,
    seed: 0,
};

/// How Θ's arm configurations are chosen ([`select_theta`]'s settings).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ThetaSelection {
    /// Random arm configurations to choose from.
    pub pool: usize,
    /// Training objects (an even sample) to count successes on.
    pub sample_objects: usize,
    /// Seed of the random configurations.
    pub seed: u64,
}

/// Chooses Θ's arm configurations as the paper does: draw `pool` random configurations, count
/// each one's feasible candidates over every base position and height for a deterministic sample
/// of `sample_objects` training objects, keep the `ARMS` best (ties by draw order). The Θ is for
/// `robot`, at its mount heights.
pub fn select_theta(
    robot: &mpao_check::Robot,
    world: &World,
    pool: usize,
    sample_objects: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> (ThetaSet, Vec<usize>) {
    let (chain, model) = (&robot.chain, &robot.spheres);
    let arms = random_arm_pool(chain, pool, seed);
    let train: Vec<(&Scene, usize)> = world
        .scenes
        .iter()
        .filter(|s| s.split == Split::Train)
        .flat_map(|s| (0..s.objects.len()).map(move |i| (s, i)))
        .collect();
    let step = (train.len() / sample_objects.max(1)).max(1);
    let sample: Vec<(&Scene, usize)> = train
        .iter()
        .step_by(step)
        .take(sample_objects)
        .copied()
        .collect();
    let probe = ThetaSet {
        arms: arms.clone(),
        provenance: String::new(),
        heights: robot.file.mount_heights_m,
        robot: robot.recorded_identity(),
    };
    let per_object: Vec<Vec<usize>> = sample
        .par_iter()
        .map(|(scene, oi)| {
            let target = TargetScene::new(scene, *oi);
            let labeler = target.labeler(chain, model, &probe);
            let counts = (0..arms.len())
                .map(|a| {
                    let cells: Vec<usize> = (0..HEIGHTS.len() * ROWS * COLS)
                        .map(|c| a * HEIGHTS.len() * ROWS * COLS + c)
                        .collect();
                    labeler.count_feasible(&cells)
                })
                .collect();
            progress();
            counts
        })
        .collect();
    let mut totals = vec![0usize; arms.len()];
    for counts in &per_object {
        for (t, c) in totals.iter_mut().zip(counts) {
            *t += c;
        }
    }
    let mut ranked: Vec<usize> = (0..arms.len()).collect();
    ranked.sort_by_key(|&a| (std::cmp::Reverse(totals[a]), a));
    let kept: Vec<usize> = ranked.into_iter().take(ARMS).collect();
    let theta = ThetaSet {
        arms: kept.iter().map(|&a| arms[a].clone()).collect(),
        provenance: format!(
            "{pool} random arm configurations (seed {seed}); the {ARMS} with most feasible candidates over {} training objects × 704 base positions; successes per kept arm: {:?}",
            sample.len(),
            kept.iter().map(|&a| totals[a]).collect::<Vec<_>>()
        ),
        heights: robot.file.mount_heights_m,
        robot: robot.recorded_identity(),
    };
    (theta, kept.iter().map(|&a| totals[a]).collect())
}
