//! Python bindings of mpao (`import mpao`): the robot's kinematics, SeqIK, ArtObjSim worlds and
//! their views, the feasibility check, the full-information search, labelling, training and
//! MPAO's query, with numpy arrays in and out. The Python package `mpao` re-exports this module, `mpao._mpao`.

mod arrays;
mod demo;
mod evaluation;
mod interrupt;
mod jobs;
mod model;
mod robot;
mod world;

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

// Signatures spell their defaults as literals, so `help()` and `inspect.signature` show them; the
// build fails if a literal ever stops being the library's value.
const _: () = assert!(mpao_decode::DEFAULT_SUBSTEPS == 3);
const _: () = assert!(same_str(mpao_robot::panda::TCP_LINK, "panda_hand_tcp"));

/// Whether two strings are equal, at compile time.
const fn same_str(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

create_exception!(
    mpao,
    Error,
    PyException,
    "Every error mpao raises (besides ValueError for bad arrays)."
);
create_exception!(
    mpao,
    RobotError,
    Error,
    "A robot could not be built or solved for (URDF, link, joints)."
);
create_exception!(
    mpao,
    WorldError,
    Error,
    "A world could not be generated, read or queried (ids, files)."
);
create_exception!(
    mpao,
    ModelError,
    Error,
    "A model directory could not be read or does not fit."
);
create_exception!(
    mpao,
    QueryError,
    Error,
    "A query could not run (object, view, view files)."
);

/// An error and every cause under it, as `anyhow` prints them: `outer: cause: root cause`.
pub(crate) fn chain(error: &dyn std::error::Error) -> String {
    mpao_world::error::with_causes(error)
}

#[pymodule]
fn _mpao(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("QueryError", py.get_type::<QueryError>())?;
    robot::register(m)?;
    world::register(m)?;
    model::register(m)?;
    jobs::register(m)?;
    evaluation::register(m)?;
    demo::register(m)?;
    m.add_function(wrap_pyfunction!(run_cli, m)?)?;
    Ok(())
}

/// Runs the `mpao` command line `argv` (the program name first, as `sys.argv`) with the GIL
/// released and returns its exit status: the `mpao` console script.
#[pyfunction]
fn run_cli(py: Python<'_>, argv: Vec<std::ffi::OsString>) -> u8 {
    py.detach(|| mpao_cli::run_with_args(argv))
}

/// `"fixed"` or `"holonomic"` as the library's base motion; anything else is refused naming the
/// argument `arg`.
pub(crate) fn parse_base_motion(
    value: &str,
    arg: &str,
) -> pyo3::PyResult<mpao_decode::whole_body::BaseMotion> {
    use mpao_decode::whole_body::BaseMotion;
    match value {
        "fixed" => Ok(BaseMotion::Fixed),
        "holonomic" => Ok(BaseMotion::Holonomic),
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{arg}: {other:?} is not \"fixed\" or \"holonomic\""
        ))),
    }
}

/// The robot of a `robot` argument: a robot directory from `mpao robot import` (checked as
/// `--robot` is), or the built-in Panda for `None`.
pub(crate) fn load_robot(path: Option<&std::path::Path>) -> pyo3::PyResult<mpao_check::Robot> {
    mpao_rank::run_setup::planning_robot(path)
        .map_err(|e| RobotError::new_err(format!("robot {}", chain(&e))))
}
