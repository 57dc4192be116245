//! Labelling one object: decode and check every candidate of Θ (paper §IV-B), with early
//! rejections that never change a label.

use mpao_check::feasibility::CandidateFailure;
use mpao_check::{BaseModel, Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::whole_body::{BASE_REACH, MAX_BASE_STEP, MAX_HEADING_STEP};
use mpao_decode::{IkFailure, PlanFailure, PlanTolerances, StateViolation};
use mpao_robot::SerialChain;
use mpao_world::{ArticulatedObject, OrientedBox, Scene};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

use crate::theta::{ThetaSet, SIZE};

/// Why a candidate is infeasible, as stored in datasets (`reason` byte).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[repr(u8)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// The plan passes every check.
    Feasible = 0,
    /// The base column overlaps the static scene.
    BasePlacement = 1,
    /// A waypoint lies beyond the arm's reach from this base (early rejection).
    OutOfReach = 2,
    /// SeqIK hit the iteration cap at some waypoint.
    IkIterationCap = 3,
    /// SeqIK stalled at joint limits.
    IkJointLimit = 4,
    /// SeqIK stalled at a singularity.
    IkSingular = 5,
    /// A densified state leaves the task path.
    PathDeviation = 6,
    /// The last state misses the goal.
    Goal = 7,
    /// Self-collision (or the arm against its base).
    SelfCollision = 8,
    /// Collision with the static scene.
    SceneCollision = 9,
    /// Collision with the moving part.
    MovingPartCollision = 10,
}

impl Reason {
    /// All reasons, indexed by their byte.
    pub const ALL: [Self; 11] = [
        Self::Feasible,
        Self::BasePlacement,
        Self::OutOfReach,
        Self::IkIterationCap,
        Self::IkJointLimit,
        Self::IkSingular,
        Self::PathDeviation,
        Self::Goal,
        Self::SelfCollision,
        Self::SceneCollision,
        Self::MovingPartCollision,
    ];

    /// snake_case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Feasible => "feasible",
            Self::BasePlacement => "base_placement",
            Self::OutOfReach => "out_of_reach",
            Self::IkIterationCap => "ik_iteration_cap",
            Self::IkJointLimit => "ik_joint_limit",
            Self::IkSingular => "ik_singular",
            Self::PathDeviation => "path_deviation",
            Self::Goal => "goal",
            Self::SelfCollision => "self_collision",
            Self::SceneCollision => "scene_collision",
            Self::MovingPartCollision => "moving_part_collision",
        }
    }

    /// The verdict most of `tally`'s decoded candidates got (index order of [`Self::ALL`]; the
    /// first of equals): those the reach bound ruled out count only when no candidate was
    /// decoded, as most of Θ's bases are out of reach of any one object. `None` when it counts
    /// none.
    pub fn dominant(tally: &[usize; Self::ALL.len()]) -> Option<Self> {
        let most = |skip_reach: bool| {
            tally
                .iter()
                .enumerate()
                .filter(|&(i, &n)| n > 0 && !(skip_reach && Self::ALL[i] == Self::OutOfReach))
                .rev()
                .max_by_key(|&(_, &n)| n)
                .map(|(i, _)| Self::ALL[i])
        };
        most(true).or_else(|| most(false))
    }

    fn of(failure: Option<CandidateFailure>) -> Self {
        match failure {
            None => Self::Feasible,
            Some(CandidateFailure::BasePlacement) => Self::BasePlacement,
            Some(CandidateFailure::Seqik(e)) => match e.reason {
                IkFailure::IterationCap | IkFailure::NonFiniteInput => Self::IkIterationCap,
                IkFailure::JointLimit => Self::IkJointLimit,
                IkFailure::Singular => Self::IkSingular,
                IkFailure::Unreachable => Self::OutOfReach,
            },
            Some(CandidateFailure::Plan(PlanFailure::PathDeviation { .. })) => Self::PathDeviation,
            Some(CandidateFailure::Plan(PlanFailure::GoalNotReached { .. })) => Self::Goal,
            Some(CandidateFailure::Plan(PlanFailure::InvalidState { violation, .. })) => {
                match violation {
                    StateViolation::SelfCollision | StateViolation::BaseCollision => {
                        Self::SelfCollision
                    }
                    StateViolation::SceneCollision => Self::SceneCollision,
                    StateViolation::MovingPartCollision => Self::MovingPartCollision,
                }
            }
        }
    }
}

/// The label of one candidate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CandidateLabel {
    /// Why it fails, or `Feasible`.
    pub reason: Reason,
    /// Largest translational deviation over the densified states examined (m; NaN if not decoded).
    pub translation_deviation: f32,
    /// Largest rotational deviation over the densified states examined (rad; NaN if not decoded).
    pub rotation_deviation: f32,
}

impl CandidateLabel {
    /// The binary label.
    pub fn feasible(&self) -> bool {
        self.reason == Reason::Feasible
    }
}

pub use mpao_check::robot::reach_bound;

/// Whether some of `waypoints` (scene frame) lies outside the reach sphere `reach` (from
/// [`reach_bound`]) of `candidate`'s base: such a candidate cannot succeed.
pub fn waypoint_out_of_reach(
    reach: &(Vector3<f64>, f64),
    waypoints: &[mpao_robot::pose::Pose],
    candidate: &Candidate,
) -> bool {
    let anchor = candidate
        .scene_from_base()
        .transform_point(&reach.0.into())
        .coords;
    let r_sq = reach.1 * reach.1;
    waypoints
        .iter()
        .any(|w| (w.translation.vector - anchor).norm_squared() > r_sq)
}

/// [`waypoint_out_of_reach`] when the base moves during execution (whole-body SeqIK with
/// `substeps` per interval): by waypoint `k` SeqIK has solved `1 + k · substeps` IK targets, each
/// moving the base at most [`MAX_BASE_STEP`] along x and y and [`MAX_HEADING_STEP`] in heading
/// (hard joint bounds), so the reach sphere's centre has moved at most that many steps' travel —
/// √2 · `MAX_BASE_STEP` each, plus the arc its offset from the heading axis sweeps — and the
/// sphere grows by that much. A waypoint beyond it cannot be reached: the rejection never
/// changes a label.
pub fn waypoint_out_of_moving_reach(
    reach: &(Vector3<f64>, f64),
    waypoints: &[mpao_robot::pose::Pose],
    candidate: &Candidate,
    substeps: usize,
) -> bool {
    let anchor = candidate
        .scene_from_base()
        .transform_point(&reach.0.into())
        .coords;
    let lever = reach.0.xy().norm();
    waypoints.iter().enumerate().any(|(k, w)| {
        let targets = (1 + k * substeps) as f64;
        let travel = (targets * MAX_BASE_STEP).min(BASE_REACH) * std::f64::consts::SQRT_2
            + lever * (targets * MAX_HEADING_STEP).min(std::f64::consts::PI);
        (w.translation.vector - anchor).norm() > reach.1 + travel
    })
}

/// What a query spent: the candidates it decoded (its tries) and the ones it looked at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Tries {
    /// Candidates decoded with SeqIK and checked: the tries of paper Fig. 6.
    pub decoded: usize,
    /// Candidates looked at, counting those ruled out before decoding (reach, base placement).
    pub examined: usize,
}

impl Tries {
    /// Goes down `items` as a query does, with a `checker` both steps use: an item `ruled_out`
    /// before decoding is looked at but not tried; the others go to `attempt`, at most
    /// `max_decoded` of them, until one returns a result. Returns that result (if any) and what
    /// the walk spent.
    pub fn walk<C, T, R>(
        checker: &mut C,
        items: impl IntoIterator<Item = T>,
        max_decoded: usize,
        ruled_out: impl Fn(&C, &T) -> bool,
        mut attempt: impl FnMut(&mut C, T) -> Option<R>,
    ) -> (Option<R>, Tries) {
        let mut tries = Tries::default();
        for item in items {
            if tries.decoded >= max_decoded {
                break;
            }
            tries.examined += 1;
            if ruled_out(checker, &item) {
                continue;
            }
            tries.decoded += 1;
            if let Some(found) = attempt(checker, item) {
                return (Some(found), tries);
            }
        }
        (None, tries)
    }
}

/// Labels every candidate of Θ for one object.
pub struct ObjectLabeler<'a> {
    chain: &'a SerialChain,
    model: &'a SphereModel,
    collider: &'a SceneCollider,
    scene: &'a Scene,
    object: &'a ArticulatedObject,
    theta: &'a ThetaSet,
    reach: (Vector3<f64>, f64),
    /// Whether to apply the early rejections (they never change a label).
    pub early_rejection: bool,
    /// SeqIK's IK solves per interval between waypoints (`SeqIkParams::substeps`).
    pub substeps: usize,
    /// Boxes that block the base column but not the arm (see
    /// `FeasibilityChecker::add_base_obstacles`); none by default.
    pub base_obstacles: &'a [OrientedBox],
    /// The whole-body chain when the base moves during execution (`None`: fixed, the paper).
    pub whole_body: Option<&'a SerialChain>,
    /// What the base is checked as.
    pub base_model: BaseModel,
    /// Gain of SeqIK's null-space joint-limit avoidance (0: the paper's plain IK step).
    pub joint_centering: f64,
    /// Whether the grasp is turned half a turn about its approach axis (`false`: as stated).
    pub grasp_turned: bool,
}

impl<'a> ObjectLabeler<'a> {
    /// A labeller for `object` of `scene` (whose static boxes built `collider`).
    pub fn new(
        chain: &'a SerialChain,
        model: &'a SphereModel,
        collider: &'a SceneCollider,
        scene: &'a Scene,
        object: &'a ArticulatedObject,
        theta: &'a ThetaSet,
    ) -> Self {
        Self {
            chain,
            model,
            collider,
            scene,
            object,
            theta,
            reach: reach_bound(chain),
            early_rejection: true,
            substeps: mpao_decode::DEFAULT_SUBSTEPS,
            base_obstacles: &[],
            whole_body: None,
            base_model: BaseModel::Column,
            joint_centering: 0.0,
            grasp_turned: false,
        }
    }

    /// The full checker this labeller decodes and checks with (its substeps, base obstacles,
    /// base motion and model, joint centering and grasp), for callers that plan otherwise.
    pub fn checker(&self) -> FeasibilityChecker<'a> {
        let mut checker = FeasibilityChecker::new(
            self.chain,
            self.model,
            self.collider,
            self.scene,
            self.object,
            PlanTolerances::default(),
        );
        checker.set_substeps(self.substeps);
        checker.add_base_obstacles(self.base_obstacles);
        checker.set_whole_body(self.whole_body);
        checker.set_base_model(self.base_model);
        checker.set_joint_centering(self.joint_centering);
        checker.set_grasp_turned(self.grasp_turned);
        checker
    }

    /// Whether some waypoint lies outside the arm's reach sphere from this candidate's base
    /// (with base motion, from wherever the base can have gone by then).
    fn out_of_reach(&self, checker: &FeasibilityChecker<'a>, candidate: &Candidate) -> bool {
        let waypoints = checker.scene_waypoints();
        if checker.base_moves() {
            waypoint_out_of_moving_reach(&self.reach, waypoints, candidate, self.substeps)
        } else {
            waypoint_out_of_reach(&self.reach, waypoints, candidate)
        }
    }

    /// Labels one candidate with a checker made by [`ObjectLabeler::checker`].
    fn label_one(
        &self,
        checker: &mut FeasibilityChecker<'a>,
        candidate: &Candidate,
    ) -> CandidateLabel {
        if self.early_rejection && self.out_of_reach(checker, candidate) {
            return CandidateLabel {
                reason: Reason::OutOfReach,
                translation_deviation: f32::NAN,
                rotation_deviation: f32::NAN,
            };
        }
        let out = checker.check(candidate);
        let (t, r) = out.evaluation.map_or((f32::NAN, f32::NAN), |e| {
            (
                e.max_translation_deviation as f32,
                e.max_rotation_deviation as f32,
            )
        });
        CandidateLabel {
            reason: Reason::of(out.failure),
            translation_deviation: t,
            rotation_deviation: r,
        }
    }

    /// Labels all 7040 candidates, in index order, on the current rayon pool.
    pub fn label_all(&self) -> Vec<CandidateLabel> {
        let indices: Vec<usize> = (0..SIZE).collect();
        indices
            .par_chunks(64)
            .flat_map_iter(|chunk| {
                let mut checker = self.checker();
                chunk
                    .iter()
                    .map(move |&i| {
                        self.label_one(&mut checker, &self.theta.candidate(self.object, i))
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// Number of feasible candidates among `indices` (the candidate set may have any number of
    /// arms: indices follow [`crate::theta::ThetaIndex`]'s layout).
    pub fn count_feasible(&self, indices: &[usize]) -> usize {
        let mut checker = self.checker();
        indices
            .iter()
            .filter(|&&i| {
                self.label_one(&mut checker, &self.theta.candidate(self.object, i))
                    .feasible()
            })
            .count()
    }

    /// Goes down `order` as a query does: a candidate ruled out before decoding — a waypoint beyond
    /// the arm's reach from its base (with `early_rejection`), or a base column the scene or
    /// `base_obstacles` refuse — is skipped without counting a try; the others are decoded and
    /// checked, at most `max_decoded` of them. Returns the first feasible one and the tries.
    pub fn first_feasible_decoding(
        &self,
        order: &[usize],
        max_decoded: usize,
    ) -> (Option<(usize, mpao_check::CandidateOutcome)>, Tries) {
        Tries::walk(
            &mut self.checker(),
            order
                .iter()
                .map(|&i| (i, self.theta.candidate(self.object, i))),
            max_decoded,
            |checker, (_, candidate)| {
                (self.early_rejection && self.out_of_reach(checker, candidate))
                    || checker.base_refused(candidate)
            },
            |checker, (i, candidate)| {
                let out = checker.check(&candidate);
                out.is_feasible().then_some((i, out))
            },
        )
    }

    /// Goes down `candidates` (any strategies, not only Θ's) until one passes the full check,
    /// skipping those out of reach (with `early_rejection`): its index and outcome.
    pub fn first_feasible_among(
        &self,
        candidates: impl IntoIterator<Item = Candidate>,
    ) -> Option<(usize, mpao_check::CandidateOutcome)> {
        let mut checker = self.checker();
        for (i, candidate) in candidates.into_iter().enumerate() {
            if self.early_rejection && self.out_of_reach(&checker, &candidate) {
                continue;
            }
            let out = checker.check(&candidate);
            if out.is_feasible() {
                return Some((i, out));
            }
        }
        None
    }

    /// Tries candidates in `order` and returns the first feasible one and the number of candidates
    /// tried: its position in `order` (candidates the reach bound rules out count as tried, as they
    /// would be decoded and fail without the bound).
    pub fn first_feasible(
        &self,
        order: &[usize],
    ) -> (Option<(usize, mpao_check::CandidateOutcome)>, usize) {
        let (found, tries, _) = self.first_feasible_tallied(order);
        (found, tries)
    }

    /// [`Self::first_feasible`], also counting the verdicts of the candidates that failed (index
    /// order of [`Reason::ALL`]; those the reach bound rules out as [`Reason::OutOfReach`]).
    pub fn first_feasible_tallied(
        &self,
        order: &[usize],
    ) -> (
        Option<(usize, mpao_check::CandidateOutcome)>,
        usize,
        [usize; Reason::ALL.len()],
    ) {
        let mut checker = self.checker();
        let mut tally = [0usize; Reason::ALL.len()];
        for (tries, &i) in order.iter().enumerate() {
            let candidate = self.theta.candidate(self.object, i);
            if self.early_rejection && self.out_of_reach(&checker, &candidate) {
                tally[Reason::OutOfReach as usize] += 1;
                continue;
            }
            let out = checker.check(&candidate);
            if out.is_feasible() {
                return (Some((i, out)), tries + 1, tally);
            }
            tally[Reason::of(out.failure) as usize] += 1;
        }
        (None, order.len(), tally)
    }
}

#[cfg(test)]
mod tests {
    use super::Reason;

    #[test]
    fn the_dominant_verdict_is_among_the_decoded_candidates_first_of_equals() {
        let mut tally = [0usize; Reason::ALL.len()];
        assert_eq!(Reason::dominant(&tally), None);
        tally[Reason::OutOfReach as usize] = 100;
        assert_eq!(Reason::dominant(&tally), Some(Reason::OutOfReach));
        tally[Reason::SceneCollision as usize] = 3;
        tally[Reason::IkJointLimit as usize] = 3;
        assert_eq!(Reason::dominant(&tally), Some(Reason::IkJointLimit));
        tally[Reason::SceneCollision as usize] = 4;
        assert_eq!(Reason::dominant(&tally), Some(Reason::SceneCollision));
    }
}
