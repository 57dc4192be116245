//! Training the detection network on ArtObjSim's views: each epoch renders a fresh view of
//! every training object (the renderer's instance ids give the exact mask, the world the kind
//! and hinge side), mirrors half of them, and minimises the mask's cross-entropy and Dice loss
//! plus the kind's and hinge side's cross-entropy over the part's cells; validation views are
//! fixed. Checkpoints after each epoch let a killed run resume exactly.

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::{log_softmax, relu, sigmoid};
use burn::tensor::{Device, Tensor, TensorData};
use mpao_rank::data::{map_objects_in, objects_of, view_seed};
use mpao_rank::train::{
    announce, cosine_lr, epoch_order, load_checkpoint, materialize, read_checkpoint_state, scalar,
    training_device, write_checkpoint, TrainEvent,
};
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::{Split, World};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::input::{input_tensor, NetInput, NetTarget};
use super::net::{DetectNet, DetectNetConfig, KINDS};
use super::options::{DetectEpoch, DetectOptions};
use super::output::OutputMap;
use super::store::{save_detector, DetectorInfo};
use super::LearnError;

/// One training or validation image with its answer.
#[derive(Clone, Debug)]
pub struct Sample {
    /// The network's input.
    pub input: NetInput,
    /// What it should answer.
    pub target: NetTarget,
}

/// One view of every object of `split` whose kind the network knows (seed `seed`), rendered in
/// parallel, in world order; `progress` is called once per object.
pub fn render_samples(
    world: &World,
    split: Split,
    seed: u64,
    config: &DetectNetConfig,
    progress: &(dyn Fn() + Sync),
) -> Vec<Sample> {
    let objects = objects_of(world, split);
    map_objects_in(world, &objects, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let view = sample_views(scene, render_scene, i, 1, seed, ViewSettings::default())
            .into_iter()
            .next();
        progress();
        let view = view?;
        let target = NetTarget::of_view(&view, i, object, config)?;
        let frame = crate::Frame::of_view(&view);
        Some(Sample {
            input: NetInput::of_frame(&frame, view.handle_pixel, config),
            target,
        })
    })
    .into_iter()
    .flatten()
    .collect()
}

/// The view seed of training epoch `epoch`: a fresh view of each object every epoch, or with
/// `fixed_views` the first one `mpao render --seed SEED` draws.
fn epoch_view_seed(options: &DetectOptions, epoch: usize) -> u64 {
    if options.fixed_views {
        return options.seed;
    }
    view_seed(options.seed, Split::Train) ^ (epoch as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)
}

/// The targets of a batch as tensors: masks `[b, 1, h, w]`, kinds one-hot `[b, K, 1, 1]`,
/// hinge sides one-hot `[b, 2, 1, 1]` (zero where the part has none).
fn target_tensors(
    targets: &[NetTarget],
    (w, h): (usize, usize),
    device: &Device,
) -> (Tensor<4>, Tensor<4>, Tensor<4>) {
    let b = targets.len();
    let mask: Vec<f32> = targets
        .iter()
        .flat_map(|t| t.mask.iter().map(|&m| f32::from(m)))
        .collect();
    let mut kind = vec![0.0f32; b * KINDS.len()];
    let mut hinge = vec![0.0f32; b * 2];
    for (i, t) in targets.iter().enumerate() {
        kind[i * KINDS.len() + t.kind] = 1.0;
        if let Some(s) = t.hinge {
            hinge[i * 2 + s] = 1.0;
        }
    }
    (
        Tensor::from_data(TensorData::new(mask, [b, 1, h, w]), device),
        Tensor::from_data(TensorData::new(kind, [b, KINDS.len(), 1, 1]), device),
        Tensor::from_data(TensorData::new(hinge, [b, 2, 1, 1]), device),
    )
}

/// The training loss of output maps `out` `[b, OUTPUTS, h, w]`: the mask's binary
/// cross-entropy and Dice loss, plus half the kind's and half the hinge side's cross-entropy,
/// each averaged over the true part's cells.
fn loss(out: Tensor<4>, mask: Tensor<4>, kind: Tensor<4>, hinge: Tensor<4>) -> Tensor<1> {
    let [b, _, h, w] = out.dims();
    let logit = out.clone().narrow(1, super::net::MASK, 1);
    let bce = (relu(logit.clone()) - logit.clone() * mask.clone()
        + logit.clone().abs().neg().exp().log1p())
    .mean();
    let p = sigmoid(logit);
    let dice = (p.clone() * mask.clone()).sum() * 2.0 / (p.sum() + mask.clone().sum() + 1.0);
    let cells = mask.clone().sum().clamp_min(1.0);
    let kinds = log_softmax(out.clone().narrow(1, super::net::KIND0, KINDS.len()), 1);
    let kind_nll = (kinds * kind.expand([b, KINDS.len(), h, w]))
        .sum_dim(1)
        .neg();
    let kind_loss = (kind_nll * mask.clone()).sum() / cells;
    let hinged = hinge.clone().sum_dim(1).expand([b, 1, h, w]) * mask;
    let sides = log_softmax(out.narrow(1, super::net::HINGE0, 2), 1);
    let hinge_nll = (sides * hinge.expand([b, 2, h, w])).sum_dim(1).neg();
    let hinge_loss = (hinge_nll * hinged.clone()).sum() / hinged.sum().clamp_min(1.0);
    bce - dice + 1.0 + kind_loss * 0.5 + hinge_loss * 0.5
}

/// What a checkpoint records besides the weights.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DetectCheckpoint {
    config: DetectNetConfig,
    options: DetectOptions,
    world_hash: String,
    epochs_done: usize,
    metrics: Vec<DetectEpoch>,
}

/// How a detector is trained.
#[derive(Clone, Debug, Default)]
pub struct DetectTraining {
    /// Architecture and input size.
    pub config: DetectNetConfig,
    /// Epochs, batch, learning rate, seed.
    pub options: DetectOptions,
    /// Starting weights (safetensors; tensors the file lacks keep their initialisation).
    pub init_weights: Option<PathBuf>,
}

/// Trains (or resumes training) a detector on `world` (its files' hash `world_hash`) into
/// `out`: `checkpoint/` after every epoch, then `detector.safetensors`, `detector.json` and
/// `metrics.csv`. Returns every epoch's figures.
pub fn train_detector(
    world: &World,
    world_hash: &str,
    out: &Path,
    training: &DetectTraining,
    report: &mut dyn FnMut(TrainEvent<'_>),
) -> Result<Vec<DetectEpoch>, LearnError> {
    let (config, options) = (training.config, &training.options);
    if let Some(problem) = config.problem() {
        return Err(LearnError::Config(problem));
    }
    let device = training_device();
    device.seed(options.seed);
    let (mut net, mut optim, start, mut metrics) =
        starting_point(out, training, world_hash, &device)?;
    let val = validation_samples(world, training, start, report);
    let train_objects = objects_of(world, Split::Train).len();
    let steps = announce(
        report,
        start,
        &mpao_rank::options::TrainOptions {
            epochs: options.epochs,
            batch_size: options.batch_size,
            ..Default::default()
        },
        train_objects,
    );
    for epoch in start..options.epochs {
        let t0 = Instant::now();
        let train = render_samples(
            world,
            Split::Train,
            epoch_view_seed(options, epoch),
            &config,
            &|| {},
        );
        if train.is_empty() || val.is_empty() {
            let split = if train.is_empty() { "train" } else { "val" };
            return Err(LearnError::NoSamples(split.into()));
        }
        let train_loss;
        (net, optim, train_loss) =
            train_epoch(net, optim, &train, &config, options, epoch, steps, report);
        let (val_loss, iou, kind_accuracy) = validate(
            &net.valid(),
            &config,
            &val,
            options.batch_size,
            &device.clone().inner(),
        );
        let m = DetectEpoch {
            epoch: epoch + 1,
            train_loss,
            val_loss,
            val_mask_iou: iou,
            val_kind_accuracy: kind_accuracy,
            seconds: t0.elapsed().as_secs_f64(),
        };
        let line = epoch_line(&m);
        metrics.push(m);
        save_checkpoint(out, &net, &optim, training, world_hash, &metrics)?;
        report(TrainEvent::Message(line));
    }
    write_detector(out, &net, training, world_hash, &metrics)?;
    Ok(metrics)
}

/// The freshly initialised network (with `training`'s starting weights, if any) and optimizer,
/// or the state of the checkpoint in `out` to resume from: the model, the optimizer, the epochs
/// done and their figures.
fn starting_point(
    out: &Path,
    training: &DetectTraining,
    world_hash: &str,
    device: &Device,
) -> Result<(DetectNet, ModuleOptimizer, usize, Vec<DetectEpoch>), LearnError> {
    let (config, options) = (training.config, &training.options);
    let mut net = materialize(config.init(device));
    if let Some(path) = &training.init_weights {
        net = super::store::load_weights(net, path, true)?;
    }
    let optim: ModuleOptimizer = AdamConfig::new().init();
    resume(out, &config, options, world_hash, net, optim)
}

/// The fixed validation views, or none when the run starting at epoch `start` is already
/// finished.
fn validation_samples(
    world: &World,
    training: &DetectTraining,
    start: usize,
    report: &mut dyn FnMut(TrainEvent<'_>),
) -> Vec<Sample> {
    let (config, options) = (training.config, &training.options);
    // A finished run (a rerun after its last checkpoint) renders nothing: it only writes the
    // detector's files again.
    if start < options.epochs {
        report(TrainEvent::Message("rendering the validation views".into()));
        render_samples(
            world,
            Split::Val,
            view_seed(options.seed, Split::Val),
            &config,
            &|| {},
        )
    } else {
        Vec::new()
    }
}

/// The line reporting an epoch's figures.
fn epoch_line(m: &DetectEpoch) -> String {
    format!(
        "epoch {}: train loss {:.4}, validation loss {:.4}, mask IoU {:.3}, kind accuracy {:.1} % ({:.0} s)",
        m.epoch, m.train_loss, m.val_loss, m.val_mask_iou, 100.0 * m.val_kind_accuracy, m.seconds
    )
}

/// Writes the checkpoint after the epochs `metrics` covers: the model, the optimizer and the
/// run's state.
fn save_checkpoint(
    out: &Path,
    net: &DetectNet,
    optim: &ModuleOptimizer,
    training: &DetectTraining,
    world_hash: &str,
    metrics: &[DetectEpoch],
) -> Result<(), LearnError> {
    let state = DetectCheckpoint {
        config: training.config,
        options: training.options.clone(),
        world_hash: world_hash.into(),
        epochs_done: metrics.len(),
        metrics: metrics.to_vec(),
    };
    write_checkpoint(out, net, optim, metrics.len(), &state)?;
    Ok(())
}

/// Writes the trained detector (weights and description) and its `metrics.csv` into `out`.
fn write_detector(
    out: &Path,
    net: &DetectNet,
    training: &DetectTraining,
    world_hash: &str,
    metrics: &[DetectEpoch],
) -> Result<(), LearnError> {
    let info = DetectorInfo {
        format: super::store::FORMAT.into(),
        config: training.config,
        options: training.options.clone(),
        world_hash: world_hash.into(),
        metrics: metrics.to_vec(),
    };
    save_detector(out, &net.valid(), &info)?;
    write_metrics(out, metrics)
}

/// One pass over `train` (epoch `epoch` of a run of `steps` steps an epoch): mirrored and
/// colour-scaled batches, Adam at the cosine schedule's rate; the model, the optimizer and the
/// mean loss.
#[allow(clippy::too_many_arguments)]
fn train_epoch(
    mut net: DetectNet,
    mut optim: ModuleOptimizer,
    train: &[Sample],
    config: &DetectNetConfig,
    options: &DetectOptions,
    epoch: usize,
    steps: usize,
    report: &mut dyn FnMut(TrainEvent<'_>),
) -> (DetectNet, ModuleOptimizer, f64) {
    let device = training_device();
    let (ow, oh) = config.output_size();
    let (mut rng, order) = epoch_order(options.seed, 0x6A09_E667, epoch, train.len());
    let mut loss_sum = 0.0;
    let batches = order.chunks(options.batch_size.max(1)).collect::<Vec<_>>();
    for (k, chunk) in batches.iter().enumerate() {
        let t = (epoch * steps + k) as f64 / (options.epochs * steps).max(1) as f64;
        let mut inputs = Vec::with_capacity(chunk.len());
        let mut targets = Vec::with_capacity(chunk.len());
        for &i in *chunk {
            let flip = rng.random_bool(0.5);
            let gain = rng.random_range(0.8f32..1.2);
            let s = &train[i];
            inputs.push((&s.input, flip, gain));
            targets.push(if flip {
                s.target.mirrored(ow)
            } else {
                s.target.clone()
            });
        }
        let x = input_tensor(&inputs, &device);
        let (m, kind, hinge) = target_tensors(&targets, (ow, oh), &device);
        let l = loss(net.forward(x), m, kind, hinge);
        let value = f64::from(scalar(l.clone()));
        let grads = GradientsParams::from_grads(l.backward(), &net);
        net = optim.step(cosine_lr(options.learning_rate, t.min(1.0)), net, grads);
        loss_sum += value;
        report(TrainEvent::Step(value));
    }
    (net, optim, loss_sum / batches.len().max(1) as f64)
}

/// Loads `dir`'s checkpoint if there is one; refuses one of another architecture, options or
/// world.
fn resume(
    dir: &Path,
    config: &DetectNetConfig,
    options: &DetectOptions,
    world_hash: &str,
    net: DetectNet,
    optim: ModuleOptimizer,
) -> Result<(DetectNet, ModuleOptimizer, usize, Vec<DetectEpoch>), LearnError> {
    let Some((state, path)) = read_checkpoint_state::<DetectCheckpoint>(dir)? else {
        return Ok((net, optim, 0, Vec::new()));
    };
    let differs = if state.config != *config {
        Some("another architecture".to_string())
    } else if state.options != *options {
        Some(format!(
            "other options ({:?}, this run {:?})",
            state.options, options
        ))
    } else if state.world_hash != world_hash {
        Some("another world".to_string())
    } else {
        None
    };
    if let Some(what) = differs {
        return Err(LearnError::Checkpoint {
            path,
            reason: format!(
                "the checkpoint is of {what}; resume with the run's own flags, or use a new --out"
            ),
        });
    }
    let (net, optim) = load_checkpoint(dir, state.epochs_done, net, optim)?;
    Ok((net, optim, state.epochs_done, state.metrics))
}

/// Mean loss, mean mask IoU and kind accuracy of `net` on `samples`.
fn validate(
    net: &DetectNet,
    config: &DetectNetConfig,
    samples: &[Sample],
    batch_size: usize,
    device: &Device,
) -> (f64, f64, f64) {
    let (ow, oh) = config.output_size();
    let (mut loss_sum, mut iou_sum, mut right) = (0.0, 0.0, 0usize);
    for chunk in samples.chunks(batch_size.max(1)) {
        let inputs: Vec<(&NetInput, bool, f32)> =
            chunk.iter().map(|s| (&s.input, false, 1.0)).collect();
        let targets: Vec<NetTarget> = chunk.iter().map(|s| s.target.clone()).collect();
        let out = net.forward(input_tensor(&inputs, device));
        let (m, kind, hinge) = target_tensors(&targets, (ow, oh), device);
        loss_sum += f64::from(scalar(loss(out.clone(), m, kind, hinge))) * chunk.len() as f64;
        let flat: Vec<f32> = out.into_data().try_to_vec().unwrap_or_default();
        for (map, t) in OutputMap::split(&flat, ow, oh).iter().zip(&targets) {
            let predicted: Vec<(usize, usize)> = (0..oh)
                .flat_map(|y| (0..ow).map(move |x| (x, y)))
                .filter(|&(x, y)| map.mask_logit(x, y) > 0.0)
                .collect();
            let truth = t.mask.iter().filter(|&&m| m == 1).count();
            let both = predicted
                .iter()
                .filter(|&&(x, y)| t.mask[y * ow + x] == 1)
                .count();
            let union = predicted.len() + truth - both;
            iou_sum += both as f64 / union.max(1) as f64;
            if !predicted.is_empty() && map.kind(&predicted).0 == t.kind {
                right += 1;
            }
        }
    }
    let n = samples.len().max(1) as f64;
    (loss_sum / n, iou_sum / n, right as f64 / n)
}

/// Writes `metrics.csv` and `loss.png` into `dir`.
fn write_metrics(dir: &Path, metrics: &[DetectEpoch]) -> Result<(), LearnError> {
    let mut csv =
        String::from("epoch,train_loss,val_loss,val_mask_iou,val_kind_accuracy,seconds\n");
    for m in metrics {
        csv.push_str(&format!(
            "{},{:.6},{:.6},{:.5},{:.5},{:.2}\n",
            m.epoch, m.train_loss, m.val_loss, m.val_mask_iou, m.val_kind_accuracy, m.seconds
        ));
    }
    let path = dir.join("metrics.csv");
    mpao_world::io::write_atomic(&path, csv.as_bytes()).map_err(|e| LearnError::File {
        path: path.clone(),
        source: e.into(),
    })?;
    let points = |f: &dyn Fn(&DetectEpoch) -> f64| -> Vec<(f64, f64)> {
        metrics.iter().map(|m| (m.epoch as f64, f(m))).collect()
    };
    mpao_render::plot::line_chart_fitted(
        &dir.join("loss.png"),
        "Training of the detector",
        "epoch",
        "loss; IoU; accuracy",
        &[
            ("train loss".into(), points(&|m| m.train_loss)),
            ("validation loss".into(), points(&|m| m.val_loss)),
            ("validation mask IoU".into(), points(&|m| m.val_mask_iou)),
            (
                "validation kind accuracy".into(),
                points(&|m| m.val_kind_accuracy),
            ),
        ],
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_world::generate::{generate_world, Preset};

    #[test]
    fn a_killed_run_resumes_to_the_same_weights() {
        let _turn = crate::learned::DEVICE_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        let world = generate_world(Preset::Small, 0);
        let dir = std::env::temp_dir().join(format!("mpao_detect_resume_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let training = DetectTraining {
            config: DetectNetConfig {
                widths: [4, 4, 4, 4],
                ..DetectNetConfig::default()
            },
            options: DetectOptions {
                epochs: 2,
                batch_size: 8,
                fixed_views: true,
                ..DetectOptions::default()
            },
            init_weights: None,
        };
        let straight = train_detector(&world, "w", &dir.join("a"), &training, &mut |_| {}).unwrap();
        // Run b is killed right after its first epoch's checkpoint, then rerun as it was.
        let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            train_detector(&world, "w", &dir.join("b"), &training, &mut |e| {
                if let TrainEvent::Message(line) = e {
                    if line.starts_with("epoch 1:") {
                        panic!("killed");
                    }
                }
            })
        }));
        assert!(killed.is_err());
        let resumed = train_detector(&world, "w", &dir.join("b"), &training, &mut |_| {}).unwrap();
        assert_eq!(straight[1].train_loss, resumed[1].train_loss);
        // The tensors, not the files' bytes: burn writes its metadata map in any order.
        let bytes = |run: &str| std::fs::read(dir.join(run).join("detector.safetensors")).unwrap();
        let (a, b) = (bytes("a"), bytes("b"));
        let (a, b) = (
            safetensors::SafeTensors::deserialize(&a).unwrap(),
            safetensors::SafeTensors::deserialize(&b).unwrap(),
        );
        assert_eq!(a.len(), b.len());
        for (name, tensor) in a.tensors() {
            assert_eq!(tensor.data(), b.tensor(&name).unwrap().data(), "{name}");
        }
        // Another world's checkpoint is refused.
        let e =
            train_detector(&world, "other", &dir.join("b"), &training, &mut |_| {}).unwrap_err();
        assert!(e.to_string().contains("new --out"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn every_training_view_shows_its_part_on_the_mask() {
        let world = generate_world(Preset::Small, 0);
        let config = DetectNetConfig::default();
        let samples = render_samples(&world, Split::Val, 7, &config, &|| {});
        assert!(!samples.is_empty());
        let cells = config.output_size().0 * config.output_size().1;
        for s in &samples {
            let on = s.target.mask.iter().filter(|&&m| m == 1).count();
            assert!(on >= 4 && on < cells / 2, "{on} of {cells} cells");
        }
    }
}
