//! The demo's report in words, as `mpao demo` prints it.

use std::fmt::Write;

use crate::readme::curves_summary;
use crate::report::{DemoReport, LearnedPart, PaperPart, ProblemPart, WorldPart};
use crate::settings::DemoSettings;

impl DemoReport {
    /// Whether every built-in problem decoded into a passing plan.
    pub fn builtin_passed(&self) -> bool {
        self.problems.iter().all(|p| p.builtin_theta0.success)
    }

    /// The report in words, one part after another (`mpao demo`'s output).
    pub fn text(&self, settings: &DemoSettings) -> String {
        let mut out = String::from("mpao demo: SeqIK+θ0 on the built-in problems (Franka Panda, 10 waypoints, metric 0.01 m / 0.01 rad)\n\n");
        for p in &self.problems {
            problem_text(&mut out, p);
        }
        if let Some(w) = &self.world {
            world_text(&mut out, w, settings);
        }
        if let Some(l) = &self.learned {
            learned_text(&mut out, l, settings);
        }
        if let Some(p) = &self.paper_scale {
            paper_text(&mut out, p);
        }
        out
    }
}

/// A built-in problem's lines.
fn problem_text(out: &mut String, r: &ProblemPart) {
    let b = &r.builtin_theta0;
    let _ = writeln!(out, "{}:", r.name);
    let _ = writeln!(
        out,
        "  built-in θ0: {} in {:.0} µs; {} densified states, max deviation {:.4} m / {:.4} rad, goal error {:.1e} m",
        if b.success { "plan passes" } else { "plan FAILS" },
        b.micros,
        b.densified_states,
        b.max_translation_deviation_m,
        b.max_rotation_deviation_rad,
        b.goal_translation_error_m.unwrap_or(f64::NAN),
    );
    if let Some(f) = &b.failure {
        let _ = writeln!(out, "  failure: {f}");
    }
    let _ = writeln!(
        out,
        "  random θ0: {}/{} decode into passing plans ({:.1}%), median {:.0} µs per decode + check",
        r.random_theta0_successes,
        r.random_theta0_tried,
        100.0 * r.random_theta0_successes as f64 / r.random_theta0_tried.max(1) as f64,
        r.random_theta0_median_micros,
    );
}

/// The `small` world's search, with Table II.
fn world_text(out: &mut String, w: &WorldPart, settings: &DemoSettings) {
    let _ = writeln!(out, "\nArtObjSim `small` world (seed {}) in {}: {} scenes, {} objects; full-information search on its test split ({} objects) in {:.1} s:\n", settings.world_seed, w.world_dir, w.scenes, w.objects, w.test_objects, w.search_seconds);
    out.push_str(&w.table_markdown);
}

/// MPAO on the `small` world: the curves, the detection, where the report is.
fn learned_text(out: &mut String, l: &LearnedPart, settings: &DemoSettings) {
    let _ = writeln!(out, "\nMPAO on the same test split: labels for all {} objects, {} epochs of training ({:.0} s), then every method's queries (first plan passing the partial-observation check, judged in the full scene):\n", l.labelled_objects, settings.epochs, l.train_seconds);
    for line in l.summary.lines() {
        let _ = writeln!(out, "  {line}");
    }
    if let Some(reason) = l
        .detected
        .as_ref()
        .and_then(|d| d.detection_failure.as_ref())
    {
        let _ = writeln!(out, "\nplanned from a detection: {reason}");
    } else if let Some(d) = &l.detected {
        let error = d.detection.as_ref().map_or(String::new(), |s| {
            format!(", waypoints {:.1} cm off", 100.0 * s.waypoint_error_m)
        });
        let _ = writeln!(
            out,
            "\nplanned from a detection (no annotation): {} detected as {}{error}; plan found: {}, feasible in the full scene: {}",
            d.object,
            d.detection.as_ref().map_or("nothing", |s| s.articulation.as_str()),
            d.found,
            d.full_check_feasible.map_or("—".into(), |f| f.to_string())
        );
    }
    let _ = writeln!(out, "\nreport (Table II, Fig. 5, Fig. 6, training curves, ranking heat map, a returned plan, a plan from a detection): {}/README.md", l.report_dir);
}

/// The shipped model at paper scale.
fn paper_text(out: &mut String, p: &PaperPart) {
    let _ = writeln!(out, "\nThe shipped model at paper scale: the `paper` preset (seed 0) in {}, {} test objects ({} per type), MPAO against its ablation and a random order ({:.0} s):\n", p.world_dir, p.objects, p.per_type, p.eval_seconds);
    for line in curves_summary(&p.curves).lines() {
        let _ = writeln!(out, "  {line}");
    }
    match &p.pictured_object {
        Some(id) => {
            let _ = writeln!(
                out,
                "\nreport (Fig. 6 at paper scale, one door query {id} drawn): {}/README.md",
                p.report_dir
            );
        }
        None => {
            let _ = writeln!(
                out,
                "\nreport (Fig. 6 at paper scale): {}/README.md",
                p.report_dir
            );
        }
    }
}
