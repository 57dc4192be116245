//! The paper's feasibility check (§V-A) of one candidate θ0 on one object: base placement, SeqIK,
//! densification to ≤ 0.01 rad, deviation from the task path, goal error, and self, scene,
//! base and moving-part collision at every densified state (the grasp's contact allowed).

use mpao_decode::whole_body::seqik_whole_body;
use mpao_decode::{
    seqik, CheckMode, IkParams, IkSolver, PlanChecker, PlanEvaluation, PlanFailure, PlanTolerances,
    SeqIkFailure, SeqIkParams, StateValidator, TaskPath,
};
use mpao_robot::pose::Pose;
use mpao_robot::{KinematicsData, SerialChain};
use mpao_world::{ArticulatedObject, ElementKind, OrientedBox, Scene};
use serde::Serialize;

use crate::base::{upright_boxes_overlap, BaseBox, BaseModel, Candidate};
use crate::collision_validator::CollisionValidator;
use crate::moving_base::MovingBaseValidator;
use crate::scene_collider::SceneCollider;
use crate::sphere_model::SphereModel;
use crate::task::scene_task_path;

/// Why a candidate failed, first failure only.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
pub enum CandidateFailure {
    /// The base column overlaps the static scene where it stands.
    BasePlacement,
    /// SeqIK did not reach a waypoint.
    Seqik(SeqIkFailure),
    /// The decoded plan fails the metric.
    Plan(PlanFailure),
}

/// The verdict on one candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CandidateOutcome {
    /// `None` when the plan is feasible.
    pub failure: Option<CandidateFailure>,
    /// The metric's measurements (absent if SeqIK or the base placement failed).
    pub evaluation: Option<PlanEvaluation>,
    /// The decoded joint trajectory (row-major, one state per reached IK target: the waypoints
    /// and the SeqIK substeps between them); with base motion each state is the whole body's,
    /// `[dx, dy, dheading, arm…]` (`mpao_decode::whole_body`).
    pub trajectory: Vec<f64>,
}

impl CandidateOutcome {
    /// Whether the plan passes every check.
    pub fn is_feasible(&self) -> bool {
        self.failure.is_none()
    }
}

/// Reusable checker for one object of one scene.
pub struct FeasibilityChecker<'a> {
    chain: &'a SerialChain,
    model: &'a SphereModel,
    scene: &'a SceneCollider,
    base: BaseBox,
    seqik_params: SeqIkParams,
    mode: CheckMode,
    scene_path: TaskPath,
    scene_waypoints: Vec<Pose>,
    base_obstacles: Vec<OrientedBox>,
    tolerances: PlanTolerances,
    solver: IkSolver<'a>,
    plan: PlanChecker<'a>,
    collisions: CollisionValidator<'a>,
    base_waypoints: Vec<Pose>,
    trajectory: Vec<f64>,
    /// Workspace and base-frame task path of [`FeasibilityChecker::configuration_is_free`].
    single: Option<(KinematicsData, TaskPath)>,
    /// What the base is checked as.
    base_model: BaseModel,
    /// The whole-body decoder, when the base moves during execution.
    whole_body: Option<WholeBody<'a>>,
    /// Whether the grasp is turned half a turn about its approach axis.
    grasp_turned: bool,
}

/// The whole-body chain with its solver, metric and the arm's workspace.
struct WholeBody<'a> {
    solver: IkSolver<'a>,
    plan: PlanChecker<'a>,
    arm_data: KinematicsData,
}

impl<'a> FeasibilityChecker<'a> {
    /// A checker for `object` in `scene` (whose static geometry `collider` was built from).
    pub fn new(
        chain: &'a SerialChain,
        model: &'a SphereModel,
        scene: &'a SceneCollider,
        scene_data: &Scene,
        object: &ArticulatedObject,
        tolerances: PlanTolerances,
    ) -> Self {
        let scene_path = scene_task_path(object);
        let scene_waypoints = scene_path.waypoints(10);
        let base_obstacles = scene_data
            .static_elements
            .iter()
            .filter(|e| e.kind != ElementKind::Floor)
            .map(|e| e.shape)
            .collect();
        Self {
            chain,
            model,
            scene,
            base: model.base,
            seqik_params: SeqIkParams::default(),
            mode: CheckMode::FirstFailure,
            scene_path,
            scene_waypoints,
            base_obstacles,
            solver: IkSolver::new(chain, IkParams::default()),
            plan: PlanChecker::new(chain, tolerances),
            collisions: CollisionValidator::new(model, scene, object),
            base_waypoints: Vec::new(),
            trajectory: Vec::new(),
            single: None,
            base_model: BaseModel::Column,
            whole_body: None,
            tolerances,
            grasp_turned: false,
        }
    }

    /// Decodes with the base moving during execution along `whole_body` (a
    /// `mpao_decode::whole_body::whole_body_chain` of this checker's arm), or fixed (`None`).
    pub fn set_whole_body(&mut self, whole_body: Option<&'a SerialChain>) {
        self.whole_body = whole_body.map(|chain| WholeBody {
            solver: IkSolver::new(chain, IkParams::default()),
            plan: PlanChecker::new(chain, self.tolerances),
            arm_data: KinematicsData::new(self.chain),
        });
    }

    /// Checks the base as a column (the default) or not at all (`Floating`).
    pub fn set_base_model(&mut self, base_model: BaseModel) {
        self.base_model = base_model;
        self.collisions.set_column(base_model == BaseModel::Column);
    }

    /// Values per state of the trajectories this checker decodes: the arm's joints, plus the
    /// base's three with base motion.
    pub fn state_dof(&self) -> usize {
        match &self.whole_body {
            Some(w) => w.solver.chain().dof(),
            None => self.chain.dof(),
        }
    }

    /// Whether the base moves during execution.
    pub fn base_moves(&self) -> bool {
        self.whole_body.is_some()
    }

    /// Adds boxes that the base column may not overlap but the arm may pass through (a partial
    /// observation's base support, `mpao_render::support`).
    pub fn add_base_obstacles(&mut self, boxes: &[OrientedBox]) {
        self.base_obstacles.extend_from_slice(boxes);
    }

    /// Measures every densified state instead of stopping at the first failure (for reports).
    pub fn set_exhaustive(&mut self, exhaustive: bool) {
        self.mode = if exhaustive {
            CheckMode::Exhaustive
        } else {
            CheckMode::FirstFailure
        };
    }

    /// Checks plans against the grasp turned half a turn about its approach axis (`true`) or as
    /// the object states it (`false`, the default): the task path and its waypoints change, the
    /// tolerances and every check stay (`TaskPath::with_grasp_turned`). Prepare configuration
    /// checks again after turning.
    pub fn set_grasp_turned(&mut self, turned: bool) {
        if turned != self.grasp_turned {
            self.scene_path = self.scene_path.with_grasp_turned();
            self.scene_waypoints = self.scene_path.waypoints(10);
            self.grasp_turned = turned;
            self.single = None;
        }
    }

    /// The object's 10 waypoints in the scene frame.
    pub fn scene_waypoints(&self) -> &[Pose] {
        &self.scene_waypoints
    }

    /// SeqIK's IK solves per interval between waypoints: every `substeps()`-th state of a decoded
    /// trajectory sits at a waypoint.
    pub fn substeps(&self) -> usize {
        self.seqik_params.substeps
    }

    /// Sets the gain of SeqIK's null-space joint-limit avoidance (`IkSolver::set_joint_centering`;
    /// 0, the default, is the paper's plain step).
    pub fn set_joint_centering(&mut self, gain: f64) {
        self.solver.set_joint_centering(gain);
        if let Some(w) = &mut self.whole_body {
            w.solver.set_joint_centering(gain);
        }
    }

    /// Sets SeqIK's IK solves per interval between waypoints (1: the paper's SeqIK; 0 counts as 1).
    pub fn set_substeps(&mut self, substeps: usize) {
        self.seqik_params.substeps = substeps.max(1);
    }

    /// Whether `candidate`'s base column overlaps the static scene where it stands: the check's
    /// first stage, decided before any decoding ([`CandidateFailure::BasePlacement`]).
    pub fn base_refused(&self, candidate: &Candidate) -> bool {
        self.base_box_refused(&candidate.base_box(&self.base))
    }

    fn base_box_refused(&self, base_box: &OrientedBox) -> bool {
        self.base_model == BaseModel::Column
            && self
                .base_obstacles
                .iter()
                .any(|o| upright_boxes_overlap(base_box, o))
    }

    /// Runs the full check on one candidate (call [`Candidate::validate`] on user input first).
    pub fn check(&mut self, candidate: &Candidate) -> CandidateOutcome {
        let base_box = candidate.base_box(&self.base);
        if self.base_box_refused(&base_box) {
            return CandidateOutcome {
                failure: Some(CandidateFailure::BasePlacement),
                evaluation: None,
                trajectory: Vec::new(),
            };
        }
        let scene_from_base = candidate.scene_from_base();
        let base_from_scene = scene_from_base.inverse();
        self.base_waypoints.clear();
        self.base_waypoints
            .extend(self.scene_waypoints.iter().map(|w| base_from_scene * w));
        let decoded = match &mut self.whole_body {
            Some(w) => seqik_whole_body(
                &mut w.solver,
                &self.seqik_params,
                &candidate.arm,
                &self.base_waypoints,
                &mut self.trajectory,
            ),
            None => seqik(
                &mut self.solver,
                &self.seqik_params,
                &candidate.arm,
                &self.base_waypoints,
                &mut self.trajectory,
            ),
        };
        if let Err(e) = decoded {
            return CandidateOutcome {
                failure: Some(CandidateFailure::Seqik(e)),
                evaluation: None,
                trajectory: self.trajectory.clone(),
            };
        }
        let trajectory = std::mem::take(&mut self.trajectory);
        let outcome = if self.whole_body.is_some() {
            self.check_whole_body_plan(candidate, &trajectory)
        } else {
            self.check_plan_from(scene_from_base, base_box, &trajectory)
        };
        self.trajectory = trajectory;
        outcome
    }

    /// The metric and the collision checks of a whole-body trajectory from `candidate`.
    fn check_whole_body_plan(
        &mut self,
        candidate: &Candidate,
        trajectory: &[f64],
    ) -> CandidateOutcome {
        let scene_from_base = candidate.scene_from_base();
        let path = self.scene_path.transformed(&scene_from_base.inverse());
        let whole_body = self.whole_body.as_mut().expect("called with base motion");
        let column_obstacles: &[OrientedBox] = match self.base_model {
            BaseModel::Column => &self.base_obstacles,
            BaseModel::Floating => &[],
        };
        let mut validator = MovingBaseValidator {
            arm_check: &mut self.collisions,
            arm: self.chain,
            arm_data: &mut whole_body.arm_data,
            start: candidate,
            base: self.base,
            column_obstacles,
        };
        let evaluation = whole_body
            .plan
            .check(trajectory, &path, &mut validator, self.mode);
        CandidateOutcome {
            failure: evaluation.failure.map(CandidateFailure::Plan),
            evaluation: Some(evaluation),
            trajectory: trajectory.to_vec(),
        }
    }

    /// Checks a given joint trajectory (row-major, any number of states from the first waypoint
    /// to the last) from `candidate`'s base placement: everything but SeqIK.
    pub fn check_trajectory(
        &mut self,
        candidate: &Candidate,
        trajectory: &[f64],
    ) -> CandidateOutcome {
        let base_box = candidate.base_box(&self.base);
        if self.base_box_refused(&base_box) {
            return CandidateOutcome {
                failure: Some(CandidateFailure::BasePlacement),
                evaluation: None,
                trajectory: trajectory.to_vec(),
            };
        }
        if self.whole_body.is_some() {
            return self.check_whole_body_plan(candidate, trajectory);
        }
        self.check_plan_from(candidate.scene_from_base(), base_box, trajectory)
    }

    fn check_plan_from(
        &mut self,
        scene_from_base: Pose,
        base_box: OrientedBox,
        trajectory: &[f64],
    ) -> CandidateOutcome {
        let path = self.scene_path.transformed(&scene_from_base.inverse());
        self.collisions.place(scene_from_base, base_box);
        let evaluation = self
            .plan
            .check(trajectory, &path, &mut self.collisions, self.mode);
        CandidateOutcome {
            failure: evaluation.failure.map(CandidateFailure::Plan),
            evaluation: Some(evaluation),
            trajectory: trajectory.to_vec(),
        }
    }

    /// Prepares single-configuration checks (for planners) from `candidate`'s base; `false` when
    /// the base itself cannot stand there.
    pub fn prepare_configuration_checks(&mut self, candidate: &Candidate) -> bool {
        let base_box = candidate.base_box(&self.base);
        if self.base_box_refused(&base_box) {
            return false;
        }
        let scene_from_base = candidate.scene_from_base();
        self.collisions.place(scene_from_base, base_box);
        self.single = Some((
            KinematicsData::new(self.chain),
            self.scene_path.transformed(&scene_from_base.inverse()),
        ));
        true
    }

    /// Whether arm configuration `q` is collision-free (self, base, scene, and the part at the
    /// articulation of the path point nearest its end effector), from the base of the last
    /// [`FeasibilityChecker::prepare_configuration_checks`].
    pub fn configuration_is_free(&mut self, q: &[f64]) -> bool {
        let Some((data, path)) = self.single.as_mut() else {
            return false;
        };
        self.chain.forward_kinematics(data, q);
        let articulation = path.deviation(data.tip()).parameter;
        self.collisions
            .check_state(0, q, data, articulation)
            .is_ok()
    }

    /// Whether the straight joint-space chord from `a` to `b`, densified as the metric densifies a
    /// plan, stays within the tolerances of the task path and free of collisions at every state,
    /// from the base of the last [`FeasibilityChecker::prepare_configuration_checks`]: the edge
    /// test of a Cartesian-path planner, with the metric's own per-state checks. `None` when the
    /// chord passes, else the first failure (never the goal test: a chord need not end there).
    pub fn chord_failure(&mut self, a: &[f64], b: &[f64]) -> Option<PlanFailure> {
        let Some((_, path)) = self.single.as_ref() else {
            return Some(PlanFailure::GoalNotReached {
                translation: f64::INFINITY,
                rotation: f64::INFINITY,
            });
        };
        self.trajectory.clear();
        self.trajectory.extend_from_slice(a);
        self.trajectory.extend_from_slice(b);
        let evaluation = self.plan.check(
            &self.trajectory,
            path,
            &mut self.collisions,
            CheckMode::FirstFailure,
        );
        evaluation
            .failure
            .filter(|f| !matches!(f, PlanFailure::GoalNotReached { .. }))
    }

    /// The object's task path in the base frame prepared last (for planners that follow it).
    pub fn prepared_path(&self) -> Option<&TaskPath> {
        self.single.as_ref().map(|(_, p)| p)
    }

    /// The chain, sphere model and scene this checker uses.
    pub fn parts(&self) -> (&'a SerialChain, &'a SphereModel, &'a SceneCollider) {
        (self.chain, self.model, self.scene)
    }
}
