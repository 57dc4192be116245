//! The ladder planner on one object: for each base placement, rungs along the task path, IK
//! vertices at each rung (SeqIK's decodes from Θ's arms, a redundancy sweep, continuations of the
//! vertices reached), edges where the joint chord passes the metric's per-state checks, and the
//! cheapest path in joint motion; the first base with a path gives the plan, and the same judge
//! as SeqIK+θ0's checks it.

use std::time::{Duration, Instant};

use mpao_check::feasibility::CandidateFailure;
use mpao_check::{BaseModel, Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::{seqik, IkParams, IkSolver, PlanFailure, PlanTolerances, SeqIkParams};
use mpao_robot::pose::Pose;
use mpao_robot::SerialChain;
use mpao_search::label::{reach_bound, waypoint_out_of_reach};
use mpao_search::theta::{grid_position_at, ThetaSet, COLS, HEIGHTS, ROWS};
use mpao_world::{ArticulatedObject, ArticulationType, Scene};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::graph::LayeredSearch;
use super::rungs::rung_poses;
use super::sampler::{continue_vertex, push_distinct, sample_sweep, RedundancySweep};

/// Where the planner stands the base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseGrid {
    /// Θ's 704 placements (11 × 16 cells at 10 cm, four mount heights), in the search's order.
    Theta,
    /// Θ's placements first, then the cells halfway between them (5 cm), the same heights.
    Fine,
}

impl BaseGrid {
    /// Parses `theta` or `fine`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "theta" => Some(Self::Theta),
            "fine" => Some(Self::Fine),
            _ => None,
        }
    }
}

/// The planner's resolution and budget.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LadderSettings {
    /// Rungs per interval between waypoints (3: one rung per SeqIK state; more: a finer ladder).
    pub substeps: usize,
    /// Values the redundancy joint is locked at in a sweep.
    pub redundancy_steps: usize,
    /// Random IK seeds per locked value.
    pub sweep_attempts: usize,
    /// A sweep runs at every `sweep_every`-th rung (0: the first rung only).
    pub sweep_every: usize,
    /// How far continuations shift the redundancy joint either way (rad).
    pub shift: f64,
    /// Vertices kept per rung besides SeqIK's own states.
    pub max_vertices: usize,
    /// Largest single-joint move of an edge worth testing (rad).
    pub max_chord: f64,
    /// Vertices closer than this in every joint count as one (rad).
    pub distinct: f64,
    /// Base placements.
    pub bases: BaseGrid,
    /// What the base is checked as.
    pub base_model: BaseModel,
    /// Whether each base is also tried with the grasp turned half a turn about the approach axis
    /// (the Panda's fingers are the same under that turn).
    pub grasp_symmetry: bool,
    /// Wall-clock budget per object.
    #[serde(serialize_with = "seconds")]
    pub budget: Duration,
}

fn seconds<S: serde::Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(d.as_secs_f64())
}

impl Default for LadderSettings {
    fn default() -> Self {
        Self {
            substeps: mpao_decode::DEFAULT_SUBSTEPS,
            redundancy_steps: 16,
            sweep_attempts: 2,
            sweep_every: mpao_decode::DEFAULT_SUBSTEPS,
            shift: 0.15,
            max_vertices: 48,
            max_chord: 0.6,
            distinct: 0.005,
            bases: BaseGrid::Theta,
            base_model: BaseModel::Column,
            grasp_symmetry: true,
            budget: Duration::from_secs(20),
        }
    }
}

/// Why no plan was found, at the furthest rung any base reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LadderFailure {
    /// Every base placement overlaps the scene.
    BasePlacement,
    /// From every free base some waypoint is beyond the arm's reach.
    OutOfReach,
    /// No IK solution at a rung.
    NoIkSolution,
    /// IK solutions at a rung, every one in collision.
    Collision,
    /// Free vertices at a rung, but no chord from the rung before passes the metric.
    Chord,
    /// The budget ran out before every base was tried.
    Budget,
}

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

/// The object's base placements, as candidates whose `arm` is Θ's first (unused).
pub fn base_placements(
    object: &ArticulatedObject,
    theta: &ThetaSet,
    order: &[usize],
    grid: BaseGrid,
) -> Vec<Candidate> {
    let cells = HEIGHTS.len() * ROWS * COLS;
    let mut seen = vec![false; cells];
    let mut bases = Vec::with_capacity(cells);
    for &i in order {
        let cell = i % cells;
        if !std::mem::replace(&mut seen[cell], true) {
            bases.push(theta.candidate(object, cell));
        }
    }
    if grid == BaseGrid::Fine {
        let arm = theta.arms[0].clone();
        for height in 0..HEIGHTS.len() {
            for row in 0..2 * ROWS - 1 {
                for col in 0..2 * COLS - 1 {
                    if row % 2 == 0 && col % 2 == 0 {
                        continue;
                    }
                    let (x, y) = grid_position_at(object, row as f64 / 2.0, col as f64 / 2.0);
                    let h = theta.heights[height];
                    bases.push(Candidate::facing(object, x, y, h, arm.clone()));
                }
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

/// Where one base's ladder stopped.
struct Stall {
    rung: usize,
    failure: LadderFailure,
}

/// One base's ladder: its cheapest path, or where it stalled.
struct BaseLadder<'s, 'a> {
    checker: &'s mut FeasibilityChecker<'a>,
    solver: &'s mut IkSolver<'a>,
    sweep: Option<&'s RedundancySweep>,
    settings: &'s LadderSettings,
    rng: ChaCha8Rng,
    vertices: usize,
    edges_tested: usize,
}

impl BaseLadder<'_, '_> {
    /// SeqIK's states from each of `arms`, per rung (as far as each decode got).
    fn seqik_tracks(
        &mut self,
        arms: &[Vec<f64>],
        waypoints: &[Pose],
        rungs: usize,
    ) -> Vec<Vec<Vec<f64>>> {
        let dof = self.solver.chain().dof();
        let params = SeqIkParams {
            substeps: self.settings.substeps,
            ..SeqIkParams::default()
        };
        let mut tracks = vec![Vec::new(); rungs];
        let mut trajectory = Vec::new();
        for arm in arms {
            let _ = seqik(self.solver, &params, arm, waypoints, &mut trajectory);
            for (rung, q) in trajectory.chunks(dof).enumerate() {
                push_distinct(&mut tracks[rung], q, 0.0);
            }
        }
        tracks
    }

    /// The vertices of `rung`: SeqIK's free states, then continuations of `reached` and (on
    /// sweep rungs) the sweep's, each free and distinct, up to the cap; also whether any IK
    /// solution was found.
    fn rung_vertices(
        &mut self,
        rung: usize,
        pose: &Pose,
        track: Vec<Vec<f64>>,
        reached: &[Vec<f64>],
    ) -> (Vec<Vec<f64>>, bool) {
        let (checker, settings) = (&mut *self.checker, self.settings);
        let mut vertices: Vec<Vec<f64>> = Vec::new();
        let mut solved = !track.is_empty();
        for q in track {
            if checker.configuration_is_free(&q) {
                vertices.push(q);
            }
        }
        let cap = vertices.len() + settings.max_vertices;
        let mut keep = |q: &[f64]| {
            solved = true;
            if vertices.len() < cap && checker.configuration_is_free(q) {
                push_distinct(&mut vertices, q, settings.distinct);
            }
        };
        for from in reached {
            continue_vertex(
                self.solver,
                pose,
                from,
                self.sweep,
                settings.shift,
                &mut self.rng,
                &mut keep,
            );
        }
        let sweep_here =
            rung == 0 || (settings.sweep_every > 0 && rung.is_multiple_of(settings.sweep_every));
        if sweep_here {
            let attempts = if self.sweep.is_some() {
                settings.sweep_attempts
            } else {
                settings.sweep_attempts * settings.redundancy_steps
            };
            sample_sweep(
                self.solver,
                pose,
                self.sweep,
                attempts,
                &mut self.rng,
                &mut keep,
            );
        }
        (vertices, solved)
    }

    /// Runs the ladder from `candidate`'s base (prepared in the checker).
    fn run(
        &mut self,
        candidate: &Candidate,
        arms: &[Vec<f64>],
        deadline: Instant,
    ) -> Result<(Vec<Vec<f64>>, f64), Stall> {
        let base_from_scene = candidate.scene_from_base().inverse();
        let waypoints: Vec<Pose> = self
            .checker
            .scene_waypoints()
            .iter()
            .map(|w| base_from_scene * w)
            .collect();
        let rungs = rung_poses(&waypoints, self.settings.substeps);
        let mut tracks = self.seqik_tracks(arms, &waypoints, rungs.len());
        let mut search = LayeredSearch::new();
        for (rung, pose) in rungs.iter().enumerate() {
            if Instant::now() >= deadline {
                return Err(Stall {
                    rung,
                    failure: LadderFailure::Budget,
                });
            }
            let reached: Vec<Vec<f64>> = search
                .reachable_last()
                .into_iter()
                .map(<[f64]>::to_vec)
                .collect();
            let track = std::mem::take(&mut tracks[rung]);
            let (vertices, solved) = self.rung_vertices(rung, pose, track, &reached);
            self.vertices += vertices.len();
            let empty = vertices.is_empty();
            let reachable = if rung == 0 {
                search.start(vertices)
            } else {
                let checker = &mut *self.checker;
                let mut edge_ok = |a: &[f64], b: &[f64]| checker.chord_failure(a, b).is_none();
                search.add_layer(vertices, self.settings.max_chord, &mut edge_ok)
            };
            if reachable == 0 {
                self.edges_tested += search.edges_tested;
                let failure = match (solved, empty) {
                    (false, _) => LadderFailure::NoIkSolution,
                    (true, true) => LadderFailure::Collision,
                    (true, false) => LadderFailure::Chord,
                };
                return Err(Stall { rung, failure });
            }
        }
        self.edges_tested += search.edges_tested;
        search.cheapest_path().ok_or(Stall {
            rung: rungs.len().saturating_sub(1),
            failure: LadderFailure::Chord,
        })
    }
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

/// The world an object's ladder is checked in.
struct ObjectWorld<'a> {
    chain: &'a SerialChain,
    model: &'a SphereModel,
    collider: &'a SceneCollider,
    scene: &'a Scene,
    object: &'a ArticulatedObject,
}

impl<'a> ObjectWorld<'a> {
    /// A checker of this object with the base checked as `base_model`, the grasp as stated or
    /// turned.
    fn checker(&self, base_model: BaseModel, grasp_turned: bool) -> FeasibilityChecker<'a> {
        let mut checker = FeasibilityChecker::new(
            self.chain,
            self.model,
            self.collider,
            self.scene,
            self.object,
            PlanTolerances::default(),
        );
        checker.set_base_model(base_model);
        checker.set_grasp_turned(grasp_turned);
        checker
    }
}

/// A found path judged from `candidate`'s base: the plan's base (its arm the first state), the
/// trajectory and the judge's deviations, or `None` when the judge refuses it.
fn judged(
    world: &ObjectWorld<'_>,
    settings: &LadderSettings,
    grasp_turned: bool,
    candidate: &Candidate,
    path: &[Vec<f64>],
) -> Option<(Candidate, Vec<f64>, f64, f64)> {
    let flat: Vec<f64> = path.iter().flatten().copied().collect();
    let mut judge = world.checker(settings.base_model, grasp_turned);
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
    let world = ObjectWorld {
        chain,
        model,
        collider,
        scene,
        object,
    };
    let grasps: &[bool] = if settings.grasp_symmetry {
        &[false, true]
    } else {
        &[false]
    };
    let mut checkers: Vec<FeasibilityChecker<'_>> = grasps
        .iter()
        .map(|&turned| world.checker(settings.base_model, turned))
        .collect();
    let mut solver = IkSolver::new(chain, IkParams::default());
    let sweep = RedundancySweep::for_chain(chain, settings.redundancy_steps);
    let reach = reach_bound(chain);
    let rungs = (checkers[0].scene_waypoints().len() - 1) * settings.substeps.max(1) + 1;
    let mut result = empty_result(object, rungs);
    let (mut free_bases, mut worst) = (0usize, None::<Stall>);
    let bases = base_placements(object, theta, order, settings.bases);
    'bases: for (b, candidate) in bases.iter().enumerate() {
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
            let mut ladder = BaseLadder {
                checker,
                solver: &mut solver,
                sweep: sweep.as_ref(),
                settings,
                rng: ChaCha8Rng::seed_from_u64(seed_of(&object.id, 2 * b + g)),
                vertices: 0,
                edges_tested: 0,
            };
            let outcome = ladder.run(candidate, &theta.arms, deadline);
            result.vertices += ladder.vertices;
            result.edges_tested += ladder.edges_tested;
            let stall = match outcome {
                Ok((path, cost)) => match judged(&world, settings, grasps[g], candidate, &path) {
                    Some((plan, flat, translation, rotation)) => {
                        result.solved = true;
                        result.grasp_turned = grasps[g];
                        result.joint_motion_rad = Some(cost);
                        result.max_translation_deviation_m = Some(translation);
                        result.max_rotation_deviation_rad = Some(rotation);
                        result.trajectory = flat;
                        result.base = Some(plan);
                        break 'bases;
                    }
                    // The edges passed the metric's own checks; a judge that disagrees is a
                    // bug, counted as the chord failure it is rather than hidden.
                    None => Stall {
                        rung: rungs - 1,
                        failure: LadderFailure::Chord,
                    },
                },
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
