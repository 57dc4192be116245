//! The demo's `small` world: generated, Θ chosen, its test split searched with full information,
//! Table II, Fig. 5 and a picture of the test scene written.

use std::time::Instant;

use mpao_search::search::{fixed_order, search_split, select_theta, table_two, Decoding};
use mpao_search::theta::ThetaSet;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{Split, World};

use crate::report::WorldPart;
use crate::settings::{DemoError, DemoEvent, DemoSettings, InStep};

/// The `small` world of `settings.world_seed`, written under `out/world` with the Θ chosen for
/// the Panda, its test split searched, and the report under `out/report`.
pub fn search_small_world(
    settings: &DemoSettings,
    robot: &mpao_check::Robot,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
) -> Result<(World, ThetaSet, WorldPart), DemoError> {
    let world_dir = settings.out.join("world");
    let report_dir = settings.out.join("report");
    let world = generate_world(Preset::Small, settings.world_seed);
    mpao_world::io::save_world(&world, &world_dir)
        .in_step(format!("writing {}", world_dir.display()))?;
    let (theta, _) = select_theta(robot, &world, 20, 8, 0, &|| {});
    let theta_file = world_dir.join("theta.json");
    let theta_json = serde_json::to_string_pretty(&theta).in_step("Θ's JSON")?;
    mpao_world::io::write_atomic(&theta_file, theta_json.as_bytes())
        .in_step(format!("writing {}", theta_file.display()))?;
    let start = Instant::now();
    let results = search_split(
        &robot.chain,
        &robot.spheres,
        &world,
        Split::Test,
        &theta,
        &fixed_order(0),
        &Decoding::fixed(mpao_decode::DEFAULT_SUBSTEPS),
        &|| {},
    );
    let search_seconds = start.elapsed().as_secs_f64();
    let rows = table_two(&results);
    let command = format!(
        "mpao demo --out {} --world-seed {}",
        settings.out.display(),
        settings.world_seed
    );
    mpao_eval::table_two_report::write_table_two(
        &report_dir,
        Split::Test,
        &rows,
        &results,
        &command,
    )
    .in_step(format!("--report {}", report_dir.display()))?;
    events(DemoEvent::Note(&format!(
        "wrote Table II and Fig. 5 to {}",
        report_dir.display()
    )));
    if let Some(scene) = world.scenes.iter().find(|s| s.split == Split::Test) {
        let picture = report_dir.join("test_scene.png");
        mpao_render::render_overview(scene, &picture, 1600, 800)
            .in_step(format!("drawing {}", picture.display()))?;
    }
    let stats = mpao_world::stats::world_stats(&world);
    let part = WorldPart {
        world_dir: world_dir.display().to_string(),
        report_dir: report_dir.display().to_string(),
        scenes: stats.total.scenes,
        objects: stats.total.objects,
        test_objects: results.len(),
        search_seconds,
        table_markdown: mpao_eval::report::table_two_markdown(&rows),
        table_ii: rows,
    };
    Ok((world, theta, part))
}
