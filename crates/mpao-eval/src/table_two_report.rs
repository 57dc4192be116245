//! Table II and Fig. 5 of a full-information search as files: the table as markdown and JSON,
//! the success rate against the deviation threshold as CSV and a chart (what `mpao search
//! --report` writes).

use std::path::Path;

use mpao_render::plot::line_chart;
use mpao_search::search::{success_vs_threshold, ObjectSearch, TableTwoRow};
use mpao_world::Split;

use crate::ReportError;

/// Writes Table II (markdown, JSON) and Fig. 5 (PNG, CSV) of `results` into `dir`.
pub fn write_table_two(
    dir: &Path,
    split: Split,
    rows: &[TableTwoRow],
    results: &[ObjectSearch],
    command: &str,
) -> Result<(), ReportError> {
    let md = format!(
        "# Table II on split `{}`\n\nMade by `{command}`.\n\n{}",
        split.as_str(),
        crate::report::table_two_markdown(rows)
    );
    mpao_world::io::write_atomic(&dir.join("table_ii.md"), md.as_bytes())?;
    mpao_world::io::write_atomic(
        &dir.join("table_ii.json"),
        serde_json::to_string_pretty(
            &serde_json::json!({"command": command, "rows": rows, "objects": results}),
        )?
        .as_bytes(),
    )?;
    // Thresholds of 0 … 0.01 in steps of 0.0002 (m and rad alike).
    let thresholds: Vec<f64> = (0..=50).map(|i| 0.0002 * i as f64).collect();
    let curves = success_vs_threshold(results, &thresholds);
    let mut csv = String::from("threshold");
    for (t, _) in &curves {
        csv += &format!(",{}", t.as_str());
    }
    csv += "\n";
    for (i, tau) in thresholds.iter().enumerate() {
        csv += &format!("{tau:.4}");
        for (_, c) in &curves {
            csv += &format!(",{:.2}", c[i]);
        }
        csv += "\n";
    }
    mpao_world::io::write_atomic(&dir.join("fig5.csv"), csv.as_bytes())?;
    let series: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .map(|(t, c)| {
            (
                t.as_str().to_string(),
                thresholds.iter().copied().zip(c.iter().copied()).collect(),
            )
        })
        .collect();
    line_chart(
        &dir.join("fig5.png"),
        "Success rate vs deviation threshold (SeqIK+θ0, full information)",
        "max deviation threshold (m / rad)",
        "success rate (%)",
        &series,
    )?;
    Ok(())
}
