//! Real furniture through the real binary (issue 20): hinges whose pivots sit behind or beyond
//! the face edge, and panels that slide sideways or up, are searched with `mpao search`, and every
//! returned plan is checked independently: FK of its trajectory against the handle moved
//! analytically along the part's real motion.

use std::path::{Path, PathBuf};
use std::process::Command;

use mpao_robot::{panda, KinematicsData};
use mpao_search::theta::{random_arm_pool, ThetaSet};
use mpao_world::{
    ArticulatedObject, ArticulationType, Axis, Category, ElementKind, Face, Handle, HingeOffset,
    HingeSide, PartShape, Scene, Split, StaticElement, World,
};
use nalgebra::Vector3;

fn mpao(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mpao"))
        .args(args)
        .output()
        .expect("mpao runs")
}

/// A front facing −x at x = 1.4 (a robot stands at x < 1.4), `width` × `height`, centred at
/// (y, z).
fn front(y: f64, z: f64, width: f64, height: f64) -> Face {
    Face {
        center: Vector3::new(1.4, y, z),
        width,
        height,
        normal: -Vector3::x(),
        up: Vector3::z(),
    }
}

fn object(
    id: &str,
    category: Category,
    articulation: ArticulationType,
    face: Face,
    handle_xy: (f64, f64),
    range: f64,
) -> ArticulatedObject {
    ArticulatedObject {
        id: id.into(),
        category,
        articulation,
        hinge_side: None,
        hinge_offset: None,
        direction: None,
        handle: Handle {
            position: face.point(handle_xy.0, handle_xy.1) + face.normal * 0.03,
            direction: Vector3::z(),
        },
        face,
        axis: None,
        range,
        part: PartShape::Box { depth: 0.02 },
    }
}

/// One piece of furniture per scene (so each is searched beside its own carcass only): a wall
/// cabinet whose hinge pivots 3 cm behind the face, a microwave door opening 120° about a pivot
/// 3.5 cm beyond its edge, a door with an explicit axis 5 cm behind the face, a sliding cabinet
/// door and a window sash sliding up.
fn furniture() -> Vec<ArticulatedObject> {
    let deg = std::f64::consts::PI / 180.0;
    let mut cabinet = object(
        "wall_cabinet",
        Category::WallCabinetDoor,
        ArticulationType::VerticalHinge,
        front(0.0, 1.1, 0.4, 0.6),
        (0.15, -0.2),
        90.0 * deg,
    );
    cabinet.hinge_side = Some(HingeSide::Left);
    cabinet.hinge_offset = Some(HingeOffset {
        behind: 0.03,
        beyond_edge: 0.0,
    });
    let mut microwave = object(
        "microwave",
        Category::MicrowaveDoor,
        ArticulationType::VerticalHinge,
        front(0.0, 1.0, 0.45, 0.3),
        (0.18, 0.0),
        120.0 * deg,
    );
    microwave.hinge_side = Some(HingeSide::Left);
    microwave.hinge_offset = Some(HingeOffset {
        behind: 0.01,
        beyond_edge: 0.035,
    });
    let mut safe = object(
        "safe",
        Category::BaseCabinetDoor,
        ArticulationType::VerticalHinge,
        front(0.0, 0.8, 0.4, 0.5),
        (0.15, 0.0),
        100.0 * deg,
    );
    let hinge_edge = safe.face.point(-0.2, 0.0);
    safe.axis = Some(Axis {
        point: hinge_edge - safe.face.normal * 0.05,
        direction: Vector3::z(),
    });
    let mut sliding_door = object(
        "sliding_door",
        Category::SlidingDoor,
        ArticulationType::Sliding,
        front(0.0, 0.6, 0.5, 0.7),
        (0.2, 0.1),
        0.3,
    );
    sliding_door.direction = Some(-sliding_door.face.right());
    let mut sash = object(
        "window_sash",
        Category::SlidingWindow,
        ArticulationType::Sliding,
        front(0.0, 1.05, 0.6, 0.4),
        (0.0, -0.15),
        0.25,
    );
    sash.direction = Some(Vector3::z());
    vec![cabinet, microwave, safe, sliding_door, sash]
}

fn world_of(objects: Vec<ArticulatedObject>) -> World {
    let scenes = objects
        .into_iter()
        .enumerate()
        .map(|(k, o)| Scene {
            id: format!("f{k}"),
            split: Split::Test,
            rooms: vec![],
            static_elements: vec![
                StaticElement::aligned_box(
                    "floor",
                    ElementKind::Floor,
                    [-1.5, -2.0, -0.05],
                    [2.5, 2.0, 0.0],
                ),
                StaticElement::aligned_box(
                    "carcass",
                    ElementKind::Carcass,
                    [
                        1.42,
                        o.face.center.y - o.face.width / 2.0 - 0.05,
                        o.face.center.z - o.face.height / 2.0 - 0.03,
                    ],
                    [
                        2.0,
                        o.face.center.y + o.face.width / 2.0 + 0.05,
                        o.face.center.z + o.face.height / 2.0 + 0.03,
                    ],
                ),
            ],
            objects: vec![o],
        })
        .collect();
    World {
        preset: "furniture".into(),
        seed: 0,
        scenes,
    }
}

fn temp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("mpao-furniture-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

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
    let objects = furniture();
    mpao_world::io::save_world(&world_of(objects.clone()), &dir).unwrap();
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let theta = ThetaSet {
        arms: random_arm_pool(&chain, 10, 7),
        provenance: "furniture test: 10 random arms".into(),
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
        let mut worst: f64 = 0.0;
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
        }
        assert!(
            worst <= 0.01,
            "{id}: the hand leaves the handle's path by {worst:.4} m"
        );
        // And the plan ends where the real part's full range puts the handle.
        let last: Vec<f64> = verdict["trajectory"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        chain.forward_kinematics(&mut data, &last);
        let end = (scene_from_base * data.tip()).translation.vector;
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
    for id in ["wall_cabinet", "sliding_door", "window_sash"] {
        assert!(found.contains(&id), "no plan for {id}: planned {planned:?}");
    }
    eprintln!("planned and verified by FK: {planned:?}");
}

#[test]
fn issue_20_a_prismatic_part_with_an_axis_is_refused_naming_it() {
    let mut drawer = object(
        "drawer",
        Category::Drawer,
        ArticulationType::Prismatic,
        front(0.0, 0.7, 0.5, 0.2),
        (0.0, 0.0),
        0.3,
    );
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
