//! The demo's paper-scale part: the shipped model against "MPAO (No NN)" and Random Order on an
//! even sample of the `paper` preset's test split (Fig. 6), and one door query drawn.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use mpao_eval::{EvalRequest, Method};
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{ArticulationType, Split, World};

use crate::pictures::write_run_pictures;
use crate::readme::paper_readme;
use crate::report::PaperPart;
use crate::settings::{DemoError, DemoEvent, InStep};

/// Generates the `paper` preset (seed 0) under `out/paper/world`, evaluates the shipped model,
/// No NN and Random Order on `per_type` test objects per type, draws the first door MPAO opened,
/// and writes `out/paper/README.md`.
pub fn paper_scale(
    out: &Path,
    per_type: usize,
    robot: &mpao_check::Robot,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
    stop: &AtomicBool,
) -> Result<PaperPart, DemoError> {
    let world_dir = out.join("paper").join("world");
    let report_dir = out.join("paper");
    let world = generate_world(Preset::Paper, 0);
    mpao_world::io::save_world(&world, &world_dir)
        .in_step(format!("writing {}", world_dir.display()))?;
    let request = EvalRequest {
        methods: Some(vec![Method::Mpao, Method::NoNetwork, Method::RandomOrder]),
        per_type: Some(per_type),
        ..EvalRequest::new(&world_dir, Split::Test, report_dir.join("eval"))
    };
    let report = mpao_eval::run_eval_on(
        &request,
        &world,
        robot,
        &|e| events(DemoEvent::Eval(e)),
        stop,
    )
    .in_step("evaluating the shipped model at paper scale")?;
    let pictured = report
        .results
        .iter()
        .find(|r| {
            r.method == Method::Mpao
                && r.success
                && r.articulation == ArticulationType::VerticalHinge
        })
        .map(|r| r.object.clone());
    if let Some(id) = &pictured {
        draw_query(
            &world,
            &world_dir,
            id,
            robot,
            &report_dir.join("door"),
            events,
        )?;
    }
    let fig6 = mpao_eval::report::markdown_at(&report.curves, &report.full, &report.command, 2);
    let md = paper_readme(&fig6, pictured.as_deref(), per_type, &report.curves);
    let readme = report_dir.join("README.md");
    mpao_world::io::write_atomic(&readme, md.as_bytes())
        .in_step(format!("writing {}", readme.display()))?;
    Ok(PaperPart {
        world_dir: world_dir.display().to_string(),
        report_dir: report_dir.display().to_string(),
        per_type,
        objects: report.results.len() / 3,
        eval_seconds: report.seconds,
        curves: report.curves,
        pictured_object: pictured,
    })
}

/// Runs the shipped model's query on `id` and writes its view, heat map and plan under `dir`.
fn draw_query(
    world: &World,
    world_dir: &Path,
    id: &str,
    robot: &mpao_check::Robot,
    dir: &Path,
    events: &(dyn Fn(DemoEvent<'_>) + Sync),
) -> Result<(), DemoError> {
    let shipped = ModelDir::shipped();
    let choice = mpao_rank::run_setup::model_theta(Some(world_dir), &shipped, robot)
        .in_step("the shipped model's Θ")?;
    for note in &choice.notes {
        events(DemoEvent::Note(note));
    }
    let ranker = Ranker::open(&shipped).in_step("opening the shipped model")?;
    let run = mpao_query::run_query(
        world,
        &choice.theta,
        &ranker,
        id,
        mpao_query::QuerySettings::default(),
    )
    .in_step(format!("the query on {id}"))?;
    write_run_pictures(&run, robot, world, dir, events)
}
