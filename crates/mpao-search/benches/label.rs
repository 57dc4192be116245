//! Labelling all 7040 candidates of one object with every check (2 threads, as the CLI runs).

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_check::SphereModel;
use mpao_robot::panda;
use mpao_search::search::TargetScene;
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
        ..Default::default()
    };
    let scene = world
        .scenes
        .iter()
        .find(|s| s.split == mpao_world::Split::Test)
        .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("label_object_7040_candidates");
    group.sample_size(10);
    for t in ArticulationType::ALL {
        let Some(index) = scene.objects.iter().position(|o| o.articulation == t) else {
            continue;
        };
        let target = TargetScene::new(scene, index);
        let labeler = target.labeler(&chain, &model, &theta);
        group.bench_function(t.as_str(), |b| {
            b.iter(|| black_box(pool.install(|| labeler.label_all()).len()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_label);
criterion_main!(benches);
