//! `mpao view DIR`: serve an output directory's `plan.html` on 127.0.0.1; and the plan view
//! (`plan.glb`, `plan.html`) that `plan`, `check` and `search` write.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_check::Robot;
use mpao_view::drawn_plan::{draw_plan, PlanToDraw};
use mpao_view::serve::DirServer;
use mpao_view::PlanSummary;
use mpao_world::Scene;

/// Arguments of `mpao view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A directory holding `plan.html` (from `mpao plan --out DIR`, `mpao check --out DIR` or
    /// `mpao search --report DIR`'s `plans/OBJECT/`).
    pub(crate) dir: PathBuf,
    /// Port on 127.0.0.1 (0: any free port).
    #[arg(long, default_value_t = 8765)]
    pub(crate) port: u16,
}

/// Runs `mpao view`: prints the page's URL, then serves until interrupted.
pub fn run(args: ViewArgs) -> Result<()> {
    if !args.dir.join("plan.html").is_file() {
        bail!(
            "{}: no plan.html here (it is written by `mpao plan --out DIR` when a plan is found, \
             `mpao check --out DIR` and `mpao search --report DIR` under plans/OBJECT/)",
            args.dir.display()
        );
    }
    let server = DirServer::bind(&args.dir, args.port).context("mpao view")?;
    let address = server.address()?;
    println!("http://{address}/plan.html");
    eprintln!(
        "serving {} on {address} (Ctrl-C to stop)",
        args.dir.display()
    );
    std::io::stdout().flush()?;
    server.run()
}

/// Writes `plan.glb` and `plan.html` of `robot`'s plan for object `index` of `scene` into
/// `dir` (`mpao_view::drawn_plan`) and says where.
pub fn write_plan_view(
    dir: &Path,
    robot: &Robot,
    scene: &Scene,
    index: usize,
    plan: PlanToDraw,
) -> Result<()> {
    let view = draw_plan(dir, robot, scene, index, plan)
        .with_context(|| format!("writing the 3D view into {}", dir.display()))?;
    say_written(&view.dir, &view.summary, view.millis);
    Ok(())
}

/// Says on stderr where the 3D view `summary` went, and that writing it took `millis`.
pub fn say_written(dir: &Path, summary: &PlanSummary, millis: f64) {
    eprintln!(
        "wrote {} and plan.html ({} states, {:.1} s of motion) in {:.0} ms; see it with `mpao view {}`",
        dir.join("plan.glb").display(),
        summary.states.len(),
        summary.duration_s,
        millis,
        dir.display()
    );
}
