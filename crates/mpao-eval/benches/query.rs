//! One MPAO query's parts on a `paper` test scene: the network's forward pass on one 160 × 120
//! image (random weights cost the same as trained ones), the partial observation from the
//! view's depth image, and decoding + checking the first 10 candidates of an order.

use burn::module::Module;
use burn::tensor::Device;
use criterion::{criterion_group, criterion_main, Criterion};
use mpao_check::SphereModel;
use mpao_query::observation::{first_passing_plan, Observation};
use mpao_rank::data::input_of_view;
use mpao_rank::model::RankNetConfig;
use mpao_rank::train::evaluate;
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_robot::panda;
use mpao_search::search::fixed_order;
use mpao_search::theta::{random_arm_pool, ThetaSet, SIZE};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::Split;
use std::hint::black_box;

fn bench_query(c: &mut Criterion) {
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
        .find(|s| s.split == Split::Test)
        .unwrap();
    let views = sample_views(
        scene,
        &RenderScene::new(scene),
        0,
        1,
        0,
        ViewSettings::default(),
    );
    let view = &views[0];
    let config = RankNetConfig::cpu_default();
    let device = Device::flex();
    let net = config.init(&device).valid();
    let sample = mpao_rank::data::Sample {
        object: String::new(),
        articulation: scene.objects[0].articulation,
        image: input_of_view(view, &config),
        labels: vec![0; SIZE],
    };
    let mut group = c.benchmark_group("mpao_query");
    group.sample_size(20);
    group.bench_function("forward_resnet18_w16_160x120", |b| {
        b.iter(|| {
            black_box(
                evaluate(&net, &config, std::slice::from_ref(&sample), 1, &device)
                    .0
                    .len(),
            )
        })
    });
    group.bench_function("partial_observation", |b| {
        b.iter(|| {
            black_box(
                Observation::from_view(scene, 0, view)
                    .scene
                    .static_elements
                    .len(),
            )
        })
    });
    // The base support's share of an observation, on a view that shows a counter top (object
    // 0's view, a fridge door, shows no horizontal surface from above).
    let drawer_view = &sample_views(
        scene,
        &RenderScene::new(scene),
        1,
        1,
        0,
        ViewSettings::default(),
    )[0];
    let points = mpao_query::observation::query_points(scene, 1, drawer_view);
    let support_boxes = points.base_support().len();
    group.bench_function("base_support", |b| {
        b.iter(|| black_box(points.base_support().len()))
    });
    let observation = Observation::from_view(scene, 0, view);
    let order = fixed_order(0);
    let labeler = observation.labeler(&chain, &model, 0, &theta);
    group.bench_function("decode_and_check_10_candidates", |b| {
        b.iter(|| black_box(first_passing_plan(&labeler, &order, 10).1))
    });
    group.finish();
    eprintln!(
        "partial observation of {}: {} boxes; base support of {}: {} boxes",
        scene.objects[0].id,
        observation.scene.static_elements.len(),
        scene.objects[1].id,
        support_boxes
    );
}

criterion_group!(benches, bench_query);
criterion_main!(benches);
