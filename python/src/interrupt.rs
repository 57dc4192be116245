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
