//! A plan as an animated glTF: the scene near the target, the target's part swinging or sliding
//! open in step with the robot, the robot's links along the densified trajectory, the base
//! column, the waypoints, the task path and the plan's closest approach to the scene.

use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::task::scene_task_path;
use mpao_check::{Candidate, SphereModel};
use mpao_decode::densify::densify_joint_path;
use mpao_decode::plan_check::PlanTolerances;
use mpao_decode::whole_body::{start_from_base, BASE_DOF};
use mpao_render::materials::{Material, Palette};
use mpao_render::rgbd::{box_triangles, part_triangles};
use mpao_robot::{KinematicsData, Pose, SerialChain};
use mpao_search::search::PLAN_REACH;
use mpao_world::{OrientedBox, Scene};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use crate::glb::{mesh_node, z_up_to_y_up, Blend, GlbBuilder, MeshData};
use crate::robot_shape::{RobotShape, ROBOT_COLOR, ROBOT_DARK_COLOR};
use crate::scene_mesh::{linear, part_mesh, push_triangles, static_meshes, StaticMeshes};
use crate::ViewError;
use gltf::json::mesh::Mode;

/// Animation time per densified state (s): joints move at most 0.01 rad a state, so 0.5 rad/s.
pub const SECONDS_PER_STATE: f64 = 0.02;
/// Radius of the waypoint markers (m).
const WAYPOINT_RADIUS: f64 = 0.015;
/// Samples of the drawn task path.
const PATH_SAMPLES: usize = 64;

/// What a plan view is made of.
pub struct PlanViewInput<'a> {
    /// The scene as the world has it (every object closed).
    pub scene: &'a Scene,
    /// Index of the target among its objects.
    pub index: usize,
    /// The plan's start: base pose and θ0.
    pub candidate: &'a Candidate,
    /// The plan: SeqIK's states (one joint vector each), densified here for the animation;
    /// with `base_moves` each state is `[dx, dy, dheading, arm…]` (`mpao_decode::whole_body`).
    pub trajectory: &'a [Vec<f64>],
    /// Whether the base moves during the plan.
    pub base_moves: bool,
    /// The arm.
    pub chain: &'a SerialChain,
    /// Its collision spheres (for the clearance).
    pub spheres: &'a SphereModel,
    /// What its links look like.
    pub shape: &'a RobotShape,
    /// A title for the page.
    pub title: String,
    /// Whether the full check accepted the plan, when known.
    pub feasible: Option<bool>,
}

/// One densified state as the page shows it.
#[derive(Clone, Debug, Serialize)]
pub struct StateInfo {
    /// Animation time (s).
    pub t: f64,
    /// The part's articulation at the hand (m or rad).
    pub articulation: f64,
    /// The hand's distance from the task path (m).
    pub translation_deviation_m: f64,
    /// Its rotation from the task path (rad).
    pub rotation_deviation_rad: f64,
    /// Smallest gap between the robot's collision spheres and the scene's static boxes and
    /// closed objects (m; negative: overlap).
    pub clearance_m: f64,
}

/// Where the robot comes closest to the scene.
#[derive(Clone, Debug, Serialize)]
pub struct ClosestApproach {
    /// Index of the densified state.
    pub state: usize,
    /// The gap (m; negative: overlap).
    pub clearance_m: f64,
    /// The robot link.
    pub link: String,
    /// The scene element.
    pub element: String,
    /// The nearest point on the robot (scene frame, m).
    pub robot_point: [f64; 3],
    /// The nearest point on the scene (scene frame, m).
    pub scene_point: [f64; 3],
}

/// Where the page's camera starts (model-viewer's `camera-target` and `camera-orbit`, in
/// glTF's y-up frame).
#[derive(Clone, Debug, Serialize)]
pub struct CameraHint {
    /// Point looked at (m).
    pub target: [f64; 3],
    /// Azimuth (deg).
    pub theta_deg: f64,
    /// Polar angle from straight up (deg).
    pub phi_deg: f64,
    /// Distance (m).
    pub radius_m: f64,
}

/// Everything the page shows beside the model.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary {
    /// Title.
    pub title: String,
    /// Target object id.
    pub object: String,
    /// Whether the full check accepted the plan.
    pub feasible: Option<bool>,
    /// Animation time per state (s).
    pub seconds_per_state: f64,
    /// Length of the animation (s).
    pub duration_s: f64,
    /// The densified states.
    pub states: Vec<StateInfo>,
    /// The closest approach over the whole plan.
    pub closest: Option<ClosestApproach>,
    /// The starting camera.
    pub camera: CameraHint,
}

/// A plan view: the GLB and what the page shows beside it.
pub struct PlanView {
    /// The animated glTF binary.
    pub glb: Vec<u8>,
    /// States, clearance, camera.
    pub summary: PlanSummary,
}

/// Densified states, each the arm's joints or the whole body's.
struct StateRows<'a> {
    values: &'a [f64],
    dof: usize,
    base_moves: bool,
}

impl StateRows<'_> {
    /// Each state as (where the base moved in θ0's base frame, the arm's joints).
    fn iter(&self) -> impl Iterator<Item = (Pose, &[f64])> + '_ {
        self.values.chunks_exact(self.dof).map(|q| {
            if self.base_moves {
                (start_from_base(q), &q[BASE_DOF..])
            } else {
                (Pose::identity(), q)
            }
        })
    }
}

/// Poses of everything that moves, per densified state.
struct Motion {
    links: Vec<Vec<Pose>>,
    part: Vec<Pose>,
    /// The arm's base (and the column under it).
    base: Vec<Pose>,
    states: Vec<StateInfo>,
    closest: Option<ClosestApproach>,
}

/// Builds the plan view.
pub fn plan_view(input: &PlanViewInput) -> Result<PlanView, ViewError> {
    let Some(object) = input.scene.objects.get(input.index) else {
        return Err(ViewError::Plan(format!(
            "object index {} is not in scene {}",
            input.index, input.scene.id
        )));
    };
    let dof = input.chain.dof() + if input.base_moves { BASE_DOF } else { 0 };
    if input.trajectory.is_empty() {
        return Err(ViewError::Plan("the trajectory is empty".into()));
    }
    if let Some((k, q)) = input
        .trajectory
        .iter()
        .enumerate()
        .find(|(_, q)| q.len() != dof || q.iter().any(|v| !v.is_finite()))
    {
        return Err(ViewError::Plan(format!(
            "state {k} has {} values, expected {dof} finite joint angles",
            q.len()
        )));
    }
    let flat: Vec<f64> = input.trajectory.iter().flatten().copied().collect();
    let densified = densify_joint_path(&flat, dof, PlanTolerances::default().max_joint_step);
    let densified = StateRows {
        values: &densified,
        dof,
        base_moves: input.base_moves,
    };
    let planned = input.scene.for_target(input.index);
    let near = |b: &OrientedBox| b.horizontal_distance(&object.handle.position) <= PLAN_REACH;
    let obstacles: Vec<(&str, OrientedBox)> = planned
        .static_elements
        .iter()
        .filter(|e| near(&e.shape))
        .map(|e| (e.name.as_str(), e.shape))
        .collect();
    let motion = follow(input, &densified, &obstacles);
    let camera = camera_hint(&motion.base, &object.handle.position);
    let glb = write_glb(input, &motion, &|e| near(&e.shape))?;
    let duration_s = SECONDS_PER_STATE * (motion.states.len().saturating_sub(1)) as f64;
    Ok(PlanView {
        glb,
        summary: PlanSummary {
            title: input.title.clone(),
            object: object.id.clone(),
            feasible: input.feasible,
            seconds_per_state: SECONDS_PER_STATE,
            duration_s,
            states: motion.states,
            closest: motion.closest,
            camera,
        },
    })
}

/// FK of every densified state: link and part poses, deviation, clearance.
fn follow(
    input: &PlanViewInput,
    densified: &StateRows,
    obstacles: &[(&str, OrientedBox)],
) -> Motion {
    let object = &input.scene.objects[input.index];
    let task = scene_task_path(object);
    let scene_from_start = input.candidate.scene_from_base();
    let mut data = KinematicsData::new(input.chain);
    let mut posed = PosedSpheres::new(input.spheres);
    let mut motion = Motion {
        links: vec![Vec::new(); input.shape.links.len()],
        part: Vec::new(),
        base: Vec::new(),
        states: Vec::new(),
        closest: None,
    };
    for (k, (start_from_base, q)) in densified.iter().enumerate() {
        let scene_from_base = scene_from_start * start_from_base;
        motion.base.push(scene_from_base);
        input.chain.forward_kinematics(&mut data, q);
        let tip = scene_from_base * data.tip();
        let deviation = task.deviation(&tip);
        for (poses, link) in motion.links.iter_mut().zip(&input.shape.links) {
            poses.push(scene_from_base * input.chain.frame_pose(&data, link.frame));
        }
        motion.part.push(object.part_motion(deviation.parameter));
        posed.update(input.spheres, input.chain, &data, &scene_from_base);
        let nearest = nearest_obstacle(input.spheres, &mut posed, obstacles, k);
        if let Some(n) = &nearest {
            if motion
                .closest
                .as_ref()
                .is_none_or(|c| n.clearance_m < c.clearance_m)
            {
                motion.closest = nearest.clone();
            }
        }
        motion.states.push(StateInfo {
            t: SECONDS_PER_STATE * k as f64,
            articulation: deviation.parameter,
            translation_deviation_m: deviation.translation,
            rotation_deviation_rad: deviation.rotation,
            clearance_m: nearest.map_or(f64::INFINITY, |n| n.clearance_m),
        });
    }
    motion
}

/// The robot sphere nearest any obstacle box, exactly (every sphere against every box: a few
/// hundred states of 74 spheres and ~100 boxes, off any hot path).
fn nearest_obstacle(
    model: &SphereModel,
    posed: &mut PosedSpheres,
    obstacles: &[(&str, OrientedBox)],
    state: usize,
) -> Option<ClosestApproach> {
    let mut best: Option<ClosestApproach> = None;
    for link in 0..model.links.len() {
        let (centers, radii) = posed.link(model, link);
        for (c, r) in centers.iter().zip(radii) {
            for (name, b) in obstacles {
                let gap = b.signed_distance(c) - r;
                if best.as_ref().is_some_and(|x| x.clearance_m <= gap) {
                    continue;
                }
                let on_box = closest_point(b, c);
                let toward = (on_box - c).try_normalize(1e-12).unwrap_or_else(Vector3::z);
                best = Some(ClosestApproach {
                    state,
                    clearance_m: gap,
                    link: model.links[link].name.clone(),
                    element: (*name).to_string(),
                    robot_point: (c + toward * *r).into(),
                    scene_point: on_box.into(),
                });
            }
        }
    }
    best
}

/// The point of box `b` nearest `p` (`p` itself when inside).
fn closest_point(b: &OrientedBox, p: &Vector3<f64>) -> Vector3<f64> {
    let r = b.rotation();
    let local = r.inverse() * (p - b.center);
    let h = b.half_extents;
    let clamped = Vector3::new(
        local.x.clamp(-h.x, h.x),
        local.y.clamp(-h.y, h.y),
        local.z.clamp(-h.z, h.z),
    );
    b.center + r * clamped
}

/// A camera behind and beside the base's start, looking at the middle of the handle and the
/// base's path, far enough back to hold them all.
fn camera_hint(bases: &[Pose], handle: &Vector3<f64>) -> CameraHint {
    let at = |p: &Pose| Vector3::new(p.translation.x, p.translation.y, handle.z.max(0.6));
    let start = bases.first().map_or(*handle, at);
    let end = bases.last().map_or(*handle, at);
    let middle = (start + end + handle * 2.0) / 4.0;
    let spread = [start, end, *handle]
        .iter()
        .map(|p| (p - middle).norm())
        .fold(0.0, f64::max);
    let away = Vector3::new(start.x - handle.x, start.y - handle.y, 0.0);
    let away = away.try_normalize(1e-9).unwrap_or_else(Vector3::x);
    let turn = 35f64.to_radians();
    let (dx, dy) = (
        away.x * turn.cos() - away.y * turn.sin(),
        away.x * turn.sin() + away.y * turn.cos(),
    );
    // glTF is y-up: scene (x, y, z) is glTF (x, z, −y); model-viewer's azimuth runs from +z to +x.
    CameraHint {
        target: [middle.x, middle.z, -middle.y],
        theta_deg: dx.atan2(-dy).to_degrees(),
        phi_deg: 62.0,
        radius_m: (4.0 * spread + 1.6).max(2.4),
    }
}

/// Colour of a render material as glTF wants it (linear RGB).
fn material_color(material: Material) -> [f32; 3] {
    let c = mpao_render::materials::albedo(
        &Palette::for_scene(""),
        material,
        &Vector3::zeros(),
        &Vector3::z(),
    );
    linear(c).map(|v| v as f32)
}

/// Packs scene, part, robot and markers into the GLB.
fn write_glb(
    input: &PlanViewInput,
    motion: &Motion,
    near: &dyn Fn(&mpao_world::StaticElement) -> bool,
) -> Result<Vec<u8>, ViewError> {
    let scene = input.scene;
    let object = &scene.objects[input.index];
    let mut b = GlbBuilder::new("mpao plan view");
    let m = add_materials(&mut b);

    let root = b.node(
        gltf::json::Node {
            name: Some("mpao (z up)".into()),
            rotation: Some(z_up_to_y_up()),
            ..Default::default()
        },
        None,
    );
    let statics = static_meshes(scene, near);
    let palette = Palette::for_scene(&scene.id);
    add_scene(&mut b, root, input, &statics, &m, &palette);

    let times: Vec<f32> = motion.states.iter().map(|s| s.t as f32).collect();
    b.keyframe_times(&times);
    let part = part_mesh(scene, object);
    let mesh = b.mesh(
        &format!("part {}", object.id),
        &[(&part, m.surfaces, Mode::Triangles)],
    );
    let node = b.node(mesh_node(&format!("part {}", object.id), mesh), Some(root));
    track(&mut b, node, &motion.part)?;

    for (link, poses) in input.shape.links.iter().zip(&motion.links) {
        let mesh = b.mesh(
            &link.name,
            &[
                (&link.shell, m.shell, Mode::Triangles),
                (&link.dark, m.dark, Mode::Triangles),
            ],
        );
        let node = b.node(mesh_node(&link.name, mesh), Some(root));
        track(&mut b, node, poses)?;
    }

    add_base_column(&mut b, root, input, &motion.base, m.column, &palette)?;
    add_task_path(&mut b, root, object, &m);
    if let Some(c) = &motion.closest {
        add_closest_approach(&mut b, root, c, m.warn);
    }
    b.finish("plan")
}

/// The plan view's glTF materials.
struct PlanMaterials {
    surfaces: gltf::json::Index<gltf::json::Material>,
    walls: gltf::json::Index<gltf::json::Material>,
    shell: gltf::json::Index<gltf::json::Material>,
    dark: gltf::json::Index<gltf::json::Material>,
    column: gltf::json::Index<gltf::json::Material>,
    marker: gltf::json::Index<gltf::json::Material>,
    path: gltf::json::Index<gltf::json::Material>,
    warn: gltf::json::Index<gltf::json::Material>,
}

/// Adds the plan view's materials to `b`.
fn add_materials(b: &mut GlbBuilder) -> PlanMaterials {
    let surfaces = b.material("surfaces", [1.0; 3], Blend::Opaque);
    let walls = b.material("walls", [1.0; 3], Blend::Translucent(0.22));
    let shell = b.material("robot", linear_f32(ROBOT_COLOR), Blend::Opaque);
    let dark = b.material("robot_dark", ROBOT_DARK_COLOR, Blend::Opaque);
    let column = b.material(
        "base_column",
        material_color(Material::RobotBase),
        Blend::Opaque,
    );
    let marker = b.material("waypoints", [0.05, 0.25, 0.9], Blend::Opaque);
    let path = b.material("task_path", [0.0, 0.6, 0.15], Blend::Opaque);
    let warn = b.material("closest_approach", [0.9, 0.02, 0.02], Blend::Opaque);
    PlanMaterials {
        surfaces,
        walls,
        shell,
        dark,
        column,
        marker,
        path,
        warn,
    }
}

/// Adds the scene under `root`: the static elements (`statics`) and the other objects' closed
/// parts within reach of the planned object's handle.
fn add_scene(
    b: &mut GlbBuilder,
    root: gltf::json::Index<gltf::json::Node>,
    input: &PlanViewInput,
    statics: &StaticMeshes,
    m: &PlanMaterials,
    palette: &Palette,
) {
    let scene = input.scene;
    let mut others = MeshData::default();
    let handle = scene.objects[input.index].handle.position;
    for (j, o) in scene.objects.iter().enumerate() {
        let reach = (o.handle.position - handle).xy().norm();
        if j != input.index && reach <= PLAN_REACH {
            push_triangles(&mut others, &part_triangles(o, 0.0, 0), palette);
        }
    }
    let mesh = b.mesh(
        "scene",
        &[
            (&statics.solid, m.surfaces, Mode::Triangles),
            (&others, m.surfaces, Mode::Triangles),
            (&statics.walls, m.walls, Mode::Triangles),
        ],
    );
    b.node(mesh_node("scene", mesh), Some(root));
}

/// Adds the base column under `root`, in the arm's base frame (from the floor up to the mount)
/// and moved with the base through `base_poses`.
fn add_base_column(
    b: &mut GlbBuilder,
    root: gltf::json::Index<gltf::json::Node>,
    input: &PlanViewInput,
    base_poses: &[Pose],
    column: gltf::json::Index<gltf::json::Material>,
    palette: &Palette,
) -> Result<(), ViewError> {
    let mut base = MeshData::default();
    let footprint = input.spheres.base;
    let h = input.candidate.height;
    let column_box = OrientedBox {
        center: Vector3::new(0.0, 0.0, -h / 2.0),
        half_extents: Vector3::new(footprint.length / 2.0, footprint.width / 2.0, h / 2.0),
        yaw: 0.0,
    };
    push_triangles(
        &mut base,
        &box_triangles(&column_box, 0, Material::RobotBase),
        palette,
    );
    let mesh = b.mesh("base column", &[(&base, column, Mode::Triangles)]);
    let node = b.node(mesh_node("base column", mesh), Some(root));
    track(b, node, base_poses)
}

/// Adds `object`'s ten waypoints and its task path (a line strip) under `root`.
fn add_task_path(
    b: &mut GlbBuilder,
    root: gltf::json::Index<gltf::json::Node>,
    object: &mpao_world::ArticulatedObject,
    m: &PlanMaterials,
) {
    let task = scene_task_path(object);
    let mut waypoints = MeshData::default();
    for w in task.waypoints(10) {
        waypoints.push_sphere(&w.translation.vector, WAYPOINT_RADIUS, [1.0; 3]);
    }
    let mut line = MeshData::default();
    for k in 0..=PATH_SAMPLES {
        let s = task.end() * k as f64 / PATH_SAMPLES as f64;
        line.indices.push(k as u32);
        line.positions
            .push(crate::glb::to_f32(&task.pose_at(s).translation.vector));
    }
    let mesh = b.mesh(
        "waypoints and task path",
        &[
            (&waypoints, m.marker, Mode::Triangles),
            (&line, m.path, Mode::LineStrip),
        ],
    );
    b.node(mesh_node("waypoints and task path", mesh), Some(root));
}

/// Adds the closest approach `c` under `root`: a dot on the robot, one on the scene and the line
/// between them.
fn add_closest_approach(
    b: &mut GlbBuilder,
    root: gltf::json::Index<gltf::json::Node>,
    c: &ClosestApproach,
    warn: gltf::json::Index<gltf::json::Material>,
) {
    let mut dots = MeshData::default();
    let (robot, scene_point) = (Vector3::from(c.robot_point), Vector3::from(c.scene_point));
    dots.push_sphere(&robot, 0.012, [1.0; 3]);
    dots.push_sphere(&scene_point, 0.012, [1.0; 3]);
    let gap = MeshData {
        positions: vec![crate::glb::to_f32(&robot), crate::glb::to_f32(&scene_point)],
        indices: vec![0, 1],
        ..Default::default()
    };
    let mesh = b.mesh(
        "closest approach",
        &[(&dots, warn, Mode::Triangles), (&gap, warn, Mode::Lines)],
    );
    b.node(mesh_node("closest approach", mesh), Some(root));
}

fn linear_f32(c: [f32; 3]) -> [f32; 3] {
    linear(c.map(f64::from)).map(|v| v as f32)
}

/// Animates `node` through `poses`.
fn track(
    b: &mut GlbBuilder,
    node: gltf::json::Index<gltf::json::Node>,
    poses: &[Pose],
) -> Result<(), ViewError> {
    let translations: Vec<Vector3<f64>> = poses.iter().map(|p| p.translation.vector).collect();
    let rotations: Vec<UnitQuaternion<f64>> = poses
        .iter()
        .map(|p| UnitQuaternion::from_rotation_matrix(&p.rotation))
        .collect();
    b.track(node, &translations, &rotations)
}
