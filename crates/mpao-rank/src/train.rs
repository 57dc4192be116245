//! Training f with binary cross-entropy against the labels (paper §IV-B): Adam, seeded shuffles
//! and augmentations, per-epoch validation metrics, and checkpoints a killed run resumes from.
//!
//! Layout of a model directory:
//! `checkpoint/state.json` (epochs done, metrics; written last and atomically, so it only ever
//! names complete files), `checkpoint/epoch-N.model` and `epoch-N.optim` (burn records, which keep
//! parameter ids so Adam's moments resume exactly), and when training ends `model.safetensors`
//! (the weights) and `model.json` (architecture, input, metrics).

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::store::ModuleRecord;
use burn::tensor::{Device, Tensor, TensorData};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::data::Sample;
pub use crate::input::image_tensor;
use crate::input::{Augmentation, InputImage};
use crate::metrics::{average_precision, first_hit, ranking};
use crate::model::{bce_with_logits, listwise_cross_entropy, RankNet, RankNetConfig};
pub use crate::options::{EpochMetrics, TrainOptions};
use crate::store::{save_model, ModelInfo};
use crate::RankError;

/// How the network starts.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrainInit<'a> {
    /// Bias of the last fully connected layer (see [`crate::model::prior_logits`]).
    pub prior_logits: Option<&'a [f32]>,
    /// Pretrained weights (safetensors; tensors the file lacks keep their initialisation).
    pub weights: Option<&'a Path>,
    /// Set, the loop stops after the step in hand with [`RankError::Interrupted`].
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
}

/// What the training loop reports as it goes.
pub enum TrainEvent<'a> {
    /// Training (re)starts at `epoch` (1-based) of `epochs`, `steps` steps each.
    Start {
        /// First epoch to run.
        epoch: usize,
        /// All epochs.
        epochs: usize,
        /// Steps per epoch.
        steps: usize,
    },
    /// One step done, with its loss.
    Step(f64),
    /// An epoch finished.
    Epoch(&'a EpochMetrics),
    /// A line to show (epochs of trainers with other metrics).
    Message(String),
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckpointState<T> {
    config: RankNetConfig,
    options: TrainOptions,
    train_samples: usize,
    epochs_done: usize,
    metrics: Vec<T>,
}

/// Where a checkpointed run stands: the model and optimizer to continue with, epochs done and
/// their metrics.
pub(crate) type Resumed<N, T> = (N, ModuleOptimizer, usize, Vec<T>);

/// Loads the last checkpoint of `dir` into `model` and `optim` if there is one (a fresh start
/// otherwise); refuses a checkpoint of another architecture, dataset size or labels' decoder.
pub(crate) fn resume<N: Module, T: serde::de::DeserializeOwned>(
    dir: &Path,
    config: &RankNetConfig,
    options: &TrainOptions,
    train_samples: usize,
    model: N,
    optim: ModuleOptimizer,
) -> Result<Resumed<N, T>, RankError> {
    let Some((state, state_path)) = read_checkpoint_state::<CheckpointState<T>>(dir)? else {
        return Ok((model, optim, 0, Vec::new()));
    };
    if state.config != *config || state.train_samples != train_samples {
        return Err(record_err(
            &state_path,
            "checkpoint is of another architecture or dataset; use a new --out",
        ));
    }
    if state.options.seqik_substeps != options.seqik_substeps {
        return Err(record_err(
            &state_path,
            format!(
                "checkpoint was trained on labels of SeqIK with {} substeps, these have {}; use a new --out",
                state.options.seqik_substeps, options.seqik_substeps
            ),
        ));
    }
    if state.options.base_motion != options.base_motion {
        return Err(record_err(
            &state_path,
            format!(
                "checkpoint was trained on labels with base motion {}, these have {}; use a new --out",
                state.options.base_motion.as_str(),
                options.base_motion.as_str()
            ),
        ));
    }
    let (model, optim) = load_checkpoint(dir, state.epochs_done, model, optim)?;
    Ok((model, optim, state.epochs_done, state.metrics))
}

/// The state a checkpointed run of `dir` wrote last (`checkpoint/state.json`) and its path;
/// `None` when the run has not checkpointed yet.
pub fn read_checkpoint_state<S: serde::de::DeserializeOwned>(
    dir: &Path,
) -> Result<Option<(S, PathBuf)>, RankError> {
    let state_path = checkpoint_dir(dir).join("state.json");
    if !state_path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&state_path).map_err(|e| crate::file_error(&state_path, e))?;
    let state = serde_json::from_str(&text).map_err(|e| crate::file_error(&state_path, e))?;
    Ok(Some((state, state_path)))
}

/// The model and optimizer that `dir`'s checkpoint saved after `epoch`, loaded into `model` and
/// `optim`.
pub fn load_checkpoint<N: Module>(
    dir: &Path,
    epoch: usize,
    model: N,
    optim: ModuleOptimizer,
) -> Result<(N, ModuleOptimizer), RankError> {
    let (m, o) = epoch_files(dir, epoch);
    let record = ModuleRecord::load(&m).map_err(|e| crate::file_error(&m, e))?;
    let model = model
        .try_load_record(record)
        .map_err(|e| crate::file_error(&m, e))?;
    let optim = optim.load(&o).map_err(|e| crate::file_error(&o, e))?;
    Ok((model, optim))
}

/// Initialises every parameter now, in module order. burn initialises parameters lazily, on first
/// use, from the device's random stream; when that first use happens on worker threads the order
/// (and so the weights) would differ from run to run.
pub fn materialize<N: Module>(module: N) -> N {
    let record = module.clone().into_record();
    module.load_record(record)
}

/// Steps per epoch for `samples` samples, after telling `report` where the run (re)starts.
pub fn announce(
    report: &mut dyn FnMut(TrainEvent<'_>),
    start: usize,
    options: &TrainOptions,
    samples: usize,
) -> usize {
    let steps = samples.div_ceil(options.batch_size.max(1));
    report(TrainEvent::Start {
        epoch: start + 1,
        epochs: options.epochs,
        steps,
    });
    steps
}

/// The random stream and sample order of `epoch` (seeded by `seed` and a trainer's `salt`, so a
/// resumed run draws exactly what the uninterrupted one would).
pub fn epoch_order(
    seed: u64,
    salt: u64,
    epoch: usize,
    samples: usize,
) -> (rand_chacha::ChaCha8Rng, Vec<usize>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ ((epoch as u64 + 1) * salt));
    let mut order: Vec<usize> = (0..samples).collect();
    order.shuffle(&mut rng);
    (rng, order)
}

/// The device training runs on: burn's CUDA backend (GPU 0) when built with the `cuda` feature,
/// else its pure-Rust CPU backend; with gradients.
pub fn training_device() -> Device {
    #[cfg(feature = "cuda")]
    let device = Device::cuda(0);
    #[cfg(not(feature = "cuda"))]
    let device = Device::flex();
    device.autodiff()
}

/// Adam's step size at training progress `t` ∈ [0, 1]: cosine decay from `base` to 5 % of it.
pub fn cosine_lr(base: f64, t: f64) -> f64 {
    base * (0.05 + 0.95 * 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
}

fn checkpoint_dir(dir: &Path) -> PathBuf {
    dir.join("checkpoint")
}

fn epoch_files(dir: &Path, epoch: usize) -> (PathBuf, PathBuf) {
    let c = checkpoint_dir(dir);
    (
        c.join(format!("epoch-{epoch}.model")),
        c.join(format!("epoch-{epoch}.optim")),
    )
}

pub(crate) fn record_err(path: &Path, e: impl std::fmt::Display) -> RankError {
    RankError::Model {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// A batch of samples' images `[b, 3, H, W]` (see [`image_tensor`]).
pub fn batch_images(
    samples: &[&Sample],
    config: &RankNetConfig,
    augment: Option<(&Augmentation, &mut rand_chacha::ChaCha8Rng)>,
    device: &Device,
) -> Tensor<4> {
    let images: Vec<&InputImage> = samples.iter().map(|s| &s.image).collect();
    image_tensor(&images, config, augment, device)
}

/// A batch as tensors: normalised images `[b, 3, H, W]` and labels `[b, 7040]`.
pub fn batch_tensors(
    samples: &[&Sample],
    config: &RankNetConfig,
    augment: Option<(&Augmentation, &mut rand_chacha::ChaCha8Rng)>,
    device: &Device,
) -> (Tensor<4>, Tensor<2>) {
    let labels: Vec<f32> = samples
        .iter()
        .flat_map(|s| s.labels.iter().map(|&l| f32::from(l)))
        .collect();
    (
        batch_images(samples, config, augment, device),
        Tensor::from_data(
            TensorData::new(labels, [samples.len(), mpao_search::theta::SIZE]),
            device,
        ),
    )
}

/// Scores `[n][7040]` and mean loss of `model` on `samples`, in batches, without gradients.
pub fn evaluate(
    model: &RankNet,
    config: &RankNetConfig,
    samples: &[Sample],
    batch_size: usize,
    device: &Device,
) -> (Vec<Vec<f32>>, f64) {
    let mut scores = Vec::with_capacity(samples.len());
    let mut loss_sum = 0.0;
    for chunk in samples.chunks(batch_size.max(1)) {
        let refs: Vec<&Sample> = chunk.iter().collect();
        let (x, y) = batch_tensors(&refs, config, None, device);
        let logits = model.forward(x);
        let loss = bce_with_logits(logits.clone(), y);
        loss_sum += f64::from(scalar(loss)) * chunk.len() as f64;
        let flat: Vec<f32> = logits.into_data().try_to_vec().unwrap_or_default();
        scores.extend(flat.chunks(mpao_search::theta::SIZE).map(<[f32]>::to_vec));
    }
    (scores, loss_sum / samples.len().max(1) as f64)
}

/// The value of a one-element tensor (NaN when it has none).
pub fn scalar(t: Tensor<1>) -> f32 {
    t.into_data()
        .try_to_vec::<f32>()
        .ok()
        .and_then(|v| v.first().copied())
        .unwrap_or(f32::NAN)
}

/// Ranking metrics of `scores` against the samples' labels.
pub fn ranking_metrics(scores: &[Vec<f32>], samples: &[Sample]) -> (f64, f64, f64, f64) {
    let (mut ap_sum, mut ap_n, mut s1, mut s10, mut any) = (0.0, 0usize, 0usize, 0usize, 0usize);
    for (s, sample) in scores.iter().zip(samples) {
        let order = ranking(s);
        if let Some(ap) = average_precision(&order, &sample.labels) {
            ap_sum += ap;
            ap_n += 1;
            any += 1;
        }
        match first_hit(&order, &sample.labels) {
            Some(1) => {
                s1 += 1;
                s10 += 1
            }
            Some(r) if r <= 10 => s10 += 1,
            _ => {}
        }
    }
    let pct = |k: usize| 100.0 * k as f64 / samples.len().max(1) as f64;
    (ap_sum / ap_n.max(1) as f64, pct(s1), pct(s10), pct(any))
}

/// Trains (or resumes training) a network of `config` in `dir`; returns every epoch's metrics.
pub fn train(
    dir: &Path,
    config: RankNetConfig,
    options: &TrainOptions,
    train: &[Sample],
    val: &[Sample],
    init: &TrainInit<'_>,
    report: &mut dyn FnMut(TrainEvent<'_>),
) -> Result<Vec<EpochMetrics>, RankError> {
    if train.is_empty() {
        return Err(RankError::NoSamples("train".into()));
    }
    let device = training_device();
    device.seed(options.seed);
    let mut model = materialize(config.init(&device));
    if let Some(logits) = init.prior_logits {
        model.set_prior_logits(logits, &device);
    }
    if let Some(path) = init.weights {
        model = crate::store::load_weights(model, path, true)?;
    }
    let optim: ModuleOptimizer = AdamConfig::new().init();
    let (mut model, mut optim, start, mut metrics) =
        resume::<RankNet, EpochMetrics>(dir, &config, options, train.len(), model, optim)?;
    let steps = announce(report, start, options, train.len());
    let plain = device.clone().inner();
    for epoch in start..options.epochs {
        let t0 = Instant::now();
        let (mut rng, order) = epoch_order(options.seed, 0x5851_F42D, epoch, train.len());
        let mut loss_sum = 0.0;
        for (k, chunk) in order.chunks(options.batch_size.max(1)).enumerate() {
            let t = (epoch * steps + k) as f64 / (options.epochs * steps).max(1) as f64;
            let lr = cosine_lr(options.learning_rate, t);
            let refs: Vec<&Sample> = chunk.iter().map(|&i| &train[i]).collect();
            let (x, y) = batch_tensors(
                &refs,
                &config,
                Some((&options.augmentation, &mut rng)),
                &device,
            );
            let logits = model.forward(x);
            let loss = if options.listwise_weight > 0.0 {
                bce_with_logits(logits.clone(), y.clone())
                    + listwise_cross_entropy(logits, y) * options.listwise_weight
            } else {
                bce_with_logits(logits, y)
            };
            let value = f64::from(scalar(loss.clone()));
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(lr, model, grads);
            loss_sum += value;
            report(TrainEvent::Step(value));
            if init
                .stop
                .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
            {
                return Err(RankError::Interrupted);
            }
        }
        let valid = model.valid();
        let (scores, val_loss) = evaluate(&valid, &config, val, options.batch_size, &plain);
        let (ap, s1, s10, any) = ranking_metrics(&scores, val);
        let m = EpochMetrics {
            epoch: epoch + 1,
            train_loss: loss_sum / steps as f64,
            val_loss,
            val_average_precision: ap,
            val_success_at_1: s1,
            val_success_at_10: s10,
            val_any_feasible: any,
            seconds: t0.elapsed().as_secs_f64(),
        };
        metrics.push(m);
        save_checkpoint(dir, &model, &optim, &config, options, train.len(), &metrics)?;
        report(TrainEvent::Epoch(&metrics[metrics.len() - 1]));
    }
    let info = ModelInfo {
        format: "mpao-ranknet".into(),
        config,
        options: options.clone(),
        metrics: metrics.clone(),
    };
    save_model(dir, &model.valid(), &info)?;
    Ok(metrics)
}

/// Writes the checkpoint after epoch `metrics.len()` (see [`write_checkpoint`]).
pub(crate) fn save_checkpoint<N: Module, T: Serialize + Clone>(
    dir: &Path,
    model: &N,
    optim: &ModuleOptimizer,
    config: &RankNetConfig,
    options: &TrainOptions,
    train_samples: usize,
    metrics: &[T],
) -> Result<(), RankError> {
    let state = CheckpointState {
        config: *config,
        options: options.clone(),
        train_samples,
        epochs_done: metrics.len(),
        metrics: metrics.to_vec(),
    };
    write_checkpoint(dir, model, optim, metrics.len(), &state)
}

/// Writes `dir`'s checkpoint after `epoch`: the model's and the optimizer's records, then `state`
/// as `checkpoint/state.json` (each atomically, the state last, so it only ever names complete
/// files), and removes the previous epoch's files.
pub fn write_checkpoint<N: Module, S: Serialize>(
    dir: &Path,
    model: &N,
    optim: &ModuleOptimizer,
    epoch: usize,
    state: &S,
) -> Result<(), RankError> {
    let (m, o) = epoch_files(dir, epoch);
    let c = checkpoint_dir(dir);
    std::fs::create_dir_all(&c).map_err(|e| crate::file_error(&c, e))?;
    let tmp = |p: &Path| p.with_extension("tmp");
    model
        .clone()
        .into_record()
        .save(tmp(&m))
        .map_err(|e| crate::file_error(&m, e))?;
    std::fs::rename(tmp(&m), &m).map_err(|e| crate::file_error(&m, e))?;
    optim.save(tmp(&o)).map_err(|e| crate::file_error(&o, e))?;
    std::fs::rename(tmp(&o), &o).map_err(|e| crate::file_error(&o, e))?;
    let state_path = c.join("state.json");
    let json = serde_json::to_vec_pretty(state).map_err(|e| crate::file_error(&state_path, e))?;
    std::fs::write(tmp(&state_path), json).map_err(|e| crate::file_error(&state_path, e))?;
    std::fs::rename(tmp(&state_path), &state_path)
        .map_err(|e| crate::file_error(&state_path, e))?;
    if epoch > 1 {
        let (pm, po) = epoch_files(dir, epoch - 1);
        let _ = std::fs::remove_file(pm);
        let _ = std::fs::remove_file(po);
    }
    Ok(())
}
