//! One SeqIK problem — θ0, the waypoints and the task path they sample — decoded and checked with
//! the world-free half of the paper's metric (no collisions): what `mpao seqik` and the Python
//! API's `seqik` run.

use std::time::Instant;

use mpao_robot::{Pose, SerialChain};

use crate::{
    seqik, CheckMode, IkParams, IkSolver, NoCollisions, PlanChecker, PlanEvaluation,
    PlanTolerances, SeqIkFailure, SeqIkParams, TaskPath,
};

/// A SeqIK problem in the robot's base frame.
#[derive(Clone, Debug)]
pub struct SeqikProblem {
    /// Initial configuration θ0.
    pub theta0: Vec<f64>,
    /// Task path.
    pub path: TaskPath,
    /// Waypoints (on the path).
    pub waypoints: Vec<Pose>,
    /// The metric's tolerances.
    pub tolerances: PlanTolerances,
    /// IK solves per interval between waypoints (1: the paper's SeqIK).
    pub substeps: usize,
}

/// A decoded and checked problem.
#[derive(Clone, Debug)]
pub struct Decoded {
    /// Row-major joint trajectory: one state per IK target reached.
    pub trajectory: Vec<f64>,
    /// Where SeqIK stopped, if it did.
    pub seqik_failure: Option<SeqIkFailure>,
    /// The metric on the whole plan (every densified state measured), when SeqIK finished.
    pub evaluation: Option<PlanEvaluation>,
    /// Wall time of decoding and checking (µs).
    pub micros: f64,
}

impl Decoded {
    /// Whether SeqIK finished and the plan passes the metric.
    pub fn success(&self) -> bool {
        self.seqik_failure.is_none() && self.evaluation.is_some_and(|e| e.failure.is_none())
    }
}

impl SeqikProblem {
    /// Decodes θ0 along the waypoints with SeqIK on `chain` and checks the plan against the path.
    pub fn decode_and_check(&self, chain: &SerialChain) -> Decoded {
        self.decode_and_check_with(chain, None)
    }

    /// [`SeqikProblem::decode_and_check`], or with `whole_body` (a [`crate::whole_body`] chain
    /// of `chain`) whole-body SeqIK: the trajectory's states are then `[dx, dy, dheading, q…]`
    /// and the metric densifies the base's values as it does the joints'.
    pub fn decode_and_check_with(
        &self,
        chain: &SerialChain,
        whole_body: Option<&SerialChain>,
    ) -> Decoded {
        let start = Instant::now();
        let solved = whole_body.unwrap_or(chain);
        let mut solver = IkSolver::new(solved, IkParams::default());
        let mut trajectory = Vec::new();
        let params = SeqIkParams {
            substeps: self.substeps,
            ..SeqIkParams::default()
        };
        let decoded = match whole_body {
            None => seqik(
                &mut solver,
                &params,
                &self.theta0,
                &self.waypoints,
                &mut trajectory,
            ),
            Some(_) => crate::whole_body::seqik_whole_body(
                &mut solver,
                &params,
                &self.theta0,
                &self.waypoints,
                &mut trajectory,
            ),
        };
        let evaluation = decoded.is_ok().then(|| {
            PlanChecker::new(solved, self.tolerances).check(
                &trajectory,
                &self.path,
                &mut NoCollisions,
                CheckMode::Exhaustive,
            )
        });
        Decoded {
            trajectory,
            seqik_failure: decoded.err(),
            evaluation,
            micros: start.elapsed().as_secs_f64() * 1e6,
        }
    }
}
