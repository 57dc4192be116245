//! FK and Jacobians of the built-in Panda against pinocchio on example-robot-data's Panda
//! (fixture made by `tools/make_kinematics_fixture.py`).

use mpao_robot::{panda, KinematicsData, SerialChain};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/panda_pinocchio_fk.json");
    serde_json::from_str(text).expect("fixture is valid JSON")
}

fn as_vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn check_chain(chain: &SerialChain, link: &str, samples: &[Value]) -> (f64, f64) {
    let mut data = KinematicsData::new(chain);
    let (mut worst_pose, mut worst_jac) = (0.0f64, 0.0f64);
    for sample in samples {
        let q = as_vec(&sample["q"]);
        let reference = &sample["frames"][link];
        chain.fk_and_jacobian(&mut data, &q);
        let t = as_vec(&reference["translation"]);
        for k in 0..3 {
            worst_pose = worst_pose.max((data.tip().translation.vector[k] - t[k]).abs());
            let row = as_vec(&reference["rotation"][k]);
            for c in 0..3 {
                worst_pose = worst_pose.max((data.tip().rotation.matrix()[(k, c)] - row[c]).abs());
            }
        }
        for r in 0..6 {
            let row = as_vec(&reference["jacobian"][r]);
            for c in 0..7 {
                worst_jac = worst_jac.max((data.jacobian()[(r, c)] - row[c]).abs());
            }
        }
    }
    (worst_pose, worst_jac)
}

#[test]
fn fk_and_jacobian_match_pinocchio_for_link8_hand_and_tcp() {
    let fixture = fixture();
    let samples = fixture["samples"].as_array().unwrap();
    assert!(samples.len() >= 200);
    for link in [
        "panda_link1",
        "panda_link4",
        "panda_link7",
        "panda_link8",
        "panda_hand",
        "panda_hand_tcp",
    ] {
        // The full arm's chain with its tip moved, so every fixture Jacobian has 7 columns.
        let chain = panda::chain(panda::TCP_LINK)
            .unwrap()
            .with_tip(link)
            .unwrap();
        let (pose_err, jac_err) = check_chain(&chain, link, samples);
        assert!(pose_err <= 1e-9, "{link}: pose error {pose_err:e}");
        assert!(jac_err <= 1e-9, "{link}: Jacobian error {jac_err:e}");
    }
}

#[test]
fn frame_poses_along_the_chain_match_pinocchio() {
    let fixture = fixture();
    let samples = fixture["samples"].as_array().unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let mut data = KinematicsData::new(&chain);
    for sample in samples.iter().take(50) {
        chain.forward_kinematics(&mut data, &as_vec(&sample["q"]));
        for link in ["panda_link4", "panda_link8", "panda_hand"] {
            let pose = chain.frame_pose(&data, chain.frame_index(link).unwrap());
            let t = as_vec(&sample["frames"][link]["translation"]);
            for k in 0..3 {
                assert!((pose.translation.vector[k] - t[k]).abs() < 1e-9, "{link}");
            }
        }
    }
}

#[test]
fn with_tip_matches_a_chain_built_to_that_tip() {
    let tcp = panda::chain(panda::TCP_LINK).unwrap();
    let link4 = tcp.with_tip("panda_link4").unwrap();
    let direct = panda::chain("panda_link4").unwrap();
    let q = panda::READY;
    let (mut a, mut b) = (KinematicsData::new(&link4), KinematicsData::new(&direct));
    link4.fk_and_jacobian(&mut a, &q);
    direct.fk_and_jacobian(&mut b, &q);
    assert!((a.tip().to_homogeneous() - b.tip().to_homogeneous()).norm() < 1e-15);
    // Joints 5-7 do not move link4: their columns vanish.
    assert_eq!(direct.dof(), 4);
    assert!((a.jacobian().columns(0, 4) - b.jacobian()).norm() < 1e-15);
    assert_eq!(a.jacobian().column(6).norm(), 0.0);
}
