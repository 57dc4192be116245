//! The demo's paper-scale part: the shipped model against "MPAO (No NN)" and Random Order on an
//! even sample of the `paper` preset's test split (Fig. 6), and one door query drawn.

use std::path::Path;

use anyhow::{Context, Result};
use mpao_eval::report::Curve;
use mpao_eval::Method;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::ArticulationType;
use serde::Serialize;

/// What the paper-scale part produced.
#[derive(Serialize)]
pub(super) struct PaperPart {
    pub(super) world_dir: String,
    pub(super) report_dir: String,
    pub(super) per_type: usize,
    pub(super) objects: usize,
    pub(super) eval_seconds: f64,
    pub(super) curves: Vec<Curve>,
    pub(super) pictured_object: Option<String>,
}

/// Generates the `paper` preset (seed 0) under `out/paper/world`, evaluates the shipped model,
/// No NN and Random Order on `per_type` test objects per type, draws the first door MPAO opened,
/// and writes `out/paper/README.md`.
pub(super) fn paper_scale(out: &Path, per_type: usize) -> Result<PaperPart> {
    let world_dir = out.join("paper").join("world");
    let report_dir = out.join("paper");
    let world = generate_world(Preset::Paper, 0);
    mpao_world::io::save_world(&world, &world_dir)
        .with_context(|| format!("writing {}", world_dir.display()))?;
    let request = mpao_eval::EvalRequest {
        methods: Some(vec![Method::Mpao, Method::NoNetwork, Method::RandomOrder]),
        per_type: Some(per_type),
        ..mpao_eval::EvalRequest::new(&world_dir, mpao_world::Split::Test, report_dir.join("eval"))
    };
    let report = super::eval::evaluate_and_report(&request, &Default::default())?;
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
        draw_query(&world, &world_dir, id, &report_dir.join("door"))?;
    }
    let fig6 = mpao_eval::report::markdown_at(&report.curves, &report.full, &report.command, 2);
    let md = readme(&fig6, pictured.as_deref(), per_type, &report.curves);
    mpao_world::io::write_atomic(&report_dir.join("README.md"), md.as_bytes())?;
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
fn draw_query(world: &mpao_world::World, world_dir: &Path, id: &str, dir: &Path) -> Result<()> {
    let shipped = ModelDir::shipped();
    let theta = super::model_theta(Some(world_dir), &shipped, &mpao_check::Robot::panda()?)?;
    let ranker = Ranker::open(&shipped)?;
    let run = mpao_query::run_query(
        world,
        &theta,
        &ranker,
        id,
        mpao_query::QuerySettings::default(),
    )?;
    super::plan::write_query_pictures(&run, &mpao_check::Robot::panda()?, world, dir)
}

fn readme(fig6: &str, pictured: Option<&str>, per_type: usize, curves: &[Curve]) -> String {
    let mut md = format!(
        "# mpao demo: the shipped model at paper scale\n\nThe `paper` ArtObjSim preset (seed 0), \
         {per_type} test objects per articulation type spread evenly over the test split; MPAO ranks with \
         the model that ships with mpao (`crates/mpao-rank/shipped/`, trained on this world's \
         training split).\n\n"
    );
    md.push_str(fig6);
    for t in ArticulationType::reported(curves.iter().map(|c| c.articulation)) {
        md.push_str(&format!("![{0}](eval/fig6_{0}.png)\n", t.as_str()));
    }
    if let Some(id) = pictured {
        md.push_str(&format!(
            "\n## One door query: {id}\n\nThe view the network saw, its ranking over the base \
             grid and the returned plan at four states:\n\n![view](door/view_rgb.png) \
             ![heat map](door/ranking_heatmap.png)\n\n![plan](door/plan_states.png)\n"
        ));
    }
    md
}
