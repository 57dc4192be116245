//! Real furniture through the real binary (issue 20): hinges whose pivots sit behind or beyond
//! the face edge, and panels that slide sideways or up, are searched with `mpao search`, and every
//! returned plan is checked independently: FK of its trajectory against the handle moved
//! analytically along the part's real motion.

use mpao_robot::{panda, KinematicsData};
use mpao_search::theta::{random_arm_pool, ThetaSet};
use mpao_world::furniture::{pieces, world_of};
use mpao_world::{ArticulatedObject, ArticulationType, Axis, Category};
use nalgebra::Vector3;

mod common;

use common::{mpao, temp};

/// Distance from `p` to the handle's path over the object's range (dense samples of the motion).
fn distance_to_handle_path(object: &ArticulatedObject, p: &Vector3<f64>) -> f64 {
    (0..=4000)
        .map(|k| {
            let s = object.range * f64::from(k) / 4000.0;
            let h = object
                .part_motion(s)
                .transform_point(&object.handle.position.into())
                .coords;
            (h - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn issue_20_hinges_behind_the_face_and_sliding_panels_are_planned_along_their_real_motion() {
    let dir = temp("world");
    let objects = pieces();
    mpao_world::io::save_world(&world_of(objects.clone()), &dir).unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let theta = ThetaSet {
        arms: random_arm_pool(&chain, 10, 7),
        provenance: "furniture test: 10 random arms".into(),
        ..Default::default()
    };
    theta.write(&dir.join("theta.json")).unwrap();
    let out = mpao(&[
        "search",
        "--world",
        dir.to_str().unwrap(),
        "--split",
        "test",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let results = report["objects"].as_array().expect("per-object results");
    let mut data = KinematicsData::new(&chain);
    let mut planned = Vec::new();
    for result in results {
        let id = result["object"].as_str().unwrap();
        let Some(index) = result["found"].as_u64() else {
            continue;
        };
        let object = objects.iter().find(|o| o.id == id).unwrap();
        let candidate = theta.candidate(object, index as usize);
        let arm: Vec<String> = candidate.arm.iter().map(|v| v.to_string()).collect();
        let check = mpao(&[
            "check",
            "--world",
            dir.to_str().unwrap(),
            "--object",
            id,
            "--base",
            &format!("{},{},{}", candidate.x, candidate.y, candidate.height),
            "--yaw",
            &candidate.yaw.to_string(),
            "--arm",
            &arm.join(","),
            "--json",
        ]);
        assert!(
            check.status.success(),
            "{}",
            String::from_utf8_lossy(&check.stderr)
        );
        let verdict: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        assert_eq!(verdict["feasible"], true, "{id}: {verdict}");
        // Independently of the checker: every state's hand on the real handle's path.
        let scene_from_base = candidate.scene_from_base();
        let (mut worst, mut end): (f64, Option<Vector3<f64>>) = (0.0, None);
        for q in verdict["trajectory"].as_array().unwrap() {
            let q: Vec<f64> = q
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            chain.forward_kinematics(&mut data, &q);
            let tcp = (scene_from_base * data.tip()).translation.vector;
            worst = worst.max(distance_to_handle_path(object, &tcp));
            end = Some(tcp);
        }
        assert!(
            worst <= 0.01,
            "{id}: the hand leaves the handle's path by {worst:.4} m"
        );
        // And the plan ends where the real part's full range puts the handle.
        let end = end.expect("a feasible plan has states");
        let goal = object
            .part_motion(object.range)
            .transform_point(&object.handle.position.into())
            .coords;
        assert!(
            (end - goal).norm() <= 0.01,
            "{id}: ends {:.4} m from the opened handle",
            (end - goal).norm()
        );
        planned.push((id.to_string(), worst));
    }
    let found: Vec<&str> = planned.iter().map(|(id, _)| id.as_str()).collect();
    for id in [
        "wall_cabinet",
        "microwave",
        "safe",
        "sliding_door",
        "window_sash",
    ] {
        assert!(found.contains(&id), "no plan for {id}: planned {planned:?}");
    }
    eprintln!("planned and verified by FK: {planned:?}");
}

#[test]
fn issue_20_a_prismatic_part_with_an_axis_is_refused_naming_it() {
    let mut drawer = pieces()[3].clone();
    drawer.id = "drawer".into();
    drawer.category = Category::Drawer;
    drawer.articulation = ArticulationType::Prismatic;
    drawer.direction = None;
    drawer.axis = Some(Axis {
        point: drawer.face.center,
        direction: Vector3::y(),
    });
    let dir = temp("prismatic-axis");
    mpao_world::io::save_world(&world_of(vec![drawer.clone()]), &dir).unwrap();
    let out = mpao(&["world", "stats", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("objects[0].axis") && err.contains("\"sliding\""),
        "{err}"
    );
    // A pull 60° off the normal, or a slide that leaves the face plane, is refused too.
    drawer.axis = None;
    drawer.direction = Some(Vector3::new(-0.5, 0.866, 0.0).normalize());
    let dir = temp("prismatic-oblique");
    mpao_world::io::save_world(&world_of(vec![drawer.clone()]), &dir).unwrap();
    let err = String::from_utf8_lossy(&mpao(&["world", "stats", dir.to_str().unwrap()]).stderr)
        .into_owned();
    assert!(
        err.contains("objects[0].direction") && err.contains("from the face normal"),
        "{err}"
    );
    let mut sash = drawer;
    sash.category = Category::SlidingWindow;
    sash.articulation = ArticulationType::Sliding;
    sash.direction = Some(Vector3::new(-0.5, 0.0, 0.866).normalize());
    let dir = temp("sliding-oblique");
    mpao_world::io::save_world(&world_of(vec![sash]), &dir).unwrap();
    let err = String::from_utf8_lossy(&mpao(&["world", "stats", dir.to_str().unwrap()]).stderr)
        .into_owned();
    assert!(err.contains("leaves the face plane by 30.0°"), "{err}");
}
