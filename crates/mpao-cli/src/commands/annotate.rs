//! `mpao annotate lift`: a 2D annotation plus a view's depth and camera → a 3D articulated object.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_render::camera::Camera;
use mpao_render::lift::{lift, Annotation};
use mpao_robot::pose::pose_from_parts;

use crate::json_input::JsonObject;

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

/// Reads a camera JSON written by `mpao render`.
pub fn read_camera(path: &PathBuf) -> Result<Camera> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", path.display()))?;
    let doc = JsonObject::new(&value, path.display().to_string())?;
    let pose = doc.object("scene_from_camera")?;
    let positive = |field: &str| -> Result<f64> {
        let v = doc.number(field)?;
        if v <= 0.0 {
            return Err(doc.error(field, format!("{v} must be positive")));
        }
        Ok(v)
    };
    let size = |field: &str| -> Result<u32> {
        let v = positive(field)?;
        if v.fract() != 0.0 || v > 16384.0 {
            return Err(doc.error(field, format!("{v} is not an image size in pixels")));
        }
        Ok(v as u32)
    };
    Ok(Camera {
        width: size("width")?,
        height: size("height")?,
        fx: positive("fx")?,
        fy: positive("fy")?,
        cx: doc.number("cx")?,
        cy: doc.number("cy")?,
        scene_from_camera: pose_from_parts(
            pose.vector3("translation")?,
            pose.rotation("rotation")?,
        ),
    })
}

/// Runs `mpao annotate …`.
pub fn run(command: AnnotateCommand) -> Result<()> {
    let AnnotateCommand::Lift(a) = command;
    let camera = read_camera(&a.camera)?;
    let text = std::fs::read_to_string(&a.annotation)
        .with_context(|| format!("reading {}", a.annotation.display()))?;
    let annotation: Annotation = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a valid annotation", a.annotation.display()))?;
    let img = image::open(&a.depth)
        .with_context(|| format!("{}: cannot read the depth image", a.depth.display()))?;
    let luma = img.to_luma16();
    if luma.width() != camera.width || luma.height() != camera.height {
        bail!(
            "{}: {} × {} pixels, but the camera is {} × {}",
            a.depth.display(),
            luma.width(),
            luma.height(),
            camera.width,
            camera.height
        );
    }
    let depth: Vec<f32> = luma
        .pixels()
        .map(|p| {
            if p.0[0] == 0 {
                f32::INFINITY
            } else {
                f32::from(p.0[0]) / 1000.0
            }
        })
        .collect();
    let object = lift(&annotation, &depth, &camera, &a.id)
        .with_context(|| format!("lifting {}", a.annotation.display()))?;
    println!("{}", serde_json::to_string_pretty(&object)?);
    Ok(())
}
