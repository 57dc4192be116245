//! Inverse kinematics: damped least squares (Levenberg–Marquardt) on the SE(3) error.
//!
//! Each iteration solves `(J Jᵀ + λ I) y = e`, `Δq = Jᵀ y` (a 6×6 Cholesky, whatever the DOF), with
//! the damping `λ = μ (½‖e‖² + λ₀)` of Sugihara's LM so steps are cautious far from the target
//! and Gauss–Newton near it, and `μ` adapted by accepting or rejecting each step. Joint limits are
//! part of the iteration: a joint the step would push past its limit is pinned there and the step
//! is re-solved without it, so every iterate is inside the limits.

use mpao_robot::pose::{is_finite, log_so3, Pose};
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{Matrix6, Vector6};
use rand::Rng;

/// Tolerances and iteration budget of an IK solve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkParams {
    /// Converged when the position error is at most this (m).
    pub position_tolerance: f64,
    /// Converged when the rotation error is at most this (rad).
    pub rotation_tolerance: f64,
    /// Iteration cap of one attempt (one seed).
    pub max_iterations: usize,
    /// Extra attempts from random seeds after the first attempt fails.
    pub restarts: usize,
    /// Base damping λ₀ added to ½‖e‖².
    pub base_damping: f64,
}

impl Default for IkParams {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-5,
            rotation_tolerance: 1e-5,
            max_iterations: 60,
            restarts: 0,
            base_damping: 1e-4,
        }
    }
}

/// Why an IK solve did not converge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IkFailure {
    /// The iteration cap was reached while the error was still shrinking.
    IterationCap,
    /// The iteration stalled with joints pinned at their limits.
    JointLimit,
    /// The iteration stalled at a (near) singular configuration.
    Singular,
    /// The target or the seed contains NaN or infinity.
    NonFiniteInput,
    /// The target lies beyond any reach of the chain ([`mpao_robot::reach::reach_bound`]):
    /// nothing was iterated.
    Unreachable,
}

impl IkFailure {
    /// Short snake_case name, as written in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::IterationCap => "iteration_cap",
            Self::JointLimit => "joint_limit",
            Self::Singular => "singular",
            Self::NonFiniteInput => "non_finite_input",
            Self::Unreachable => "unreachable",
        }
    }
}

impl std::fmt::Display for IkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What one IK solve did; the configuration itself is in [`IkSolver::solution`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkReport {
    /// `None` when converged, otherwise why not.
    pub failure: Option<IkFailure>,
    /// Position error of the returned configuration (m).
    pub position_error: f64,
    /// Rotation error of the returned configuration (rad).
    pub rotation_error: f64,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// Random restarts used.
    pub restarts: usize,
}

impl IkReport {
    /// Whether the solve met both tolerances.
    pub fn converged(&self) -> bool {
        self.failure.is_none()
    }
}

/// Reusable IK workspace for one chain: owns the kinematics data and scratch buffers.
#[derive(Clone, Debug)]
pub struct IkSolver<'a> {
    chain: &'a SerialChain,
    params: IkParams,
    data: KinematicsData,
    q: Vec<f64>,
    trial: Vec<f64>,
    best: Vec<f64>,
    pinned: Vec<bool>,
    /// Per joint, the inverse of its weight in the step's norm (1: the plain damped least squares).
    inverse_weights: Vec<f64>,
    /// Per joint, the interval it is kept in: the chain's limits unless narrowed for one solve.
    bounds: Vec<(f64, f64)>,
    /// The sphere the tip cannot leave: centre (base frame) and radius (m).
    reach: (nalgebra::Vector3<f64>, f64),
    /// Gain of the null-space step toward the middle of each joint's interval (0: the plain
    /// step, the paper's).
    centering: f64,
    /// The null-space step's joint motion of the current iteration.
    null_step: Vec<f64>,
}

/// Outcome of one attempt from one seed.
struct Attempt {
    converged: bool,
    /// The SE(3) error of the last accepted iterate (`self.q`).
    error: Vector6<f64>,
    iterations: usize,
    cost: f64,
    stalled_at_limit: bool,
    stalled_singular: bool,
}

impl<'a> IkSolver<'a> {
    /// A solver for `chain` with `params` (allocates its buffers once).
    pub fn new(chain: &'a SerialChain, params: IkParams) -> Self {
        let n = chain.dof();
        Self {
            chain,
            params,
            data: KinematicsData::new(chain),
            q: vec![0.0; n],
            trial: vec![0.0; n],
            best: vec![0.0; n],
            pinned: vec![false; n],
            inverse_weights: vec![1.0; n],
            bounds: chain.joints().iter().map(|j| (j.lower, j.upper)).collect(),
            reach: mpao_robot::reach::reach_bound(chain),
            centering: 0.0,
            null_step: vec![0.0; n],
        }
    }

    /// Weights each joint's motion in the step: the step minimises `Σ wᵢ Δqᵢ²` among those that
    /// reduce the pose error (weighted least norm), so a joint of weight 100 moves only where the
    /// others cannot do the job at a tenth of its motion. `weights` has one positive finite value
    /// per joint; all ones (the default) is the plain damped least squares, bit for bit.
    pub fn set_joint_weights(&mut self, weights: &[f64]) {
        debug_assert_eq!(weights.len(), self.inverse_weights.len());
        for (iw, w) in self.inverse_weights.iter_mut().zip(weights) {
            *iw = if w.is_finite() && *w > 0.0 {
                1.0 / w
            } else {
                1.0
            };
        }
    }

    /// Adds a secondary task to every step: joint-limit avoidance in the null space of the pose
    /// error's Jacobian (Liégeois' gradient projection). Each step also moves every free joint
    /// `gain · (mid − q) / half-range` toward the middle of its interval (scaled by its inverse
    /// weight, by `1/μ` while the damping is high and down with the pose error below 0.05),
    /// projected so that it leaves the step's
    /// effect on the pose error as it was: the pose error stays the primary task. `0` (the
    /// default) is the plain step, bit for bit; negative or non-finite gains count as `0`.
    pub fn set_joint_centering(&mut self, gain: f64) {
        self.centering = if gain.is_finite() && gain > 0.0 {
            gain
        } else {
            0.0
        };
    }

    /// Keeps joint `i` within `lo..=hi` (intersected with its limits) until
    /// [`IkSolver::reset_bounds`]: a per-step bound on how far it may move.
    pub fn narrow_bounds(&mut self, i: usize, lo: f64, hi: f64) {
        let joint = &self.chain.joints()[i];
        // An interval beyond the limits shrinks to the nearest limit, never past it.
        let lo = lo.clamp(joint.lower, joint.upper);
        let hi = hi.clamp(joint.lower, joint.upper).max(lo);
        self.bounds[i] = (lo, hi);
    }

    /// Restores every joint's interval to its limits.
    pub fn reset_bounds(&mut self) {
        for (b, j) in self.bounds.iter_mut().zip(self.chain.joints()) {
            *b = (j.lower, j.upper);
        }
    }

    /// The chain this solver works on.
    pub fn chain(&self) -> &'a SerialChain {
        self.chain
    }

    /// The solver's parameters.
    pub fn params(&self) -> &IkParams {
        &self.params
    }

    /// Replaces the parameters (e.g. a larger iteration cap for the first SeqIK waypoint).
    pub fn set_params(&mut self, params: IkParams) {
        self.params = params;
    }

    /// The configuration the last solve returned (the best one found if it failed).
    pub fn solution(&self) -> &[f64] {
        &self.best
    }

    /// Solves for `base_from_target` starting from `seed` (clamped into the joints' bounds: their
    /// limits, or what [`IkSolver::narrow_bounds`] set), then from
    /// random seeds drawn from `rng` for up to `params.restarts` more attempts.
    pub fn solve<R: Rng>(
        &mut self,
        base_from_target: &Pose,
        seed: &[f64],
        rng: &mut R,
    ) -> IkReport {
        let n = self.chain.dof();
        if !is_finite(base_from_target) || seed.len() != n || seed.iter().any(|v| !v.is_finite()) {
            self.best.iter_mut().for_each(|v| *v = f64::NAN);
            return IkReport {
                failure: Some(IkFailure::NonFiniteInput),
                position_error: f64::NAN,
                rotation_error: f64::NAN,
                iterations: 0,
                restarts: 0,
            };
        }
        self.q.copy_from_slice(seed);
        for (v, (lo, hi)) in self.q.iter_mut().zip(&self.bounds) {
            *v = v.clamp(*lo, *hi);
        }
        self.run_attempts(base_from_target, rng)
    }

    /// Solves for `base_from_target` warm-started from the previous solve's solution (SeqIK's step).
    pub fn solve_from_last<R: Rng>(&mut self, base_from_target: &Pose, rng: &mut R) -> IkReport {
        if !is_finite(base_from_target) || self.best.iter().any(|v| !v.is_finite()) {
            let seed = vec![f64::NAN; self.chain.dof()];
            return self.solve(base_from_target, &seed, rng);
        }
        self.q.copy_from_slice(&self.best);
        for (v, (lo, hi)) in self.q.iter_mut().zip(&self.bounds) {
            *v = v.clamp(*lo, *hi);
        }
        self.run_attempts(base_from_target, rng)
    }

    /// Solves from random seeds only (`1 + params.restarts` attempts).
    pub fn solve_cold<R: Rng>(&mut self, base_from_target: &Pose, rng: &mut R) -> IkReport {
        if !is_finite(base_from_target) {
            let seed = vec![f64::NAN; self.chain.dof()];
            return self.solve(base_from_target, &seed, rng);
        }
        self.randomize_seed(rng);
        self.run_attempts(base_from_target, rng)
    }

    fn randomize_seed<R: Rng>(&mut self, rng: &mut R) {
        for ((v, joint), (lower, upper)) in
            self.q.iter_mut().zip(self.chain.joints()).zip(&self.bounds)
        {
            let (lo, hi) = seed_range(joint);
            // Within the joint's bounds too (the same interval while they are its limits).
            let (lo, hi) = (lo.clamp(*lower, *upper), hi.clamp(*lower, *upper));
            *v = rng.random_range(lo..=hi.max(lo));
        }
    }

    fn run_attempts<R: Rng>(&mut self, target: &Pose, rng: &mut R) -> IkReport {
        // Beyond the sphere the tip cannot leave, no iterate can converge: say so at once.
        let gap = (target.translation.vector - self.reach.0).norm() - self.reach.1;
        if gap > self.params.position_tolerance {
            self.best.copy_from_slice(&self.q);
            return IkReport {
                failure: Some(IkFailure::Unreachable),
                position_error: gap,
                rotation_error: f64::NAN,
                iterations: 0,
                restarts: 0,
            };
        }
        let mut iterations = 0;
        let mut best_cost = f64::INFINITY;
        let mut last = None;
        for attempt in 0..=self.params.restarts {
            if attempt > 0 {
                self.randomize_seed(rng);
            }
            let result = self.attempt(target);
            iterations += result.iterations;
            if result.cost < best_cost || result.converged {
                best_cost = result.cost;
                self.best.copy_from_slice(&self.q);
            }
            if result.converged {
                // `best` is this attempt's last iterate, whose error the attempt measured.
                return report_of(&result.error, None, iterations, attempt);
            }
            last = Some(result);
        }
        let last = last.expect("at least one attempt runs");
        let reason = if last.stalled_at_limit {
            IkFailure::JointLimit
        } else if last.stalled_singular {
            IkFailure::Singular
        } else {
            IkFailure::IterationCap
        };
        self.report(target, Some(reason), iterations, self.params.restarts)
    }

    fn report(
        &mut self,
        target: &Pose,
        failure: Option<IkFailure>,
        iterations: usize,
        restarts: usize,
    ) -> IkReport {
        self.chain.forward_kinematics(&mut self.data, &self.best);
        report_of(
            &pose_error(self.data.tip(), target),
            failure,
            iterations,
            restarts,
        )
    }

    /// The error the damped step solves for: `e` itself, or with joint centering `e − J z`
    /// for this iteration's centring motion `z` (left in `null_step`), so that the step
    /// `Jᵀy + z` changes the pose as the plain step would (`J·Δq = e − λy` either way).
    fn centred_error(&mut self, e: &Vector6<f64>, mu: f64) -> Vector6<f64> {
        if self.centering == 0.0 {
            return *e;
        }
        // The centring fades with the pose error (fully on beyond 5 cm ≙ 0.05 rad) and while the
        // damping is high, so that it never holds the iteration off the target.
        let gain = self.centering * mu.recip().min(1.0) * (e.norm() / 0.05).min(1.0);
        let mut jz = Vector6::zeros();
        for (i, &(lower, upper)) in self.bounds.iter().enumerate() {
            let half = 0.5 * (upper - lower);
            self.null_step[i] = if self.pinned[i] || !(half.is_finite() && half > 0.0) {
                0.0
            } else {
                -gain * self.inverse_weights[i] * (self.q[i] - 0.5 * (upper + lower)) / half
            };
            jz += self.data.jacobian().column(i) * self.null_step[i];
        }
        e - jz
    }

    /// The damped step from `self.q` into `self.trial` (damping `lambda`): solves, pins the
    /// joints the step pushes past a limit (moving them there in `self.q` and updating `e` and
    /// `cost`) and re-solves once without them. Returns whether any joint was pinned; when the
    /// system is not positive definite, sets `stalled_singular` and leaves `self.trial` at
    /// `self.q`.
    #[inline]
    fn pinned_step(
        &mut self,
        target: &Pose,
        mu: f64,
        lambda: f64,
        e: &mut Vector6<f64>,
        cost: &mut f64,
        stalled_singular: &mut bool,
    ) -> bool {
        let chain = self.chain;
        self.pinned.iter_mut().for_each(|v| *v = false);
        let mut any_pinned = false;
        // Solve, pin joints the step pushes past a limit, re-solve once without them.
        for pass in 0..2 {
            let e_step = self.centred_error(e, mu);
            let Some(y) = solve_damped(
                self.data.jacobian(),
                &self.pinned,
                &self.inverse_weights,
                lambda,
                &e_step,
            ) else {
                // Not positive definite: treat as a rejected step (more damping next time).
                *stalled_singular = true;
                self.trial.copy_from_slice(&self.q);
                break;
            };
            let mut newly_pinned = false;
            for (i, &(lower, upper)) in self.bounds.iter().enumerate() {
                let dq = if self.pinned[i] {
                    0.0
                } else if self.centering > 0.0 {
                    self.inverse_weights[i] * self.data.jacobian().column(i).dot(&y)
                        + self.null_step[i]
                } else {
                    self.inverse_weights[i] * self.data.jacobian().column(i).dot(&y)
                };
                let v = self.q[i] + dq;
                if v < lower || v > upper {
                    if pass == 0 && !self.pinned[i] {
                        self.pinned[i] = true;
                        newly_pinned = true;
                    }
                    self.trial[i] = v.clamp(lower, upper);
                } else {
                    self.trial[i] = v;
                }
            }
            if newly_pinned {
                any_pinned = true;
                // Pinned joints go to their limit, the rest re-solve around them.
                for i in 0..self.q.len() {
                    if self.pinned[i] {
                        self.q[i] = self.trial[i];
                    }
                }
                chain.fk_and_jacobian(&mut self.data, &self.q);
                *e = pose_error(self.data.tip(), target);
                *cost = 0.5 * e.norm_squared();
                continue;
            }
            break;
        }
        any_pinned
    }

    /// One LM run from `self.q`; leaves the last accepted iterate in `self.q`.
    fn attempt(&mut self, target: &Pose) -> Attempt {
        let p = self.params;
        let chain = self.chain;
        chain.fk_and_jacobian(&mut self.data, &self.q);
        let mut e = pose_error(self.data.tip(), target);
        let mut cost = 0.5 * e.norm_squared();
        let mut mu = 1.0;
        let mut rejects = 0;
        let mut stalled_at_limit = false;
        let mut stalled_singular = false;
        for it in 0..p.max_iterations {
            if within_tolerance(&e, &p) {
                return Attempt {
                    converged: true,
                    error: e,
                    iterations: it,
                    cost,
                    stalled_at_limit,
                    stalled_singular,
                };
            }
            let lambda = mu * (cost + p.base_damping);
            let any_pinned =
                self.pinned_step(target, mu, lambda, &mut e, &mut cost, &mut stalled_singular);
            // The trial's Jacobian is needed only if the step is kept and more steps follow.
            chain.forward_kinematics(&mut self.data, &self.trial);
            let e_trial = pose_error(self.data.tip(), target);
            let cost_trial = 0.5 * e_trial.norm_squared();
            if cost_trial < cost {
                std::mem::swap(&mut self.q, &mut self.trial);
                e = e_trial;
                cost = cost_trial;
                if !within_tolerance(&e, &p) {
                    chain.jacobian_after_fk(&mut self.data);
                }
                mu = (mu * 0.5).max(1e-3);
                rejects = 0;
            } else {
                mu *= 8.0;
                rejects += 1;
                chain.fk_and_jacobian(&mut self.data, &self.q);
                if rejects >= 6 {
                    // Stuck in a local minimum: report why and let a restart take over.
                    stalled_at_limit = any_pinned;
                    stalled_singular = !any_pinned && min_singular_sq(self.data.jacobian()) < 1e-8;
                    return Attempt {
                        converged: false,
                        error: e,
                        iterations: it + 1,
                        cost,
                        stalled_at_limit,
                        stalled_singular,
                    };
                }
            }
            stalled_at_limit = any_pinned;
        }
        let converged = within_tolerance(&e, &p);
        Attempt {
            converged,
            error: e,
            iterations: p.max_iterations,
            cost,
            stalled_at_limit: !converged && stalled_at_limit,
            stalled_singular: !converged && stalled_singular,
        }
    }
}

/// The report of a solve whose returned configuration has SE(3) error `e`.
fn report_of(
    e: &Vector6<f64>,
    failure: Option<IkFailure>,
    iterations: usize,
    restarts: usize,
) -> IkReport {
    IkReport {
        failure,
        position_error: e.fixed_rows::<3>(0).norm(),
        rotation_error: e.fixed_rows::<3>(3).norm(),
        iterations,
        restarts,
    }
}

/// SE(3) error from `current` to `target` in base-frame axes: `[p_t − p_c; log(R_t R_cᵀ)]`,
/// which the geometric Jacobian maps joint velocities onto.
#[inline]
pub fn pose_error(current: &Pose, target: &Pose) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let r = target.rotation.matrix() * current.rotation.matrix().transpose();
    let w = log_so3(&r);
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

#[inline]
fn within_tolerance(e: &Vector6<f64>, p: &IkParams) -> bool {
    e.fixed_rows::<3>(0).norm_squared() <= p.position_tolerance * p.position_tolerance
        && e.fixed_rows::<3>(3).norm_squared() <= p.rotation_tolerance * p.rotation_tolerance
}

/// Solves `(J_free W⁻¹ J_freeᵀ + λ I) y = e`, skipping pinned columns (the step is then
/// `Δqᵢ = wᵢ⁻¹ Jᵢ · y`); `None` if not positive definite.
#[inline]
fn solve_damped(
    jacobian: &nalgebra::Matrix6xX<f64>,
    pinned: &[bool],
    inverse_weights: &[f64],
    lambda: f64,
    e: &Vector6<f64>,
) -> Option<Vector6<f64>> {
    let mut a = Matrix6::<f64>::identity() * lambda;
    for (i, column) in jacobian.column_iter().enumerate() {
        if pinned[i] {
            continue;
        }
        let iw = inverse_weights[i];
        for c in 0..6 {
            // `x * 1.0 == x` exactly: unit weights leave the plain solve unchanged.
            let jc = column[c] * iw;
            for r in c..6 {
                a[(r, c)] += column[r] * jc;
            }
        }
    }
    for c in 0..6 {
        for r in 0..c {
            a[(r, c)] = a[(c, r)];
        }
    }
    let chol = a.cholesky()?;
    let y = chol.solve(e);
    y.iter().all(|v| v.is_finite()).then_some(y)
}

/// Smallest eigenvalue of `J Jᵀ` (the squared smallest singular value of J).
fn min_singular_sq(jacobian: &nalgebra::Matrix6xX<f64>) -> f64 {
    let a = jacobian * jacobian.transpose();
    a.symmetric_eigenvalues().min()
}

/// Where random seeds of `joint` are drawn: within its limits, and within half a turn (revolute)
/// or a metre (prismatic) of the point of its range nearest zero, so that continuous joints and
/// joints whose whole range lies beyond ±π still get a non-empty interval.
fn seed_range(joint: &mpao_robot::Joint) -> (f64, f64) {
    let half_width = match joint.kind {
        mpao_robot::JointKind::Revolute => std::f64::consts::PI,
        mpao_robot::JointKind::Prismatic => 1.0,
    };
    let centre = 0.0_f64.clamp(joint.lower, joint.upper);
    (
        joint.lower.max(centre - half_width),
        joint.upper.min(centre + half_width),
    )
}
