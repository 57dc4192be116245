//! Constrained planning on the task manifold (OMPL's constrained state spaces, Kingston et al.):
//! ambient states x = (q, s) — arm joints and the articulation parameter — constrained by
//! F(x) = SE(3) error between FK(q) and the task path at s; points are projected onto F = 0 by
//! Newton steps with the 6 × (n + 1) Jacobian [−J(q), ṗath(s)], and RRT-Connect grows trees whose
//! edges are walked in small steps. Two ways to walk ([`ConstrainedVariant`]):
//!
//! - *projected* (OMPL's `ProjectedStateSpace`): a straight ambient step toward the target, then
//!   a Newton projection;
//! - *tangent bundle* (OMPL's `TangentBundleStateSpace`): steps in the tangent space of a chart —
//!   the null space of [−J, ṗath] at the chart's anchor — and a new chart only once the chart
//!   point has drifted more than [`ConstrainedSettings::lazy_tolerance`] from the manifold
//!   (OMPL's ε). Every state that enters a tree is still projected to
//!   [`ConstrainedSettings::tolerance`], so paths pass the metric the same way.

use std::time::Instant;

use mpao_decode::ik::pose_error;
use mpao_decode::TaskPath;
use mpao_robot::{KinematicsData, SerialChain};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use rand::Rng;

/// How edges are walked on the manifold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ConstrainedVariant {
    /// Straight ambient step, then Newton projection (OMPL's projected state space).
    #[default]
    Projected,
    /// Steps in a chart's tangent space, re-anchored lazily (OMPL's tangent bundle).
    TangentBundle,
}

impl ConstrainedVariant {
    /// Command-line / JSON name (`projected`, `tangent-bundle`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Projected => "projected",
            Self::TangentBundle => "tangent-bundle",
        }
    }

    /// Parses [`Self::as_str`]'s names.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "projected" => Some(Self::Projected),
            "tangent-bundle" | "tangent_bundle" => Some(Self::TangentBundle),
            _ => None,
        }
    }
}

/// Settings of the constrained planner.
#[derive(Clone, Copy, Debug)]
pub struct ConstrainedSettings {
    /// How edges are walked.
    pub variant: ConstrainedVariant,
    /// Largest ambient move of one extension (rad / path units, max-norm).
    pub step: f64,
    /// Ambient step of projected edge walks (max-norm).
    pub delta: f64,
    /// Projection tolerance on ‖F‖ (m and rad together).
    pub tolerance: f64,
    /// Newton iterations per projection.
    pub max_projection_iterations: usize,
    /// Tangent bundle: a chart point farther than this from the manifold (‖F‖) starts a new chart.
    pub lazy_tolerance: f64,
}

impl Default for ConstrainedSettings {
    fn default() -> Self {
        Self {
            variant: ConstrainedVariant::Projected,
            step: 0.2,
            delta: 0.02,
            tolerance: 1e-4,
            max_projection_iterations: 30,
            lazy_tolerance: 0.05,
        }
    }
}

/// The constraint: chain, path, and a workspace.
pub struct TaskManifold<'a> {
    chain: &'a SerialChain,
    path: &'a TaskPath,
    data: KinematicsData,
    bounds: Vec<(f64, f64)>,
}

impl<'a> TaskManifold<'a> {
    /// The manifold of `chain` configurations whose tip lies on `path` (base frame).
    pub fn new(chain: &'a SerialChain, path: &'a TaskPath) -> Self {
        let mut bounds: Vec<(f64, f64)> = chain.lower_limits().zip(chain.upper_limits()).collect();
        bounds.push((0.0, path.end()));
        Self {
            chain,
            path,
            data: KinematicsData::new(chain),
            bounds,
        }
    }

    /// Ambient bounds: joint limits, then [0, end] for the path parameter.
    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn tangent(&self, s: f64) -> Vector6<f64> {
        match self.path {
            TaskPath::Line { direction, .. } => {
                Vector6::new(direction.x, direction.y, direction.z, 0.0, 0.0, 0.0)
            }
            TaskPath::Arc {
                axis_point,
                axis_direction,
                ..
            } => {
                let p = self.path.pose_at(s).translation.vector;
                let v = axis_direction.cross(&(p - axis_point));
                Vector6::new(
                    v.x,
                    v.y,
                    v.z,
                    axis_direction.x,
                    axis_direction.y,
                    axis_direction.z,
                )
            }
        }
    }

    /// The constraint Jacobian A = ∂F/∂x = [−J(q), ṗath(s)] at the FK in `self.data`.
    fn constraint_jacobian(&self, s: f64) -> DMatrix<f64> {
        let n = self.chain.dof();
        let mut a = DMatrix::<f64>::zeros(6, n + 1);
        for c in 0..n {
            a.set_column(c, &(-self.data.jacobian().column(c)));
        }
        a.set_column(n, &self.tangent(s));
        a
    }

    /// ‖F(x)‖: the SE(3) error between FK(q) and the path pose at s (m and rad together).
    pub fn residual(&mut self, x: &[f64]) -> f64 {
        let n = self.chain.dof();
        self.chain.forward_kinematics(&mut self.data, &x[..n]);
        pose_error(self.data.tip(), &self.path.pose_at(x[n])).norm()
    }

    /// Projects `x` onto the manifold in place; `true` if it converged within the bounds.
    pub fn project(&mut self, x: &mut [f64], settings: &ConstrainedSettings) -> bool {
        self.project_measured(x, settings).0
    }

    /// As [`Self::project`], also returning ‖F‖ at the input (the first iteration's residual).
    fn project_measured(&mut self, x: &mut [f64], settings: &ConstrainedSettings) -> (bool, f64) {
        let n = self.chain.dof();
        let mut initial = f64::NAN;
        for iteration in 0..settings.max_projection_iterations {
            self.chain.fk_and_jacobian(&mut self.data, &x[..n]);
            let target = self.path.pose_at(x[n]);
            let e = pose_error(self.data.tip(), &target);
            if iteration == 0 {
                initial = e.norm();
            }
            if e.norm() < settings.tolerance {
                return (true, initial);
            }
            // F = e (path pose − FK), A = ∂F/∂x = [−J, t]; minimum-norm Newton step dx = −Aᵀ(AAᵀ + λI)⁻¹ F.
            let a = self.constraint_jacobian(x[n]);
            let aat: Matrix6<f64> = Matrix6::from_iterator((&a * a.transpose()).iter().copied())
                + Matrix6::identity() * 1e-9;
            let Some(chol) = aat.cholesky() else {
                return (false, initial);
            };
            let y = chol.solve(&e);
            let dx: DVector<f64> = -(a.transpose() * DVector::from_column_slice(y.as_slice()));
            for (k, v) in x.iter_mut().enumerate() {
                *v = (*v + dx[k]).clamp(self.bounds[k].0, self.bounds[k].1);
            }
        }
        (self.residual(x) < settings.tolerance, initial)
    }

    /// The orthogonal projector onto the tangent space at `x`, the null space of A(x):
    /// P = I − Aᵀ(AAᵀ)⁻¹A; `None` where AAᵀ is singular.
    pub fn tangent_projector(&mut self, x: &[f64]) -> Option<DMatrix<f64>> {
        let n = self.chain.dof();
        self.chain.fk_and_jacobian(&mut self.data, &x[..n]);
        let a = self.constraint_jacobian(x[n]);
        let aat: Matrix6<f64> = Matrix6::from_iterator((&a * a.transpose()).iter().copied())
            + Matrix6::identity() * 1e-9;
        let chol = aat.cholesky()?;
        let mut inv_a = DMatrix::<f64>::zeros(6, n + 1);
        for c in 0..=n {
            let col = chol.solve(&Vector6::from_iterator(a.column(c).iter().copied()));
            inv_a.set_column(c, &DVector::from_column_slice(col.as_slice()));
        }
        Some(DMatrix::<f64>::identity(n + 1, n + 1) - a.transpose() * inv_a)
    }
}

fn max_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Walks from `a` toward `b` in projected steps of `delta`, stopping after `limit` ambient
/// distance; returns the valid projected states reached (excluding `a`).
fn walk(
    m: &mut TaskManifold<'_>,
    a: &[f64],
    b: &[f64],
    limit: f64,
    settings: &ConstrainedSettings,
    valid: &mut dyn FnMut(&[f64]) -> bool,
) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut current = a.to_vec();
    let mut travelled = 0.0;
    while travelled < limit {
        let d = max_dist(&current, b);
        if d < 1e-9 {
            break;
        }
        let f = (settings.delta / d).min(1.0);
        let mut next: Vec<f64> = current
            .iter()
            .zip(b)
            .map(|(x, y)| x + (y - x) * f)
            .collect();
        if !m.project(&mut next, settings) || !valid(&next) {
            break;
        }
        let moved = max_dist(&current, &next);
        // No progress toward b (the projection pulled back), or a jump: stop.
        if max_dist(&next, b) >= d - 1e-9 || moved > 2.0 * settings.delta {
            break;
        }
        travelled += moved;
        current = next.clone();
        out.push(next);
        if f >= 1.0 {
            break;
        }
    }
    out
}

/// Walks from `a` toward `b` in the tangent bundle: steps of `delta` in the tangent space of a
/// chart anchored at `a`, a new chart wherever the chart point drifted more than
/// `lazy_tolerance` from the manifold; every returned state is the chart point's projection
/// (to `tolerance`), so the states are on the manifold as [`walk`]'s are.
fn walk_tangent(
    m: &mut TaskManifold<'_>,
    a: &[f64],
    b: &[f64],
    limit: f64,
    settings: &ConstrainedSettings,
    valid: &mut dyn FnMut(&[f64]) -> bool,
) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let Some(mut projector) = m.tangent_projector(a) else {
        return out;
    };
    let mut current = a.to_vec();
    let mut chart_point = DVector::from_column_slice(a);
    let target = DVector::from_column_slice(b);
    let mut travelled = 0.0;
    while travelled < limit {
        let d = max_dist(&current, b);
        if d < 1e-9 {
            break;
        }
        let u = &projector * (&target - &chart_point);
        let largest = u.amax();
        if largest < 1e-12 {
            break;
        }
        let f = (settings.delta / largest).min(1.0);
        let moved_chart: DVector<f64> = &chart_point + u * f;
        let mut next: Vec<f64> = moved_chart
            .iter()
            .zip(m.bounds())
            .map(|(v, (l, h))| v.clamp(*l, *h))
            .collect();
        let (converged, drift) = m.project_measured(&mut next, settings);
        if !converged || !valid(&next) {
            break;
        }
        let moved = max_dist(&current, &next);
        // No progress toward b, or a jump: stop (as `walk`).
        if max_dist(&next, b) >= d - 1e-9 || moved > 2.0 * settings.delta {
            break;
        }
        travelled += moved;
        let close = max_dist(&next, b) < 0.5 * settings.delta;
        // The lazy part: keep stepping in the same chart until it no longer approximates the
        // manifold, or until its tangent plane has nothing left to give toward b.
        if drift > settings.lazy_tolerance || (f >= 1.0 && !close) {
            match m.tangent_projector(&next) {
                Some(p) => projector = p,
                None => {
                    out.push(next);
                    break;
                }
            }
            chart_point = DVector::from_column_slice(&next);
        } else {
            chart_point = moved_chart;
        }
        current = next.clone();
        out.push(next);
        if f >= 1.0 && close {
            break;
        }
    }
    out
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

impl Tree {
    fn nearest(&self, q: &[f64]) -> usize {
        (0..self.nodes.len())
            .min_by(|&a, &b| max_dist(&self.nodes[a], q).total_cmp(&max_dist(&self.nodes[b], q)))
            .expect("non-empty")
    }

    /// Appends a chain of states after node `from`; returns the last index.
    fn add_chain(&mut self, from: usize, chain: Vec<Vec<f64>>) -> usize {
        let mut parent = from;
        for s in chain {
            self.nodes.push(s);
            self.parents.push(parent);
            parent = self.nodes.len() - 1;
        }
        parent
    }

    fn path_to_root(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i].clone());
            i = self.parents[i];
        }
        out
    }
}

/// A path of projected ambient states (q, s) from `start` to `goal`, or `None` by `deadline`.
pub fn constrained_rrt_connect<R: Rng>(
    manifold: &mut TaskManifold<'_>,
    start: &[f64],
    goal: &[f64],
    valid: &mut dyn FnMut(&[f64]) -> bool,
    settings: &ConstrainedSettings,
    rng: &mut R,
    deadline: Instant,
) -> Option<Vec<Vec<f64>>> {
    let mut a = Tree {
        nodes: vec![start.to_vec()],
        parents: vec![usize::MAX],
    };
    let mut b = Tree {
        nodes: vec![goal.to_vec()],
        parents: vec![usize::MAX],
    };
    let mut a_is_start = true;
    while Instant::now() < deadline {
        let mut sample: Vec<f64> = manifold
            .bounds()
            .iter()
            .map(|(l, u)| rng.random_range(*l..=*u))
            .collect();
        if !manifold.project(&mut sample, settings) {
            continue;
        }
        let near = a.nearest(&sample);
        let from = a.nodes[near].clone();
        let walker = match settings.variant {
            ConstrainedVariant::Projected => walk,
            ConstrainedVariant::TangentBundle => walk_tangent,
        };
        let grown = walker(manifold, &from, &sample, settings.step, settings, valid);
        if let Some(last) = grown.last().cloned() {
            let ia = a.add_chain(near, grown);
            // Connect: b walks toward the new state without a length limit.
            let nb = b.nearest(&last);
            let from_b = b.nodes[nb].clone();
            let bridge = walker(manifold, &from_b, &last, f64::INFINITY, settings, valid);
            let reached = bridge
                .last()
                .is_some_and(|s| max_dist(s, &last) < settings.delta)
                || max_dist(&from_b, &last) < settings.delta;
            let ib = b.add_chain(nb, bridge);
            if reached {
                let mut path = a.path_to_root(ia);
                path.reverse();
                path.extend(b.path_to_root(ib).into_iter().skip(1));
                if !a_is_start {
                    path.reverse();
                }
                return Some(path);
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_decode::builtin::panda_drawer;
    use mpao_decode::{IkParams, IkSolver};
    use rand::SeedableRng;

    /// The built-in drawer's task path and ambient start (first waypoint, s = 0) and goal
    /// (last waypoint, s = end), IK-solved from its θ0.
    fn drawer_endpoints(
        chain: &SerialChain,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> (TaskPath, Vec<f64>, Vec<f64>) {
        let problem = panda_drawer();
        let path = problem.path.clone();
        let mut solver = IkSolver::new(chain, IkParams::default());
        let wps = path.waypoints(10);
        solver.solve(&wps[0], &problem.theta0, rng);
        let mut start = solver.solution().to_vec();
        start.push(0.0);
        solver.solve(&wps[9], &problem.theta0, rng);
        let mut goal = solver.solution().to_vec();
        goal.push(path.end());
        (path, start, goal)
    }

    #[test]
    fn free_space_drawer_path_stays_on_the_manifold() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let (path, start, goal) = drawer_endpoints(&chain, &mut rng);
        let mut manifold = TaskManifold::new(&chain, &path);
        let settings = ConstrainedSettings::default();
        let deadline = Instant::now() + std::time::Duration::from_secs(10);
        let result = constrained_rrt_connect(
            &mut manifold,
            &start,
            &goal,
            &mut |_| true,
            &settings,
            &mut rng,
            deadline,
        )
        .expect("a path in free space");
        assert_eq!(result[0], start);
        assert_eq!(result.last().unwrap(), &goal);
        let mut data = KinematicsData::new(&chain);
        for x in &result {
            chain.forward_kinematics(&mut data, &x[..7]);
            assert!(
                pose_error(data.tip(), &path.pose_at(x[7])).norm() < 2e-4,
                "off the manifold"
            );
        }
        for w in result.windows(2) {
            assert!(max_dist(&w[0], &w[1]) <= 2.0 * settings.delta + 1e-9);
        }
    }

    #[test]
    fn both_variants_stay_on_the_manifold_when_densified() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (path, start, goal) = drawer_endpoints(&chain, &mut rng);
        for variant in [
            ConstrainedVariant::Projected,
            ConstrainedVariant::TangentBundle,
        ] {
            let settings = ConstrainedSettings {
                variant,
                ..ConstrainedSettings::default()
            };
            let mut manifold = TaskManifold::new(&chain, &path);
            let deadline = Instant::now() + std::time::Duration::from_secs(20);
            let result = constrained_rrt_connect(
                &mut manifold,
                &start,
                &goal,
                &mut |_| true,
                &settings,
                &mut rng,
                deadline,
            )
            .unwrap_or_else(|| panic!("{}: a path in free space", variant.as_str()));
            assert_eq!(result[0], start);
            assert_eq!(result.last().unwrap(), &goal);
            let flat: Vec<f64> = result.iter().flatten().copied().collect();
            let dense = mpao_decode::densify::densify_joint_path(&flat, 8, 0.01);
            for x in dense.chunks(8) {
                let r = manifold.residual(x);
                assert!(r < 1e-3, "{}: ‖F‖ = {r} off the manifold", variant.as_str());
            }
        }
    }

    #[test]
    fn tangent_projector_annihilates_the_constraint_jacobian() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let path = mpao_decode::builtin::panda_door().path;
        let mut manifold = TaskManifold::new(&chain, &path);
        let mut x = mpao_decode::builtin::panda_door().theta0;
        x.push(0.3);
        let p = manifold.tangent_projector(&x).unwrap();
        // P is idempotent and A·P = 0 (P maps into the null space of A).
        let idem = (&p * &p - &p).amax();
        assert!(idem < 1e-6, "{idem}");
        let a = manifold.constraint_jacobian(x[7]);
        let ap = (a * &p).amax();
        assert!(ap < 1e-6, "{ap}");
        assert!(
            (p.trace() - 2.0).abs() < 1e-6,
            "8 − 6 = 2 tangent dimensions"
        );
    }
}
