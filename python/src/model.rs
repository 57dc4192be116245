//! `mpao.Model`: a trained ranking network (the shipped one by default) that ranks Θ from an RGB
//! image and plans for an object from a rendered view or a camera frame.

use std::path::PathBuf;
use std::sync::Mutex;

use mpao_perceive::Detector;
use mpao_query::{
    plan_frame, run_query, run_query_on_view, FrameSettings, QueryRun, QuerySettings,
};
use mpao_rank::input::InputImage;
use mpao_rank::ranker::Ranker;
use mpao_render::camera::Camera;
use mpao_render::view_files::{
    camera_from_json, frame_view, intrinsics_problem, FrameFiles, MAX_IMAGE_SIDE,
};
use mpao_search::theta::{ThetaSet, COLS, ROWS, SIZE};
use mpao_view::pictures::{write_query_pictures, QueryPictures};
use numpy::ndarray::{Array3, Axis};
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::{f64_array, json_to_py, matrix_array, pose, vector};
use crate::world::{view_dict, World};
use crate::{chain, ModelError, QueryError};

/// A trained MPAO ranking network with the Θ it ranks.
#[pyclass(module = "mpao", frozen)]
pub struct Model {
    /// The network (burn's CPU modules are not `Sync`: one call at a time).
    ranker: Mutex<Ranker>,
    theta: ThetaSet,
    robot: mpao_check::Robot,
    origin: String,
    /// What it was loaded from, `(path, robot, base_motion)`, as `load` took them (for pickling).
    source: (Option<PathBuf>, Option<PathBuf>, Option<String>),
    /// The model directory's content hash when it was loaded.
    hash: String,
}

impl Model {
    fn ranker(&self) -> std::sync::MutexGuard<'_, Ranker> {
        self.ranker
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// `rgb` as an `(H, W, 3)` uint8 image.
fn rgb_image(rgb: &Bound<'_, PyAny>) -> PyResult<(Vec<[u8; 3]>, usize, usize)> {
    let array: PyReadonlyArray3<u8> = rgb
        .extract()
        .map_err(|_| PyValueError::new_err("rgb: expected a uint8 array of shape (H, W, 3)"))?;
    let shape = array.shape().to_vec();
    let (h, w) = (shape[0], shape[1]);
    if shape[2] != 3
        || w == 0
        || h == 0
        || w > MAX_IMAGE_SIDE as usize
        || h > MAX_IMAGE_SIDE as usize
    {
        return Err(PyValueError::new_err(format!(
            "rgb: expected shape (H, W, 3) with H, W in 1..={MAX_IMAGE_SIDE}, got {shape:?}"
        )));
    }
    let a = array.as_array();
    let pixels = a
        .lanes(Axis(2))
        .into_iter()
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok((pixels, w, h))
}

/// The query's outcome as a dict (`mpao plan --json`'s fields), its `trajectory` an array
/// `(states, dof)` (`(states, dof + 3)`, the base's move first, for a model trained with base
/// motion), with the `view` it saw and the `scores` `(40, 11, 16)`; a `mpao._results.Result`,
/// which warns when a deprecated field name is read.
fn run_dict<'py>(py: Python<'py>, run: &QueryRun, dof: usize) -> PyResult<Bound<'py, PyDict>> {
    let json = serde_json::to_value(&run.output).map_err(|e| QueryError::new_err(e.to_string()))?;
    let fields = json_to_py(py, &json)?;
    let out = py
        .import("mpao._results")?
        .getattr("Result")?
        .call1((fields,))?
        .cast_into::<PyDict>()?;
    out.set_item("trajectory", trajectory_array(py, &run.output.plan, dof))?;
    out.set_item("scores", scores_array(py, &run.scores))?;
    out.set_item("view_images", view_dict(py, &run.view)?)?;
    Ok(out)
}

/// A plan's trajectory as an array `(states, dof)`, or `(states, dof + 3)` with base motion.
fn trajectory_array<'py>(
    py: Python<'py>,
    plan: &mpao_query::PlanCore,
    dof: usize,
) -> Bound<'py, PyArrayDyn<f64>> {
    let flat: Vec<f64> = plan.trajectory.iter().flatten().copied().collect();
    let width = if plan.base_motion.is_fixed() {
        dof
    } else {
        dof + mpao_decode::whole_body::BASE_DOF
    };
    matrix_array(py, flat, width)
}

fn scores_array<'py>(py: Python<'py>, scores: &[f32]) -> Bound<'py, PyArrayDyn<f64>> {
    let values: Vec<f64> = scores.iter().map(|&s| f64::from(s)).collect();
    Array3::from_shape_vec((SIZE / (ROWS * COLS), ROWS, COLS), values)
        .expect("7040 = 40 × 11 × 16")
        .into_dyn()
        .into_pyarray(py)
}

/// Writes `pictures` into `dir` with the GIL released, naming `out` in its error.
fn write_pictures(
    py: Python<'_>,
    pictures: &QueryPictures<'_>,
    robot: &mpao_check::Robot,
    dir: &std::path::Path,
) -> PyResult<()> {
    py.detach(|| write_query_pictures(pictures, robot, dir))
        .map(|_| ())
        .map_err(|e| QueryError::new_err(format!("out {}: {}", dir.display(), chain(&e))))
}

#[pymethods]
impl Model {
    /// The model in directory `path` (from `mpao train`), or the model that ships with mpao
    /// (trained on the `paper` preset, seed 0) when `path` is None: the fixed-base one, or the one
    /// trained with base motion for `base_motion="holonomic"`; given with `path`, `base_motion`
    /// must be the model's. It plans for `robot`, a robot directory from `mpao robot import`
    /// (default: the built-in Panda), which must be the robot its Θ was made for.
    #[staticmethod]
    #[pyo3(signature = (path = None, robot = None, base_motion = None))]
    fn load(
        py: Python<'_>,
        path: Option<PathBuf>,
        robot: Option<PathBuf>,
        base_motion: Option<String>,
    ) -> PyResult<Self> {
        let robot_dir = robot;
        let robot = crate::load_robot(robot_dir.as_deref())?;
        let asked = base_motion
            .as_deref()
            .map(|m| crate::parse_base_motion(m, "base_motion"))
            .transpose()?;
        let (model, hash) = py
            .detach(|| -> Result<_, String> {
                let model = mpao_rank::run_setup::query_model(path.as_deref(), asked, None, &robot)
                    .map_err(|e| chain(&e))?;
                let hash = model.dir.content_hash().map_err(|e| chain(&e))?;
                Ok((model, hash))
            })
            .map_err(ModelError::new_err)?;
        let mpao_rank::run_setup::QueryModel {
            dir, ranker, theta, ..
        } = model;
        Ok(Self {
            ranker: Mutex::new(ranker),
            theta,
            robot,
            origin: dir.describe(),
            source: (path, robot_dir, base_motion),
            hash,
        })
    }

    /// The model `load(path, robot, base_motion)` gives, refused unless its files and its
    /// robot's hash to what they did when it was pickled.
    #[staticmethod]
    #[pyo3(signature = (path, robot, hash, robot_hash, base_motion = None))]
    fn _load_verified(
        py: Python<'_>,
        path: Option<PathBuf>,
        robot: Option<PathBuf>,
        hash: String,
        robot_hash: String,
        base_motion: Option<String>,
    ) -> PyResult<Self> {
        let model = Self::load(py, path, robot, base_motion)?;
        if model.hash != hash || model.robot.hash() != robot_hash {
            return Err(ModelError::new_err(format!(
                "{}: its files or its robot's changed since the model was pickled",
                model.origin
            )));
        }
        Ok(model)
    }

    /// Pickles as where it was loaded from and the hashes of what it read there (checked when it
    /// is unpickled).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let rebuild = py.import("mpao")?.getattr("_rebuild")?;
        let args = (
            self.source.0.clone(),
            self.source.1.clone(),
            self.hash.clone(),
            self.robot.hash().to_string(),
            self.source.2.clone(),
        );
        (rebuild, ("Model", "_load_verified", args)).into_pyobject(py)
    }

    /// f's scores (logits) of the 7040 candidates for one RGB image `(H, W, 3)` uint8 with the
    /// red target marker drawn at `handle_pixel` `(u, v)`, as `(40, 11, 16)`: channel = arm ×
    /// 4 + height, then the base grid's rows and columns (index order of Θ).
    #[pyo3(signature = (rgb, handle_pixel))]
    fn rank<'py>(
        &self,
        py: Python<'py>,
        rgb: &Bound<'py, PyAny>,
        handle_pixel: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (pixels, w, h) = rgb_image(rgb)?;
        let marker = vector(handle_pixel, "handle_pixel", 2)?;
        let scores = py.detach(|| {
            let ranker = self.ranker();
            let c = ranker.config();
            let image = InputImage::from_rgb(
                &pixels,
                w,
                h,
                [marker[0], marker[1]],
                c.input_width,
                c.input_height,
            );
            ranker.scores(&image).0
        });
        Ok(scores_array(py, &scores))
    }

    /// One MPAO query on `object_id`: rank Θ from the view, decode in ranking order until a
    /// plan passes the check against what the depth image shows, and judge it in the full scene.
    /// The view is rendered (`view`, `seed`, as `mpao plan`), or given as a camera frame posed
    /// in the world's frame: `rgb` `(H, W, 3)` uint8 (without the marker: it is drawn), `depth`
    /// `(H, W)` float metres or uint16 millimetres (0 where nothing is seen), `camera` a dict
    /// with `intrinsics` 3 × 3 and
    /// `scene_from_camera` 4 × 4 (x right, y down, z forward). Returns a dict with `mpao plan
    /// --json`'s fields. With `out`, also writes what `mpao plan --out` writes there: the view,
    /// the ranking heat map, the observation, the plan's states and its 3D view (`plan.html`).
    #[pyo3(signature = (world, object_id, view = 0, seed = 0, rgb = None, depth = None, camera = None, max_tries = 100, base_support = true, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        world: &World,
        object_id: &str,
        view: usize,
        seed: i128,
        rgb: Option<&Bound<'py, PyAny>>,
        depth: Option<&Bound<'py, PyAny>>,
        camera: Option<&Bound<'py, PyDict>>,
        max_tries: usize,
        base_support: bool,
        out: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let seed = crate::arrays::seed(seed, "seed")?;
        if !(1..=SIZE).contains(&max_tries) {
            return Err(PyValueError::new_err(format!(
                "max_tries: {max_tries} is not in 1..={SIZE}"
            )));
        }
        let (scene, index) = world.locate(object_id)?;
        let settings = QuerySettings {
            view,
            view_files: None,
            seed,
            max_tries,
            base_support,
            detect: None,
            robot: Some(&self.robot),
        };
        let given = match (rgb, depth, camera) {
            (None, None, None) => None,
            (Some(rgb), Some(depth), Some(camera)) => {
                let handle = scene.objects[index].handle.position;
                Some(camera_frame(rgb, depth, camera, &handle)?)
            }
            _ => {
                return Err(PyValueError::new_err(
                    "rgb, depth and camera: give all three or none",
                ))
            }
        };
        let inner = &world.inner;
        let run = py
            .detach(|| {
                let ranker = self.ranker();
                match given {
                    Some(v) => run_query_on_view(
                        inner,
                        &self.theta,
                        &ranker,
                        object_id,
                        v,
                        false,
                        settings,
                    ),
                    None => run_query(inner, &self.theta, &ranker, object_id, settings),
                }
            })
            .map_err(|e| QueryError::new_err(chain(&e)))?;
        if let Some(dir) = &out {
            let pictures = QueryPictures::of_run(&run, inner)
                .ok_or_else(|| QueryError::new_err("the planned object is not in the world"))?;
            write_pictures(py, &pictures, &self.robot, dir)?;
        }
        run_dict(py, &run, self.robot.chain.dof())
    }

    /// Plans from one camera frame alone, with no world, as `mpao plan --rgbd PREFIX --detect
    /// DET` without `--world` does: `rgb` `(H, W, 3)` uint8, `depth` `(H, W)` uint16 millimetres
    /// (as the depth PNG holds them) or float metres (0 where nothing is seen), `camera` the dict
    /// a camera file holds (`width`, `height`, `fx`, `fy`, `cx`, `cy`, `scene_from_camera` with
    /// `translation` and `rotation` rows, in a floor frame; optionally `handle_pixel`), `pixel`
    /// `(u, v)` (default: the camera's `handle_pixel`), `detector` `"geometric"` or a directory
    /// from `mpao detect train`. Returns that command's JSON as a dict, `trajectory` an array.
    /// With `out`, also writes that command's `--out` pictures and 3D view there.
    #[pyo3(signature = (rgb, depth, camera, pixel = None, detector = "geometric", max_tries = 100, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn plan_frame<'py>(
        &self,
        py: Python<'py>,
        rgb: &Bound<'py, PyAny>,
        depth: &Bound<'py, PyAny>,
        camera: &Bound<'py, PyDict>,
        pixel: Option<&Bound<'py, PyAny>>,
        detector: &str,
        max_tries: usize,
        out: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(1..=SIZE).contains(&max_tries) {
            return Err(PyValueError::new_err(format!(
                "max_tries: {max_tries} is not in 1..={SIZE}"
            )));
        }
        let text: String = py
            .import("json")?
            .call_method1("dumps", (camera,))?
            .extract()?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| PyValueError::new_err(format!("camera: {e}")))?;
        let (camera, marked_pixel) =
            camera_from_json(value, "camera").map_err(|e| PyValueError::new_err(chain(&e)))?;
        let (pixels, w, h) = rgb_image(rgb)?;
        if (w, h) != (camera.width as usize, camera.height as usize) {
            return Err(PyValueError::new_err(format!(
                "rgb: {w} × {h} pixels, but the camera says {} × {}",
                camera.width, camera.height
            )));
        }
        let files = FrameFiles {
            camera,
            marked_pixel,
            rgb: pixels,
            depth: frame_depth(depth, w, h)?,
        };
        let pixel = pixel
            .map(|p| vector(p, "pixel", 2).map(|v| [v[0], v[1]]))
            .transpose()?;
        let detector = Detector::open(detector)
            .map_err(|e| ModelError::new_err(format!("detector {detector:?}: {}", chain(&e))))?;
        let run = py
            .detach(|| {
                let ranker = self.ranker();
                plan_frame(
                    &files,
                    pixel,
                    &self.theta,
                    &ranker,
                    FrameSettings {
                        detector: &detector,
                        robot: &self.robot,
                        max_tries,
                        base_support: true,
                    },
                )
            })
            .map_err(|e| QueryError::new_err(chain(&e)))?;
        if let Some(dir) = &out {
            write_pictures(py, &QueryPictures::of_frame(&run), &self.robot, dir)?;
        }
        let json =
            serde_json::to_value(&run.output).map_err(|e| QueryError::new_err(e.to_string()))?;
        let out = json_to_py(py, &json)?.cast_into::<PyDict>()?;
        out.set_item(
            "trajectory",
            trajectory_array(py, &run.output.plan, self.robot.chain.dof()),
        )?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("Model({})", self.origin)
    }
}

/// A frame's depth `(h, w)`: uint16 millimetres, as a depth PNG holds them (0: nothing seen),
/// or float metres in 0…100 (0: nothing seen); in metres, +∞ where nothing is seen.
fn frame_depth(depth: &Bound<'_, PyAny>, w: usize, h: usize) -> PyResult<Vec<f32>> {
    if let Ok(mm) = depth.extract::<numpy::PyReadonlyArray2<u16>>() {
        if mm.shape() != [h, w] {
            return Err(crate::arrays::shape_error(
                "depth",
                &format!("({h}, {w}) as rgb"),
                mm.shape(),
            ));
        }
        return Ok(mm
            .as_array()
            .iter()
            .map(|&v| {
                if v == 0 {
                    f32::INFINITY
                } else {
                    f32::from(v) / 1000.0
                }
            })
            .collect());
    }
    let d = f64_array(depth, "depth")?;
    if d.shape() != [h, w] {
        return Err(crate::arrays::shape_error(
            "depth",
            &format!("({h}, {w}) as rgb"),
            d.shape(),
        ));
    }
    if let Some(v) = d.iter().find(|v| !(0.0..=100.0).contains(*v)) {
        return Err(PyValueError::new_err(format!(
            "depth: {v} is not a depth in 0…100 m (0: nothing seen)"
        )));
    }
    Ok(d.iter()
        .map(|&v| if v > 0.0 { v as f32 } else { f32::INFINITY })
        .collect())
}

/// A camera frame from arrays, checked as `mpao plan --rgbd` checks its files.
fn camera_frame(
    rgb: &Bound<'_, PyAny>,
    depth: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyDict>,
    handle: &nalgebra::Vector3<f64>,
) -> PyResult<mpao_render::views::View> {
    let (pixels, w, h) = rgb_image(rgb)?;
    let depth = frame_depth(depth, w, h)?;
    let item = |key: &str| {
        camera.get_item(key)?.ok_or_else(|| {
            PyValueError::new_err(format!(
                "camera: no `{key}` (expected intrinsics 3 × 3, scene_from_camera 4 × 4)"
            ))
        })
    };
    let k = f64_array(&item("intrinsics")?, "camera['intrinsics']")?;
    if k.shape() != [3, 3] {
        return Err(crate::arrays::shape_error(
            "camera['intrinsics']",
            "(3, 3)",
            k.shape(),
        ));
    }
    let (fx, fy, cx, cy) = (k[[0, 0]], k[[1, 1]], k[[0, 2]], k[[1, 2]]);
    if let Some(problem) = intrinsics_problem(w as u32, h as u32, [fx, fy, cx, cy]) {
        return Err(PyValueError::new_err(format!(
            "camera['intrinsics']: {problem}"
        )));
    }
    let camera = Camera {
        width: w as u32,
        height: h as u32,
        fx,
        fy,
        cx,
        cy,
        scene_from_camera: pose(&item("scene_from_camera")?, "camera['scene_from_camera']")?,
    };
    frame_view(camera, pixels, depth, None, handle)
        .map_err(|r| PyValueError::new_err(format!("camera: {r}")))
}

/// Adds the model API to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    Ok(())
}
