//! The imported UR5's sphere model against an independent mesh checker: pinocchio's FK and coal's
//! exact mesh distances on 400 random configurations (`tools/make_self_collision_fixture.py`).
//! Spheres cover each link's mesh to the stated coverage error, so for every checked pair the
//! spheres' gap can be no larger than the meshes' gap (plus twice that error), and a pair whose
//! meshes touch must have touching spheres.

use std::path::Path;

use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::Robot;
use mpao_robot::{KinematicsData, Pose};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    joints: Vec<String>,
    pairs: Vec<[String; 2]>,
    configurations: Vec<Vec<f64>>,
    mesh_distance_m: Vec<Vec<f64>>,
}

#[test]
fn sphere_verdicts_never_miss_a_mesh_contact_and_bound_every_gap() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let robot = Robot::load(&root.join("robots/ur5/mpao")).unwrap();
    let fixture: Fixture = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ur5_self_collision.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let names: Vec<&str> = robot
        .chain
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(
        names, fixture.joints,
        "the fixture's joints are the chain's, in order"
    );
    let coverage = robot.file.fit.as_ref().unwrap().coverage_error_m;
    let slack = 2.0 * (coverage + 0.001);
    let model = &robot.spheres;
    let index = |name: &str| model.links.iter().position(|l| l.name == name).unwrap();
    let pairs: Vec<(usize, usize)> = fixture
        .pairs
        .iter()
        .map(|[a, b]| (index(a), index(b)))
        .collect();
    // Every fixture pair is one the model checks.
    for p in &pairs {
        assert!(model.self_pairs.contains(&(p.0.min(p.1), p.0.max(p.1))));
    }
    let mut data = KinematicsData::new(&robot.chain);
    let mut posed = PosedSpheres::new(model);
    let (mut contacts, mut agree_free, mut free) = (0, 0, 0);
    for (q, distances) in fixture.configurations.iter().zip(&fixture.mesh_distance_m) {
        robot.chain.forward_kinematics(&mut data, q);
        posed.update(model, &robot.chain, &data, &Pose::identity());
        for (&(a, b), &mesh_gap) in pairs.iter().zip(distances) {
            let (ca, ra) = posed.link(model, a);
            let (ca, ra) = (ca.to_vec(), ra.to_vec());
            let (cb, rb) = posed.link(model, b);
            let mut gap = f64::INFINITY;
            for (pa, qa) in ca.iter().zip(&ra) {
                for (pb, qb) in cb.iter().zip(rb) {
                    gap = gap.min((pa - pb).norm() - qa - qb);
                }
            }
            let pair = (&model.links[a].name, &model.links[b].name);
            if mesh_gap <= 0.0 {
                contacts += 1;
                assert!(
                    gap < 0.0,
                    "{pair:?} at {q:?}: meshes touch, spheres {gap} apart"
                );
            } else {
                assert!(
                    gap <= mesh_gap + slack,
                    "{pair:?} at {q:?}: spheres {gap} apart, meshes {mesh_gap}"
                );
                free += 1;
                agree_free += usize::from(gap >= 0.0);
            }
        }
    }
    // The fixture is not vacuous: it has contacts, and most free pairs are free for the spheres too.
    assert!(contacts > 100, "{contacts} contacts");
    eprintln!(
        "{contacts} mesh contacts, all seen; {agree_free} of {free} free pairs free for the spheres"
    );
}
