//! A robot's plan drawn into a directory (`plan.glb`, `plan.html`), as `mpao check --out` and
//! `mpao search --report` write it: the built-in Panda with its meshes, another robot as its
//! collision spheres.

use std::path::Path;
use std::time::Instant;

use mpao_check::{Candidate, Robot};
use mpao_world::Scene;

use crate::robot_shape::RobotShape;
use crate::{write_plan_view, PlanSummary, PlanViewInput, ViewError};

/// A plan to draw: its start θ0, its states and what is known of it.
pub struct PlanToDraw<'a> {
    /// θ0.
    pub candidate: &'a Candidate,
    /// SeqIK's states (the whole body's when `base_moves`).
    pub trajectory: &'a [Vec<f64>],
    /// Whether the base moves during the plan.
    pub base_moves: bool,
    /// The full check's verdict, when known.
    pub feasible: Option<bool>,
    /// The page's title.
    pub title: String,
}

/// A plan's view as written: where, what it shows, and how long writing it took (ms).
pub struct WrittenView {
    /// The directory of `plan.glb` and `plan.html`.
    pub dir: std::path::PathBuf,
    /// What the view shows.
    pub summary: PlanSummary,
    /// Time to make and write it (ms).
    pub millis: f64,
}

/// Writes `plan.glb` and `plan.html` of `robot`'s `plan` for object `index` of `scene` into `dir`
/// (created if missing).
pub fn draw_plan(
    dir: &Path,
    robot: &Robot,
    scene: &Scene,
    index: usize,
    plan: PlanToDraw<'_>,
) -> Result<WrittenView, ViewError> {
    std::fs::create_dir_all(dir).map_err(|source| ViewError::Io {
        path: dir.display().to_string(),
        action: "cannot create",
        source,
    })?;
    let start = Instant::now();
    let shape = RobotShape::of_robot(robot)?;
    let summary = write_plan_view(
        dir,
        &PlanViewInput {
            scene,
            index,
            candidate: plan.candidate,
            trajectory: plan.trajectory,
            base_moves: plan.base_moves,
            chain: &robot.chain,
            spheres: &robot.spheres,
            shape: &shape,
            title: plan.title,
            feasible: plan.feasible,
        },
    )?;
    Ok(WrittenView {
        dir: dir.to_path_buf(),
        summary,
        millis: start.elapsed().as_secs_f64() * 1e3,
    })
}
