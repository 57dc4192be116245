//! A query's pictures written for the demo's reports, the 3D view's summary reported as an event.

use std::path::Path;
use std::time::Instant;

use mpao_query::query::QueryRun;
use mpao_view::pictures::{write_query_pictures, QueryPictures};

use crate::settings::{DemoError, DemoEvent, InStep};

/// Writes the pictures of `run` (a query on `world`) into `dir` (`mpao_view::pictures`).
pub fn write_run_pictures(
    run: &QueryRun,
    robot: &mpao_check::Robot,
    world: &mpao_world::World,
    dir: &Path,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
) -> Result<(), DemoError> {
    let step = || format!("writing the pictures into {}", dir.display());
    let pictures = QueryPictures::of_run(run, world).ok_or_else(|| DemoError::Step {
        step: step(),
        source: "the planned object is not in the world".into(),
    })?;
    let start = Instant::now();
    if let Some(summary) = write_query_pictures(&pictures, robot, dir).in_step(step())? {
        events(DemoEvent::ViewWritten {
            dir,
            summary: &summary,
            millis: start.elapsed().as_secs_f64() * 1e3,
        });
    }
    Ok(())
}
