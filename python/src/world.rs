//! `mpao.World` (generate, load, objects, render), `mpao.check` and `mpao.search`.

use std::path::PathBuf;
use std::sync::Arc;

use mpao_check::task::scene_task_path;
use mpao_check::{Candidate, SphereModel};
use mpao_rank::data::view_seed;
use mpao_rank::model_dir::ModelDir;
use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_robot::panda;
use mpao_search::check_one::{candidate_from_base, check_candidate, CheckSettings};
use mpao_search::dataset::world_hash;
use mpao_search::search::{fixed_order, TargetScene};
use mpao_search::theta::ThetaSet;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::io::{load_world, save_world};
use mpao_world::{Scene, World as Inner};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::{json_to_py, matrix, matrix_array, pose_array, vector};
use crate::{chain, ModelError, RobotError, WorldError};

/// An ArtObjSim world: scenes of static boxes with articulated objects.
#[pyclass(module = "mpao", frozen)]
pub struct World {
    pub(crate) inner: Arc<Inner>,
    /// The directory it was loaded from (its `theta.json`, if any, is Θ for `search`).
    pub(crate) dir: Option<PathBuf>,
    /// The hash of `dir`'s files when it was loaded (what a pickled world is checked against).
    pub(crate) hash: Option<String>,
    /// `objects`, built on first use (its dicts and arrays cost about 0.1 s for `paper`).
    objects: std::sync::OnceLock<Py<PyTuple>>,
}

/// One object as `World.objects` lists it.
fn object_dict<'py>(
    py: Python<'py>,
    scene: &Scene,
    object: &mpao_world::ArticulatedObject,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("id", &object.id)?;
    d.set_item("scene", &scene.id)?;
    d.set_item("split", scene.split.as_str())?;
    d.set_item("type", object.articulation.as_str())?;
    d.set_item("category", object.category.as_str())?;
    d.set_item("range", object.range)?;
    d.set_item(
        "waypoints",
        pose_array(py, &scene_task_path(object).waypoints(10)),
    )?;
    Ok(d)
}

impl World {
    /// Scene and index of object `id`, or a `WorldError` naming it.
    pub(crate) fn locate(&self, id: &str) -> PyResult<(&Scene, usize)> {
        self.inner.object_index(id).ok_or_else(|| {
            WorldError::new_err(format!("object_id {id:?}: no such object in the world"))
        })
    }

    /// Θ for the search: the world directory's `theta.json`, else the shipped model's.
    fn theta(&self) -> PyResult<ThetaSet> {
        if let Some(path) = self
            .dir
            .as_ref()
            .map(|d| d.join("theta.json"))
            .filter(|p| p.exists())
        {
            return ThetaSet::read(&path, panda::DOF).map_err(|e| WorldError::new_err(chain(&e)));
        }
        ModelDir::shipped()
            .theta(panda::DOF)
            .map_err(|e| ModelError::new_err(chain(&e)))?
            .ok_or_else(|| ModelError::new_err("the shipped model records no Θ"))
    }
}

/// One rendered view as numpy arrays.
pub(crate) fn view_dict<'py>(py: Python<'py>, view: &View) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = (view.image.width as usize, view.image.height as usize);
    let out = PyDict::new(py);
    let rgb: Vec<u8> = view.rgb_with_marker().iter().flatten().copied().collect();
    out.set_item(
        "rgb",
        Array3::from_shape_vec((h, w, 3), rgb)
            .expect("w × h × 3")
            .into_pyarray(py),
    )?;
    let depth: Vec<f32> = view
        .image
        .depth
        .iter()
        .map(|&d| if d.is_finite() { d } else { 0.0 })
        .collect();
    out.set_item(
        "depth",
        Array2::from_shape_vec((h, w), depth)
            .expect("w × h")
            .into_pyarray(py),
    )?;
    out.set_item(
        "ids",
        Array2::from_shape_vec((h, w), view.image.ids.clone())
            .expect("w × h")
            .into_pyarray(py),
    )?;
    let c = &view.camera;
    let k = vec![c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0];
    out.set_item(
        "intrinsics",
        Array2::from_shape_vec((3, 3), k)
            .expect("3 × 3")
            .into_pyarray(py),
    )?;
    let pose =
        Array2::from_shape_vec((4, 4), matrix(&c.scene_from_camera).to_vec()).expect("4 × 4");
    out.set_item("scene_from_camera", pose.into_pyarray(py))?;
    out.set_item(
        "handle_pixel",
        Array1::from(view.handle_pixel.to_vec()).into_pyarray(py),
    )?;
    Ok(out)
}

#[pymethods]
impl World {
    /// A procedurally generated world: `preset` is `"paper"` (97 scenes, 3758 objects) or
    /// `"small"`; the same seed gives the same world.
    #[staticmethod]
    #[pyo3(signature = (preset = "small", seed = 0))]
    fn generate(py: Python<'_>, preset: &str, seed: i128) -> PyResult<Self> {
        let seed = crate::arrays::seed(seed, "seed")?;
        let preset = Preset::parse(preset).ok_or_else(|| {
            PyValueError::new_err(format!("preset: {preset:?} is not \"paper\" or \"small\""))
        })?;
        let inner = py.detach(|| generate_world(preset, seed));
        Ok(Self {
            inner: Arc::new(inner),
            dir: None,
            hash: None,
            objects: std::sync::OnceLock::new(),
        })
    }

    /// The world in directory `path` (from `mpao world generate`, `mpao world import` or
    /// `World.save`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        if !path.is_dir() {
            return Err(WorldError::new_err(format!(
                "path {}: no such directory (a world directory holds world.json and scenes/)",
                path.display()
            )));
        }
        let (inner, hash) = py
            .detach(|| -> Result<_, String> {
                let inner = load_world(&path).map_err(|e| chain(&e))?;
                let hash = world_hash(&path).map_err(|e| chain(&e))?;
                Ok((inner, hash))
            })
            .map_err(WorldError::new_err)?;
        Ok(Self {
            inner: Arc::new(inner),
            dir: Some(path),
            hash: Some(hash),
            objects: std::sync::OnceLock::new(),
        })
    }

    /// The world in `path`, refused unless its files hash to `hash`: how a pickled world that
    /// was loaded from a directory comes back.
    #[staticmethod]
    fn _load_verified(py: Python<'_>, path: PathBuf, hash: String) -> PyResult<Self> {
        let world = Self::load(py, path.clone())?;
        match &world.hash {
            Some(now) if *now == hash => Ok(world),
            now => Err(WorldError::new_err(format!(
                "world {}: its files changed since the world was pickled ({hash}, now {})",
                path.display(),
                now.as_deref().unwrap_or("none")
            ))),
        }
    }

    /// Writes the world into directory `path` (created if needed) as `mpao world generate --out`
    /// does, for `mpao.label` and the CLI to read; a directory holding another world is refused.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| save_world(&self.inner, &path))
            .map_err(|e| WorldError::new_err(chain(&e)))
    }

    /// Pickles as the recipe that makes this world again: its preset and seed, or its
    /// directory and the hash of its files (checked when it is unpickled).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let rebuild = py.import("mpao")?.getattr("_rebuild")?;
        let args = match (&self.dir, &self.hash) {
            (Some(dir), Some(hash)) => (
                "World",
                "_load_verified",
                (dir.clone(), hash.clone()).into_pyobject(py)?.into_any(),
            ),
            _ => (
                "World",
                "generate",
                (self.inner.preset.clone(), self.inner.seed)
                    .into_pyobject(py)?
                    .into_any(),
            ),
        };
        (rebuild, args).into_pyobject(py)
    }

    /// Every object, in world order: a tuple of dicts with `id`, `scene`, `split`, `type`
    /// (articulation), `category`, `range` (m or rad) and `waypoints` `(10, 4, 4)` in the scene
    /// frame. Built once per world and shared by every access (copy a dict before changing it).
    #[getter]
    fn objects<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if let Some(t) = self.objects.get() {
            return Ok(t.bind(py).clone());
        }
        let mut dicts = Vec::new();
        for scene in &self.inner.scenes {
            for object in &scene.objects {
                dicts.push(object_dict(py, scene, object)?);
            }
        }
        let tuple = PyTuple::new(py, dicts)?;
        Ok(self.objects.get_or_init(|| tuple.unbind()).bind(py).clone())
    }

    /// The dict of object `object_id` (as `objects` holds it), or a `WorldError` naming it.
    fn object<'py>(&self, py: Python<'py>, object_id: &str) -> PyResult<Bound<'py, PyAny>> {
        let (scene, index) = self.locate(object_id)?;
        let position = self
            .inner
            .scenes
            .iter()
            .take_while(|s| s.id != scene.id)
            .map(|s| s.objects.len())
            .sum::<usize>()
            + index;
        self.objects(py)?.get_item(position)
    }

    /// The task path of object `object_id` (its handle's grasp pulled along the articulation) as
    /// an `mpao.TaskPath`: in the scene's frame, or, with `base` `(x, y, height, yaw)` (the form
    /// `plan`, `search` and `check` give), in the frame of the arm's root on that base, where
    /// `mpao.seqik` and `Robot.fk` work.
    #[pyo3(signature = (object_id, base = None))]
    fn task_path(
        &self,
        object_id: &str,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::robot::TaskPath> {
        let (scene, index) = self.locate(object_id)?;
        let path = scene_task_path(&scene.objects[index]);
        let Some(base) = base else {
            return Ok(crate::robot::TaskPath { path });
        };
        let b = vector(base, "base", 4)?;
        if let Some(v) = b.iter().find(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "base: {v} is not a finite number"
            )));
        }
        let at = Candidate {
            x: b[0],
            y: b[1],
            height: b[2],
            yaw: b[3],
            arm: Vec::new(),
        };
        let base_from_scene = at.scene_from_base().inverse();
        Ok(crate::robot::TaskPath {
            path: path.transformed(&base_from_scene),
        })
    }

    /// View `view` of object `object_id` (views are drawn from `seed` and the object's split, as
    /// `mpao plan` draws them): a dict with `rgb` `(H, W, 3)` uint8 with the red target marker,
    /// `depth` `(H, W)` float32 metres (0 where nothing is seen), `ids` `(H, W)` uint16,
    /// `intrinsics` 3 × 3, `scene_from_camera` 4 × 4 (x right, y down, z forward) and
    /// `handle_pixel`.
    #[pyo3(signature = (object_id, view = 0, seed = 0))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        object_id: &str,
        view: usize,
        seed: i128,
    ) -> PyResult<Bound<'py, PyDict>> {
        let seed = crate::arrays::seed(seed, "seed")?;
        let (scene, index) = self.locate(object_id)?;
        if view >= 64 {
            return Err(PyValueError::new_err(format!(
                "view: {view} is not in 0..64"
            )));
        }
        let views = py.detach(|| {
            sample_views(
                scene,
                &RenderScene::new(scene),
                index,
                view + 1,
                view_seed(seed, scene.split),
                ViewSettings::default(),
            )
        });
        let v = views.get(view).ok_or_else(|| {
            WorldError::new_err(format!(
                "view {view}: object {object_id} has only {} valid views",
                views.len()
            ))
        })?;
        view_dict(py, v)
    }

    fn __repr__(&self) -> String {
        let objects: usize = self.inner.scenes.iter().map(|s| s.objects.len()).sum();
        format!(
            "World(scenes={}, objects={objects})",
            self.inner.scenes.len()
        )
    }
}

/// The paper's feasibility check of one candidate θ0 on `object_id`: the base at `base`
/// `(x, y, height, yaw)` (the `base` that `plan` and `search` return), or `(x, y, height)`
/// facing the handle (or turned to `yaw`), the arm starting at `arm` `(7,)`. Returns a dict as
/// `mpao check --json` prints, its `trajectory` an array `(states, 7)`.
#[pyfunction]
#[pyo3(signature = (world, object_id, base, arm, yaw = None, substeps = 3))]
pub fn check<'py>(
    py: Python<'py>,
    world: &World,
    object_id: &str,
    base: &Bound<'py, PyAny>,
    arm: &Bound<'py, PyAny>,
    yaw: Option<f64>,
    substeps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (scene, index) = world.locate(object_id)?;
    let object = &scene.objects[index];
    let b = crate::arrays::f64_array(base, "base")?;
    let b: Vec<f64> = match b.shape() {
        [3] | [4] => b.iter().copied().collect(),
        s => return Err(crate::arrays::shape_error("base", "(4,) or (3,)", s)),
    };
    if let Some(yaw) = yaw.filter(|y| !y.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "yaw: {yaw} is not a finite number"
        )));
    }
    if !mpao_decode::SUBSTEPS_RANGE.contains(&substeps) {
        return Err(PyValueError::new_err(format!(
            "substeps: {substeps} is not in {:?}",
            mpao_decode::SUBSTEPS_RANGE
        )));
    }
    let candidate =
        candidate_from_base(object, &b, yaw, vector(arm, "arm", panda::DOF)?, panda::DOF)
            .map_err(|e| PyValueError::new_err(chain(&e)))?;
    let robot = mpao_check::Robot::panda().map_err(|e| RobotError::new_err(chain(&e)))?;
    let settings = CheckSettings {
        substeps,
        base_motion: mpao_decode::whole_body::BaseMotion::Fixed,
        base_model: mpao_check::BaseModel::Column,
    };
    let checked = py
        .detach(|| check_candidate(&robot, scene, index, &candidate, None, settings))
        .map_err(|e| RobotError::new_err(chain(&e)))?;
    let out = PyDict::new(py);
    out.set_item("object", &checked.object)?;
    out.set_item("feasible", checked.feasible)?;
    out.set_item("base", checked.base.to_vec())?;
    out.set_item("yaw", checked.yaw)?;
    out.set_item("arm", checked.arm.clone())?;
    out.set_item(
        "failure",
        json_to_py(py, &checked.failure.clone().unwrap_or_default())?,
    )?;
    out.set_item("densified_states", checked.densified_states)?;
    out.set_item(
        "max_translation_deviation_m",
        checked.max_translation_deviation_m,
    )?;
    out.set_item(
        "max_rotation_deviation_rad",
        checked.max_rotation_deviation_rad,
    )?;
    out.set_item("goal_translation_error_m", checked.goal_translation_error_m)?;
    out.set_item("goal_rotation_error_rad", checked.goal_rotation_error_rad)?;
    let flat: Vec<f64> = checked.trajectory.iter().flatten().copied().collect();
    out.set_item("trajectory", matrix_array(py, flat, panda::DOF))?;
    out.set_item("substeps", checked.substeps)?;
    out.set_item("micros", checked.micros)?;
    Ok(out)
}

/// Full-information search on `object_id`: Θ's 7040 candidates in the fixed order of
/// `order_seed` (as `mpao search`) until the first feasible plan. Θ is the world directory's
/// `theta.json`, or the shipped model's. Returns a dict: `feasible`, `tries` (candidates looked
/// at), `candidate_index`, `base` `[x, y, height, yaw]`, `arm`, `trajectory` `(states, 7)`,
/// `seconds`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (world, object_id, order_seed = 0))]
pub fn search<'py>(
    py: Python<'py>,
    world: &World,
    object_id: &str,
    order_seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let (scene, index) = world.locate(object_id)?;
    let object = &scene.objects[index];
    let theta = world.theta()?;
    let chain_ = panda::chain(panda::TCP_LINK).map_err(|e| RobotError::new_err(chain(&e)))?;
    let model = SphereModel::panda(&chain_).map_err(|e| RobotError::new_err(chain(&e)))?;
    let (found, tries, seconds) = py.detach(|| {
        let start = std::time::Instant::now();
        let target = TargetScene::new(scene, index);
        let (found, tries) = target
            .labeler(&chain_, &model, &theta)
            .first_feasible(&fixed_order(order_seed));
        (found, tries, start.elapsed().as_secs_f64())
    });
    let out = PyDict::new(py);
    out.set_item("object", &object.id)?;
    out.set_item("feasible", found.is_some())?;
    out.set_item("tries", tries)?;
    match found {
        Some((i, outcome)) => {
            let c = theta.candidate(object, i);
            out.set_item("candidate_index", i)?;
            out.set_item("base", vec![c.x, c.y, c.height, c.yaw])?;
            out.set_item("arm", c.arm)?;
            out.set_item(
                "trajectory",
                matrix_array(py, outcome.trajectory, panda::DOF),
            )?;
        }
        None => {
            for key in ["candidate_index", "base", "arm", "trajectory"] {
                out.set_item(key, py.None())?;
            }
        }
    }
    out.set_item("seconds", seconds)?;
    Ok(out)
}

/// Adds the world API to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<World>()?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(search, m)?)?;
    Ok(())
}
