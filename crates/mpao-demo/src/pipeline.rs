//! The demo from end to end: each part in turn, as the settings ask.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::builtin::builtin_problems;
use crate::learned::{learn, SmallWorld};
use crate::paper_scale::paper_scale;
use crate::report::DemoReport;
use crate::settings::{DemoError, DemoEvent, DemoSettings, InStep};
use crate::small_world::search_small_world;

/// Runs the demo as `settings` ask, writing under `settings.out`; `events` hears the progress.
/// Once `stop` is set, it stops after the step in hand with [`DemoError::Interrupted`]. A
/// built-in problem that does not pass is in the report (`success: false`); the caller decides
/// (the CLI exits with an error then).
pub fn run_demo(
    settings: &DemoSettings,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
    stop: &Arc<AtomicBool>,
) -> Result<DemoReport, DemoError> {
    let stopped = || -> Result<(), DemoError> {
        match stop.load(Ordering::Relaxed) {
            true => Err(DemoError::Interrupted),
            false => Ok(()),
        }
    };
    let problems = builtin_problems(settings.random_theta0, settings.seed)?;
    stopped()?;
    let robot = mpao_check::Robot::panda().in_step("the built-in Panda")?;
    let (world, learned) = if settings.builtin_only {
        (None, None)
    } else {
        let (world, theta, part) = search_small_world(settings, &robot, events)?;
        stopped()?;
        let small = SmallWorld {
            world: &world,
            theta: &theta,
            part: &part,
        };
        let learned = learn(settings, &small, &robot, events, stop)?;
        (Some(part), Some(learned))
    };
    stopped()?;
    let paper = if settings.builtin_only || settings.quick {
        None
    } else {
        Some(paper_scale(
            &settings.out,
            settings.per_type,
            &robot,
            events,
            stop,
        )?)
    };
    Ok(DemoReport {
        problems,
        world,
        learned,
        paper_scale: paper,
    })
}
