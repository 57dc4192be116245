//! FK + Jacobian of the built-in Panda per call.

use criterion::{criterion_group, criterion_main, Criterion};
use mpao_robot::{panda, KinematicsData};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

fn random_configs(n: usize) -> Vec<[f64; 7]> {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    (0..n)
        .map(|_| {
            let mut q = [0.0; 7];
            for (v, j) in q.iter_mut().zip(chain.joints()) {
                *v = rng.random_range(j.lower..=j.upper);
            }
            q
        })
        .collect()
}

fn bench_kinematics(c: &mut Criterion) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut data = KinematicsData::new(&chain);
    let configs = random_configs(1024);
    let mut i = 0;
    c.bench_function("panda_fk_tcp", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            chain.forward_kinematics(&mut data, black_box(&configs[i]));
            black_box(data.tip().translation.x)
        })
    });
    c.bench_function("panda_fk_and_jacobian_tcp", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            chain.fk_and_jacobian(&mut data, black_box(&configs[i]));
            black_box(data.jacobian()[(0, 0)])
        })
    });
}

criterion_group!(benches, bench_kinematics);
fn bench_trig(c: &mut Criterion) {
    let configs = random_configs(1024);
    let mut i = 0;
    c.bench_function("std_sin_cos_x7", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            let mut acc = 0.0;
            for v in black_box(&configs[i]) {
                let (s, c) = v.sin_cos();
                acc += s * c;
            }
            black_box(acc)
        })
    });
}
criterion_group!(trig, bench_trig);
criterion_main!(benches, trig);
