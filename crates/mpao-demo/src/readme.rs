//! The demo reports' README files and their one-line-per-curve summaries.

use mpao_eval::report::{at, markdown_at, Curve};
use mpao_eval::EvalReport;
use mpao_world::ArticulationType;

use crate::report::{DetectedQuery, WorldPart};
use crate::settings::DemoSettings;

/// One line per method and type: success within 1, 10 and 100 tries.
pub fn curves_summary(curves: &[Curve]) -> String {
    curves
        .iter()
        .map(|c| {
            format!(
                "{:<18} {:<15} success within 1 / 10 / 100 tries: {:5.1} / {:5.1} / {:5.1} %\n",
                c.method.label(),
                c.articulation.as_str(),
                at(c, 1),
                at(c, 10),
                at(c, 100)
            )
        })
        .collect()
}

/// The Fig. 6 plots of `curves`, one image line per reported type.
fn fig6_images(curves: &[Curve]) -> String {
    ArticulationType::reported(curves.iter().map(|c| c.articulation))
        .iter()
        .map(|t| format!("![{0}](eval/fig6_{0}.png)\n", t.as_str()))
        .collect()
}

/// The `small` world report's README: Table II, training, Fig. 6, one query, one detection.
pub fn small_world_readme(
    settings: &DemoSettings,
    world: &WorldPart,
    report: &EvalReport,
    pictured: Option<&str>,
    detected: Option<&DetectedQuery>,
) -> String {
    let mut md = String::from("# mpao demo report\n\n");
    md.push_str(&format!(
        "Made by `mpao demo --out {} --world-seed {} --epochs {} --train-views {}` on the `small` ArtObjSim preset.\n\n",
        settings.out.display(), settings.world_seed, settings.epochs, settings.train_views
    ));
    md.push_str(
        "![test scene](test_scene.png)\n\n## Full-information search (Table II, Fig. 5)\n\n",
    );
    md.push_str("### Table II on split `test`\n\n");
    md.push_str(&world.table_markdown);
    md.push_str("\n\n![Fig. 5](fig5.png)\n\n## Training of the ranking network\n\n");
    md.push_str("![loss](../model/loss.png)\n\n![validation](../model/val_success.png)\n\n");
    md.push_str(&markdown_at(
        &report.curves,
        &report.full,
        &report.command,
        2,
    ));
    md.push_str(&fig6_images(&report.curves));
    if let Some(id) = pictured {
        md.push_str(&format!("\n## One MPAO query: {id}\n\nThe view the network saw (red marker on the handle), its ranking over the base grid (paper Fig. 7b), the returned plan at four states (Fig. 7c–e; the robot drawn as its collision spheres) and what the robot knew when it checked the plans (the depth image's voxels in grey, the base support under surfaces seen from above in amber, the returned base column in blue):\n\n![view](plan/view_rgb.png) ![heat map](plan/ranking_heatmap.png)\n\n![plan](plan/plan_states.png)\n\n![observation](plan/observation.png)\n"));
    }
    if let Some(d) = detected.filter(|d| d.detection.is_some()) {
        md.push_str(&detection_section(d));
    }
    md
}

/// The README's section on the query planned from a detection.
fn detection_section(d: &DetectedQuery) -> String {
    let figures = d.detection.as_ref().map_or(String::new(), |s| {
        format!(
            "the detector took it for a {} ({}), its waypoints {:.1} cm from the annotation's on average; ",
            s.category.as_str(),
            s.articulation.as_str(),
            100.0 * s.waypoint_error_m
        )
    });
    format!(
        "\n## Planned from a detection: {}\n\nThe same query, but the target is what the geometric detector finds at the marker (face green, handle red; docs/perception.md), not the world's annotation: {figures}plan found: {}, feasible in the full scene: {}, largest distance from the true task path {}.\n\n![detection](detected/detection.png) ![plan](detected/plan_states.png)\n",
        d.object,
        d.found,
        d.full_check_feasible.map_or("—".into(), |f| f.to_string()),
        d.max_translation_deviation_m.map_or("—".into(), |m| format!("{:.1} mm", 1e3 * m)),
    )
}

/// The paper-scale report's README: Fig. 6 of the shipped model and one door query.
pub fn paper_readme(
    fig6: &str,
    pictured: Option<&str>,
    per_type: usize,
    curves: &[Curve],
) -> String {
    let mut md = format!(
        "# mpao demo: the shipped model at paper scale\n\nThe `paper` ArtObjSim preset (seed 0), \
         {per_type} test objects per articulation type spread evenly over the test split; MPAO ranks with \
         the model that ships with mpao (`crates/mpao-rank/shipped/`, trained on this world's \
         training split).\n\n"
    );
    md.push_str(fig6);
    md.push_str(&fig6_images(curves));
    if let Some(id) = pictured {
        md.push_str(&format!(
            "\n## One door query: {id}\n\nThe view the network saw, its ranking over the base \
             grid and the returned plan at four states:\n\n![view](door/view_rgb.png) \
             ![heat map](door/ranking_heatmap.png)\n\n![plan](door/plan_states.png)\n"
        ));
    }
    md
}
