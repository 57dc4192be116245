//! Jobs that Ctrl-C reaches while they run: the job runs on a scoped thread while the calling
//! (main) thread, the only one Python runs signal handlers on, checks for signals.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the main thread checks for signals while a job runs.
const POLL: Duration = Duration::from_millis(20);

/// Runs `job` with the GIL released on a scoped thread while this thread checks for signals every
/// 20 ms; the first exception a signal's handler raises (Ctrl-C's `KeyboardInterrupt`) sets
/// `stop`, which the job watches, and comes back beside the job's result.
pub(crate) fn run_watched<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    job: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    std::thread::scope(|scope| {
        let handle = scope.spawn(job);
        let mut raised = None;
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(POLL));
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    raised = Some(e);
                }
            }
        }
        let result = py.detach(|| handle.join());
        match result {
            Ok(value) => (value, raised),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// A job's optional Python progress callback: each event it is given becomes a dict and a call,
/// the GIL taken for it; the first exception the callback raises is kept and sets `stop`.
pub(crate) struct Progress<'a> {
    callback: Option<Py<PyAny>>,
    stop: &'a AtomicBool,
    failed: std::sync::Mutex<Option<PyErr>>,
}

impl<'a> Progress<'a> {
    /// Calls `callback` (when given) for the job that watches `stop`.
    pub(crate) fn new(callback: Option<Py<PyAny>>, stop: &'a AtomicBool) -> Self {
        Self {
            callback,
            stop,
            failed: std::sync::Mutex::new(None),
        }
    }

    /// Calls the callback with the dict `fill` makes, unless `fill` says `false` (an event not
    /// passed on) or the callback has raised before.
    pub(crate) fn send(
        &self,
        fill: impl FnOnce(&Bound<'_, pyo3::types::PyDict>) -> PyResult<bool>,
    ) {
        let Some(callback) = &self.callback else {
            return;
        };
        let mut failed = self.failed.lock().unwrap_or_else(|p| p.into_inner());
        if failed.is_some() {
            return;
        }
        Python::attach(|py| {
            let d = pyo3::types::PyDict::new(py);
            let called = fill(&d).and_then(|pass| match pass {
                true => callback.call1(py, (d,)).map(drop),
                false => Ok(()),
            });
            if let Err(e) = called {
                *failed = Some(e);
                self.stop.store(true, Ordering::Relaxed);
            }
        });
    }

    /// The first exception the callback raised.
    pub(crate) fn raised(self) -> Option<PyErr> {
        self.failed.into_inner().unwrap_or_else(|p| p.into_inner())
    }
}
