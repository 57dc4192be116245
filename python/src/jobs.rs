//! `mpao.label` and `mpao.train`: the resumable labelling job and a training run, with progress
//! reaching Python as a callback. Both release the GIL; the callback takes it back for each call.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use mpao_check::Robot;
use mpao_rank::data::world_of_labels;
use mpao_rank::model::RankNetConfig;
use mpao_rank::train::{TrainEvent, TrainOptions};
use mpao_rank::train_job::{train_ranking, JobEvent, RankingSettings};
use mpao_search::dataset::LabelSet;
use mpao_search::job::{LabelEvent, LabelJob, LabelSettings, Shard};
use mpao_search::theta::ThetaSet;
use mpao_world::io::load_world;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::{chain, ModelError, WorldError};

/// Calls the optional Python `progress` with a dict made by `fill`, holding the GIL for the call;
/// the first exception it raises is kept in `failed` (the job runs on, its result then dropped).
fn notify(
    progress: &Option<Py<PyAny>>,
    failed: &mut Option<PyErr>,
    fill: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>,
) {
    let Some(callback) = progress else { return };
    if failed.is_some() {
        return;
    }
    Python::attach(|py| {
        let event = PyDict::new(py);
        if let Err(e) = fill(&event).and_then(|()| callback.call1(py, (event,)).map(drop)) {
            *failed = Some(e);
        }
    });
}

/// Whether a job goes on: not after its callback raised, nor once a signal's handler (Ctrl-C's
/// KeyboardInterrupt) raised, which is then kept in `failed`.
fn go_on(failed: &mut Option<PyErr>) -> bool {
    if failed.is_none() {
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            *failed = Some(e);
        }
    }
    failed.is_none()
}

/// `robot`'s Θ of a world directory (`theta.json`, another robot's `theta-NAME.json`), chosen
/// first with `mpao theta select`'s defaults (and saved there) when it has none: the CLI's
/// answer, with its checks (`mpao_rank::run_setup::world_theta`).
fn world_theta(world: &mpao_world::World, dir: &Path, robot: &Robot) -> PyResult<ThetaSet> {
    mpao_rank::run_setup::world_theta(robot, world, dir, &|| {})
        .map(|choice| choice.theta)
        .map_err(|e| WorldError::new_err(chain(&e)))
}

/// Labels all 7040 candidates of every object of the world in `world_dir` into `out`, as
/// `mpao label` does (same files, byte for byte): resumable, `shard` `"i/n"` of a sharded run.
/// `progress`, if given, is called with a dict per event: `{"event": "start", "todo", "in_shard"}`
/// and `{"event": "labelled", "object", "seconds"}`. `base_motion` is `"fixed"` (the paper) or
/// `"holonomic"` (whole-body SeqIK). `robot` is a robot directory from `mpao robot import`
/// (default: the built-in Panda), as `mpao label --robot`. Returns `{"labelled", "in_shard"}`.
#[pyfunction]
#[pyo3(signature = (world_dir, out, shard = "0/1", substeps = 3, early_rejection = true, progress = None, base_motion = "fixed", robot = None))]
#[allow(clippy::too_many_arguments)]
pub fn label<'py>(
    py: Python<'py>,
    world_dir: PathBuf,
    out: PathBuf,
    shard: &str,
    substeps: usize,
    early_rejection: bool,
    progress: Option<Py<PyAny>>,
    base_motion: &str,
    robot: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let robot = crate::load_robot(robot.as_deref())?;
    let base_motion = crate::parse_base_motion(base_motion, "base_motion")?;
    let shard = Shard::parse(shard).map_err(|e| PyValueError::new_err(format!("shard: {e}")))?;
    if !mpao_decode::SUBSTEPS_RANGE.contains(&substeps) {
        return Err(PyValueError::new_err(format!(
            "substeps: {substeps} is not in {:?}",
            mpao_decode::SUBSTEPS_RANGE
        )));
    }
    let (labelled, in_shard) = py.detach(|| -> PyResult<(usize, usize)> {
        let world = load_world(&world_dir).map_err(|e| WorldError::new_err(chain(&e)))?;
        let theta = world_theta(&world, &world_dir, &robot)?;
        let settings = LabelSettings {
            substeps,
            early_rejection,
            base_motion,
        };
        let job = LabelJob::prepare(&world, &world_dir, &theta, &out, shard, settings)
            .map_err(|e| WorldError::new_err(chain(&e)))?;
        let (mut labelled, mut in_shard, mut failed) = (0, 0, None);
        // The job stops after the object in hand when the callback raises or Ctrl-C arrives.
        job.run_while(&robot, |event| {
            match event {
                LabelEvent::Start { todo, in_shard: n } => {
                    in_shard = n;
                    notify(&progress, &mut failed, |d| {
                        d.set_item("event", "start")?;
                        d.set_item("todo", todo)?;
                        d.set_item("in_shard", n)
                    });
                }
                LabelEvent::Labelled { object, seconds } => {
                    labelled += 1;
                    notify(&progress, &mut failed, |d| {
                        d.set_item("event", "labelled")?;
                        d.set_item("object", object)?;
                        d.set_item("seconds", seconds)
                    });
                }
                LabelEvent::SkippedDoneElsewhere { .. } => {}
            }
            go_on(&mut failed)
        })
        .map_err(|e| WorldError::new_err(chain(&e)))?;
        match failed {
            Some(e) => Err(e),
            None => Ok((labelled, in_shard)),
        }
    })?;
    let out = PyDict::new(py);
    out.set_item("labelled", labelled)?;
    out.set_item("in_shard", in_shard)?;
    Ok(out)
}

/// Trains MPAO's ranking network on the labels in `data` into the model directory `out`, as
/// `mpao train` does (resumes from `out/checkpoint`). `world_dir` defaults to the one the labels'
/// manifest records. `progress`, if given, is called with `{"event": "start", "epoch", "epochs",
/// "steps"}`, `{"event": "step", "loss"}` and `{"event": "epoch", …metrics}`. Returns the
/// per-epoch metrics as a list of dicts. Ctrl-C, or an exception raised by `progress`, stops it
/// within a training step (or an object's views while the samples are rendered) and is raised
/// here; the model directory keeps its checkpoint, and the same call resumes from it.
#[pyfunction]
#[pyo3(signature = (data, out, world_dir = None, epochs = 12, batch_size = 32, learning_rate = 1e-3, views = 2, seed = 0, listwise_weight = 0.05, arch = "resnet18-w16", progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    data: PathBuf,
    out: PathBuf,
    world_dir: Option<PathBuf>,
    epochs: usize,
    batch_size: usize,
    learning_rate: f64,
    views: usize,
    seed: i128,
    listwise_weight: f64,
    arch: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let seed = crate::arrays::seed(seed, "seed")?;
    let config = RankNetConfig::by_name(arch).ok_or_else(|| {
        PyValueError::new_err(format!(
            "arch: {arch:?} is not resnet18-w16, resnet34-w16, resnet18 or resnet34"
        ))
    })?;
    use mpao_rank::options::limits;
    let bounded = [
        ("epochs", epochs, limits::EPOCHS),
        ("batch_size", batch_size, limits::BATCH_SIZE),
        ("views", views, limits::VIEWS),
    ];
    if let Some((name, v, range)) = bounded.into_iter().find(|(_, v, r)| !r.contains(v)) {
        return Err(PyValueError::new_err(format!(
            "{name}: {v} is not in {range:?}"
        )));
    }
    for (name, v, range) in [
        ("learning_rate", learning_rate, limits::LEARNING_RATE),
        ("listwise_weight", listwise_weight, limits::LISTWISE_WEIGHT),
    ] {
        if !(v.is_finite() && range.contains(&v)) {
            return Err(PyValueError::new_err(format!(
                "{name}: {v} is not in {range:?}"
            )));
        }
    }
    let world_dir = world_dir
        .or_else(|| world_of_labels(&data))
        .ok_or_else(|| {
            WorldError::new_err(format!(
                "{}: the manifest records no world; pass world_dir",
                data.join("manifest.json").display()
            ))
        })?;
    let mut settings = RankingSettings {
        config,
        options: TrainOptions {
            epochs,
            batch_size,
            learning_rate,
            seed,
            listwise_weight,
            ..TrainOptions::default()
        },
        views,
        init_weights: None,
        stop: None,
    };
    let stop = std::sync::Arc::new(AtomicBool::new(false));
    settings.stop = Some(stop.clone());
    let (metrics, raised) = crate::interrupt::run_watched(py, &stop, || -> PyResult<_> {
        let world = load_world(&world_dir).map_err(|e| WorldError::new_err(chain(&e)))?;
        let labels =
            LabelSet::open(&data, &world_dir).map_err(|e| ModelError::new_err(chain(&e)))?;
        let mut failed = None;
        let result = train_ranking(&world, &labels, &data, &out, &settings, &|| {}, &mut |e| {
            if let JobEvent::Train(e) = e {
                notify(&progress, &mut failed, |d| train_event_fields(d, e));
                if failed.is_some() {
                    stop.store(true, Ordering::Relaxed);
                }
            }
        });
        match (failed, result) {
            (Some(e), _) => Err(e),
            (None, result) => result.map_err(|e| ModelError::new_err(chain(&e))),
        }
    });
    // Ctrl-C's KeyboardInterrupt before the job's own "stopped on request".
    let metrics = match raised {
        Some(e) => return Err(e),
        None => metrics?,
    };
    let list = PyList::empty(py);
    for m in &metrics {
        let d = PyDict::new(py);
        epoch_fields(&d, m)?;
        list.append(d)?;
    }
    Ok(list)
}

/// One training event as the progress callback's dict.
fn train_event_fields(d: &Bound<'_, PyDict>, e: TrainEvent<'_>) -> PyResult<()> {
    match e {
        TrainEvent::Start {
            epoch,
            epochs,
            steps,
        } => {
            d.set_item("event", "start")?;
            d.set_item("epoch", epoch)?;
            d.set_item("epochs", epochs)?;
            d.set_item("steps", steps)
        }
        TrainEvent::Step(loss) => {
            d.set_item("event", "step")?;
            d.set_item("loss", loss)
        }
        TrainEvent::Epoch(m) => {
            d.set_item("event", "epoch")?;
            epoch_fields(d, m)
        }
        TrainEvent::Message(line) => {
            d.set_item("event", "message")?;
            d.set_item("text", line)
        }
    }
}

pub(crate) fn epoch_fields(
    d: &Bound<'_, PyDict>,
    m: &mpao_rank::options::EpochMetrics,
) -> PyResult<()> {
    d.set_item("epoch", m.epoch)?;
    d.set_item("train_loss", m.train_loss)?;
    d.set_item("val_loss", m.val_loss)?;
    d.set_item("val_average_precision", m.val_average_precision)?;
    d.set_item("val_success_at_1", m.val_success_at_1)?;
    d.set_item("val_success_at_10", m.val_success_at_10)?;
    d.set_item("val_any_feasible", m.val_any_feasible)?;
    d.set_item("seconds", m.seconds)
}

/// Adds the jobs to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(label, m)?)?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    Ok(())
}
