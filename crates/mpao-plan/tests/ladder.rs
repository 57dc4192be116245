//! The ladder planner against closed-form cases: a drawer and a door in front of their own
//! carcass that it must solve, the same door behind a wall and a drawer far above any mount
//! height that it must not, and the same plan whatever the run.

use std::time::Duration;

use mpao_check::Robot;
use mpao_plan::ladder::{plan_objects, LadderFailure, LadderResult, LadderSettings};
use mpao_search::search::fixed_order;
use mpao_search::theta::{random_arm_pool, ThetaSet, ARMS};
use mpao_world::articulation::{ArticulationType, HingeSide};
use mpao_world::category::Category;
use mpao_world::furniture::world_of;
use mpao_world::object::{ArticulatedObject, Face, Handle, PartShape};
use mpao_world::scene::{ElementKind, StaticElement, World};
use nalgebra::Vector3;

/// A front facing −x at x = 1.4, centred at height `z`, its handle 3 cm proud at `handle_y` (m
/// right of the centre, seen from the robot).
fn front_object(id: &str, articulation: ArticulationType, z: f64, range: f64) -> ArticulatedObject {
    let face = Face {
        center: Vector3::new(1.4, 0.0, z),
        width: 0.45,
        height: 0.3,
        normal: -Vector3::x(),
        up: Vector3::z(),
    };
    let (category, handle_x, hinge_side) = match articulation {
        ArticulationType::VerticalHinge => (Category::BaseCabinetDoor, 0.17, Some(HingeSide::Left)),
        _ => (Category::Drawer, 0.0, None),
    };
    ArticulatedObject {
        id: id.into(),
        category,
        articulation,
        hinge_side,
        hinge_offset: None,
        direction: None,
        handle: Handle {
            position: face.point(handle_x, 0.0) + face.normal * 0.03,
            direction: if hinge_side.is_some() {
                Vector3::z()
            } else {
                face.right()
            },
        },
        face,
        axis: None,
        range,
        part: PartShape::Box { depth: 0.02 },
    }
}

fn plan(world: &World) -> Vec<LadderResult> {
    let robot = Robot::panda().unwrap();
    let theta = ThetaSet {
        arms: random_arm_pool(&robot.chain, ARMS, 0),
        provenance: "test: ten random arms".into(),
        ..ThetaSet::default()
    };
    let objects: Vec<(usize, usize)> = (0..world.scenes.len()).map(|s| (s, 0)).collect();
    let settings = LadderSettings {
        budget: Duration::from_secs(120),
        ..LadderSettings::default()
    };
    plan_objects(
        &robot,
        world,
        &objects,
        &theta,
        &fixed_order(0),
        &settings,
        &|| {},
    )
}

#[test]
fn free_drawer_and_door_are_solved_and_blocked_or_unreachable_ones_are_not() {
    let deg = std::f64::consts::PI / 180.0;
    let drawer = front_object("drawer", ArticulationType::Prismatic, 0.8, 0.3);
    let door = front_object("door", ArticulationType::VerticalHinge, 0.9, 90.0 * deg);
    let high = front_object("high_drawer", ArticulationType::Prismatic, 3.6, 0.3);
    let mut world = world_of(vec![drawer, door.clone(), high, door]);
    // The last door stands behind a wall from floor to 2.5 m, 20 cm thick, across the whole
    // grid, 40 cm in front of its face: no base stands between, and no arm reaches through.
    world.scenes[3]
        .static_elements
        .push(StaticElement::aligned_box(
            "wall",
            ElementKind::Wall,
            [0.8, -2.0, 0.0],
            [1.0, 2.0, 2.5],
        ));
    let results = plan(&world);
    let [drawer, door, high, walled] = &results[..] else {
        panic!("four results")
    };

    for solved in [drawer, door] {
        assert!(solved.solved, "{}: {:?}", solved.object, solved.failure);
        assert_eq!(solved.failure, None);
        assert!(solved.max_translation_deviation_m.unwrap() <= 0.01);
        assert!(solved.max_rotation_deviation_rad.unwrap() <= 0.01);
        let dof = 7;
        assert_eq!(solved.trajectory.len(), solved.rungs * dof);
        assert_eq!(solved.rungs, 9 * 3 + 1);
        let base = solved.base.as_ref().unwrap();
        assert_eq!(&base.arm[..], &solved.trajectory[..dof]);
    }
    assert!(!high.solved);
    assert_eq!(high.failure, Some(LadderFailure::OutOfReach), "{high:?}");
    assert_eq!(high.bases_tried, 0);
    assert!(!walled.solved);
    assert!(walled.trajectory.is_empty());
    assert!(
        matches!(
            walled.failure,
            Some(
                LadderFailure::Collision
                    | LadderFailure::Chord
                    | LadderFailure::OutOfReach
                    | LadderFailure::BasePlacement
            )
        ),
        "{walled:?}"
    );
}

#[test]
fn the_same_objects_give_the_same_plans_on_any_thread_count() {
    let drawer = front_object("drawer", ArticulationType::Prismatic, 0.6, 0.25);
    let world = world_of(vec![drawer.clone(), drawer]);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| plan(&world));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| plan(&world));
    assert!(one[0].solved);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(a.base, b.base);
    }
}
