//! The judge of a returned plan: the paper's full feasibility check in the full simulator (every
//! static box, the other objects closed), which the query itself never sees.

use mpao_check::{Candidate, CandidateOutcome, FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_robot::SerialChain;
use mpao_search::search::TargetScene;

/// Checks `trajectory` from `candidate`'s base against the full scene of `target` at
/// `tolerances`: everything but SeqIK (the plan is judged as returned). Every state is measured,
/// also past the first failure, so the reported deviations are the whole plan's. With
/// `whole_body`, the trajectory's states are whole-body (`[dx, dy, dheading, q…]`) and the base
/// column is checked where the base moved.
pub fn judge(
    chain: &SerialChain,
    whole_body: Option<&SerialChain>,
    model: &SphereModel,
    target: &TargetScene,
    candidate: &Candidate,
    trajectory: &[f64],
    tolerances: PlanTolerances,
) -> CandidateOutcome {
    let object = &target.scene.objects[target.index];
    let mut checker = FeasibilityChecker::new(
        chain,
        model,
        &target.collider,
        &target.scene,
        object,
        tolerances,
    );
    checker.set_whole_body(whole_body);
    checker.set_exhaustive(true);
    checker.check_trajectory(candidate, trajectory)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_check::task::scene_task_path;
    use mpao_robot::{panda, KinematicsData};
    use mpao_world::generate::{generate_world, Preset};

    /// The largest distance from the true path of the given states' tips (not densified).
    fn deviation_of_states(
        chain: &SerialChain,
        candidate: &Candidate,
        states: &[&[f64]],
        target: &TargetScene,
    ) -> f64 {
        let path = scene_task_path(&target.scene.objects[target.index]);
        let mut data = KinematicsData::new(chain);
        states
            .iter()
            .map(|q| {
                chain.forward_kinematics(&mut data, q);
                path.deviation(&(candidate.scene_from_base() * data.tip()))
                    .translation
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_plan_is_measured_past_its_first_failure() {
        let chain = panda::chain(panda::TCP_LINK).unwrap();
        let model = SphereModel::panda(&chain).unwrap();
        let world = generate_world(Preset::Small, 0);
        let along = |t: f64| -> Vec<f64> {
            chain
                .joints()
                .iter()
                .map(|j| j.lower + t * (j.upper - j.lower))
                .collect()
        };
        let (a, b) = (along(0.35), along(0.65));
        let mut judged = 0;
        for (scene, index) in world
            .scenes
            .iter()
            .flat_map(|s| (0..s.objects.len()).map(move |i| (s, i)))
            .take(20)
        {
            let target = TargetScene::new(scene, index);
            let object = &target.scene.objects[index];
            let stand = object.handle.position + object.face.normal * 0.9;
            let candidate = Candidate::facing(object, stand.x, stand.y, 0.25, a.clone());
            // Both states lie far off the path; the one farther from it comes second, so a
            // check that stops at the first failure would report the nearer one.
            let (off_a, off_b) = (
                deviation_of_states(&chain, &candidate, &[&a], &target),
                deviation_of_states(&chain, &candidate, &[&b], &target),
            );
            let states: [&[f64]; 2] = if off_a < off_b { [&a, &b] } else { [&b, &a] };
            let (first, whole) = (off_a.min(off_b), off_a.max(off_b));
            let trajectory = states.concat();
            let verdict = judge(
                &chain,
                None,
                &model,
                &target,
                &candidate,
                &trajectory,
                PlanTolerances::default(),
            );
            let Some(evaluation) = verdict.evaluation else {
                continue; // the base cannot stand here
            };
            assert!(
                first > PlanTolerances::default().path_translation,
                "{first}"
            );
            assert!(whole > first + 0.01, "{whole} {first}");
            assert!(
                evaluation.max_translation_deviation >= whole - 1e-9,
                "{} < {whole}",
                evaluation.max_translation_deviation
            );
            assert!(verdict.failure.is_some());
            judged += 1;
        }
        assert!(judged >= 3, "only {judged} bases stood");
    }
}
