//! The cross-check's problems planned with mpao's planners, one at a time on one thread as the
//! OMPL and Descartes scripts run theirs, and the outcomes as a markdown table: what
//! `mpao baseline crosscheck --problems FILE` runs and prints.

use std::time::Duration;

use mpao_robot::SerialChain;

use crate::constrained::ConstrainedSettings;
use crate::crosscheck::{run_ladder_problem, run_problem, CrosscheckOutcome, PreparedProblem};
use crate::ladder::LadderSettings;

/// Which of mpao's planners plans the problems.
#[derive(Clone, Debug)]
pub enum CrosscheckPlanner {
    /// Constrained RRT-Connect with these settings.
    Constrained(ConstrainedSettings),
    /// The ladder with these settings.
    Ladder(LadderSettings),
}

/// Plans every problem `runs` times with `planner`, each within `budget`.
pub fn plan_problems(
    chain: &SerialChain,
    problems: &[PreparedProblem],
    planner: &CrosscheckPlanner,
    budget: Duration,
    runs: usize,
) -> Vec<CrosscheckOutcome> {
    let mut results = Vec::new();
    for problem in problems {
        for run in 0..runs {
            results.push(match planner {
                CrosscheckPlanner::Ladder(l) => run_ladder_problem(chain, problem, l, budget, run),
                CrosscheckPlanner::Constrained(c) => run_problem(chain, problem, c, budget, run),
            });
        }
    }
    results
}

/// The outcomes as a markdown table, one row per problem and run.
pub fn outcomes_markdown(results: &[CrosscheckOutcome]) -> String {
    let mut md = String::from("| Problem | Run | Success | Transl. dev. (m) | Rot. dev. (rad) | Time (s) |\n|---|---|---|---|---|---|\n");
    let dash = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.5}"));
    for r in results {
        md += &format!(
            "| {} | {} | {} | {} | {} | {:.3} |\n",
            r.problem,
            r.run,
            if r.success { "yes" } else { "no" },
            dash(r.max_translation_deviation_m),
            dash(r.max_rotation_deviation_rad),
            r.seconds
        );
    }
    md
}
