//! The feasibility check on hand-built cases: a plan through a wall, a plan whose interpolation
//! leaves the path by 2 cm, and plans hitting the opening door; and feasible plans in generated scenes.

use mpao_check::feasibility::CandidateFailure;
use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::{Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::{IkParams, IkSolver, PlanFailure, PlanTolerances, StateViolation};
use mpao_robot::{panda, KinematicsData, SerialChain};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{
    ArticulatedObject, ArticulationType, Category, ElementKind, Face, Handle, HingeSide,
    OrientedBox, PartShape, Scene, Split, StaticElement,
};
use nalgebra::{Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};

/// A cabinet against the wall at x = 2, its front at x = 1.4 facing −x, with one front.
fn cabinet_scene(object: ArticulatedObject, extra: Vec<StaticElement>) -> Scene {
    let mut static_elements = vec![
        StaticElement::aligned_box(
            "floor",
            ElementKind::Floor,
            [-1.0, -2.0, -0.05],
            [2.2, 2.0, 0.0],
        ),
        StaticElement::aligned_box(
            "cabinet",
            ElementKind::Carcass,
            [1.42, -0.6, 0.0],
            [2.0, 0.6, 0.86],
        ),
    ];
    static_elements.extend(extra);
    Scene {
        id: "t".into(),
        split: Split::Test,
        rooms: vec![],
        static_elements,
        objects: vec![object],
    }
}

fn drawer() -> ArticulatedObject {
    let face = Face {
        center: Vector3::new(1.44, 0.0, 0.7),
        width: 0.5,
        height: 0.2,
        normal: -Vector3::x(),
        up: Vector3::z(),
    };
    ArticulatedObject {
        id: "t_o000".into(),
        category: Category::Drawer,
        articulation: ArticulationType::Prismatic,
        hinge_side: None,
        hinge_offset: None,
        direction: None,
        handle: Handle {
            position: face.center + face.normal * 0.035 + Vector3::z() * 0.04,
            direction: face.right(),
        },
        face,
        axis: None,
        range: 0.35,
        part: PartShape::Box { depth: 0.45 },
    }
}

fn door() -> ArticulatedObject {
    let face = Face {
        center: Vector3::new(1.44, 0.0, 0.45),
        width: 0.45,
        height: 0.7,
        normal: -Vector3::x(),
        up: Vector3::z(),
    };
    ArticulatedObject {
        id: "t_o000".into(),
        category: Category::BaseCabinetDoor,
        articulation: ArticulationType::VerticalHinge,
        hinge_side: Some(HingeSide::Left),
        hinge_offset: None,
        direction: None,
        handle: Handle {
            position: face.point(0.17, 0.25) + face.normal * 0.035,
            direction: Vector3::z(),
        },
        face,
        axis: None,
        range: std::f64::consts::FRAC_PI_2,
        part: PartShape::Box { depth: 0.019 },
    }
}

fn static_boxes(scene: &Scene) -> Vec<OrientedBox> {
    scene.static_elements.iter().map(|e| e.shape).collect()
}

/// Random candidates in front of the object, mount heights from the paper's four.
fn random_candidate<R: Rng>(
    chain: &SerialChain,
    object: &ArticulatedObject,
    rng: &mut R,
) -> Candidate {
    let h = object.handle.position;
    let n = object.face.normal;
    let side = Vector3::new(-n.y, n.x, 0.0);
    let p = h + n * rng.random_range(0.45..1.1) + side * rng.random_range(-0.6..0.6);
    let height = [0.25, 0.5, 1.0, 1.5][rng.random_range(0..4)];
    let arm = chain
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect();
    Candidate::facing(object, p.x, p.y, height, arm)
}

fn first_feasible(
    chain: &SerialChain,
    model: &SphereModel,
    scene: &Scene,
    tries: usize,
    seed: u64,
) -> Option<(Candidate, Vec<f64>)> {
    let collider = SceneCollider::new(&static_boxes(scene));
    let object = &scene.objects[0];
    let mut checker = FeasibilityChecker::new(
        chain,
        model,
        &collider,
        scene,
        object,
        PlanTolerances::default(),
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..tries).find_map(|_| {
        let c = random_candidate(chain, object, &mut rng);
        let out = checker.check(&c);
        out.is_feasible().then_some((c, out.trajectory))
    })
}

/// The Panda, its spheres, the drawer cabinet and the first feasible plan of seeded random
/// candidates for it.
fn feasible_drawer_plan() -> (SerialChain, SphereModel, Scene, Candidate, Vec<f64>) {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let scene = cabinet_scene(drawer(), vec![]);
    let (candidate, trajectory) =
        first_feasible(&chain, &model, &scene, 4000, 1).expect("a feasible drawer plan exists");
    (chain, model, scene, candidate, trajectory)
}

/// Where link 4 (the forearm) is at the middle state of `trajectory` (scene frame).
fn link4_at_middle_state(
    chain: &SerialChain,
    model: &SphereModel,
    candidate: &Candidate,
    trajectory: &[f64],
) -> Vector3<f64> {
    let mut data = KinematicsData::new(chain);
    let mid = trajectory.len() / 7 / 2;
    chain.forward_kinematics(&mut data, &trajectory[mid * 7..mid * 7 + 7]);
    let mut posed = PosedSpheres::new(model);
    posed.update(model, chain, &data, &candidate.scene_from_base());
    let link4 = model
        .links
        .iter()
        .position(|l| l.name == "panda_link4")
        .unwrap();
    posed.bound(link4).0
}

#[test]
fn a_plan_through_a_wall_fails_as_a_scene_collision() {
    let (chain, model, scene, candidate, trajectory) = feasible_drawer_plan();
    // Put a 12 cm block where link 4 is at the middle state.
    let c = link4_at_middle_state(&chain, &model, &candidate, &trajectory);
    let wall = StaticElement::aligned_box(
        "wall",
        ElementKind::Wall,
        [c.x - 0.06, c.y - 0.06, c.z - 0.06],
        [c.x + 0.06, c.y + 0.06, c.z + 0.06],
    );
    let blocked = cabinet_scene(drawer(), vec![wall]);
    let collider = SceneCollider::new(&static_boxes(&blocked));
    let mut checker = FeasibilityChecker::new(
        &chain,
        &model,
        &collider,
        &blocked,
        &blocked.objects[0],
        PlanTolerances::default(),
    );
    let out = checker.check_trajectory(&candidate, &trajectory);
    assert!(
        matches!(
            out.failure,
            Some(CandidateFailure::Plan(PlanFailure::InvalidState {
                violation: StateViolation::SceneCollision,
                ..
            }))
        ),
        "{:?}",
        out.failure
    );
    // And the unblocked scene still accepts the very same trajectory.
    let collider = SceneCollider::new(&static_boxes(&scene));
    let mut checker = FeasibilityChecker::new(
        &chain,
        &model,
        &collider,
        &scene,
        &scene.objects[0],
        PlanTolerances::default(),
    );
    assert!(checker
        .check_trajectory(&candidate, &trajectory)
        .is_feasible());
}

#[test]
fn interpolation_leaving_the_path_by_two_centimetres_fails_with_that_deviation() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let scene = cabinet_scene(drawer(), vec![]);
    let (candidate, trajectory) =
        first_feasible(&chain, &model, &scene, 4000, 2).expect("a feasible drawer plan exists");
    // Re-solve waypoint 5 for a pose 2 cm above the drawer's line (in the base frame).
    let base_from_scene = candidate.scene_from_base().inverse();
    let object = &scene.objects[0];
    let lifted = Translation3::new(0.0, 0.0, 0.02) * object.waypoints(10)[5];
    let mut solver = IkSolver::new(&chain, IkParams::default());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    // The state at waypoint 5: SeqIK keeps (states − 1) / 9 states per waypoint interval.
    let at5 = 5 * (trajectory.len() / 7 - 1) / 9 * 7;
    let report = solver.solve(
        &(base_from_scene * lifted),
        &trajectory[at5..at5 + 7],
        &mut rng,
    );
    assert!(report.converged());
    let mut bent = trajectory.clone();
    bent[at5..at5 + 7].copy_from_slice(solver.solution());
    let collider = SceneCollider::new(&static_boxes(&scene));
    let mut checker = FeasibilityChecker::new(
        &chain,
        &model,
        &collider,
        &scene,
        object,
        PlanTolerances::default(),
    );
    checker.set_exhaustive(true);
    let out = checker.check_trajectory(&candidate, &bent);
    let eval = out.evaluation.unwrap();
    assert!(
        matches!(
            out.failure,
            Some(CandidateFailure::Plan(PlanFailure::PathDeviation { .. }))
        ),
        "{:?}",
        out.failure
    );
    assert!(
        (eval.max_translation_deviation - 0.02).abs() < 0.002,
        "{eval:?}"
    );
}

#[test]
fn plans_hitting_the_opening_door_fail_as_moving_part_collisions() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let scene = cabinet_scene(door(), vec![]);
    let object = &scene.objects[0];
    let collider = SceneCollider::new(&static_boxes(&scene));
    // Loose path tolerances let more plans reach the collision checks; the verdict under test
    // is the door's.
    let loose = PlanTolerances {
        path_translation: 0.05,
        path_rotation: 0.05,
        ..PlanTolerances::default()
    };
    let mut checker = FeasibilityChecker::new(&chain, &model, &collider, &scene, object, loose);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut confirmed = 0;
    for _ in 0..50_000 {
        // Stand on the hinge side (+y), where the opening door swings toward the arm.
        let arm = chain
            .joints()
            .iter()
            .map(|j| rng.random_range(j.lower..=j.upper))
            .collect();
        let candidate = Candidate::facing(
            object,
            rng.random_range(0.6..1.2),
            rng.random_range(0.1..0.8),
            [0.25, 0.5][rng.random_range(0..2)],
            arm,
        );
        let out = checker.check(&candidate);
        let Some(CandidateFailure::Plan(PlanFailure::InvalidState {
            state,
            violation: StateViolation::MovingPartCollision,
        })) = out.failure
        else {
            continue;
        };
        // Independent confirmation: rebuild the failing state and test the door slab against
        // every non-finger sphere by brute force, with the door placed from the object directly.
        let dense = mpao_decode::densify::densify_joint_path(&out.trajectory, 7, 0.01);
        let q = &dense[state * 7..state * 7 + 7];
        let mut data = KinematicsData::new(&chain);
        chain.forward_kinematics(&mut data, q);
        let scene_from_tcp = candidate.scene_from_base() * data.tip();
        let angle = mpao_check::task::scene_task_path(object)
            .deviation(&scene_from_tcp)
            .parameter;
        let door_from_scene = (object.part_motion(angle) * object.scene_from_face()).inverse();
        let mut posed = PosedSpheres::new(&model);
        posed.update(&model, &chain, &data, &candidate.scene_from_base());
        let hit = model
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| !l.touches_part)
            .any(|(i, _)| {
                let (centers, radii) = posed.link(&model, i);
                centers.iter().zip(radii).any(|(c, r)| {
                    let p = door_from_scene.transform_point(&(*c).into());
                    let d = Vector3::new(
                        (p.x.abs() - 0.225).max(0.0),
                        (p.y.abs() - 0.35).max(0.0),
                        ((p.z + 0.0095).abs() - 0.0095).max(0.0),
                    );
                    d.norm() < *r
                })
            });
        // …or the door sweeps into the base column: a dense grid over the slab.
        let base = candidate.base_box(&mpao_check::BaseBox::default());
        let scene_from_door = door_from_scene.inverse();
        let hits_base = (0..=20).any(|i| {
            (0..=20).any(|j| {
                (0..=2).any(|k| {
                    let p = scene_from_door.transform_point(&nalgebra::Point3::new(
                        -0.225 + 0.0225 * i as f64,
                        -0.35 + 0.035 * j as f64,
                        -0.0095 * k as f64,
                    ));
                    base.signed_distance(&p.coords) < 0.0
                })
            })
        });
        assert!(
            hit || hits_base,
            "state {state} reported as hitting the door, but nothing touches it"
        );
        confirmed += 1;
        if confirmed == 5 {
            break;
        }
    }
    assert!(confirmed > 0, "no candidate ran into the opening door");
}

#[test]
fn some_candidates_are_feasible_for_objects_of_a_generated_scene() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 4);
    let scene = &world.scenes[0];
    let collider = SceneCollider::new(&static_boxes(scene));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut solved = 0;
    for object in scene
        .objects
        .iter()
        .filter(|o| o.articulation == ArticulationType::Prismatic)
        .take(3)
    {
        let mut checker = FeasibilityChecker::new(
            &chain,
            &model,
            &collider,
            scene,
            object,
            PlanTolerances::default(),
        );
        if (0..3000).any(|_| {
            checker
                .check(&random_candidate(&chain, object, &mut rng))
                .is_feasible()
        }) {
            solved += 1;
        }
    }
    assert!(
        solved > 0,
        "no drawer of a generated kitchen could be opened by any of 3000 random candidates"
    );
    let _ = Rotation3::<f64>::identity();
}

/// The check skips links whose clearance from the scene or the part, measured at an earlier
/// state, exceeds how far they moved since: its verdicts — the failing state and kind included —
/// equal checking every densified state from scratch (a fresh reference per state).
#[test]
fn skipping_links_by_their_clearance_gives_the_verdicts_of_checking_every_state() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let world = generate_world(Preset::Small, 4);
    let scene = &world.scenes[0];
    let collider = SceneCollider::new(&static_boxes(scene));
    let tolerances = PlanTolerances::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let (mut late_collisions, mut feasible, mut part_collisions) = (0, 0, 0);
    let mut scratch = vec![0.0; chain.dof()];
    for object in scene.objects.iter().take(12) {
        let mut checker =
            FeasibilityChecker::new(&chain, &model, &collider, scene, object, tolerances);
        let mut reference =
            FeasibilityChecker::new(&chain, &model, &collider, scene, object, tolerances);
        for _ in 0..300 {
            let candidate = random_candidate(&chain, object, &mut rng);
            let out = checker.check(&candidate);
            if out.evaluation.is_none() {
                continue;
            }
            // The first densified state in collision, each checked with no earlier state.
            let mut first_collision = None;
            mpao_decode::densify::for_each_densified_state(
                &out.trajectory,
                chain.dof(),
                tolerances.max_joint_step,
                &mut scratch,
                |i, q| {
                    assert!(reference.prepare_configuration_checks(&candidate));
                    if !reference.configuration_is_free(q) {
                        first_collision = Some(i);
                        return false;
                    }
                    true
                },
            );
            match out.failure {
                Some(CandidateFailure::Plan(PlanFailure::InvalidState { state, violation })) => {
                    assert_eq!(first_collision, Some(state), "{}", object.id);
                    late_collisions += usize::from(state > 5);
                    part_collisions +=
                        usize::from(violation == StateViolation::MovingPartCollision);
                }
                Some(CandidateFailure::Plan(PlanFailure::PathDeviation { state, .. })) => {
                    assert!(first_collision.is_none_or(|s| s >= state), "{}", object.id);
                }
                _ => {
                    assert_eq!(first_collision, None, "{}", object.id);
                    feasible += usize::from(out.is_feasible());
                }
            }
        }
    }
    assert!(
        late_collisions > 20 && part_collisions > 0 && feasible > 0,
        "{late_collisions} collisions after state 5, {part_collisions} with the part, {feasible} feasible"
    );
}

#[test]
fn base_obstacles_block_the_base_column_and_not_the_arm() {
    let (chain, model, scene, candidate, trajectory) = feasible_drawer_plan();
    // A 12 cm box where link 4 is at the middle state: a scene obstacle there fails the plan
    // (`a_plan_through_a_wall_fails_as_a_scene_collision`), a base obstacle does not.
    let c = link4_at_middle_state(&chain, &model, &candidate, &trajectory);
    let at_arm = OrientedBox::from_min_max(c - Vector3::repeat(0.06), c + Vector3::repeat(0.06));
    // A 4 cm cube at the middle of the base column.
    let b = Vector3::new(candidate.x, candidate.y, candidate.height / 2.0);
    let at_base = OrientedBox::from_min_max(b - Vector3::repeat(0.02), b + Vector3::repeat(0.02));
    let collider = SceneCollider::new(&static_boxes(&scene));
    let checker = || {
        FeasibilityChecker::new(
            &chain,
            &model,
            &collider,
            &scene,
            &scene.objects[0],
            PlanTolerances::default(),
        )
    };
    let mut arm_only = checker();
    arm_only.add_base_obstacles(&[at_arm]);
    assert!(arm_only
        .check_trajectory(&candidate, &trajectory)
        .is_feasible());
    assert!(arm_only.check(&candidate).is_feasible());
    let mut base = checker();
    base.add_base_obstacles(&[at_arm, at_base]);
    assert_eq!(
        base.check(&candidate).failure,
        Some(CandidateFailure::BasePlacement)
    );
    assert_eq!(
        base.check_trajectory(&candidate, &trajectory).failure,
        Some(CandidateFailure::BasePlacement)
    );
}
