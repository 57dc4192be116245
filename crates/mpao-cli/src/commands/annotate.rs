//! `mpao annotate lift`: a 2D annotation plus a view's depth and camera → a 3D articulated object.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use mpao_render::lift::{lift, Annotation};
use mpao_render::view_files::{read_camera, read_depth_png};
use mpao_world::id::check_id;

/// `mpao annotate` subcommands.
#[derive(Subcommand, Debug)]
pub enum AnnotateCommand {
    /// Lift a 2D annotation to 3D with the view's depth image and camera; prints the object JSON.
    Lift(LiftArgs),
}

/// Arguments of `mpao annotate lift`.
#[derive(Args, Debug)]
pub struct LiftArgs {
    /// Annotation JSON (see docs/rendering.md).
    #[arg(long)]
    annotation: PathBuf,
    /// Depth image: 16-bit PNG in millimetres (0 = no depth), as `mpao render` writes.
    #[arg(long)]
    depth: PathBuf,
    /// Camera JSON, as `mpao render` writes.
    #[arg(long)]
    camera: PathBuf,
    /// Id to give the object.
    #[arg(long, default_value = "lifted_o000")]
    id: String,
}

/// Runs `mpao annotate …`.
pub fn run(command: AnnotateCommand) -> Result<()> {
    let AnnotateCommand::Lift(a) = command;
    let camera = read_camera(&a.camera)?;
    check_id(&a.id).map_err(|r| anyhow::anyhow!("--id: {r}"))?;
    let text = std::fs::read_to_string(&a.annotation)
        .with_context(|| format!("reading {}", a.annotation.display()))?;
    let annotation: Annotation = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a valid annotation", a.annotation.display()))?;
    let depth = read_depth_png(&a.depth, camera.width, camera.height)?;
    let object = lift(&annotation, &depth, &camera, &a.id)
        .with_context(|| format!("lifting {}", a.annotation.display()))?;
    println!("{}", serde_json::to_string_pretty(&object)?);
    Ok(())
}
