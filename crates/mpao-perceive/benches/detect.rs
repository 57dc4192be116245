//! The detectors on one 320 × 240 frame of a `paper`-preset scene: the geometric one on a drawer
//! and a door; the learned one's network pass, and its whole detection with the detector that
//! `MPAO_DETECTOR=DIR` names (a freshly initialised network otherwise: the same pass, but its
//! mask is noise).

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_perceive::learned::net::DetectNetConfig;
use mpao_perceive::learned::options::DetectOptions;
use mpao_perceive::learned::store::{save_detector, DetectorInfo, FORMAT};
use mpao_perceive::learned::LearnedDetector;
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
        if articulation == ArticulationType::Prismatic {
            let learned = learned_detector();
            c.bench_function("detect_learned_network_320x240", |b| {
                b.iter(|| black_box(learned.output(&frame, view.handle_pixel).width))
            });
            c.bench_function("detect_learned_320x240_drawer", |b| {
                b.iter(|| black_box(learned.detect(&frame, view.handle_pixel, "d").is_ok()))
            });
        }
    }
}

/// The detector `MPAO_DETECTOR` names, or a freshly initialised one written to a temporary
/// directory.
fn learned_detector() -> LearnedDetector {
    if let Ok(dir) = std::env::var("MPAO_DETECTOR") {
        return LearnedDetector::load(std::path::Path::new(&dir)).expect("MPAO_DETECTOR");
    }
    let config = DetectNetConfig::default();
    let dir = std::env::temp_dir().join(format!("mpao-bench-detector-{}", std::process::id()));
    let info = DetectorInfo {
        format: FORMAT.into(),
        config,
        options: DetectOptions::default(),
        world_hash: "untrained".into(),
        metrics: Vec::new(),
    };
    save_detector(&dir, &config.init(&burn::tensor::Device::flex()), &info).expect("writing");
    LearnedDetector::load(&dir).expect("loading")
}

criterion_group!(benches, bench_detect);
criterion_main!(benches);
