//! `mpao.Robot` (FK, Jacobian, IK of a serial chain), `mpao.TaskPath` and `mpao.seqik`.

use mpao_check::report::{plan_failure_json, seqik_failure_json};
use mpao_decode::{IkParams, IkSolver, PlanTolerances, SeqikProblem, TaskPath as Path};
use mpao_robot::{panda, KinematicsData, SerialChain};
use nalgebra::{Unit, Vector3};
use numpy::ndarray::{Array3, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;

use crate::arrays::{
    json_to_py, matrix, matrix_array, pose, pose_array, poses, rows, set_evaluation, vector,
};
use crate::{chain, RobotError};

/// A robot arm as a serial chain from its URDF's root link to a tip link.
#[pyclass(module = "mpao", frozen)]
pub struct Robot {
    pub(crate) chain: SerialChain,
    /// The URDF text the chain was read from (what a pickled robot is rebuilt from).
    urdf: std::sync::Arc<str>,
}

fn robot_error(e: mpao_robot::RobotError) -> PyErr {
    RobotError::new_err(chain(&e))
}

#[pymethods]
impl Robot {
    /// The built-in Franka Panda, tip `panda_hand_tcp` (or `tip_link`).
    #[staticmethod]
    #[pyo3(signature = (tip_link = "panda_hand_tcp"))]
    fn panda(tip_link: &str) -> PyResult<Self> {
        Ok(Self {
            chain: panda::chain(tip_link).map_err(robot_error)?,
            urdf: panda::URDF.into(),
        })
    }

    /// A robot read from a URDF file, the chain from `root_link` (default: the URDF's root
    /// link) to `tip_link`; poses are in `root_link`'s frame.
    #[staticmethod]
    #[pyo3(signature = (path, tip_link, root_link = None))]
    fn from_urdf(
        path: std::path::PathBuf,
        tip_link: &str,
        root_link: Option<&str>,
    ) -> PyResult<Self> {
        if path.is_dir() {
            return Err(RobotError::new_err(format!(
                "path {}: a directory, not a URDF file; a robot directory from `mpao robot import` is read with Robot.load(DIR)",
                path.display()
            )));
        }
        let chain = SerialChain::from_urdf_file(&path, root_link, tip_link).map_err(robot_error)?;
        let urdf = std::fs::read_to_string(&path).map_err(|e| {
            RobotError::new_err(format!("path {}: cannot read: {e}", path.display()))
        })?;
        Ok(Self {
            chain,
            urdf: urdf.into(),
        })
    }

    /// A robot from URDF text, the chain from `root_link` to `tip_link`: how a pickled robot
    /// comes back.
    #[staticmethod]
    fn _from_urdf_text(text: &str, tip_link: &str, root_link: &str) -> PyResult<Self> {
        Ok(Self {
            chain: SerialChain::from_urdf_str(text, Some(root_link), tip_link)
                .map_err(robot_error)?,
            urdf: text.into(),
        })
    }

    /// Pickles as its URDF text, root link and tip link.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let rebuild = py.import("mpao")?.getattr("_rebuild")?;
        let args = (
            &*self.urdf,
            self.chain.tip_link.as_str(),
            self.chain.base_link.as_str(),
        );
        (rebuild, ("Robot", "_from_urdf_text", args)).into_pyobject(py)
    }

    /// The chain's root link: the frame every pose of this robot is in.
    #[getter]
    fn root_link(&self) -> String {
        self.chain.base_link.clone()
    }

    /// A robot directory from `mpao robot import`: the chain every stage plans with (from the
    /// directory's root to its grasp frame), the same as the CLI's `--robot DIR`.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        let robot = crate::load_robot(Some(&path))?;
        Ok(Self {
            chain: robot.chain,
            urdf: robot.urdf.into(),
        })
    }

    /// Number of moving joints.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The tip link FK reports and IK solves for.
    #[getter]
    fn tip_link(&self) -> String {
        self.chain.tip_link.clone()
    }

    /// The moving joints' names, root to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Lower joint limits, shape `(dof,)` (rad or m).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        numpy::ndarray::Array1::from_iter(self.chain.lower_limits())
            .into_dyn()
            .into_pyarray(py)
    }

    /// Upper joint limits, shape `(dof,)`.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        numpy::ndarray::Array1::from_iter(self.chain.upper_limits())
            .into_dyn()
            .into_pyarray(py)
    }

    /// The tip's pose in the base frame: `q` of shape `(dof,)` gives `(4, 4)`, a batch `(n, dof)`
    /// gives `(n, 4, 4)`.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.per_state(py, q, [4, 4], |chain, data, row, out| {
            chain.forward_kinematics(data, row);
            out.extend_from_slice(&matrix(data.tip()));
        })
    }

    /// The 6 × dof geometric Jacobian of the tip in the base frame (rows: linear then angular
    /// velocity); a batch `(n, dof)` gives `(n, 6, dof)`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.chain.dof();
        self.per_state(py, q, [6, n], |chain, data, row, out| {
            chain.fk_and_jacobian(data, row);
            let j = data.jacobian();
            out.extend((0..6).flat_map(|r| (0..n).map(move |c| j[(r, c)])));
        })
    }

    /// IK for the tip at `target` (4 × 4): from `seed` (shape `(dof,)`) when given, otherwise
    /// from random seeds within the limits (`rng_seed` makes them repeatable), with up to
    /// `restarts` random restarts. Returns a dict: `q` (None unless converged), `converged`,
    /// `position_error_m`, `rotation_error_rad`, `iterations`, `restarts`, `failure`.
    #[pyo3(signature = (target, seed = None, restarts = 100, rng_seed = 0, position_tolerance = 1e-5, rotation_tolerance = 1e-5, max_iterations = 60))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        restarts: usize,
        rng_seed: i128,
        position_tolerance: f64,
        rotation_tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rng_seed = crate::arrays::seed(rng_seed, "rng_seed")?;
        let params = ik_params(
            restarts,
            position_tolerance,
            rotation_tolerance,
            max_iterations,
        )?;
        if crate::arrays::f64_array(target, "target")?.ndim() == 3 {
            return self.ik_batch(py, target, seed, params, rng_seed);
        }
        let target = pose(target, "target")?;
        let seed = seed
            .map(|s| vector(s, "seed", self.chain.dof()))
            .transpose()?;
        let (report, q) =
            py.detach(|| solve_one(&self.chain, params, &target, seed.as_deref(), rng_seed, 0));
        let out = PyDict::new(py);
        let converged = report.converged();
        if converged {
            out.set_item(
                "q",
                numpy::ndarray::Array1::from(q).into_dyn().into_pyarray(py),
            )?;
        } else {
            out.set_item("q", py.None())?;
        }
        out.set_item("converged", converged)?;
        out.set_item("position_error_m", report.position_error)?;
        out.set_item("rotation_error_rad", report.rotation_error)?;
        out.set_item("iterations", report.iterations)?;
        out.set_item("restarts", report.restarts)?;
        out.set_item("failure", report.failure.map(|f| f.as_str()))?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(dof={}, tip_link={:?})",
            self.chain.dof(),
            self.chain.tip_link
        )
    }
}

/// IK's parameters, each checked against its range.
fn ik_params(
    restarts: usize,
    position_tolerance: f64,
    rotation_tolerance: f64,
    max_iterations: usize,
) -> PyResult<IkParams> {
    if restarts > 10_000 || max_iterations > 100_000 || max_iterations == 0 {
        return Err(PyValueError::new_err(
            "restarts: at most 10000; max_iterations: 1 to 100000",
        ));
    }
    for (name, v) in [
        ("position_tolerance", position_tolerance),
        ("rotation_tolerance", rotation_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 1.0) {
            return Err(PyValueError::new_err(format!(
                "{name}: {v} is not in (0, 1]"
            )));
        }
    }
    Ok(IkParams {
        position_tolerance,
        rotation_tolerance,
        max_iterations,
        restarts,
        ..IkParams::default()
    })
}

/// One IK solve from `seed` (or cold), its random numbers from `rng_seed`'s stream `stream`
/// (row `stream` of a batch; a single call is stream 0): the report and the last configuration.
fn solve_one(
    chain: &SerialChain,
    params: IkParams,
    target: &mpao_robot::Pose,
    seed: Option<&[f64]>,
    rng_seed: u64,
    stream: u64,
) -> (mpao_decode::IkReport, Vec<f64>) {
    solve_with(
        &mut IkSolver::new(chain, params),
        target,
        seed,
        rng_seed,
        stream,
    )
}

/// [`solve_one`] with a solver (and its workspace) reused across solves.
fn solve_with(
    solver: &mut IkSolver<'_>,
    target: &mpao_robot::Pose,
    seed: Option<&[f64]>,
    rng_seed: u64,
    stream: u64,
) -> (mpao_decode::IkReport, Vec<f64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(rng_seed);
    rng.set_stream(stream);
    let report = match seed {
        Some(s) => solver.solve(target, s, &mut rng),
        None => solver.solve_cold(target, &mut rng),
    };
    (report, solver.solution().to_vec())
}

impl Robot {
    /// IK for a batch of targets `(n, 4, 4)` with seeds `(n, dof)` or none, rows solved in
    /// parallel with the GIL released (row `i` draws its random numbers from `rng_seed`'s stream
    /// `i`: the same answers for any thread count). Returns a dict of arrays.
    fn ik_batch<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        params: IkParams,
        rng_seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        use rayon::prelude::*;
        let targets = crate::arrays::poses(target, "target")?;
        let dof = self.chain.dof();
        let seeds = match seed {
            None => None,
            Some(s) => {
                let a = crate::arrays::f64_array(s, "seed")?;
                if a.shape() != [targets.len(), dof] {
                    return Err(crate::arrays::shape_error(
                        "seed",
                        &format!("({}, {dof}) as target", targets.len()),
                        a.shape(),
                    ));
                }
                Some(a.iter().copied().collect::<Vec<f64>>())
            }
        };
        let solved: Vec<(mpao_decode::IkReport, Vec<f64>)> = py.detach(|| {
            targets
                .par_iter()
                .enumerate()
                .map_init(
                    || IkSolver::new(&self.chain, params),
                    |solver, (i, t)| {
                        let s = seeds.as_ref().map(|v| &v[i * dof..(i + 1) * dof]);
                        solve_with(solver, t, s, rng_seed, i as u64)
                    },
                )
                .collect()
        });
        let n = solved.len();
        let mut q = Vec::with_capacity(n * dof);
        for (report, solution) in &solved {
            if report.converged() {
                q.extend_from_slice(solution);
            } else {
                q.extend(std::iter::repeat_n(f64::NAN, dof));
            }
        }
        let column = |f: &dyn Fn(&mpao_decode::IkReport) -> f64| {
            numpy::ndarray::Array1::from_iter(solved.iter().map(|(r, _)| f(r)))
                .into_dyn()
                .into_pyarray(py)
        };
        let out = PyDict::new(py);
        out.set_item("q", crate::arrays::matrix_array(py, q, dof))?;
        let converged: Vec<bool> = solved.iter().map(|(r, _)| r.converged()).collect();
        out.set_item(
            "converged",
            numpy::ndarray::Array1::from(converged).into_pyarray(py),
        )?;
        out.set_item("position_error_m", column(&|r| r.position_error))?;
        out.set_item("rotation_error_rad", column(&|r| r.rotation_error))?;
        out.set_item("iterations", column(&|r| r.iterations as f64))?;
        out.set_item("restarts", column(&|r| r.restarts as f64))?;
        let failures: Vec<Option<&str>> = solved
            .iter()
            .map(|(r, _)| r.failure.map(|f| f.as_str()))
            .collect();
        out.set_item("failure", failures)?;
        Ok(out)
    }

    /// `shape` numbers per configuration of `q` (one `(dof,)` or a batch `(n, dof)`), written by
    /// `f` with the GIL released: an array of `shape`, or `(n, …shape)` for a batch.
    fn per_state<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        shape: [usize; 2],
        f: impl Fn(&SerialChain, &mut KinematicsData, &[f64], &mut Vec<f64>) + Send + Sync,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.chain.dof();
        let (values, batched) = rows(q, "q", n)?;
        let out = py.detach(|| {
            let mut data = KinematicsData::new(&self.chain);
            let mut out = Vec::with_capacity(values.len() / n.max(1) * shape[0] * shape[1]);
            for row in values.chunks(n.max(1)) {
                f(&self.chain, &mut data, row, &mut out);
            }
            out
        });
        let count = out.len() / (shape[0] * shape[1]).max(1);
        let array = Array3::from_shape_vec((count, shape[0], shape[1]), out)
            .expect("whole states")
            .into_dyn();
        let array = if batched {
            array
        } else {
            array
                .into_shape_with_order(IxDyn(&shape))
                .expect("one state")
        };
        Ok(array.into_pyarray(py))
    }
}

/// An end-effector task path: a line (a drawer) or an arc (a door), in the robot's base frame.
#[pyclass(module = "mpao", frozen)]
pub struct TaskPath {
    pub(crate) path: Path,
}

fn unit(v: Vec<f64>, name: &str) -> PyResult<Unit<Vector3<f64>>> {
    let v = Vector3::new(v[0], v[1], v[2]);
    Unit::try_new(v, 1e-9)
        .ok_or_else(|| PyValueError::new_err(format!("{name}: a zero vector has no direction")))
}

#[pymethods]
impl TaskPath {
    /// The grasp translating from `start` (4 × 4) along `direction` (3,) by `length` metres.
    #[staticmethod]
    fn line(start: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, length: f64) -> PyResult<Self> {
        if !(length.is_finite() && length > 0.0 && length <= 10.0) {
            return Err(PyValueError::new_err(format!(
                "length: {length} is not in (0, 10] m"
            )));
        }
        Ok(Self {
            path: Path::Line {
                start: pose(start, "start")?,
                direction: unit(vector(direction, "direction", 3)?, "direction")?,
                length,
            },
        })
    }

    /// The grasp turning from `start` (4 × 4) by `angle` radians about the axis through
    /// `axis_point` (3,) along `axis_direction` (3,), right-handed.
    #[staticmethod]
    fn arc(
        start: &Bound<'_, PyAny>,
        axis_point: &Bound<'_, PyAny>,
        axis_direction: &Bound<'_, PyAny>,
        angle: f64,
    ) -> PyResult<Self> {
        if !(angle.is_finite() && angle > 0.0 && angle <= 2.0 * std::f64::consts::PI) {
            return Err(PyValueError::new_err(format!(
                "angle: {angle} is not in (0, 2π] rad"
            )));
        }
        let p = vector(axis_point, "axis_point", 3)?;
        Ok(Self {
            path: Path::Arc {
                start: pose(start, "start")?,
                axis_point: Vector3::new(p[0], p[1], p[2]),
                axis_direction: unit(
                    vector(axis_direction, "axis_direction", 3)?,
                    "axis_direction",
                )?,
                angle,
            },
        })
    }

    /// Pickles as the constructor call that makes this path again.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let rows = |p: &mpao_robot::pose::Pose| -> Vec<Vec<f64>> {
            crate::arrays::matrix(p)
                .chunks(4)
                .map(<[f64]>::to_vec)
                .collect()
        };
        let rebuild = py.import("mpao")?.getattr("_rebuild")?;
        let v = |v: &Vector3<f64>| vec![v.x, v.y, v.z];
        match &self.path {
            Path::Line {
                start,
                direction,
                length,
            } => (
                rebuild,
                ("TaskPath", "line", (rows(start), v(direction), *length)),
            )
                .into_pyobject(py),
            Path::Arc {
                start,
                axis_point,
                axis_direction,
                angle,
            } => (
                rebuild,
                (
                    "TaskPath",
                    "arc",
                    (rows(start), v(axis_point), v(axis_direction), *angle),
                ),
            )
                .into_pyobject(py),
        }
    }

    /// `n` poses at evenly spaced parameters from closed to fully open, shape `(n, 4, 4)`.
    #[pyo3(signature = (n = 10))]
    fn waypoints<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if !(2..=10_000).contains(&n) {
            return Err(PyValueError::new_err(format!("n: {n} is not in 2..=10000")));
        }
        Ok(pose_array(py, &self.path.waypoints(n)))
    }
}

/// Decodes `theta0` along the task path's waypoints with SeqIK and checks the plan with the
/// paper's metric (0.01 rad steps, 0.01 m / 0.01 rad from the path; no collisions). `waypoints`
/// `(n, 4, 4)` replaces the path's 10 evenly spaced ones. Returns a dict as `mpao seqik` prints,
/// its `trajectory` an array `(states, dof)`.
#[pyfunction]
#[pyo3(signature = (robot, theta0, path, waypoints = None, substeps = 3))]
pub fn seqik<'py>(
    py: Python<'py>,
    robot: &Robot,
    theta0: &Bound<'py, PyAny>,
    path: &TaskPath,
    waypoints: Option<&Bound<'py, PyAny>>,
    substeps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if !mpao_decode::SUBSTEPS_RANGE.contains(&substeps) {
        return Err(PyValueError::new_err(format!(
            "substeps: {substeps} is not in {:?}",
            mpao_decode::SUBSTEPS_RANGE
        )));
    }
    let waypoints = match waypoints {
        Some(w) => poses(w, "waypoints")?,
        None => path.path.waypoints(10),
    };
    if waypoints.len() < 2 || waypoints.len() > 10_000 {
        return Err(PyValueError::new_err(
            "waypoints: expected 2 to 10000 poses",
        ));
    }
    let problem = SeqikProblem {
        theta0: vector(theta0, "theta0", robot.chain.dof())?,
        path: path.path.clone(),
        waypoints,
        tolerances: PlanTolerances::default(),
        substeps,
    };
    let decoded = py.detach(|| problem.decode_and_check(&robot.chain));
    let out = PyDict::new(py);
    out.set_item("success", decoded.success())?;
    let dof = robot.chain.dof();
    out.set_item(
        "trajectory",
        matrix_array(py, decoded.trajectory.clone(), dof),
    )?;
    out.set_item("waypoints", problem.waypoints.len())?;
    out.set_item("substeps", substeps)?;
    let e = decoded.evaluation;
    set_evaluation(&out, e)?;
    let failure = match (&decoded.seqik_failure, &e) {
        (Some(f), _) => Some(seqik_failure_json(f)),
        (None, Some(e)) => e.failure.map(plan_failure_json),
        (None, None) => None,
    };
    out.set_item("failure", json_to_py(py, &failure.unwrap_or_default())?)?;
    out.set_item("micros", decoded.micros)?;
    Ok(out)
}

/// Adds the robot API to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<TaskPath>()?;
    m.add_function(wrap_pyfunction!(seqik, m)?)?;
    Ok(())
}
