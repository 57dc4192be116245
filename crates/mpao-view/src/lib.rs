//! 3D views of mpao's plans and scenes.
//!
//! - [`plan_view`]: a plan as an animated glTF binary — the scene near the target, the part
//!   opening in step with the robot, the robot's links along the densified trajectory, the base
//!   column, waypoints, task path and the closest approach — with each state's deviation and
//!   clearance;
//! - [`page`]: `plan.html`, a self-contained offline page (the viewer library inlined) with
//!   orbit, play/pause and a time slider;
//! - [`pictures`]: a query's pictures — its view, the ranking heat map, what the robot knew and
//!   the plan at four states — beside its 3D view;
//! - [`drawn_plan`]: a robot's plan drawn into a directory (`plan.glb`, `plan.html`);
//! - [`search_views`]: the views of a full-information search's found plans, with an index;
//! - [`world_view`]: a whole scene as glTF (`mpao world show --glb`);
//! - [`serve`]: `mpao view DIR`, the directory's files on 127.0.0.1;
//! - [`glb`], [`scene_mesh`], [`robot_shape`]: the GLB writer, the scene's coloured meshes and
//!   the robot's (the Panda's simplified visual meshes, or any robot's collision spheres).

pub mod drawn_plan;
pub mod glb;
pub mod page;
pub mod pictures;
pub mod plan_view;
pub mod robot_shape;
pub mod scene_mesh;
pub mod search_views;
pub mod serve;
pub mod world_view;

use std::path::Path;

pub use plan_view::{plan_view, PlanSummary, PlanView, PlanViewInput};

/// Errors of making or serving a 3D view.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The plan cannot be drawn (what is wrong with it).
    #[error("plan view: {0}")]
    Plan(String),
    /// A bad argument (the path and what was expected).
    #[error("{0}")]
    Input(String),
    /// A file that ships with mpao is unreadable.
    #[error("bundled asset {0}")]
    Asset(String),
    /// A file or socket operation failed.
    #[error("{action} {path}")]
    Io {
        /// The file or address.
        path: String,
        /// What was being done.
        action: &'static str,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A broken invariant of this crate.
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// Writes `bytes` to `path` through a temporary file beside it, so a reader never sees half.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ViewError> {
    let io = |action, source| ViewError::Io {
        path: path.display().to_string(),
        action,
        source,
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    std::fs::write(&tmp, bytes).map_err(|e| io("cannot write", e))?;
    std::fs::rename(&tmp, path).map_err(|e| io("cannot rename into", e))
}

/// Writes `plan.glb` and `plan.html` into `dir` (which must exist) and returns the summary.
pub fn write_plan_view(dir: &Path, input: &PlanViewInput) -> Result<PlanSummary, ViewError> {
    let view = plan_view(input)?;
    write_atomically(&dir.join("plan.glb"), &view.glb)?;
    let html = page::plan_page(&view.glb, &view.summary)?;
    write_atomically(&dir.join("plan.html"), html.as_bytes())?;
    Ok(view.summary)
}
