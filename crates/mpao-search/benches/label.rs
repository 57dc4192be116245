//! Labelling all 7040 candidates of one object with every check (2 threads, as the CLI runs).

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_check::SphereModel;
use mpao_robot::panda;
use mpao_search::label::ObjectLabeler;
use mpao_search::search::scene_collider;
use mpao_search::theta::{random_arm_pool, ThetaSet};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::ArticulationType;
use std::hint::black_box;

fn bench_label(c: &mut Criterion) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Paper, 0);
    let theta = ThetaSet {
        arms: random_arm_pool(&chain, 10, 0),
        provenance: "bench".into(),
    };
    let scene = world
        .scenes
        .iter()
        .find(|s| s.split == mpao_world::Split::Test)
        .unwrap();
    let collider = scene_collider(scene);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("label_object_7040_candidates");
    group.sample_size(10);
    for t in ArticulationType::ALL {
        let Some(object) = scene.objects.iter().find(|o| o.articulation == t) else {
            continue;
        };
        let labeler = ObjectLabeler::new(&chain, &model, &collider, scene, object, &theta);
        group.bench_function(t.as_str(), |b| {
            b.iter(|| black_box(pool.install(|| labeler.label_all()).len()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_label);
criterion_main!(benches);
