//! Fig. 6 of the paper from query results: success vs number of tries per articulation type and
//! method, as CSV, a markdown table and one PNG per type.

use std::fmt::Write as _;
use std::path::Path;

use mpao_render::plot::{line_chart, PlotError};
use mpao_search::search::TableTwoRow;
use mpao_world::ArticulationType;
use serde::Serialize;

use crate::evaluate::{FullSearch, Method, QueryResult};
use crate::ReportError;

/// Tries shown in the markdown table.
pub const TABLE_TRIES: [usize; 6] = [1, 5, 10, 20, 50, 100];

/// Success vs tries of one method on one articulation type.
#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    /// The method.
    pub method: Method,
    /// The articulation type.
    pub articulation: ArticulationType,
    /// Object views evaluated.
    pub queries: usize,
    /// Success (%) within k tries, k = 1 … max tries (index k − 1).
    pub success_percent: Vec<f64>,
    /// Success (%) within k candidates looked at, counting those ruled out before decoding as
    /// tries too (the accounting of sessions before 10; index k − 1).
    pub success_percent_examined: Vec<f64>,
    /// Median query time (s), over every query (those that give up after the last try too).
    pub median_seconds: f64,
    /// Median time of the queries that returned a plan (s; NaN when none did).
    pub median_seconds_returned: f64,
    /// Median time of the network's forward pass (s).
    pub median_rank_seconds: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The curves of every (method, type) pair present in `results`.
pub fn curves(results: &[QueryResult], methods: &[Method], max_tries: usize) -> Vec<Curve> {
    let mut out = Vec::new();
    for &method in methods {
        for &t in &ArticulationType::ALL {
            let rs: Vec<&QueryResult> = results
                .iter()
                .filter(|r| r.method == method && r.articulation == t)
                .collect();
            if rs.is_empty() {
                continue;
            }
            let within = |count: &dyn Fn(&QueryResult) -> Option<usize>| -> Vec<f64> {
                (1..=max_tries)
                    .map(|k| {
                        let n = rs
                            .iter()
                            .filter(|r| r.success && count(r).is_some_and(|x| x <= k))
                            .count();
                        100.0 * n as f64 / rs.len() as f64
                    })
                    .collect()
            };
            out.push(Curve {
                method,
                articulation: t,
                queries: rs.len(),
                success_percent: within(&|r| r.tries),
                success_percent_examined: within(&|r| r.examined),
                median_seconds: median(rs.iter().map(|r| r.seconds).collect()),
                median_seconds_returned: median(
                    rs.iter()
                        .filter(|r| r.tries.is_some())
                        .map(|r| r.seconds)
                        .collect(),
                ),
                median_rank_seconds: median(rs.iter().map(|r| r.rank_seconds).collect()),
            });
        }
    }
    out
}

/// Full-information search success (%) per type: the ceiling any ordering of Θ can reach.
pub fn full_search_percent(full: &[FullSearch], t: ArticulationType) -> f64 {
    let of: Vec<&FullSearch> = full.iter().filter(|f| f.articulation == t).collect();
    100.0 * of.iter().filter(|f| f.feasible).count() as f64 / of.len().max(1) as f64
}

/// Success at `k` tries (k clamped to the curve's length).
pub fn at(curve: &Curve, k: usize) -> f64 {
    value_at(&curve.success_percent, k)
}

fn value_at(percent: &[f64], k: usize) -> f64 {
    let k = k.clamp(1, percent.len().max(1));
    percent.get(k - 1).copied().unwrap_or(f64::NAN)
}

/// The markdown report: success at 1 … 100 tries per type and method, beside full search.
pub fn markdown(curves: &[Curve], full: &[FullSearch], command: &str) -> String {
    markdown_at(curves, full, command, 1)
}

/// [`markdown`] as a section of a larger report: its title at heading `level` (1: `#`), its
/// subsections one deeper.
pub fn markdown_at(curves: &[Curve], full: &[FullSearch], command: &str, level: usize) -> String {
    let (h, sub) = ("#".repeat(level.max(1)), "#".repeat(level.max(1) + 1));
    let mut s = String::new();
    let _ = writeln!(s, "{h} Success vs number of tries (paper Fig. 6)\n");
    let _ = writeln!(s, "Made by `{command}`.\n");
    let _ = writeln!(
        s,
        "A query returns the first plan that passes the check against the view's partial observation; \
         it succeeds within k tries when that plan came at try ≤ k and is feasible in the full simulator \
         (0.01 m / 0.01 rad, no collision). Full search = some candidate of all 7040 is feasible. \
         An object without a valid view counts as a failed query for every method. \
         A try is a decoded candidate (or a checked plan): candidates ruled out before decoding \
         (a waypoint beyond the arm's reach from the base, a base column the observation refuses) \
         are skipped without counting; the last table counts them too.\n"
    );
    for &t in &ArticulationType::ALL {
        let of: Vec<&Curve> = curves.iter().filter(|c| c.articulation == t).collect();
        if of.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "{sub} {} ({} objects, full search {:.1} %)\n",
            t.as_str(),
            of[0].queries,
            full_search_percent(full, t)
        );
        let _ = write!(s, "| method |");
        for k in TABLE_TRIES {
            let _ = write!(s, " {k} |");
        }
        let _ = writeln!(s, " median query (ms) | median query, plan returned (ms) |");
        let _ = writeln!(s, "|---|{}---:|---:|", "---:|".repeat(TABLE_TRIES.len()));
        for c in of {
            let _ = write!(s, "| {} |", c.method.label());
            for k in TABLE_TRIES {
                let _ = write!(s, " {:.1} |", at(c, k));
            }
            let _ = writeln!(
                s,
                " {:.1} | {:.1} |",
                1000.0 * c.median_seconds,
                1000.0 * c.median_seconds_returned
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "{sub} Counting every candidate looked at as a try\n\n\
         Success (%) within k candidates looked at, those ruled out before decoding included \
         (how sessions before 10 counted tries).\n"
    );
    let _ = write!(s, "| type | method |");
    for k in TABLE_TRIES {
        let _ = write!(s, " {k} |");
    }
    let _ = writeln!(s, "\n|---|---|{}", "---:|".repeat(TABLE_TRIES.len()));
    for c in curves {
        let _ = write!(s, "| {} | {} |", c.articulation.as_str(), c.method.label());
        for k in TABLE_TRIES {
            let _ = write!(s, " {:.1} |", at_examined(c, k));
        }
        let _ = writeln!(s);
    }
    s
}

/// Success at `k` candidates looked at (k clamped to the curve's length).
pub fn at_examined(curve: &Curve, k: usize) -> f64 {
    value_at(&curve.success_percent_examined, k)
}

/// CSV rows `method,articulation,tries,success_percent,success_percent_examined`.
pub fn csv(curves: &[Curve]) -> String {
    let mut s =
        String::from("method,articulation,tries,success_percent,success_percent_examined\n");
    for c in curves {
        for (k, (v, e)) in c
            .success_percent
            .iter()
            .zip(&c.success_percent_examined)
            .enumerate()
        {
            let _ = writeln!(
                s,
                "{:?},{},{},{:.3},{:.3}",
                c.method,
                c.articulation.as_str(),
                k + 1,
                v,
                e
            );
        }
    }
    s
}

/// One PNG per articulation type: `fig6_<type>.png` in `dir`.
pub fn plots(curves: &[Curve], full: &[FullSearch], dir: &Path) -> Result<(), PlotError> {
    for &t in ArticulationType::reported(curves.iter().map(|c| c.articulation)) {
        let mut series: Vec<(String, Vec<(f64, f64)>)> = curves
            .iter()
            .filter(|c| c.articulation == t)
            .map(|c| {
                (
                    c.method.label().to_string(),
                    c.success_percent
                        .iter()
                        .enumerate()
                        .map(|(k, &v)| ((k + 1) as f64, v))
                        .collect(),
                )
            })
            .collect();
        if series.is_empty() {
            continue;
        }
        let n = series[0].1.len() as f64;
        let f = full_search_percent(full, t);
        series.push(("Full search (7040)".into(), vec![(1.0, f), (n, f)]));
        line_chart(
            &dir.join(format!("fig6_{}.png", t.as_str())),
            &format!("Success vs tries: {}", t.as_str()),
            "number of tries",
            "success (%)",
            &series,
        )?;
    }
    Ok(())
}

/// Table II (full-information search per articulation type) as a markdown table.
pub fn table_two_markdown(rows: &[TableTwoRow]) -> String {
    let mut out = String::from("| Articulation type | Objects | Success rate (%) | Translational deviation (m) | Rotational deviation (rad) | Median # initializations | Time per object (s) |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {:.1} | {:.4} | {:.4} | {} | {:.3} |",
            r.articulation.as_str(),
            r.objects,
            r.success_rate_percent,
            r.mean_translation_deviation_m,
            r.mean_rotation_deviation_rad,
            r.median_initializations,
            r.mean_seconds
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(tries: Option<usize>, examined: Option<usize>, success: bool) -> QueryResult {
        QueryResult {
            object: "o".into(),
            articulation: ArticulationType::Prismatic,
            method: Method::Mpao,
            tries,
            examined,
            success,
            max_translation_deviation_m: None,
            max_rotation_deviation_rad: None,
            translation_deviation: None,
            rotation_deviation: None,
            // 10 ms per candidate looked at; a query that gives up takes a second.
            seconds: examined.map_or(1.0, |n| 0.01 * n as f64),
            rank_seconds: 0.0,
        }
    }

    /// Four queries, closed form: success within k counts the successes returned at try ≤ k, by
    /// decoded tries in one curve and by candidates looked at in the other.
    #[test]
    fn curves_count_decoded_tries_and_examined_candidates() {
        let results = [
            result(Some(1), Some(3), true),
            result(Some(2), Some(2), true),
            result(Some(1), Some(1), false),
            result(None, None, false),
        ];
        let c = &curves(&results, &[Method::Mpao], 4)[0];
        assert_eq!(c.queries, 4);
        assert_eq!(c.success_percent, vec![25.0, 50.0, 50.0, 50.0]);
        assert_eq!(c.success_percent_examined, vec![0.0, 25.0, 50.0, 50.0]);
        assert_eq!((at(c, 1), at_examined(c, 1), at(c, 99)), (25.0, 0.0, 50.0));
        // Times 30, 20, 10 ms and 1 s: the upper median of all four, and of the three that
        // returned a plan.
        assert!(
            (c.median_seconds - 0.03).abs() < 1e-12,
            "{}",
            c.median_seconds
        );
        assert!((c.median_seconds_returned - 0.02).abs() < 1e-12);
        let table = csv(std::slice::from_ref(c));
        assert!(table.contains("Mpao,prismatic,1,25.000,0.000\n"), "{table}");
    }
}

/// What an evaluation's report files hold besides its curves.
#[derive(Serialize)]
pub struct EvalRecord<'a> {
    /// The command that made it.
    pub command: &'a str,
    /// Its wall time (s).
    pub seconds: f64,
    /// SeqIK's solves per interval.
    pub seqik_substeps: usize,
    /// Whether the base moved during the plans.
    pub base_motion: mpao_decode::whole_body::BaseMotion,
    /// Whether the internal check assumed the base support.
    pub base_support: bool,
    /// Success vs tries per method and type.
    pub curves: &'a [Curve],
    /// Every query.
    pub results: &'a [QueryResult],
    /// Full search per object (the ceiling of every curve).
    pub full_search: &'a [FullSearch],
}

/// Writes Fig. 6 into `dir`: `fig6.md`, `fig6.csv`, `eval.json` (all of `record`) and the
/// plots; returns the markdown.
pub fn write_fig6(dir: &Path, record: &EvalRecord<'_>) -> Result<String, ReportError> {
    let md = markdown(record.curves, record.full_search, record.command);
    mpao_world::io::write_atomic(&dir.join("fig6.md"), md.as_bytes())?;
    mpao_world::io::write_atomic(&dir.join("fig6.csv"), csv(record.curves).as_bytes())?;
    let json = serde_json::to_string_pretty(record)?;
    mpao_world::io::write_atomic(&dir.join("eval.json"), json.as_bytes())?;
    plots(record.curves, record.full_search, dir)?;
    Ok(md)
}
