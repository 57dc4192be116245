//! The full feasibility check of a feasible 10-waypoint plan in a generated kitchen (densify,
//! deviation, goal, self/scene/base/moving-part collision), with and without the SeqIK decode.

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_check::{Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_robot::{panda, SerialChain};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{ArticulatedObject, ArticulationType};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

fn random_candidate<R: Rng>(
    chain: &SerialChain,
    object: &ArticulatedObject,
    rng: &mut R,
) -> Candidate {
    let n = object.face.normal;
    let side = nalgebra::Vector3::new(-n.y, n.x, 0.0);
    let p = object.handle.position
        + n * rng.random_range(0.45..1.1)
        + side * rng.random_range(-0.6..0.6);
    let arm = chain
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect();
    Candidate::facing(
        object,
        p.x,
        p.y,
        [0.25, 0.5, 1.0, 1.5][rng.random_range(0..4)],
        arm,
    )
}

fn bench_feasibility(c: &mut Criterion) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 4);
    let scene = &world.scenes[0];
    let boxes: Vec<_> = scene.static_elements.iter().map(|e| e.shape).collect();
    let start = std::time::Instant::now();
    let collider = SceneCollider::new(&boxes);
    eprintln!(
        "scene collider: {} boxes, built in {:.1} ms",
        collider.len(),
        start.elapsed().as_secs_f64() * 1e3
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for kind in [ArticulationType::Prismatic, ArticulationType::VerticalHinge] {
        // The first object of this type with a feasible candidate among 20000 random ones.
        let found = scene
            .objects
            .iter()
            .filter(|o| o.articulation == kind)
            .find_map(|object| {
                let mut checker = FeasibilityChecker::new(
                    &chain,
                    &model,
                    &collider,
                    scene,
                    object,
                    PlanTolerances::default(),
                );
                (0..20_000).find_map(|_| {
                    let cand = random_candidate(&chain, object, &mut rng);
                    let out = checker.check(&cand);
                    out.is_feasible().then_some((object, cand, out))
                })
            });
        let Some((object, candidate, outcome)) = found else {
            eprintln!("no feasible {kind:?} plan found for the bench");
            continue;
        };
        eprintln!(
            "{kind:?} {}: {} densified states",
            object.id,
            outcome.evaluation.unwrap().states
        );
        let mut checker = FeasibilityChecker::new(
            &chain,
            &model,
            &collider,
            scene,
            object,
            PlanTolerances::default(),
        );
        c.bench_function(&format!("feasibility_check_{}", kind.as_str()), |b| {
            b.iter(|| {
                black_box(
                    checker
                        .check_trajectory(&candidate, &outcome.trajectory)
                        .is_feasible(),
                )
            })
        });
        // The world-free part alone (densify, FK, deviation, goal) on the same plan, for reference.
        let base_from_scene = candidate.scene_from_base().inverse();
        let path = mpao_check::task::scene_task_path(object).transformed(&base_from_scene);
        let mut plan = mpao_decode::PlanChecker::new(&chain, PlanTolerances::default());
        c.bench_function(&format!("world_free_check_{}", kind.as_str()), |b| {
            b.iter(|| {
                black_box(plan.check(
                    &outcome.trajectory,
                    &path,
                    &mut mpao_decode::NoCollisions,
                    mpao_decode::CheckMode::FirstFailure,
                ))
            })
        });
        c.bench_function(
            &format!("seqik_and_feasibility_check_{}", kind.as_str()),
            |b| b.iter(|| black_box(checker.check(&candidate).is_feasible())),
        );
    }
}

/// The check as labelling meets it: every plan SeqIK fully decodes for random candidates in front
/// of the scene's objects (most fail the metric part-way), timed one by one; prints the median.
fn median_over_decoded_plans(c: &mut Criterion) {
    let _ = c;
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 4);
    let scene = &world.scenes[0];
    let boxes: Vec<_> = scene.static_elements.iter().map(|e| e.shape).collect();
    let collider = SceneCollider::new(&boxes);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let mut times = Vec::new();
    for object in &scene.objects {
        let mut checker = FeasibilityChecker::new(
            &chain,
            &model,
            &collider,
            scene,
            object,
            PlanTolerances::default(),
        );
        for _ in 0..3000 {
            let cand = random_candidate(&chain, object, &mut rng);
            let out = checker.check(&cand);
            if out.evaluation.is_some() {
                let start = std::time::Instant::now();
                for _ in 0..20 {
                    black_box(checker.check_trajectory(&cand, &out.trajectory));
                }
                times.push(start.elapsed().as_secs_f64() * 1e6 / 20.0);
            }
        }
    }
    times.sort_by(f64::total_cmp);
    eprintln!(
        "feasibility check of every fully decoded plan ({} plans over {} objects): median {:.1} µs, p90 {:.1} µs",
        times.len(),
        scene.objects.len(),
        times[times.len() / 2],
        times[times.len() * 9 / 10]
    );
}

criterion_group!(benches, bench_feasibility, median_over_decoded_plans);
criterion_main!(benches);
