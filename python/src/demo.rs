//! `mpao.demo`: `mpao demo`'s pipeline (`mpao_demo::run_demo`), its progress reaching Python as a
//! callback and Ctrl-C stopping it after the step in hand.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use mpao_demo::settings::{MAX_EPOCHS, MAX_PER_TYPE, MAX_RANDOM_THETA0, MAX_TRAIN_VIEWS};
use mpao_demo::{run_demo, DemoEvent, DemoSettings};
use mpao_eval::EvalEvent;
use mpao_rank::train::TrainEvent;
use mpao_search::job::LabelEvent;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{count_in, seed as seed_of};
use crate::{chain, ModelError};

/// One demo event as the progress callback's dict; `false` for events not passed on.
fn event_fields(d: &Bound<'_, PyDict>, event: &DemoEvent<'_>) -> PyResult<bool> {
    match event {
        DemoEvent::Note(text) => {
            d.set_item("event", "message")?;
            d.set_item("text", *text)?;
        }
        DemoEvent::ViewWritten { dir, .. } => {
            d.set_item("event", "view_written")?;
            d.set_item("dir", dir.display().to_string())?;
        }
        DemoEvent::Label(LabelEvent::Start { todo, .. }) => {
            d.set_item("event", "label_start")?;
            d.set_item("todo", *todo)?;
        }
        DemoEvent::Label(LabelEvent::Labelled { object, .. }) => {
            d.set_item("event", "labelled")?;
            d.set_item("object", *object)?;
        }
        DemoEvent::Train(TrainEvent::Epoch(m)) => {
            d.set_item("event", "epoch")?;
            crate::jobs::epoch_fields(d, m)?;
        }
        DemoEvent::Eval(EvalEvent::Start { objects }) => {
            d.set_item("event", "eval_start")?;
            d.set_item("objects", *objects)?;
        }
        DemoEvent::Eval(EvalEvent::Evaluated { object }) => {
            d.set_item("event", "evaluated")?;
            d.set_item("object", *object)?;
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// Runs `mpao demo`'s pipeline into `out`, as `mpao demo --out OUT` does (the same files): the
/// built-in problems, then (unless `builtin_only`) the `small` world searched, labelled, trained
/// and evaluated, then (unless `quick`) the shipped model at paper scale. `progress`, if given, is
/// called with `{"event": "message", "text"}`, `{"event": "label_start", "todo"}`,
/// `{"event": "labelled", "object"}`, `{"event": "epoch", …metrics}`,
/// `{"event": "eval_start", "objects"}`, `{"event": "evaluated", "object"}` and
/// `{"event": "view_written", "dir"}`. Returns `mpao demo --json`'s fields plus `text`, the report
/// in words. Ctrl-C, or an exception raised by `progress`, stops it after the step in hand.
#[pyfunction]
#[pyo3(signature = (out, quick = false, builtin_only = false, random_theta0 = 1000, seed = 1, world_seed = 0, epochs = 8, train_views = 6, per_type = 20, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn demo<'py>(
    py: Python<'py>,
    out: PathBuf,
    quick: bool,
    builtin_only: bool,
    random_theta0: i128,
    seed: i128,
    world_seed: i128,
    epochs: i128,
    train_views: i128,
    per_type: i128,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = DemoSettings {
        random_theta0: count_in(random_theta0, "random_theta0", 0, MAX_RANDOM_THETA0)?,
        seed: seed_of(seed, "seed")?,
        out,
        world_seed: seed_of(world_seed, "world_seed")?,
        builtin_only,
        epochs: count_in(epochs, "epochs", 1, MAX_EPOCHS)?,
        train_views: count_in(train_views, "train_views", 1, MAX_TRAIN_VIEWS)?,
        quick,
        per_type: count_in(per_type, "per_type", 1, MAX_PER_TYPE)?,
    };
    let stop = Arc::new(AtomicBool::new(false));
    let progress = crate::interrupt::Progress::new(progress, &stop);
    let events = |event: DemoEvent<'_>| progress.send(|d| event_fields(d, &event));
    let (report, raised) =
        crate::interrupt::run_watched(py, &stop, || run_demo(&settings, &events, &stop));
    // Ctrl-C's KeyboardInterrupt, then the callback's exception, before the job's "stopped".
    if let Some(e) = raised.or_else(|| progress.raised()) {
        return Err(e);
    }
    let report = report.map_err(|e| ModelError::new_err(chain(&e)))?;
    let value = serde_json::to_value(&report).map_err(|e| ModelError::new_err(e.to_string()))?;
    let result = crate::arrays::json_to_py(py, &value)?;
    result.set_item("text", report.text(&settings))?;
    Ok(result)
}

/// Adds `demo` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(demo, m)?)?;
    Ok(())
}
