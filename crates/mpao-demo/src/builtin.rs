//! The demo's first part: the built-in drawer pull and door swing decoded with SeqIK+θ0 from
//! their own θ0, then from random θ0, to show how much θ0 matters.

use mpao_check::report::decode_and_report;
use mpao_decode::builtin::{panda_door, panda_drawer, DecodeProblem};
use mpao_decode::{PlanTolerances, SeqikProblem};
use mpao_robot::panda;
use rand::{Rng, SeedableRng};

use crate::report::ProblemPart;
use crate::settings::{DemoError, InStep};

/// Decodes each built-in problem from its θ0 and from `random_theta0` random θ0 (seeded by
/// `seed`).
pub fn builtin_problems(random_theta0: usize, seed: u64) -> Result<Vec<ProblemPart>, DemoError> {
    let chain = panda::chain(panda::TCP_LINK).in_step("the built-in Panda")?;
    let mut parts = Vec::new();
    for problem in [panda_drawer(), panda_door()] {
        let builtin = decode_and_report(&chain, None, &to_seqik(&problem, problem.theta0.clone()));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut successes = 0;
        let mut micros = Vec::with_capacity(random_theta0);
        for _ in 0..random_theta0 {
            let theta0 = chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.sampling_range()))
                .collect();
            let out = decode_and_report(&chain, None, &to_seqik(&problem, theta0));
            successes += usize::from(out.success);
            micros.push(out.micros);
        }
        micros.sort_by(f64::total_cmp);
        parts.push(ProblemPart {
            name: problem.name,
            builtin_theta0: builtin,
            random_theta0_tried: random_theta0,
            random_theta0_successes: successes,
            random_theta0_median_micros: micros.get(micros.len() / 2).copied().unwrap_or(f64::NAN),
        });
    }
    Ok(parts)
}

/// `problem` as SeqIK's problem from `theta0`, with the default tolerances and substeps.
fn to_seqik(problem: &DecodeProblem, theta0: Vec<f64>) -> SeqikProblem {
    SeqikProblem {
        theta0,
        path: problem.path.clone(),
        waypoints: problem.path.waypoints(problem.waypoints),
        tolerances: PlanTolerances::default(),
        substeps: mpao_decode::DEFAULT_SUBSTEPS,
    }
}
