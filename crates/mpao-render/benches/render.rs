//! One 320 × 240 RGB-D view of a `paper`-preset scene.

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_render::rgbd::{render, RenderScene};
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::generate::{generate_world, Preset};
use std::hint::black_box;

fn bench_render(c: &mut Criterion) {
    let world = generate_world(Preset::Paper, 0);
    let scene = &world.scenes[3];
    let rs = RenderScene::new(scene);
    eprintln!("scene {}: {} triangles", scene.id, rs.triangles.len());
    let view = sample_views(scene, &rs, 0, 1, 0, ViewSettings::default())
        .pop()
        .expect("a view");
    c.bench_function("render_rgbd_320x240_paper_scene", |b| {
        b.iter(|| black_box(render(&rs, &view.camera).depth[0]))
    });
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
