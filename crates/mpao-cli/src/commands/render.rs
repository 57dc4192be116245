//! `mpao render`: RGB-D views of one object (RGB with the target marker, depth, ids, camera).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_render::rgbd::RenderScene;
use mpao_render::view_files::write_view;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::io::load_world;

/// Arguments of `mpao render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// World directory.
    #[arg(long)]
    world: PathBuf,
    /// Object id.
    #[arg(long)]
    object: String,
    /// Number of views.
    #[arg(long, default_value_t = 4, value_parser = super::count_in(1, 256))]
    views: usize,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the camera poses.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Image width (pixels).
    #[arg(long, default_value_t = 320, value_parser = super::pixels_in(16, 4096))]
    width: u32,
    /// Image height (pixels).
    #[arg(long, default_value_t = 240, value_parser = super::pixels_in(16, 4096))]
    height: u32,
    /// Horizontal field of view (degrees).
    #[arg(long, default_value_t = 70.0, value_parser = super::finite_in(10.0, 150.0))]
    hfov: f64,
}

/// Runs `mpao render`.
pub fn run(a: RenderArgs) -> Result<()> {
    if a.width == 0
        || a.height == 0
        || a.width > 8192
        || a.height > 8192
        || !(10.0..=170.0).contains(&a.hfov)
    {
        bail!("--width/--height must be 1..=8192 pixels and --hfov 10..=170 degrees");
    }
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let Some(scene) = world
        .scenes
        .iter()
        .find(|s| s.objects.iter().any(|o| o.id == a.object))
    else {
        bail!(
            "--object {}: no such object in {}",
            a.object,
            a.world.display()
        );
    };
    let index = scene
        .objects
        .iter()
        .position(|o| o.id == a.object)
        .expect("found above");
    let render_scene = RenderScene::new(scene);
    let start = std::time::Instant::now();
    let views = sample_views(
        scene,
        &render_scene,
        index,
        a.views,
        a.seed,
        ViewSettings {
            width: a.width,
            height: a.height,
            hfov_deg: a.hfov,
        },
    );
    for (k, v) in views.iter().enumerate() {
        write_view(v, &a.out, &format!("{}_view{k}", a.object))?;
    }
    eprintln!(
        "wrote {} of {} requested views of {} to {} in {:.2} s",
        views.len(),
        a.views,
        a.object,
        a.out.display(),
        start.elapsed().as_secs_f64()
    );
    if views.is_empty() {
        bail!(
            "no unoccluded view of {} found (tried {} camera poses)",
            a.object,
            60 * a.views.max(1)
        );
    }
    Ok(())
}
