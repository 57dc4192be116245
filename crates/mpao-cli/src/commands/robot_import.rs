//! `mpao robot import`: a robot directory made from a URDF's own collision geometry.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mpao_robot_import::{import_robot, ImportSettings};
use serde::Serialize;

/// Arguments of `mpao robot import`.
#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The robot's URDF (meshes as package://, file:// or relative paths; STL, OBJ, PLY, GLB).
    #[arg(long, value_name = "FILE.urdf")]
    urdf: PathBuf,
    /// The grasp frame link: z into the part's face, y the fingers' closing direction.
    #[arg(long, value_name = "LINK")]
    tip: String,
    /// The chain's root link, mounted on the base (default: the URDF's root).
    #[arg(long, value_name = "LINK")]
    root: Option<String>,
    /// SRDF whose `disable_collisions` decide the self-collision pairs (default: found by
    /// sampling random configurations).
    #[arg(long, value_name = "FILE.srdf")]
    srdf: Option<PathBuf>,
    /// Links allowed to touch the part, comma-separated (default: the tip or its nearest
    /// ancestor with collision geometry, and the links hanging off it).
    #[arg(long, value_name = "A,B,…", value_delimiter = ',')]
    grasp_links: Option<Vec<String>>,
    /// The base column's footprint: length along the base's forward axis, width (m).
    #[arg(long, value_name = "L,W", default_value = "0.6,0.6")]
    base_footprint: String,
    /// Θ's four mount heights of the chain's root above the floor (m, increasing).
    #[arg(long, value_name = "H1,H2,H3,H4", default_value = "0.25,0.5,1.0,1.5")]
    mount_heights: String,
    /// The robot's name (an id; default: the URDF's).
    #[arg(long)]
    name: Option<String>,
    /// Surface points per link the spheres are fitted to.
    #[arg(long, default_value_t = 2000, value_parser = super::count_in(100, 200_000))]
    points_per_link: usize,
    /// Random configurations sampled to find the self-collision pairs (with --srdf: to find the
    /// pairs its spheres make always touch).
    #[arg(long, default_value_t = 5000, value_parser = super::count_in(100, 1_000_000))]
    pair_samples: usize,
    /// Robot directory to write (robot.json, robot.urdf).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Serialize)]
struct ImportSummary<'a> {
    robot: &'a str,
    hash: &'a str,
    dof: usize,
    links_with_spheres: usize,
    spheres: usize,
    coverage_error_m: Option<f64>,
    max_overreach_m: Option<f64>,
    self_collision_pairs: usize,
    skipped_pairs: usize,
    grasp_links: &'a [String],
    reach_m: f64,
    notes: &'a [String],
    out: String,
}

/// Runs `mpao robot import`.
pub fn run(a: ImportArgs) -> Result<()> {
    let footprint = super::numbers(&a.base_footprint, "--base-footprint", 2)?;
    let heights = super::numbers(&a.mount_heights, "--mount-heights", 4)?;
    mpao_check::robot::check_base(
        [footprint[0], footprint[1]],
        [heights[0], heights[1], heights[2], heights[3]],
        std::path::Path::new("--base-footprint/--mount-heights"),
    )?;
    let settings = ImportSettings {
        tip: a.tip.clone(),
        root: a.root.clone(),
        name: a.name.clone(),
        srdf: a.srdf.clone(),
        grasp_links: a.grasp_links.clone(),
        base_footprint: [footprint[0], footprint[1]],
        mount_heights: [heights[0], heights[1], heights[2], heights[3]],
        points_per_link: a.points_per_link,
        pair_samples: a.pair_samples,
    };
    let robot = import_robot(&a.urdf, &settings)
        .with_context(|| format!("importing --urdf {}", a.urdf.display()))?;
    mpao_search::search::check_plan_reach(&robot)
        .map_err(|e| anyhow::anyhow!("importing --urdf {}: {e}", a.urdf.display()))?;
    robot
        .write(&a.out)
        .with_context(|| format!("writing the robot directory --out {}", a.out.display()))?;
    let f = &robot.file;
    let summary = ImportSummary {
        robot: &f.name,
        hash: robot.hash(),
        dof: robot.chain.dof(),
        links_with_spheres: robot.spheres.links.len(),
        spheres: robot.spheres.sphere_count(),
        coverage_error_m: f.fit.as_ref().map(|r| r.coverage_error_m),
        max_overreach_m: f.fit.as_ref().map(|r| r.max_overreach_m),
        self_collision_pairs: f.self_collision_pairs.len(),
        skipped_pairs: f.skipped_pairs.len(),
        grasp_links: &f.grasp_links,
        reach_m: f.reach_m,
        notes: &f.notes,
        out: a.out.display().to_string(),
    };
    println!("{}", serde_json::to_string_pretty(&summary)?);
    for note in &f.notes {
        eprintln!("note: {note}");
    }
    Ok(())
}
