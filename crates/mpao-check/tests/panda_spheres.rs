//! The Panda sphere model against its collision meshes and against coal's mesh verdicts.

use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::SphereModel;
use mpao_robot::pose::Pose;
use mpao_robot::{panda, KinematicsData};
use nalgebra::Vector3;
use serde_json::Value;

/// Triangles of a binary STL file.
fn read_stl(path: &str) -> Vec<[Vector3<f64>; 3]> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    (0..n)
        .map(|i| {
            let base = 84 + i * 50 + 12;
            let f = |k: usize| {
                f32::from_le_bytes(bytes[base + 4 * k..base + 4 * k + 4].try_into().unwrap()) as f64
            };
            [
                Vector3::new(f(0), f(1), f(2)),
                Vector3::new(f(3), f(4), f(5)),
                Vector3::new(f(6), f(7), f(8)),
            ]
        })
        .collect()
}

/// Points on every triangle: vertices and a barycentric lattice (spacing ≤ ~5 mm on these meshes).
fn surface_points(tris: &[[Vector3<f64>; 3]]) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    for [a, b, c] in tris {
        let n = 8;
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                out.push(a + (b - a) * u + (c - a) * v);
            }
        }
    }
    out
}

fn mesh_volume(tris: &[[Vector3<f64>; 3]]) -> f64 {
    tris.iter()
        .map(|[a, b, c]| a.dot(&b.cross(c)))
        .sum::<f64>()
        .abs()
        / 6.0
}

#[test]
fn spheres_cover_every_collision_mesh_to_one_centimetre_and_are_not_grossly_fat() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda_collision");
    let mut report = Vec::new();
    for link in &model.links {
        let Some(file) = link
            .name
            .strip_prefix("panda_")
            .filter(|n| !n.ends_with("finger"))
        else {
            continue;
        };
        let tris = read_stl(&format!("{dir}/{file}.stl"));
        let mut worst = f64::NEG_INFINITY;
        for p in surface_points(&tris) {
            let outside = link
                .centers
                .iter()
                .zip(&link.radii)
                .map(|(c, r)| (p - c).norm() - r)
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(outside);
        }
        assert!(
            worst <= 0.01,
            "{}: a mesh point is {worst:.4} m outside the spheres",
            link.name
        );
        // Volume of the sphere union by a deterministic lattice count, against the mesh's.
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for (c, r) in link.centers.iter().zip(&link.radii) {
            lo = lo.inf(&(c - Vector3::repeat(*r)));
            hi = hi.sup(&(c + Vector3::repeat(*r)));
        }
        let step = 0.004;
        let mut inside = 0usize;
        let mut x = lo.x;
        while x < hi.x {
            let mut y = lo.y;
            while y < hi.y {
                let mut z = lo.z;
                while z < hi.z {
                    let p = Vector3::new(x, y, z);
                    inside += usize::from(
                        link.centers
                            .iter()
                            .zip(&link.radii)
                            .any(|(c, r)| (p - c).norm_squared() <= r * r),
                    );
                    z += step;
                }
                y += step;
            }
            x += step;
        }
        let ratio = inside as f64 * step.powi(3) / mesh_volume(&tris);
        report.push(format!(
            "{}: {} spheres, worst {:.4} m outside, union/mesh volume {ratio:.2}",
            link.name,
            link.radii.len(),
            worst
        ));
        assert!(
            ratio < 2.5,
            "{}: union is {ratio:.2}× the mesh volume",
            link.name
        );
    }
    eprintln!("{}", report.join("\n"));
    assert!(model.sphere_count() >= 40, "{}", model.sphere_count());
}

#[test]
fn self_collision_verdicts_agree_with_coal_on_the_meshes() {
    let fixture: Value =
        serde_json::from_str(include_str!("fixtures/panda_self_collision_coal.json")).unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    // The same enabled pairs as the fixture's SRDF-filtered geometry model.
    assert_eq!(
        fixture["enabled_pairs"].as_array().unwrap().len(),
        model.self_pairs.len()
    );
    let mut data = KinematicsData::new(&chain);
    let mut posed = PosedSpheres::new(&model);
    let samples = fixture["samples"].as_array().unwrap();
    let (mut agree, mut missed_deep) = (0, Vec::new());
    let (mut sphere_only, mut mesh_only) = (0, 0);
    for s in samples {
        let q: Vec<f64> = s["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        chain.forward_kinematics(&mut data, &q);
        posed.update(&model, &chain, &data, &Pose::identity());
        let spheres = posed.self_collision(&model).is_some();
        let mesh = s["collides"].as_bool().unwrap();
        if spheres == mesh {
            agree += 1;
        } else if spheres {
            sphere_only += 1;
        } else {
            mesh_only += 1;
            if s["max_penetration_m"].as_f64().unwrap() > 0.01 {
                missed_deep.push(s["pairs"].clone());
            }
        }
    }
    let rate = agree as f64 / samples.len() as f64;
    eprintln!("self-collision agreement with coal: {agree}/{} ({:.1}%), spheres-only {sphere_only}, mesh-only {mesh_only}", samples.len(), 100.0 * rate);
    assert!(samples.len() >= 2000);
    assert!(rate >= 0.98, "agreement {rate:.3}");
    assert!(
        missed_deep.is_empty(),
        "free verdicts where meshes penetrate > 1 cm: {missed_deep:?}"
    );
}

#[test]
fn skipping_pairs_by_their_clearance_gives_the_verdicts_of_fresh_checks() {
    use rand::{Rng, SeedableRng};
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let mut data = KinematicsData::new(&chain);
    let (mut kept, mut fresh) = (PosedSpheres::new(&model), PosedSpheres::new(&model));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (mut colliding, mut states) = (0, 0);
    // Straight joint-space walks of ≤ 0.01 rad steps, as densified plans move, from random
    // configurations into random self-colliding ones. (The test fails when the skip is 6 cm too
    // optimistic; 3 cm hides in the capsules' slack over the spheres.)
    for _ in 0..150 {
        let draw = |rng: &mut rand_chacha::ChaCha8Rng| -> Vec<f64> {
            chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect()
        };
        let from = draw(&mut rng);
        let to = loop {
            let q = draw(&mut rng);
            chain.forward_kinematics(&mut data, &q);
            fresh.forget_clearances();
            fresh.place_bounds(&model, &data, &Pose::identity());
            if fresh.self_collision(&model).is_some() {
                break q;
            }
        };
        let steps = from
            .iter()
            .zip(&to)
            .map(|(a, b)| ((b - a).abs() / 0.01).ceil() as usize)
            .max()
            .unwrap();
        kept.forget_clearances();
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let q: Vec<f64> = from.iter().zip(&to).map(|(a, b)| a + (b - a) * t).collect();
            chain.forward_kinematics(&mut data, &q);
            kept.place_bounds(&model, &data, &Pose::identity());
            fresh.forget_clearances();
            fresh.place_bounds(&model, &data, &Pose::identity());
            let verdict = fresh.self_collision(&model);
            assert_eq!(kept.self_collision(&model), verdict, "walk state {s}");
            colliding += usize::from(verdict.is_some());
            states += 1;
        }
    }
    assert!(
        colliding > states / 20 && colliding < states / 2,
        "{colliding} of {states} states collide"
    );
}
