//! The partial observation: a plan hitting an obstacle the depth image shows fails the partial
//! check; a plan hitting only geometry hidden from the camera passes it (and fails the full check).

use mpao_check::feasibility::CandidateFailure;
use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::{Candidate, FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::{PlanFailure, PlanTolerances, StateViolation};
use mpao_render::camera::Camera;
use mpao_render::observation::observed_scene;
use mpao_render::rgbd::{render, RenderScene, OBJECT_ID_BASE};
use mpao_robot::{panda, KinematicsData, SerialChain};
use mpao_world::{
    ArticulatedObject, ArticulationType, Category, ElementKind, Face, Handle, PartShape, Scene,
    Split, StaticElement,
};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

fn drawer_scene(extra: Vec<StaticElement>) -> Scene {
    let face = Face {
        center: Vector3::new(1.44, 0.0, 0.7),
        width: 0.5,
        height: 0.2,
        normal: -Vector3::x(),
        up: Vector3::z(),
    };
    let drawer = ArticulatedObject {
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
    };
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
            [2.0, 0.6, 0.6],
        ),
        StaticElement::aligned_box(
            "counter",
            ElementKind::Counter,
            [1.42, -0.6, 0.8],
            [2.0, 0.6, 0.84],
        ),
    ];
    static_elements.extend(extra);
    Scene {
        id: "t".into(),
        split: Split::Test,
        rooms: vec![],
        static_elements,
        objects: vec![drawer],
    }
}

fn checker_outcome(
    chain: &SerialChain,
    model: &SphereModel,
    scene: &Scene,
    candidate: &Candidate,
    trajectory: &[f64],
) -> Option<CandidateFailure> {
    let collider = SceneCollider::new(
        &scene
            .static_elements
            .iter()
            .map(|e| e.shape)
            .collect::<Vec<_>>(),
    );
    let mut checker = FeasibilityChecker::new(
        chain,
        model,
        &collider,
        scene,
        &scene.objects[0],
        PlanTolerances::default(),
    );
    checker.check_trajectory(candidate, trajectory).failure
}

#[test]
fn seen_obstacles_fail_the_partial_check_and_hidden_ones_pass_it() {
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let open = drawer_scene(vec![]);
    let collider = SceneCollider::new(
        &open
            .static_elements
            .iter()
            .map(|e| e.shape)
            .collect::<Vec<_>>(),
    );
    let object = &open.objects[0];
    let mut checker = FeasibilityChecker::new(
        &chain,
        &model,
        &collider,
        &open,
        object,
        PlanTolerances::default(),
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let (candidate, trajectory) = (0..5000)
        .find_map(|_| {
            let p = object.handle.position
                + object.face.normal * rng.random_range(0.45..1.1)
                + Vector3::y() * rng.random_range(-0.6..0.6);
            let arm = chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            let c = Candidate::facing(
                object,
                p.x,
                p.y,
                [0.25, 0.5, 1.0][rng.random_range(0..3)],
                arm,
            );
            let out = checker.check(&c);
            out.is_feasible().then_some((c, out.trajectory))
        })
        .expect("a feasible drawer plan");
    // A 12 cm block where the forearm (link 4) is at the middle state.
    let mut data = KinematicsData::new(&chain);
    let mid = trajectory.len() / 7 / 2;
    chain.forward_kinematics(&mut data, &trajectory[mid * 7..mid * 7 + 7]);
    let mut posed = PosedSpheres::new(&model);
    posed.update(&model, &chain, &data, &candidate.scene_from_base());
    let link4 = model
        .links
        .iter()
        .position(|l| l.name == "panda_link4")
        .unwrap();
    let c = posed.bound(link4).0;
    let blocked = drawer_scene(vec![StaticElement::aligned_box(
        "block",
        ElementKind::Clutter,
        [c.x - 0.06, c.y - 0.06, c.z - 0.06],
        [c.x + 0.06, c.y + 0.06, c.z + 0.06],
    )]);
    assert!(matches!(
        checker_outcome(&chain, &model, &blocked, &candidate, &trajectory),
        Some(CandidateFailure::Plan(PlanFailure::InvalidState {
            violation: StateViolation::SceneCollision,
            ..
        }))
    ));
    let render_scene = RenderScene::new(&blocked);
    let drawer_ids = [OBJECT_ID_BASE];

    // Seen: a camera behind the robot looking at the block and the drawer.
    let eye = Vector3::new(c.x - 1.6, c.y - 0.8, 1.6);
    let seen = Camera::look_at(eye, (c + object.handle.position) / 2.0, 320, 240, 80.0);
    assert!(seen
        .project(&c)
        .is_some_and(|(u, v, _)| (0.0..320.0).contains(&u) && (0.0..240.0).contains(&v)));
    let observed = observed_scene(
        &blocked,
        &render(&render_scene, &seen),
        &seen,
        &drawer_ids,
        None,
    );
    let failure = checker_outcome(&chain, &model, &observed, &candidate, &trajectory);
    assert!(
        matches!(
            failure,
            Some(CandidateFailure::Plan(PlanFailure::InvalidState {
                violation: StateViolation::SceneCollision,
                ..
            }))
        ),
        "{failure:?}"
    );

    // Hidden: a narrow camera looking at the drawer front only, every corner of the block outside
    // its frustum.
    let block_corners = blocked.static_elements.last().unwrap().shape.corners();
    let outside = |cam: &Camera, p: &Vector3<f64>| {
        cam.project(p)
            .is_none_or(|(u, v, _)| !(0.0..320.0).contains(&u) || !(0.0..240.0).contains(&v))
    };
    let hidden = [25.0, 20.0, 15.0, 10.0]
        .into_iter()
        .map(|fov| {
            Camera::look_at(
                object.handle.position + Vector3::new(-1.2, 0.0, 0.3),
                object.handle.position,
                320,
                240,
                fov,
            )
        })
        .find(|cam| block_corners.iter().all(|p| outside(cam, p)))
        .expect("a field of view that leaves the block out");
    let observed = observed_scene(
        &blocked,
        &render(&render_scene, &hidden),
        &hidden,
        &drawer_ids,
        None,
    );
    assert!(
        !observed.static_elements.is_empty(),
        "the camera sees the cabinet"
    );
    let failure = checker_outcome(&chain, &model, &observed, &candidate, &trajectory);
    assert_eq!(
        failure, None,
        "the partial check only knows what the camera saw"
    );
}

/// A wall seen face-on becomes thin slabs where it is — nothing reaches more than 1 mm towards
/// the camera (whole 2 cm voxels reached up to 2 cm out) — and the slabs cover every point of the
/// wall the camera sees, without holes.
#[test]
fn a_seen_wall_is_thin_where_it_is_and_has_no_holes() {
    let front = 1.431;
    let scene = Scene {
        id: "wall".into(),
        split: Split::Test,
        rooms: vec![],
        static_elements: vec![StaticElement::aligned_box(
            "wall",
            ElementKind::Wall,
            [front, -3.0, 0.0],
            [front + 0.1, 3.0, 2.0],
        )],
        objects: vec![],
    };
    let camera = Camera::look_at(
        Vector3::new(0.0, 0.1, 0.9),
        Vector3::new(front, 0.0, 0.8),
        320,
        240,
        70.0,
    );
    let observed = observed_scene(
        &scene,
        &render(&RenderScene::new(&scene), &camera),
        &camera,
        &[],
        None,
    );
    let boxes: Vec<_> = observed.static_elements.iter().map(|e| e.shape).collect();
    assert!(boxes.len() < 200, "{} boxes", boxes.len());
    for b in &boxes {
        let near = b.center.x - b.half_extents.x;
        assert!(
            near >= front - 1e-3,
            "a box reaches {near} (wall at {front})"
        );
    }
    let collider = SceneCollider::new(&boxes);
    let mut covered = 0;
    for iy in -40..=40 {
        for iz in 10..=150 {
            let p = Vector3::new(front, f64::from(iy) * 0.01, f64::from(iz) * 0.01);
            if camera
                .project(&p)
                .is_none_or(|(u, v, _)| !(2.0..318.0).contains(&u) || !(2.0..238.0).contains(&v))
            {
                continue;
            }
            // A 5 mm sphere 2 mm in front of the seen wall touches its slabs everywhere.
            assert!(
                collider.sphere_collides(&(p - Vector3::x() * 0.002), 0.005),
                "hole at {p:?}"
            );
            covered += 1;
        }
    }
    assert!(covered > 5000, "{covered} wall points in view");
}
