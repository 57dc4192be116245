//! The geometric detector on one 320 × 240 frame of a `paper`-preset scene: a drawer and a door.

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_perceive::{geometric, Frame};
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::ArticulationType;
use std::hint::black_box;

fn bench_detect(c: &mut Criterion) {
    let world = generate_world(Preset::Paper, 0);
    let scene = &world.scenes[3];
    let rs = RenderScene::new(scene);
    for (name, articulation) in [
        (
            "detect_geometric_320x240_drawer",
            ArticulationType::Prismatic,
        ),
        (
            "detect_geometric_320x240_door",
            ArticulationType::VerticalHinge,
        ),
    ] {
        let index = scene
            .objects
            .iter()
            .position(|o| o.articulation == articulation)
            .expect("an object of the type");
        let view = sample_views(scene, &rs, index, 1, 0, ViewSettings::default())
            .pop()
            .expect("a view");
        let frame = Frame::of_view(&view);
        c.bench_function(name, |b| {
            b.iter(|| black_box(geometric::detect(&frame, view.handle_pixel, "d").is_ok()))
        });
    }
}

criterion_group!(benches, bench_detect);
criterion_main!(benches);
