//! Training data, the training loop and the query-time model of the imitation-learning baseline.
//!
//! Ground-truth plans of an object are the decoded plans of its feasible candidates in Θ (the
//! labels say which), at most [`PROPOSALS`] of them, evenly spread over the feasible indices.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::{Device, Tensor, TensorData};
use mpao_check::{Candidate, FeasibilityChecker, SphereModel};
use mpao_decode::{waypoint_states, PlanTolerances};
use mpao_render::views::{sample_views, ViewSettings};
use mpao_robot::SerialChain;
use mpao_search::search::TargetScene;
use mpao_search::theta::ThetaSet;
use mpao_world::{Split, World};
use serde::{Deserialize, Serialize};

use mpao_search::dataset::LabelSet;

use crate::data::{input_of_view, map_objects, read_labels, view_seed, Sample};
use crate::imitation::{
    decode_plan, encode_plan, imitation_loss, match_targets, plan_error, waypoint_features,
    ImitationNet, PLAN_DIM, PROPOSALS, WAYPOINT_FEATURES,
};
use crate::model::RankNetConfig;
use crate::train::{
    announce, batch_images, cosine_lr, epoch_order, materialize, record_err, resume,
    save_checkpoint, scalar, TrainEvent, TrainOptions,
};
use crate::RankError;

/// One training image of the imitation baseline.
#[derive(Clone, Debug)]
pub struct ImitationSample {
    /// The image (its `labels` are unused).
    pub sample: Sample,
    /// The waypoints in this view's camera frame.
    pub waypoints: Vec<f32>,
    /// Coded ground-truth plans.
    pub truths: Vec<Vec<f32>>,
}

/// Metrics after one epoch of imitation training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImitationEpoch {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss.
    pub train_loss: f64,
    /// Mean over validation images with ground truth of the error of the proposal the error
    /// head ranks first, to its nearest ground-truth plan.
    pub val_first_error: f64,
    /// The same for the best of all proposals.
    pub val_best_error: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// Samples of `split` with their ground-truth plans (objects without a feasible candidate keep
/// no truth; they are skipped in training), decoded by SeqIK with `substeps` (the labels').
#[allow(clippy::too_many_arguments)]
pub fn build_imitation_samples(
    world: &World,
    labels: &LabelSet,
    split: Split,
    views: usize,
    seed: u64,
    config: &RankNetConfig,
    robot: (&SerialChain, &SphereModel, &ThetaSet),
    substeps: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ImitationSample>, RankError> {
    let (chain, model, theta) = robot;
    let per_object = map_objects(world, split, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let result = read_labels(labels, &object.id).map(|labels| {
            let feasible: Vec<usize> = (0..labels.len()).filter(|&k| labels[k] != 0).collect();
            let step = feasible.len().div_ceil(PROPOSALS).max(1);
            let target = TargetScene::new(scene, i);
            let mut checker = FeasibilityChecker::new(
                chain,
                model,
                &target.collider,
                &target.scene,
                object,
                PlanTolerances::default(),
            );
            checker.set_substeps(substeps);
            let truths: Vec<Vec<f32>> = feasible
                .iter()
                .step_by(step)
                .filter_map(|&k| {
                    let c = theta.candidate(object, k);
                    let out = checker.check(&c);
                    // The network predicts one configuration per waypoint (paper §V-B).
                    out.is_feasible().then(|| {
                        let states =
                            waypoint_states(&out.trajectory, chain.dof(), checker.substeps());
                        encode_plan(object, &c, &states)
                    })
                })
                .collect();
            let waypoints = checker.scene_waypoints().to_vec();
            sample_views(
                scene,
                render_scene,
                i,
                views,
                view_seed(seed, split),
                ViewSettings::default(),
            )
            .iter()
            .map(|v| ImitationSample {
                sample: Sample {
                    object: object.id.clone(),
                    articulation: object.articulation,
                    image: input_of_view(v, config),
                    labels: Vec::new(),
                },
                waypoints: waypoint_features(&waypoints, &v.camera),
                truths: truths.clone(),
            })
            .collect::<Vec<_>>()
        });
        progress();
        result
    });
    let mut out = Vec::new();
    for s in per_object {
        out.extend(s?);
    }
    Ok(out)
}

fn waypoint_tensor(samples: &[&ImitationSample], device: &Device) -> Tensor<2> {
    let flat: Vec<f32> = samples
        .iter()
        .flat_map(|s| s.waypoints.iter().copied())
        .collect();
    Tensor::from_data(
        TensorData::new(flat, [samples.len(), WAYPOINT_FEATURES]),
        device,
    )
}

fn forward_batch(
    net: &ImitationNet,
    config: &RankNetConfig,
    samples: &[&ImitationSample],
    augment: Option<(&crate::input::Augmentation, &mut rand_chacha::ChaCha8Rng)>,
    device: &Device,
) -> (Tensor<3>, Tensor<2>) {
    let images: Vec<&Sample> = samples.iter().map(|s| &s.sample).collect();
    let x = batch_images(&images, config, augment, device);
    net.forward(x, waypoint_tensor(samples, device))
}

/// Plans `[n][K × PLAN_DIM]` and predicted errors `[n][K]` as vectors.
fn to_vecs(plans: Tensor<3>, errors: Tensor<2>) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
    let p: Vec<f32> = plans.into_data().try_to_vec().unwrap_or_default();
    let e: Vec<f32> = errors.into_data().try_to_vec().unwrap_or_default();
    (
        p.chunks(PROPOSALS * PLAN_DIM)
            .map(<[f32]>::to_vec)
            .collect(),
        e.chunks(PROPOSALS).map(<[f32]>::to_vec).collect(),
    )
}

/// Trains (or resumes) the imitation network in `dir`; writes `model.safetensors` and
/// `model.json` (format `mpao-imitation`) at the end.
pub fn train_imitation(
    dir: &Path,
    config: RankNetConfig,
    options: &TrainOptions,
    train: &[ImitationSample],
    val: &[ImitationSample],
    report: &mut dyn FnMut(TrainEvent<'_>),
) -> Result<Vec<ImitationEpoch>, RankError> {
    let train: Vec<&ImitationSample> = train.iter().filter(|s| !s.truths.is_empty()).collect();
    let val: Vec<&ImitationSample> = val.iter().filter(|s| !s.truths.is_empty()).collect();
    if train.is_empty() {
        return Err(RankError::NoSamples(
            "imitation training (with a feasible plan)".into(),
        ));
    }
    let device = crate::train::training_device();
    device.seed(options.seed);
    let mut net = materialize(ImitationNet::new(&config, &device));
    let truths = train.iter().flat_map(|s| s.truths.iter());
    let count = train.iter().map(|s| s.truths.len()).sum::<usize>().max(1) as f32;
    let mut mean = vec![0f32; PLAN_DIM];
    for t in truths {
        for (m, v) in mean.iter_mut().zip(t) {
            *m += v / count;
        }
    }
    net.set_mean_plan(&mean, &device);
    // Clipped gradients: regression targets in radians give the first steps large gradients.
    let optim: ModuleOptimizer = AdamConfig::new()
        .with_grad_clipping(Some(burn::grad_clipping::GradientClippingConfig::Norm(1.0)))
        .init();
    let (mut net, mut optim, start, mut metrics) =
        resume::<ImitationNet, ImitationEpoch>(dir, &config, options, train.len(), net, optim)?;
    let steps = announce(report, start, options, train.len());
    let plain = device.clone().inner();
    for epoch in start..options.epochs {
        let t0 = Instant::now();
        let (mut rng, order) = epoch_order(options.seed, 0x2545_F491, epoch, train.len());
        let mut loss_sum = 0.0;
        for (k, chunk) in order.chunks(options.batch_size.max(1)).enumerate() {
            let t = (epoch * steps + k) as f64 / (options.epochs * steps).max(1) as f64;
            let batch: Vec<&ImitationSample> = chunk.iter().map(|&i| train[i]).collect();
            let (plans, errors) = forward_batch(
                &net,
                &config,
                &batch,
                Some((&options.augmentation, &mut rng)),
                &device,
            );
            // Matching needs the current predictions on the CPU.
            let (p, _) = to_vecs(plans.clone().detach(), errors.clone().detach());
            let targets: Vec<_> = batch
                .iter()
                .zip(&p)
                .map(|(s, p)| match_targets(p, &s.truths))
                .collect();
            let loss = imitation_loss(plans, errors, &targets, &device);
            let value = f64::from(scalar(loss.clone()));
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(cosine_lr(options.learning_rate, t), net, grads);
            loss_sum += value;
            report(TrainEvent::Step(value));
        }
        let valid = net.valid();
        let (mut first, mut best) = (0.0, 0.0);
        for chunk in val.chunks(options.batch_size.max(1)) {
            let (plans, errors) = forward_batch(&valid, &config, chunk, None, &plain);
            let (p, e) = to_vecs(plans, errors);
            for ((s, p), e) in chunk.iter().zip(&p).zip(&e) {
                let err = |j: usize| {
                    s.truths
                        .iter()
                        .map(|t| plan_error(&p[j * PLAN_DIM..(j + 1) * PLAN_DIM], t))
                        .fold(f64::INFINITY, f64::min)
                };
                first += err(sorted_by_error(e)[0]);
                best += (0..PROPOSALS).map(err).fold(f64::INFINITY, f64::min);
            }
        }
        let n = val.len().max(1) as f64;
        metrics.push(ImitationEpoch {
            epoch: epoch + 1,
            train_loss: loss_sum / steps as f64,
            val_first_error: first / n,
            val_best_error: best / n,
            seconds: t0.elapsed().as_secs_f64(),
        });
        save_checkpoint(dir, &net, &optim, &config, options, train.len(), &metrics)?;
        report(TrainEvent::Message(format!(
            "epoch {:>3}: train loss {:.4}, val error of the first-ranked proposal {:.4}, of the best {:.4} (mean squared, per number), {:.0} s",
            epoch + 1, metrics[epoch].train_loss, metrics[epoch].val_first_error, metrics[epoch].val_best_error, metrics[epoch].seconds
        )));
    }
    save_imitation(dir, &net.valid(), &config, options, &metrics)?;
    Ok(metrics)
}

/// Proposal indices by ascending predicted error.
pub fn sorted_by_error(errors: &[f32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..errors.len()).collect();
    order.sort_by(|&a, &b| errors[a].total_cmp(&errors[b]).then(a.cmp(&b)));
    order
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImitationInfo {
    format: String,
    config: RankNetConfig,
    options: TrainOptions,
    metrics: Vec<ImitationEpoch>,
}

fn save_imitation(
    dir: &Path,
    net: &ImitationNet,
    config: &RankNetConfig,
    options: &TrainOptions,
    metrics: &[ImitationEpoch],
) -> Result<(), RankError> {
    let weights = dir.join("model.safetensors");
    let tmp = dir.join("model.safetensors.tmp");
    net.save_into(&mut SafetensorsStore::from_file(&tmp))
        .map_err(|e| record_err(&weights, e))?;
    std::fs::rename(&tmp, &weights).map_err(|e| record_err(&weights, e))?;
    let info = ImitationInfo {
        format: "mpao-imitation".into(),
        config: *config,
        options: options.clone(),
        metrics: metrics.to_vec(),
    };
    let path = dir.join("model.json");
    let json = serde_json::to_vec_pretty(&info).map_err(|e| record_err(&path, e))?;
    std::fs::write(dir.join("model.json.tmp"), json).map_err(|e| record_err(&path, e))?;
    std::fs::rename(dir.join("model.json.tmp"), &path).map_err(|e| record_err(&path, e))
}

/// A trained imitation network for queries.
pub struct Imitator {
    net: ImitationNet,
    config: RankNetConfig,
    device: Device,
}

impl Imitator {
    /// Loads `dir/model.json` (format `mpao-imitation`) and `dir/model.safetensors`.
    pub fn load(dir: &Path) -> Result<Self, RankError> {
        let path = dir.join("model.json");
        let text = std::fs::read_to_string(&path).map_err(|e| record_err(&path, e))?;
        if crate::store::format_of(&text).as_deref() == Some("mpao-ranknet") {
            return Err(record_err(
                &path,
                "this is a ranking model (format \"mpao-ranknet\", from `mpao train`), not an imitation model: pass it as --model",
            ));
        }
        let info: ImitationInfo = serde_json::from_str(&text).map_err(|e| record_err(&path, e))?;
        if info.format != "mpao-imitation" {
            return Err(record_err(
                &path,
                format!(
                    "field `format`: expected \"mpao-imitation\", got {:?}",
                    info.format
                ),
            ));
        }
        if let Some(problem) = info.config.problem() {
            return Err(record_err(&path, format!("field {problem}")));
        }
        let device = Device::flex();
        let weights = dir.join("model.safetensors");
        let bytes = std::fs::read(&weights).map_err(|e| record_err(&weights, e))?;
        crate::store::check_finite_weights(&bytes, &weights)?;
        let mut net = ImitationNet::new(&info.config, &device);
        let result = net
            .load_from(&mut SafetensorsStore::from_bytes(Some(bytes)))
            .map_err(|e| record_err(&weights, e))?;
        if !result.missing.is_empty() {
            return Err(record_err(&weights, "tensors missing for this network"));
        }
        Ok(Self {
            net: net.valid(),
            config: info.config,
            device,
        })
    }

    /// The network's input configuration.
    pub fn config(&self) -> &RankNetConfig {
        &self.config
    }

    /// The K proposals for one view, sorted by predicted error: (base candidate, trajectory).
    pub fn propose(
        &self,
        object: &mpao_world::ArticulatedObject,
        image: &crate::input::InputImage,
        waypoints: Vec<f32>,
    ) -> Vec<(Candidate, Vec<f64>)> {
        let s = ImitationSample {
            sample: Sample {
                object: String::new(),
                articulation: object.articulation,
                image: image.clone(),
                labels: Vec::new(),
            },
            waypoints,
            truths: Vec::new(),
        };
        let (plans, errors) = forward_batch(&self.net, &self.config, &[&s], None, &self.device);
        let (p, e) = to_vecs(plans, errors);
        let (Some(p), Some(e)) = (p.first(), e.first()) else {
            return Vec::new();
        };
        sorted_by_error(e)
            .into_iter()
            .map(|j| decode_plan(object, &p[j * PLAN_DIM..(j + 1) * PLAN_DIM]))
            .collect()
    }
}
