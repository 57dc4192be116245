//! A query's pictures (paper Fig. 7): the view it saw, f's ranking over the base grid, what the
//! robot knew when it checked plans, and the returned plan at four states beside its 3D view.
//! What `mpao plan --out`, the demo and a program of its own write.

use std::path::Path;

use image::{ImageBuffer, Rgb};
use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::task::scene_task_path;
use mpao_check::{Candidate, Robot};
use mpao_query::query::QueryRun;
use mpao_query::FrameRun;
use mpao_render::camera::Camera;
use mpao_render::materials::Material;
use mpao_render::rgbd::{render, RenderScene};
use mpao_render::view_files::write_view;
use mpao_render::views::View;
use mpao_robot::KinematicsData;
use mpao_search::theta::{COLS, ROWS, SIZE};
use mpao_world::{ArticulatedObject, ElementKind, OrientedBox, Scene, World};
use nalgebra::{Rotation3, Vector3};

use crate::robot_shape::RobotShape;
use crate::{PlanSummary, PlanViewInput, ViewError};

/// What the pictures of one query show.
pub struct QueryPictures<'a> {
    /// The view the query saw.
    pub view: &'a View,
    /// f's scores over Θ.
    pub scores: &'a [f32],
    /// The scene drawn around the target (the world's, or the observed one of a camera frame).
    pub scene: &'a Scene,
    /// The target's index in it.
    pub index: usize,
    /// What the robot knew: the observed scene and the base support under seen surfaces.
    pub observed: (&'a Scene, &'a [OrientedBox]),
    /// The returned plan's θ0, if any.
    pub candidate: Option<&'a Candidate>,
    /// Its states (the whole body's when `base_moves`).
    pub trajectory: &'a [Vec<f64>],
    /// Whether the base moves during the plan.
    pub base_moves: bool,
    /// The query's tries.
    pub tries: usize,
    /// The full check's verdict, when a world judged the plan.
    pub feasible: Option<bool>,
}

impl<'a> QueryPictures<'a> {
    /// The pictures of `run`, a query on an object of `world`; `None` when the planned object is
    /// not in `world`.
    pub fn of_run(run: &'a QueryRun, world: &'a World) -> Option<Self> {
        let (scene, index) = world.object_index(&run.output.object)?;
        Some(Self {
            view: &run.view,
            scores: &run.scores,
            scene,
            index,
            observed: (&run.observation.scene, &run.observation.base_support),
            candidate: run.candidate.as_ref(),
            trajectory: &run.output.plan.trajectory,
            base_moves: !run.output.plan.base_motion.is_fixed(),
            tries: run.output.plan.tries,
            feasible: run.output.full_check_feasible,
        })
    }

    /// The pictures of `run`, a plan from a camera frame alone, drawn in the observed scene.
    pub fn of_frame(run: &'a FrameRun) -> Self {
        Self {
            view: &run.view,
            scores: &run.scores,
            scene: &run.observation.scene,
            index: 0,
            observed: (&run.observation.scene, &run.observation.base_support),
            candidate: run.candidate.as_ref(),
            trajectory: &run.output.plan.trajectory,
            base_moves: !run.output.plan.base_motion.is_fixed(),
            tries: run.output.plan.tries,
            feasible: None,
        }
    }
}

/// Writes the view (`view_*`), the ranking heat map (`ranking_heatmap.png`), what the robot knew
/// (`observation.png`) and, when a plan was returned, the robot at four states of it
/// (`plan_states.png`) and its 3D view (`plan.glb`, `plan.html`) into `dir`; the 3D view's
/// summary when one was written.
pub fn write_query_pictures(
    p: &QueryPictures<'_>,
    robot: &Robot,
    dir: &Path,
) -> Result<Option<PlanSummary>, ViewError> {
    let object = &p.scene.objects[p.index].id;
    write_view(p.view, dir, "view").map_err(|e| ViewError::Input(e.to_string()))?;
    let probabilities: Vec<f64> = p
        .scores
        .iter()
        .map(|&s| 1.0 / (1.0 + (-f64::from(s)).exp()))
        .collect();
    mpao_render::plot::heat_map(
        &dir.join("ranking_heatmap.png"),
        &format!("MPAO ranking over the base grid: {object} (best over arms and heights, ÷ max)"),
        "grid column (0.1 m steps across the object)",
        "grid row (0.1 m steps outward)",
        ROWS,
        COLS,
        &relative(&grid_maximum(&probabilities)),
    )
    .map_err(|e| ViewError::Input(e.to_string()))?;
    draw_observation(
        robot,
        p.scene,
        p.index,
        p.observed,
        p.candidate,
        &dir.join("observation.png"),
    )?;
    let Some(c) = p.candidate else {
        return Ok(None);
    };
    draw_plan_states(
        robot,
        p.scene,
        p.index,
        c,
        p.trajectory,
        &dir.join("plan_states.png"),
    )?;
    if p.trajectory.is_empty() {
        return Ok(None);
    }
    let shape = RobotShape::of_robot(robot)?;
    let summary = crate::write_plan_view(
        dir,
        &PlanViewInput {
            scene: p.scene,
            index: p.index,
            candidate: c,
            trajectory: p.trajectory,
            base_moves: p.base_moves,
            chain: &robot.chain,
            spheres: &robot.spheres,
            shape: &shape,
            title: format!("mpao plan: {object} after {} tries", p.tries),
            feasible: p.feasible,
        },
    )?;
    Ok(Some(summary))
}

/// Per base-grid cell, the best value over every arm and height channel.
pub fn grid_maximum(values: &[f64]) -> Vec<f64> {
    let cells = ROWS * COLS;
    (0..cells)
        .map(|cell| {
            (0..SIZE / cells)
                .map(|ch| values[ch * cells + cell])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}

/// `values` divided by their maximum (for colour maps).
fn relative(values: &[f64]) -> Vec<f64> {
    let max = values.iter().copied().fold(0.0f64, f64::max);
    values
        .iter()
        .map(|v| if max > 0.0 { v / max } else { 0.0 })
        .collect()
}

/// An image that could not be written to `path`.
fn image_error(path: &Path, e: image::ImageError) -> ViewError {
    ViewError::Io {
        path: path.display().to_string(),
        action: "cannot write",
        source: std::io::Error::other(e),
    }
}

/// Instance id of the robot in pictures.
const ROBOT_ID: u16 = 60000;

/// Draws `robot` at the first, two middle and last states of `trajectory` (its configurations,
/// or whole-body states with base motion) for object `index` of `scene`, from a camera behind
/// and beside the base.
pub fn draw_plan_states(
    robot: &Robot,
    scene: &Scene,
    index: usize,
    candidate: &Candidate,
    trajectory: &[Vec<f64>],
    path: &Path,
) -> Result<(), ViewError> {
    let object = &scene.objects[index];
    let (chain, model) = (&robot.chain, &robot.spheres);
    let task = scene_task_path(object);
    let (w, hgt) = (480u32, 360u32);
    let camera = picture_camera(scene, object, Some(candidate), w, hgt);
    let n = trajectory.len();
    let picks: Vec<usize> = if n == 0 {
        Vec::new()
    } else {
        let mut p = vec![0, n / 3, 2 * n / 3, n - 1];
        p.dedup();
        p
    };
    let mut canvas =
        ImageBuffer::from_pixel(w * picks.len().max(1) as u32, hgt, Rgb([255u8, 255, 255]));
    let mut data = KinematicsData::new(chain);
    let mut posed = PosedSpheres::new(model);
    for (slot, &k) in picks.iter().enumerate() {
        // A whole-body state is `[dx, dy, dheading, q…]`: the base's move, then the arm.
        let state = &trajectory[k];
        let (start_from_base, q) = match state.len().checked_sub(chain.dof()) {
            Some(mpao_decode::whole_body::BASE_DOF) => (
                mpao_decode::whole_body::start_from_base(state),
                &state[mpao_decode::whole_body::BASE_DOF..],
            ),
            _ => (mpao_robot::Pose::identity(), &state[..]),
        };
        let (scene_from_base, base_box) = candidate.moved(&start_from_base, &model.base);
        chain.forward_kinematics(&mut data, q);
        let tip = scene_from_base * data.tip();
        let articulation = task.deviation(&tip).parameter;
        let mut values = vec![0.0; scene.objects.len()];
        values[index] = articulation;
        let mut rs = RenderScene::with_articulation(scene, &values);
        posed.update(model, chain, &data, &scene_from_base);
        for link in 0..model.links.len() {
            let (centers, radii) = posed.link(model, link);
            for (c, r) in centers.iter().zip(radii) {
                rs.push_sphere(*c, *r, ROBOT_ID, Material::Robot);
            }
        }
        rs.push_box(&base_box, ROBOT_ID + 1, Material::RobotBase);
        let img = render(&rs, &camera);
        for y in 0..hgt {
            for x in 0..w {
                canvas.put_pixel(slot as u32 * w + x, y, Rgb(img.rgb[(y * w + x) as usize]));
            }
        }
    }
    canvas.save(path).map_err(|e| image_error(path, e))
}

/// Draws what the robot knew when it checked plans (`observed`: the voxels of the view's depth
/// image in grey, `base_support` in amber, the target object closed) and, with a returned
/// `candidate`, its base column, from the camera of [`draw_plan_states`].
pub fn draw_observation(
    robot: &Robot,
    scene: &Scene,
    index: usize,
    (observed, base_support): (&Scene, &[OrientedBox]),
    candidate: Option<&Candidate>,
    path: &Path,
) -> Result<(), ViewError> {
    let object = &scene.objects[index];
    let (w, hgt) = (640u32, 480u32);
    let camera = picture_camera(scene, object, candidate, w, hgt);
    // The known floor and the target's part (from the articulation model), as the check has them.
    let known = Scene {
        id: scene.id.clone(),
        split: scene.split,
        rooms: Vec::new(),
        static_elements: scene
            .static_elements
            .iter()
            .filter(|e| e.kind == ElementKind::Floor)
            .cloned()
            .collect(),
        objects: vec![object.clone()],
    };
    let mut rs = RenderScene::new(&known);
    for e in &observed.static_elements {
        rs.push_box(&e.shape, ROBOT_ID + 2, Material::Observed);
    }
    for b in base_support {
        rs.push_box(b, ROBOT_ID + 3, Material::Support);
    }
    if let Some(c) = candidate {
        rs.push_box(
            &c.base_box(&robot.spheres.base),
            ROBOT_ID + 1,
            Material::RobotBase,
        );
    }
    let img = render(&rs, &camera);
    ImageBuffer::from_fn(w, hgt, |x, y| Rgb(img.rgb[(y * w + x) as usize]))
        .save(path)
        .map_err(|e| image_error(path, e))
}

/// The pictures' camera: in free space inside the room, 1.9 m high, as far back and as much to
/// the side of the object's outward direction as the room allows, looking between the handle
/// and the base (the handle alone without a candidate).
fn picture_camera(
    scene: &Scene,
    object: &ArticulatedObject,
    candidate: Option<&Candidate>,
    width: u32,
    height: u32,
) -> Camera {
    let h = object.handle.position;
    let free = |p: &Vector3<f64>| {
        scene
            .static_elements
            .iter()
            .all(|e| e.shape.signed_distance(p) > 0.15)
            && scene.rooms.iter().any(|r| {
                p.x > r.min[0] + 0.1
                    && p.x < r.max[0] - 0.1
                    && p.y > r.min[1] + 0.1
                    && p.y < r.max[1] - 0.1
            })
    };
    let mut eye = Vector3::new(h.x, h.y, 1.9) + object.outward() * 1.2;
    'search: for d in [2.6, 2.2, 1.8, 1.5, 1.2] {
        for yaw in [40f64, -40.0, 25.0, -25.0, 0.0] {
            let dir =
                Rotation3::from_axis_angle(&Vector3::z_axis(), yaw.to_radians()) * object.outward();
            let e = Vector3::new(h.x, h.y, 1.9) + dir * d;
            if free(&e) {
                eye = e;
                break 'search;
            }
        }
    }
    let base = candidate.map_or(h, |c| Vector3::new(c.x, c.y, 0.7));
    Camera::look_at(eye, (h + base) / 2.0, width, height, 80.0)
}
