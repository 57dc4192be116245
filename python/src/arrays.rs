//! numpy arrays in and out: inputs converted to float64 and checked (shape, finiteness) with a
//! `ValueError` that names the argument; poses as 4 × 4 matrices; JSON values as Python objects.

use mpao_robot::Pose;
use nalgebra::{Matrix3, Matrix4, Rotation3, Translation3};
use numpy::ndarray::{Array2, Array3, ArrayD};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `value` as a float64 array: numpy arrays of booleans, integers or floats and (nested)
/// sequences of numbers are accepted; complex, object and string data are refused, and so is any
/// NaN or infinity.
pub fn f64_array(value: &Bound<'_, PyAny>, name: &str) -> PyResult<ArrayD<f64>> {
    // The fast path: already a float64 array (no conversion, ~100 ns).
    let array = if let Ok(a) = value.cast::<PyArrayDyn<f64>>() {
        a.readonly().as_array().to_owned()
    } else {
        let np = value.py().import("numpy")?;
        let converted = np
            .call_method1("asarray", (value,))
            .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
        let dtype = converted.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(PyValueError::new_err(format!(
                "{name}: expected real numbers (converted to float64), got dtype {}",
                dtype.str()?
            )));
        }
        let as_f64 = converted.call_method1("astype", ("float64",))?;
        let read: PyReadonlyArrayDyn<f64> = as_f64.extract()?;
        read.as_array().to_owned()
    };
    if let Some((i, v)) = array.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: element {i} (flat index) is {v}: expected finite numbers"
        )));
    }
    Ok(array)
}

/// A `ValueError` for `name` whose shape is not `expected`.
pub fn shape_error(name: &str, expected: &str, shape: &[usize]) -> PyErr {
    PyValueError::new_err(format!("{name}: expected shape {expected}, got {shape:?}"))
}

/// `value` as one vector of `n` numbers.
pub fn vector(value: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let a = f64_array(value, name)?;
    if a.shape() != [n] {
        return Err(shape_error(name, &format!("({n},)"), a.shape()));
    }
    Ok(a.iter().copied().collect())
}

/// `value` as one vector of `n` numbers (`(n,)` → one row) or a batch of them (`(m, n)`);
/// whether it was a batch.
pub fn rows(value: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<(Vec<f64>, bool)> {
    let a = f64_array(value, name)?;
    match a.shape() {
        [k] if *k == n => Ok((a.iter().copied().collect(), false)),
        [_, k] if *k == n => Ok((a.iter().copied().collect(), true)),
        s => Err(shape_error(name, &format!("({n},) or (m, {n})"), s)),
    }
}

/// `value` as a rigid transform: a 4 × 4 homogeneous matrix with an orthonormal, right-handed
/// rotation (to 1e-6) and last row 0 0 0 1.
pub fn pose(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Pose> {
    let a = f64_array(value, name)?;
    if a.shape() != [4, 4] {
        return Err(shape_error(name, "(4, 4)", a.shape()));
    }
    pose_from(&a.iter().copied().collect::<Vec<_>>(), name)
}

/// `value` as `n` rigid transforms, shape `(n, 4, 4)`.
pub fn poses(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Pose>> {
    let a = f64_array(value, name)?;
    match a.shape() {
        [_, 4, 4] => {
            let flat: Vec<f64> = a.iter().copied().collect();
            flat.chunks(16)
                .enumerate()
                .map(|(i, m)| pose_from(m, &format!("{name}[{i}]")))
                .collect()
        }
        s => Err(shape_error(name, "(n, 4, 4)", s)),
    }
}

fn pose_from(m: &[f64], name: &str) -> PyResult<Pose> {
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let orthonormal =
        (r.transpose() * r - Matrix3::identity()).abs().max() < 1e-6 && r.determinant() > 0.0;
    let last_row = [m[12], m[13], m[14], m[15]] == [0.0, 0.0, 0.0, 1.0];
    if !orthonormal || !last_row {
        return Err(PyValueError::new_err(format!(
            "{name}: not a rigid transform (the rotation block must be orthonormal with \
             determinant +1 to 1e-6, the last row 0 0 0 1)"
        )));
    }
    Ok(Pose::from_parts(
        Translation3::new(m[3], m[7], m[11]),
        Rotation3::from_matrix_unchecked(r),
    ))
}

/// A pose as its 4 × 4 homogeneous matrix (row-major).
pub fn matrix(pose: &Pose) -> [f64; 16] {
    let m: Matrix4<f64> = pose.to_homogeneous();
    let mut out = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = m[(r, c)];
        }
    }
    out
}

/// Poses as an `(n, 4, 4)` array.
pub fn pose_array<'py>(py: Python<'py>, poses: &[Pose]) -> Bound<'py, PyArrayDyn<f64>> {
    let flat: Vec<f64> = poses.iter().flat_map(matrix).collect();
    Array3::from_shape_vec((poses.len(), 4, 4), flat)
        .expect("16 numbers per pose")
        .into_dyn()
        .into_pyarray(py)
}

/// Row-major `values` as an `(m, n)` array.
pub fn matrix_array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    n: usize,
) -> Bound<'py, PyArrayDyn<f64>> {
    let m = values.len().checked_div(n).unwrap_or(0);
    Array2::from_shape_vec((m, n), values)
        .expect("whole rows")
        .into_dyn()
        .into_pyarray(py)
}

/// A JSON value as the Python object `json.loads` would give.
pub fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_py(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The metric's figures of a plan into `out`, as the CLI prints them: `densified_states`,
/// `max_translation_deviation_m`, `max_rotation_deviation_rad`, `goal_translation_error_m`,
/// `goal_rotation_error_rad` (None where the plan was not measured or the goal not reached).
pub fn set_evaluation(
    out: &Bound<'_, PyDict>,
    e: Option<mpao_decode::PlanEvaluation>,
) -> PyResult<()> {
    let finite = |v: f64| v.is_finite().then_some(v);
    out.set_item("densified_states", e.map_or(0, |e| e.states))?;
    out.set_item(
        "max_translation_deviation_m",
        e.map(|e| e.max_translation_deviation),
    )?;
    out.set_item(
        "max_rotation_deviation_rad",
        e.map(|e| e.max_rotation_deviation),
    )?;
    out.set_item(
        "goal_translation_error_m",
        e.and_then(|e| finite(e.goal_translation_error)),
    )?;
    out.set_item(
        "goal_rotation_error_rad",
        e.and_then(|e| finite(e.goal_rotation_error)),
    )
}

/// A seed given as a Python int: any integer in 0…2⁶⁴ − 1, else a `ValueError` naming `name`.
pub fn seed(value: i128, name: &str) -> PyResult<u64> {
    u64::try_from(value).map_err(|_| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "{name}: {value} is not a seed (expected an integer in 0…18446744073709551615)"
        ))
    })
}

/// A count given as a Python int: an integer in `lo…hi`, else a `ValueError` naming `name`.
pub fn count_in(value: i128, name: &str, lo: usize, hi: usize) -> PyResult<usize> {
    usize::try_from(value)
        .ok()
        .filter(|v| (lo..=hi).contains(v))
        .ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!("{name}: {value} is not in {lo}…{hi}"))
        })
}
