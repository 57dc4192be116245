//! `mpao.eval`: MPAO and its baselines on one split (paper Fig. 6) as `mpao eval` runs them,
//! with progress reaching Python as a callback and Ctrl-C stopping it between objects.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use mpao_eval::{run_eval, EvalError, EvalEvent, EvalRequest, Method};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{chain, ModelError, WorldError};

/// The methods named in `names` (`mpao eval --methods`' names), refused naming the argument.
fn methods_of(names: Vec<String>) -> PyResult<Vec<Method>> {
    names
        .iter()
        .map(|name| {
            Method::from_name(name).ok_or_else(|| {
                let all: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                PyValueError::new_err(format!(
                    "methods: {name:?} is not a method; expected some of {}",
                    all.join(", ")
                ))
            })
        })
        .collect()
}

/// The split `name` names, refused naming the argument.
fn split_of(name: &str) -> PyResult<mpao_world::Split> {
    mpao_world::Split::parse(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "split: {name:?} is not \"train\", \"val\" or \"test\""
        ))
    })
}

/// One evaluation event as the progress callback's dict.
fn event_fields(d: &Bound<'_, PyDict>, event: &EvalEvent<'_>) -> PyResult<()> {
    match event {
        EvalEvent::Note(text) => {
            d.set_item("event", "message")?;
            d.set_item("text", *text)
        }
        EvalEvent::ThetaObject => d.set_item("event", "theta_object"),
        EvalEvent::Start { objects } => {
            d.set_item("event", "start")?;
            d.set_item("objects", *objects)
        }
        EvalEvent::Evaluated { object } => {
            d.set_item("event", "evaluated")?;
            d.set_item("object", *object)
        }
    }
}

/// Evaluates MPAO and its baselines on `split` of the world in `world_dir` as `mpao eval` does
/// and writes the same report into `out` (`fig6.md`, `fig6.csv`, `eval.json`, the plots).
/// `model` is a model directory (the shipped model of `base_motion` when None), `methods` some
/// of `mpao eval --methods`' names (`"mpao"`, `"mpao-image"`, `"no-nn"`, `"random"`,
/// `"ik-init"`, `"il"`, `"il-loose"`). `progress`, if given, is called with
/// `{"event": "start", "objects"}`, `{"event": "evaluated", "object"}` and
/// `{"event": "message", "text"}`. Returns `eval.json`'s fields plus `markdown`. Ctrl-C, or an
/// exception raised by `progress`, stops it after the objects in hand (within about a second)
/// and is raised here; nothing is written then.
#[pyfunction]
#[pyo3(signature = (world_dir, out, split = "test", model = None, methods = None, imitation = None, max_tries = 100, seed = 0, per_type = None, base_support = true, base_motion = None, robot = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn eval<'py>(
    py: Python<'py>,
    world_dir: PathBuf,
    out: PathBuf,
    split: &str,
    model: Option<PathBuf>,
    methods: Option<Vec<String>>,
    imitation: Option<PathBuf>,
    max_tries: i128,
    seed: i128,
    per_type: Option<i128>,
    base_support: bool,
    base_motion: Option<&str>,
    robot: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let request = EvalRequest {
        model,
        imitation,
        methods: methods.map(methods_of).transpose()?,
        max_tries: crate::arrays::count_in(max_tries, "max_tries", 1, mpao_search::theta::SIZE)?,
        seed: crate::arrays::seed(seed, "seed")?,
        per_type: per_type
            .map(|n| crate::arrays::count_in(n, "per_type", 1, 1_000_000))
            .transpose()?,
        base_support,
        base_motion: base_motion
            .map(|m| crate::parse_base_motion(m, "base_motion"))
            .transpose()?,
        ..EvalRequest::new(world_dir, split_of(split)?, out)
    };
    let robot = crate::load_robot(robot.as_deref())?;
    let stop = AtomicBool::new(false);
    let progress = crate::interrupt::Progress::new(progress, &stop);
    let events = |event: EvalEvent<'_>| progress.send(|d| event_fields(d, &event).map(|()| true));
    let (report, raised) =
        crate::interrupt::run_watched(py, &stop, || run_eval(&request, &robot, &events, &stop));
    // Ctrl-C's KeyboardInterrupt, then the callback's exception, before the job's "stopped".
    if let Some(e) = raised.or_else(|| progress.raised()) {
        return Err(e);
    }
    let report = report.map_err(|e| match e {
        EvalError::World { .. } | EvalError::Setup(_) => WorldError::new_err(chain(&e)),
        EvalError::MaxTries(_) | EvalError::NoMethods | EvalError::NeedsImitation => {
            PyValueError::new_err(chain(&e))
        }
        _ => ModelError::new_err(chain(&e)),
    })?;
    let value =
        serde_json::to_value(report.record()).map_err(|e| ModelError::new_err(e.to_string()))?;
    let result = crate::arrays::json_to_py(py, &value)?;
    result.set_item("markdown", report.markdown)?;
    Ok(result)
}

/// Adds `eval` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(eval, m)?)?;
    Ok(())
}
