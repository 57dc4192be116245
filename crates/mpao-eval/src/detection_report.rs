//! The detection evaluation's report: its per-type table and its success curves as markdown,
//! and Fig. 6 with detected beside known waypoints as CSV and one chart per type (what `mpao
//! detect eval` prints and writes with `--out`).

use std::path::{Path, PathBuf};

use mpao_render::plot::{line_chart, PlotError};

use crate::detection::{DetectionReport, WaypointCurve, MAX_TRIES};

/// The per-type table and, when the evaluation planned, the success within 1, 10 and 100 tries,
/// as markdown.
pub fn detection_markdown(report: &DetectionReport) -> String {
    let mut md = String::from(
        "| type | objects | detected | right type | median waypoint error (m) | at the true range (m) | p90 (m) | median rotation error (rad) | waypoints within 0.01 m | within 0.05 m | plan within 0.01 m | within 0.05 m | full metric |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let show = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
    let percent = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{:.1} %", 100.0 * x));
    for (t, s) in &report.types {
        md.push_str(&format!(
            "| {t} | {} | {:.1} % | {:.1} % | {} | {} | {} | {} | {:.1} % | {:.1} % | {} | {} | {} |\n",
            s.objects,
            100.0 * s.detected,
            100.0 * s.type_correct,
            show(s.median_waypoint_error_m),
            show(s.median_waypoint_error_at_true_range_m),
            show(s.p90_waypoint_error_m),
            show(s.median_rotation_error_rad),
            100.0 * s.waypoints_within_0_01_m,
            100.0 * s.waypoints_within_0_05_m,
            percent(s.plan_within_0_01_m),
            percent(s.plan_within_0_05_m),
            percent(s.full_metric_success)
        ));
    }
    if !report.curves.is_empty() {
        md.push_str("\n| type | waypoints | success within 1 try | 10 tries | 100 tries |\n|---|---|---|---|---|\n");
        for c in &report.curves {
            let at = |k: usize| c.success_percent[k - 1];
            md.push_str(&format!(
                "| {} | {} | {:.1} % | {:.1} % | {:.1} % |\n",
                c.articulation,
                c.waypoints,
                at(1),
                at(10),
                at(MAX_TRIES)
            ));
        }
    }
    md
}

/// Every curve as CSV: `articulation,waypoints,tries,success_percent`.
pub fn curves_csv(curves: &[WaypointCurve]) -> String {
    let mut csv = String::from("articulation,waypoints,tries,success_percent\n");
    for c in curves {
        for (k, v) in c.success_percent.iter().enumerate() {
            csv.push_str(&format!(
                "{},{},{},{v:.3}\n",
                c.articulation,
                c.waypoints,
                k + 1
            ));
        }
    }
    csv
}

/// Draws one chart per type into `dir` (`fig6_detected_TYPE.png`), detected beside known
/// waypoints, and returns the files written.
pub fn plot_curves(curves: &[WaypointCurve], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut types: Vec<&str> = curves.iter().map(|c| c.articulation.as_str()).collect();
    types.dedup();
    let mut written = Vec::new();
    for t in types {
        let series: Vec<(String, Vec<(f64, f64)>)> = curves
            .iter()
            .filter(|c| c.articulation == t)
            .map(|c| {
                let points = c
                    .success_percent
                    .iter()
                    .enumerate()
                    .map(|(k, v)| ((k + 1) as f64, *v))
                    .collect();
                (format!("MPAO, {} waypoints", c.waypoints), points)
            })
            .collect();
        let path = dir.join(format!("fig6_detected_{t}.png"));
        line_chart(
            &path,
            &format!("{t}: plans from detected and from known waypoints"),
            "tries",
            "success rate (%)",
            &series,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Writes Fig. 6 with detected beside known waypoints into `dir`: `fig6_detected.csv` with every
/// curve and one chart per type (`fig6_detected_TYPE.png`).
pub fn write_detected_fig6(dir: &Path, curves: &[WaypointCurve]) -> Result<(), crate::ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| mpao_world::WorldError::io(dir, e))?;
    mpao_world::io::write_atomic(
        &dir.join("fig6_detected.csv"),
        curves_csv(curves).as_bytes(),
    )?;
    plot_curves(curves, dir)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_has_a_row_per_curve_and_try() {
        let curve = |waypoints: &str, v: f64| WaypointCurve {
            articulation: "prismatic".into(),
            waypoints: waypoints.into(),
            success_percent: vec![v, 2.0 * v],
        };
        let csv = curves_csv(&[curve("detected", 10.0), curve("known", 20.0)]);
        assert_eq!(
            csv,
            "articulation,waypoints,tries,success_percent\n\
             prismatic,detected,1,10.000\nprismatic,detected,2,20.000\n\
             prismatic,known,1,20.000\nprismatic,known,2,40.000\n"
        );
    }
}
