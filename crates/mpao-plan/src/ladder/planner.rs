//! The ladder planner on one object: for each base placement, rungs along the task path, IK
//! vertices at each rung (SeqIK's decodes from Θ's arms, a redundancy sweep, continuations of the
//! vertices reached), edges where the joint chord passes the metric's per-state checks, and the
//! cheapest path in joint motion; the first base with a path gives the plan, and the same judge
//! as SeqIK+θ0's checks it.

use std::time::Instant;

use mpao_check::feasibility::CandidateFailure;
use mpao_check::{Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::{IkParams, IkSolver, PlanFailure};
use mpao_robot::pose::Pose;
use mpao_robot::SerialChain;
use mpao_search::label::{reach_bound, waypoint_out_of_reach, ObjectLabeler};
use mpao_search::theta::{cells_between, ThetaIndex, ThetaSet, COLS, HEIGHTS, ROWS};
use mpao_world::{ArticulatedObject, ArticulationType, Scene};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::base_ladder::{BaseLadder, LadderFailure, Stall};
use super::sampler::RedundancySweep;
use super::settings::{BaseGrid, LadderSettings};

/// How SeqIK from one of Θ's arms fares at the base where the ladder found a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeqIkVerdict {
    /// The plan passes.
    Feasible,
    /// IK from θ0 does not reach the first waypoint.
    FirstWaypointStall,
    /// IK stalls part-way along the path.
    MidPathStall,
    /// A state collides.
    Collision,
    /// A state leaves the task path (or the goal is missed).
    Deviation,
}

/// The planner's outcome on one object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LadderResult {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// Whether a plan passing the full check was found.
    pub solved: bool,
    /// Wall time (s).
    pub seconds: f64,
    /// Why not, when not solved.
    pub failure: Option<LadderFailure>,
    /// The furthest rung reached (0-based) and the rungs of the path, over the bases tried.
    pub furthest_rung: usize,
    /// Rungs of the ladder.
    pub rungs: usize,
    /// Base placements laddered (free and within reach).
    pub bases_tried: usize,
    /// Whether the budget cut the object short.
    pub budget_exhausted: bool,
    /// Whether the plan grasps the handle turned half a turn about the approach axis.
    pub grasp_turned: bool,
    /// The plan's base (its `arm` is the plan's first state).
    pub base: Option<Candidate>,
    /// Where that base stands on Θ's grid.
    pub base_cell: Option<GridCell>,
    /// The plan, row-major, one state per rung.
    pub trajectory: Vec<f64>,
    /// Its joint motion (rad, summed Euclidean norms of the steps).
    pub joint_motion_rad: Option<f64>,
    /// The judge's largest translational deviation (m).
    pub max_translation_deviation_m: Option<f64>,
    /// The judge's largest rotational deviation (rad).
    pub max_rotation_deviation_rad: Option<f64>,
    /// SeqIK from each of Θ's arms at the plan's base (why the decoder misses what the ladder finds).
    pub seqik_at_base: Vec<SeqIkVerdict>,
    /// Vertices over the bases tried.
    pub vertices: usize,
    /// Edge tests over the bases tried.
    pub edges_tested: usize,
}

/// Where a base stands on Θ's grid: row and column (halves on the fine grid) and height index.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GridCell {
    /// Row, 0 nearest the object (0.3 m out), in steps of 0.1 m.
    pub row: f64,
    /// Column, 0 at −0.75 m across, in steps of 0.1 m.
    pub col: f64,
    /// Index of the mount height.
    pub height: usize,
}

/// The object's base placements with their grid cells, as candidates whose `arm` is Θ's first
/// (unused): Θ's cells in the order `order` first meets them, then (fine) the cells between.
pub fn base_placements(
    object: &ArticulatedObject,
    theta: &ThetaSet,
    order: &[usize],
    grid: BaseGrid,
) -> Vec<(Candidate, GridCell)> {
    let cells = HEIGHTS.len() * ROWS * COLS;
    let mut seen = vec![false; cells];
    let mut bases = Vec::with_capacity(cells);
    for &i in order {
        let cell = i % cells;
        if !std::mem::replace(&mut seen[cell], true) {
            let t = ThetaIndex::from_flat(cell);
            let at = GridCell {
                row: t.row as f64,
                col: t.col as f64,
                height: t.height,
            };
            bases.push((theta.candidate(object, cell), at));
        }
    }
    if grid == BaseGrid::Fine {
        for height in 0..HEIGHTS.len() {
            for (row, col) in cells_between() {
                let at = GridCell { row, col, height };
                bases.push((theta.candidate_at(object, (row, col), height, 0), at));
            }
        }
    }
    bases
}

/// A seed that depends only on the object and the base: the same plans whatever the thread count.
fn seed_of(object: &str, base: usize) -> u64 {
    object.bytes().fold(0x9e37_79b9_7f4a_7c15u64, |h, b| {
        h.wrapping_mul(0x100_0000_01b3).wrapping_add(u64::from(b))
    }) ^ (base as u64).wrapping_mul(0x2545_f491_4f6c_dd1d)
}

/// How SeqIK from each of `arms` fares from `candidate`'s base (the full check, SeqIK's default
/// substeps).
fn seqik_verdicts(
    checker: &mut FeasibilityChecker<'_>,
    candidate: &Candidate,
    arms: &[Vec<f64>],
) -> Vec<SeqIkVerdict> {
    arms.iter()
        .map(|arm| {
            let c = Candidate {
                arm: arm.clone(),
                ..candidate.clone()
            };
            match checker.check(&c).failure {
                None => SeqIkVerdict::Feasible,
                Some(CandidateFailure::Seqik(f)) if f.waypoint == 0 => {
                    SeqIkVerdict::FirstWaypointStall
                }
                Some(CandidateFailure::Seqik(_)) => SeqIkVerdict::MidPathStall,
                Some(CandidateFailure::Plan(PlanFailure::InvalidState { .. })) => {
                    SeqIkVerdict::Collision
                }
                Some(_) => SeqIkVerdict::Deviation,
            }
        })
        .collect()
}

/// The labeller's full checker with the grasp as stated or turned.
fn checker_of<'a>(labeler: &mut ObjectLabeler<'a>, grasp_turned: bool) -> FeasibilityChecker<'a> {
    labeler.grasp_turned = grasp_turned;
    labeler.checker()
}

/// A found path judged from `candidate`'s base: the plan's base (its arm the first state), the
/// trajectory and the judge's deviations, or `None` when the judge refuses it.
fn judged(
    mut judge: FeasibilityChecker<'_>,
    candidate: &Candidate,
    path: &[Vec<f64>],
) -> Option<(Candidate, Vec<f64>, f64, f64)> {
    let flat: Vec<f64> = path.iter().flatten().copied().collect();
    judge.set_exhaustive(true);
    let plan = Candidate {
        arm: path[0].clone(),
        ..candidate.clone()
    };
    let verdict = judge.check_trajectory(&plan, &flat);
    let evaluation = verdict.evaluation.filter(|_| verdict.is_feasible())?;
    Some((
        plan,
        flat,
        evaluation.max_translation_deviation,
        evaluation.max_rotation_deviation,
    ))
}

/// A result with nothing found yet.
fn empty_result(object: &ArticulatedObject, rungs: usize) -> LadderResult {
    LadderResult {
        object: object.id.clone(),
        articulation: object.articulation,
        solved: false,
        seconds: 0.0,
        failure: None,
        furthest_rung: 0,
        rungs,
        bases_tried: 0,
        budget_exhausted: false,
        grasp_turned: false,
        base: None,
        base_cell: None,
        trajectory: Vec::new(),
        joint_motion_rad: None,
        max_translation_deviation_m: None,
        max_rotation_deviation_rad: None,
        seqik_at_base: Vec::new(),
        vertices: 0,
        edges_tested: 0,
    }
}

/// Plans `object` of `scene` (whose static boxes built `collider`) with the ladder, trying the
/// base placements of `settings.bases` in the order Θ's `order` gives their cells, at each the
/// grasp as stated and then (with `settings.grasp_symmetry`) turned half a turn.
#[allow(clippy::too_many_arguments)]
pub fn plan_object(
    chain: &SerialChain,
    model: &SphereModel,
    collider: &SceneCollider,
    scene: &Scene,
    object: &ArticulatedObject,
    theta: &ThetaSet,
    order: &[usize],
    settings: &LadderSettings,
) -> LadderResult {
    let start = Instant::now();
    let deadline = start + settings.budget;
    let mut labeler = ObjectLabeler::new(chain, model, collider, scene, object, theta);
    labeler.base_model = settings.base_model;
    let grasps: &[bool] = if settings.grasp_symmetry {
        &[false, true]
    } else {
        &[false]
    };
    let mut checkers: Vec<FeasibilityChecker<'_>> = grasps
        .iter()
        .map(|&turned| checker_of(&mut labeler, turned))
        .collect();
    let mut solver = IkSolver::new(chain, IkParams::default());
    let sweep = RedundancySweep::for_chain(chain, settings.redundancy_steps);
    let reach = reach_bound(chain);
    let rungs = (checkers[0].scene_waypoints().len() - 1) * settings.substeps.max(1) + 1;
    let mut result = empty_result(object, rungs);
    let (mut free_bases, mut worst) = (0usize, None::<Stall>);
    let bases = base_placements(object, theta, order, settings.bases);
    'bases: for (b, (candidate, cell)) in bases.iter().enumerate() {
        for (g, checker) in checkers.iter_mut().enumerate() {
            if Instant::now() >= deadline {
                result.budget_exhausted = true;
                break 'bases;
            }
            if !checker.prepare_configuration_checks(candidate) {
                continue;
            }
            free_bases += 1;
            if waypoint_out_of_reach(&reach, checker.scene_waypoints(), candidate) {
                continue;
            }
            result.bases_tried += 1;
            let waypoints = base_frame_waypoints(checker, candidate);
            let mut ladder = BaseLadder {
                checks: checker,
                solver: &mut solver,
                sweep: sweep.as_ref(),
                settings,
                rng: ChaCha8Rng::seed_from_u64(seed_of(&object.id, 2 * b + g)),
                vertices: 0,
                edges_tested: 0,
            };
            let outcome = ladder.run(&waypoints, &theta.arms, None, deadline);
            result.vertices += ladder.vertices;
            result.edges_tested += ladder.edges_tested;
            let stall = match outcome {
                Ok((path, cost)) => {
                    match judged(checker_of(&mut labeler, grasps[g]), candidate, &path) {
                        Some((plan, flat, translation, rotation)) => {
                            result.solved = true;
                            result.grasp_turned = grasps[g];
                            result.joint_motion_rad = Some(cost);
                            result.max_translation_deviation_m = Some(translation);
                            result.max_rotation_deviation_rad = Some(rotation);
                            result.trajectory = flat;
                            result.base = Some(plan);
                            result.base_cell = Some(*cell);
                            break 'bases;
                        }
                        // The edges passed the metric's own checks; a judge that disagrees is a
                        // bug, counted as the chord failure it is rather than hidden.
                        None => Stall {
                            rung: rungs - 1,
                            failure: LadderFailure::Chord,
                        },
                    }
                }
                Err(stall) => stall,
            };
            result.budget_exhausted |= stall.failure == LadderFailure::Budget;
            worst = worst.max_by_rung(stall);
        }
    }
    if let Some(base) = &result.base {
        // SeqIK as full search runs it (the grasp as stated) from Θ's arms at the plan's base.
        result.furthest_rung = rungs - 1;
        result.seqik_at_base = seqik_verdicts(&mut checkers[0], base, &theta.arms);
        result.seconds = start.elapsed().as_secs_f64();
        return result;
    }
    unsolved(result, worst, free_bases, start)
}

/// The checker's waypoints in the frame of `candidate`'s arm base.
fn base_frame_waypoints(checker: &FeasibilityChecker<'_>, candidate: &Candidate) -> Vec<Pose> {
    let base_from_scene = candidate.scene_from_base().inverse();
    checker
        .scene_waypoints()
        .iter()
        .map(|w| base_from_scene * w)
        .collect()
}

/// `result` of an object no base solved: the furthest stall's rung and why, or why no base was
/// laddered at all.
fn unsolved(
    mut result: LadderResult,
    worst: Option<Stall>,
    free_bases: usize,
    start: Instant,
) -> LadderResult {
    result.furthest_rung = worst.as_ref().map_or(0, |s| s.rung);
    result.failure = Some(if result.budget_exhausted {
        LadderFailure::Budget
    } else if free_bases == 0 {
        LadderFailure::BasePlacement
    } else if result.bases_tried == 0 {
        LadderFailure::OutOfReach
    } else {
        worst.map_or(LadderFailure::NoIkSolution, |s| s.failure)
    });
    result.seconds = start.elapsed().as_secs_f64();
    result
}

/// Keeps the stall that got furthest (the later failure stage on a tie).
trait FurthestStall {
    fn max_by_rung(self, other: Stall) -> Option<Stall>;
}

impl FurthestStall for Option<Stall> {
    fn max_by_rung(self, other: Stall) -> Option<Stall> {
        match self {
            Some(s) if (s.rung, s.failure) >= (other.rung, other.failure) => Some(s),
            _ => Some(other),
        }
    }
}
