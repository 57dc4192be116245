//! The imitation-learning baseline (paper §V-B): from the image and the waypoints in the camera
//! frame, a network regresses K = 100 whole plans (base placement + 10 joint configurations);
//! training matches them to the object's ground-truth plans with the Hungarian algorithm and
//! minimises the L2 error of matched pairs, while a second head learns each proposal's error so
//! that the proposals can be sorted at query time.
//!
//! A plan is coded in the object's frame (the Θ grid's: x outward, y across, origin under the
//! handle) as `[forward, lateral, height, heading offset, q(waypoint 0)…, q(waypoint 9)…]`.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use mpao_check::Candidate;
use mpao_render::camera::Camera;
use mpao_robot::Pose;
use mpao_search::theta::grid_origin;
use mpao_world::ArticulatedObject;
use nalgebra::Vector3;

use crate::backbone::Backbone;
use crate::model::RankNetConfig;

/// Proposals per image.
pub const PROPOSALS: usize = 100;
/// Waypoints per plan.
pub const WAYPOINTS: usize = 10;
/// Arm joints.
pub const JOINTS: usize = 7;
/// Numbers per coded plan: 4 for the base, 7 per waypoint.
pub const PLAN_DIM: usize = 4 + WAYPOINTS * JOINTS;
/// Numbers per waypoint input: position (3) and the first two rotation columns (6).
pub const WAYPOINT_FEATURES: usize = WAYPOINTS * 9;

/// The object's frame on the floor: origin and unit x (outward) and y (across) axes.
fn object_frame(object: &ArticulatedObject) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let x = object.outward();
    (grid_origin(object), x, Vector3::z().cross(&x))
}

/// Codes a plan (candidate base + one joint configuration per waypoint, row-major).
pub fn encode_plan(
    object: &ArticulatedObject,
    candidate: &Candidate,
    trajectory: &[f64],
) -> Vec<f32> {
    let (o, x, y) = object_frame(object);
    let p = Vector3::new(candidate.x, candidate.y, 0.0) - o;
    let facing = Candidate::facing(
        object,
        candidate.x,
        candidate.y,
        candidate.height,
        Vec::new(),
    )
    .yaw;
    let heading = (candidate.yaw - facing + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    let mut v = vec![
        p.dot(&x) as f32,
        p.dot(&y) as f32,
        candidate.height as f32,
        heading as f32,
    ];
    v.extend(trajectory.iter().map(|&q| q as f32));
    v.resize(PLAN_DIM, 0.0);
    v
}

/// Decodes a coded plan into its base (as a candidate whose θ0 is the first configuration) and
/// the joint trajectory; the height is kept within Θ's 0.25–1.5 m.
pub fn decode_plan(object: &ArticulatedObject, code: &[f32]) -> (Candidate, Vec<f64>) {
    let (o, x, y) = object_frame(object);
    let p = o + x * f64::from(code[0]) + y * f64::from(code[1]);
    let height = f64::from(code[2]).clamp(0.25, 1.5);
    let mut c = Candidate::facing(object, p.x, p.y, height, Vec::new());
    c.yaw += f64::from(code[3]);
    let trajectory: Vec<f64> = code[4..PLAN_DIM].iter().map(|&q| f64::from(q)).collect();
    c.arm = trajectory[..JOINTS].to_vec();
    (c, trajectory)
}

/// The waypoints as the network sees them: in the camera frame, position and two rotation columns.
pub fn waypoint_features(waypoints: &[Pose], camera: &Camera) -> Vec<f32> {
    let camera_from_scene = camera.scene_from_camera.inverse();
    let mut v = Vec::with_capacity(WAYPOINT_FEATURES);
    for w in waypoints.iter().take(WAYPOINTS) {
        let c = camera_from_scene * w;
        let r = c.rotation.matrix();
        v.extend(c.translation.vector.iter().map(|&a| a as f32));
        v.extend((0..3).map(|i| r[(i, 0)] as f32));
        v.extend((0..3).map(|i| r[(i, 1)] as f32));
    }
    v.resize(WAYPOINT_FEATURES, 0.0);
    v
}

/// The imitation network: backbone features + waypoints → K plans and K predicted errors.
#[derive(Module, Debug)]
pub struct ImitationNet {
    backbone: Backbone,
    fc1: Linear,
    fc2: Linear,
    plans: Linear,
    errors: Linear,
}

impl ImitationNet {
    /// A network with `config`'s backbone, input and hidden width.
    pub fn new(config: &RankNetConfig, device: &Device) -> Self {
        let backbone = Backbone::new(&config.blocks, config.width, device);
        let features = backbone.channels() + WAYPOINT_FEATURES;
        Self {
            fc1: LinearConfig::new(features, config.hidden).init(device),
            fc2: LinearConfig::new(config.hidden, config.hidden).init(device),
            plans: LinearConfig::new(config.hidden, PROPOSALS * PLAN_DIM).init(device),
            errors: LinearConfig::new(config.hidden, PROPOSALS).init(device),
            backbone,
        }
    }

    /// Starts every proposal at `mean` (a coded plan, e.g. the training plans' mean) by setting the
    /// plan layer's bias; the weights' small random part tells the proposals apart.
    pub fn set_mean_plan(&mut self, mean: &[f32], device: &Device) {
        let bias: Vec<f32> = (0..PROPOSALS).flat_map(|_| mean.iter().copied()).collect();
        let t = Tensor::<1>::from_data(TensorData::new(bias, [PROPOSALS * PLAN_DIM]), device);
        self.plans.bias = Some(burn::module::Param::from_tensor(t));
    }

    /// Coded plans `[batch, K, PLAN_DIM]` and predicted errors `[batch, K]` for normalised images
    /// `[batch, 3, H, W]` and waypoint features `[batch, WAYPOINT_FEATURES]`.
    pub fn forward(&self, images: Tensor<4>, waypoints: Tensor<2>) -> (Tensor<3>, Tensor<2>) {
        let [batch, _, _, _] = images.dims();
        let f = Tensor::cat(vec![self.backbone.forward(images), waypoints], 1);
        let h = relu(self.fc2.forward(relu(self.fc1.forward(f))));
        let plans = self
            .plans
            .forward(h.clone())
            .reshape([batch, PROPOSALS, PLAN_DIM]);
        (plans, self.errors.forward(h))
    }
}

/// Mean squared error per number between two coded plans.
pub fn plan_error(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from(x - y).powi(2))
        .sum::<f64>()
        / PLAN_DIM as f64
}

/// Minimum-cost assignment of `rows ≤ cols` (row-major `cost`): for each row its column.
/// The Hungarian algorithm with potentials, O(rows² · cols).
pub fn hungarian(cost: &[f64], rows: usize, cols: usize) -> Vec<usize> {
    assert!(
        rows <= cols && cost.len() == rows * cols,
        "need rows ≤ cols"
    );
    // 1-based arrays as in the classic formulation; column 0 is the virtual start.
    let inf = f64::INFINITY;
    let mut u = vec![0.0; rows + 1];
    let mut v = vec![0.0; cols + 1];
    let mut matched_row = vec![0usize; cols + 1];
    let mut way = vec![0usize; cols + 1];
    for i in 1..=rows {
        matched_row[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; cols + 1];
        let mut used = vec![false; cols + 1];
        loop {
            used[j0] = true;
            let i0 = matched_row[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=cols {
                if !used[j] {
                    let cur = cost[(i0 - 1) * cols + (j - 1)] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=cols {
                if used[j] {
                    u[matched_row[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if matched_row[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            matched_row[j0] = matched_row[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut assignment = vec![0usize; rows];
    for j in 1..=cols {
        if matched_row[j] > 0 {
            assignment[matched_row[j] - 1] = j - 1;
        }
    }
    assignment
}

/// Per image: target plans, match mask and error targets (see [`match_targets`]).
pub type Targets = (Vec<f32>, Vec<f32>, Vec<f32>);

/// Training targets of one image: for each proposal, the plan it must move to (its matched
/// ground truth) and whether it was matched; and the (log) error each proposal's head must predict.
pub fn match_targets(predicted: &[f32], truth: &[Vec<f32>]) -> Targets {
    let k = PROPOSALS;
    let mut target = predicted.to_vec();
    let mut mask = vec![0f32; k];
    let errors: Vec<f64> = (0..k)
        .map(|j| {
            let p = &predicted[j * PLAN_DIM..(j + 1) * PLAN_DIM];
            truth
                .iter()
                .map(|t| plan_error(p, t))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut error_targets: Vec<f32> = errors.iter().map(|&e| error_target(e)).collect();
    let m = truth.len().min(k);
    if m > 0 {
        let cost: Vec<f64> = truth[..m]
            .iter()
            .flat_map(|t| (0..k).map(move |j| (t, j)))
            .map(|(t, j)| plan_error(&predicted[j * PLAN_DIM..(j + 1) * PLAN_DIM], t))
            .collect();
        for (i, j) in hungarian(&cost, m, k).into_iter().enumerate() {
            target[j * PLAN_DIM..(j + 1) * PLAN_DIM].copy_from_slice(&truth[i]);
            mask[j] = 1.0;
            error_targets[j] = error_target(cost[i * k + j]);
        }
    }
    (target, mask, error_targets)
}

/// The error head's target for a proposal with mean squared error `e`: ln(e + 10⁻³). On the log
/// scale the head's loss grows slowly with how wrong a proposal is (predicting the raw error fed
/// a quartic loss back into the shared trunk and training diverged on the `paper` preset).
pub fn error_target(e: f64) -> f32 {
    (e + 1e-3).ln() as f32
}

/// The batch loss: mean squared error of matched proposals plus the error head's squared error.
pub fn imitation_loss(
    plans: Tensor<3>,
    errors: Tensor<2>,
    targets: &[Targets],
    device: &Device,
) -> Tensor<1> {
    let b = targets.len();
    let flat = |f: &dyn Fn(&Targets) -> &Vec<f32>| -> Vec<f32> {
        targets.iter().flat_map(|t| f(t).iter().copied()).collect()
    };
    let target = Tensor::<3>::from_data(
        TensorData::new(flat(&|t| &t.0), [b, PROPOSALS, PLAN_DIM]),
        device,
    );
    let mask = Tensor::<3>::from_data(TensorData::new(flat(&|t| &t.1), [b, PROPOSALS, 1]), device);
    let error_target =
        Tensor::<2>::from_data(TensorData::new(flat(&|t| &t.2), [b, PROPOSALS]), device);
    let matched = mask.clone().sum().clamp_min(1.0);
    let diff = (plans - target) * mask;
    let plan_loss = (diff.clone() * diff).sum() / (matched * PLAN_DIM as f64);
    let e = errors - error_target;
    plan_loss + (e.clone() * e).mean()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute_force(cost: &[f64], rows: usize, cols: usize) -> f64 {
        fn go(r: usize, rows: usize, cols: usize, used: &mut Vec<bool>, cost: &[f64]) -> f64 {
            if r == rows {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for j in 0..cols {
                if !used[j] {
                    used[j] = true;
                    best = best.min(cost[r * cols + j] + go(r + 1, rows, cols, used, cost));
                    used[j] = false;
                }
            }
            best
        }
        go(0, rows, cols, &mut vec![false; cols], cost)
    }

    #[test]
    fn hungarian_matches_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        for _ in 0..200 {
            let rows = rng.random_range(1..5);
            let cols = rng.random_range(rows..7);
            let cost: Vec<f64> = (0..rows * cols)
                .map(|_| rng.random_range(0.0..10.0))
                .collect();
            let a = hungarian(&cost, rows, cols);
            let mut seen = std::collections::HashSet::new();
            assert!(
                a.iter().all(|&j| j < cols && seen.insert(j)),
                "not a matching: {a:?}"
            );
            let total: f64 = a.iter().enumerate().map(|(i, &j)| cost[i * cols + j]).sum();
            assert!((total - brute_force(&cost, rows, cols)).abs() < 1e-9);
        }
    }

    #[test]
    fn match_targets_moves_matched_proposals_to_their_truths() {
        let mut predicted = vec![0f32; PROPOSALS * PLAN_DIM];
        predicted[7 * PLAN_DIM] = 1.0; // proposal 7 is nearest to truth 0
        let mut t0 = vec![0f32; PLAN_DIM];
        t0[0] = 1.1;
        let (target, mask, err) = match_targets(&predicted, &[t0.clone()]);
        assert_eq!(mask.iter().filter(|&&m| m > 0.0).count(), 1);
        assert_eq!(mask[7], 1.0);
        assert_eq!(&target[7 * PLAN_DIM..8 * PLAN_DIM], &t0[..]);
        assert!((err[7] - error_target(0.01 / PLAN_DIM as f64)).abs() < 1e-6);
    }
}
