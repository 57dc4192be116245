//! `mpao world generate|stats|show|import`: ArtObjSim worlds on disk.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::io::{load_world, save_world};
use mpao_world::stats::{stats_markdown, world_stats};

/// `mpao world` subcommands.
#[derive(Subcommand, Debug)]
pub enum WorldCommand {
    /// Generate a procedural world (kitchens and bathrooms) into a directory.
    Generate(GenerateArgs),
    /// Print Table I of a world: scenes and objects per split and articulation type.
    Stats(StatsArgs),
    /// Draw an overview picture of one scene (PNG).
    Show(ShowArgs),
    /// Import a real scan (GLB/OBJ/PLY/STL mesh, metres) with lifted objects as a one-scene world.
    Import(ImportArgs),
}

/// Arguments of `mpao world import`.
#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The scan's mesh: GLB, OBJ, PLY or STL, in metres.
    #[arg(long)]
    mesh: PathBuf,
    /// Lifted objects: a JSON array of objects, or one object, as `mpao annotate lift` prints.
    #[arg(long)]
    objects: PathBuf,
    /// Output world directory.
    #[arg(long)]
    out: PathBuf,
    /// Scene id.
    #[arg(long, default_value = "s000")]
    scene_id: String,
    /// Split of the scene.
    #[arg(long, default_value = "test")]
    split: String,
    /// Voxel edge of the static geometry (m).
    #[arg(long, default_value_t = 0.04, value_parser = super::finite_in(0.005, 0.5))]
    voxel: f64,
    /// The mesh is y-up (glTF, HM3D): rotate it to z-up.
    #[arg(long)]
    y_up: bool,
    /// Where a part's sweep meets the scan, cut its range back to where it is clear (said on
    /// stderr) instead of refusing the import.
    #[arg(long)]
    cap_ranges: bool,
}

/// Arguments of `mpao world generate`.
#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// `paper` (97 scenes, Table I exactly) or `small` (4 scenes for tests and the demo).
    #[arg(long, default_value = "small")]
    preset: String,
    /// Seed: the same seed gives a byte-identical world.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `mpao world stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// World directory.
    dir: PathBuf,
    /// Print JSON instead of a markdown table.
    #[arg(long)]
    json: bool,
}

/// Arguments of `mpao world show`.
#[derive(Args, Debug)]
pub struct ShowArgs {
    /// World directory.
    dir: PathBuf,
    /// Scene id (e.g. `s000`).
    #[arg(long)]
    scene: String,
    /// Output PNG (the overview picture).
    #[arg(long, required_unless_present = "glb")]
    out: Option<PathBuf>,
    /// Also (or only) write the scene as a glTF binary: every object closed, fronts coloured by
    /// articulation type, hinge axes, handles and opening directions as in the PNG.
    #[arg(long)]
    glb: Option<PathBuf>,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 1600, value_parser = super::pixels_in(64, 8192))]
    width: u32,
    /// Picture height in pixels.
    #[arg(long, default_value_t = 800, value_parser = super::pixels_in(64, 8192))]
    height: u32,
}

/// Runs a `mpao world` subcommand.
pub fn run(command: WorldCommand) -> Result<()> {
    match command {
        WorldCommand::Generate(a) => generate(a),
        WorldCommand::Stats(a) => stats(a),
        WorldCommand::Import(a) => import(a),
        WorldCommand::Show(a) => show(a),
    }
}

/// `mpao world generate`.
fn generate(a: GenerateArgs) -> Result<()> {
    let Some(preset) = Preset::parse(&a.preset) else {
        bail!("--preset {:?}: expected `paper` or `small`", a.preset);
    };
    let start = std::time::Instant::now();
    let world = generate_world(preset, a.seed);
    save_world(&world, &a.out)
        .with_context(|| format!("writing the world to {}", a.out.display()))?;
    let stats = world_stats(&world);
    eprintln!(
        "generated {} scenes with {} objects ({} preset, seed {}) in {:.2} s into {}",
        stats.total.scenes,
        stats.total.objects,
        preset.as_str(),
        a.seed,
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

/// `mpao world stats`.
fn stats(a: StatsArgs) -> Result<()> {
    let world =
        load_world(&a.dir).with_context(|| format!("loading the world in {}", a.dir.display()))?;
    let stats = world_stats(&world);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&stats)?);
    } else {
        print!("{}", stats_markdown(&stats));
    }
    Ok(())
}

/// `mpao world import`.
fn import(a: ImportArgs) -> Result<()> {
    mpao_world::id::check_id(&a.scene_id).map_err(|r| anyhow::anyhow!("--scene-id: {r}"))?;
    let Some(split) = mpao_world::Split::parse(&a.split) else {
        bail!("--split {:?}: expected train, val or test", a.split);
    };
    let request = mpao_world::import_job::ScanImport {
        scene_id: &a.scene_id,
        split,
        mesh: &a.mesh,
        objects: &a.objects,
        settings: mpao_world::import::ImportSettings {
            voxel: a.voxel,
            y_up: a.y_up,
        },
        cap_ranges: a.cap_ranges,
    };
    let imported = mpao_world::import_job::import_scan(&request)?;
    for c in &imported.capped {
        eprintln!(
            "capped the range of {} from {:.3} to {:.3}: beyond, its part meets {:?}",
            c.object, c.from, c.to, c.obstacle
        );
    }
    let world = &imported.world;
    save_world(world, &a.out)
        .with_context(|| format!("writing the world to {}", a.out.display()))?;
    eprintln!(
        "imported {} triangles as {} static boxes with {} objects into {}",
        imported.triangles,
        world.scenes[0].static_elements.len(),
        world.scenes[0].objects.len(),
        a.out.display()
    );
    Ok(())
}

/// `mpao world show`.
fn show(a: ShowArgs) -> Result<()> {
    let world =
        load_world(&a.dir).with_context(|| format!("loading the world in {}", a.dir.display()))?;
    let Some(scene) = world.scene(&a.scene) else {
        let ids: Vec<&str> = world.scenes.iter().map(|s| s.id.as_str()).collect();
        bail!(
            "--scene {}: no such scene (there are {}: {} … {})",
            a.scene,
            ids.len(),
            ids.first().unwrap_or(&""),
            ids.last().unwrap_or(&"")
        );
    };
    for path in a.out.iter().chain(&a.glb) {
        if Some(path) == a.out.as_ref() {
            mpao_render::render_overview(scene, path, a.width, a.height)?;
        } else {
            let glb = mpao_view::world_view::scene_glb(scene)?;
            mpao_view::write_atomically(path, &glb)?;
        }
        eprintln!(
            "wrote {} ({} objects, {} static elements)",
            path.display(),
            scene.objects.len(),
            scene.static_elements.len()
        );
    }
    Ok(())
}
