//! JSON input read field by field, with errors that name the line or document, the field and
//! what was expected (`mpao seqik`'s problem, `mpao robot fk|ik`'s lines).

use mpao_robot::pose::Pose;
use serde_json::{Map, Value};

use crate::path_spec::SpecError;

/// Why a JSON input was refused: where, which field, what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A field is missing, of the wrong kind or out of range (the message names them).
    #[error("{0}")]
    Field(String),
    /// A pose or task path's written form is not one.
    #[error(transparent)]
    Spec(#[from] SpecError),
}

/// The result of reading a field.
pub type Result<T, E = InputError> = std::result::Result<T, E>;

/// `message` as an input error.
fn fail(message: String) -> InputError {
    InputError::Field(message)
}

/// A JSON object from one input line (or document), with its location for error messages.
pub struct JsonObject<'a> {
    /// The object's fields.
    pub map: &'a Map<String, Value>,
    /// Where it came from, e.g. `stdin line 3` or `problem.waypoints[2]`.
    pub location: String,
}

/// Parses one line of JSON lines input as an object.
pub fn parse_line(line: &str, line_number: usize) -> Result<Value> {
    serde_json::from_str(line)
        .map_err(|e| fail(format!("stdin line {line_number}: not valid JSON: {e}")))
}

impl<'a> JsonObject<'a> {
    /// Views `value` as an object, or fails naming `location`.
    pub fn new(value: &'a Value, location: impl Into<String>) -> Result<Self> {
        let location = location.into();
        match value.as_object() {
            Some(map) => Ok(Self { map, location }),
            None => Err(fail(format!(
                "{location}: expected a JSON object, got {}",
                kind(value)
            ))),
        }
    }

    /// Error naming this object's location and `field`.
    pub fn error(&self, field: &str, reason: impl std::fmt::Display) -> InputError {
        fail(format!("{}: field `{field}`: {reason}", self.location))
    }

    /// Fails naming the first field of this object that is not in `known`, and the known ones:
    /// a misspelt field is an error, not a silent default.
    pub fn only(&self, known: &[&str]) -> Result<&Self> {
        match self.map.keys().find(|k| !known.contains(&k.as_str())) {
            None => Ok(self),
            Some(k) => Err(self.error(k, format!("unknown field (known: {})", known.join(", ")))),
        }
    }

    /// A required string field.
    pub fn string(&self, field: &str) -> Result<&'a str> {
        let v = self.required(field)?;
        v.as_str()
            .ok_or_else(|| self.error(field, format!("expected a string, got {}", kind(v))))
    }

    /// A required number in `range` (inclusive), named with its unit in the message.
    pub fn number_in(
        &self,
        field: &str,
        range: std::ops::RangeInclusive<f64>,
        unit: &str,
    ) -> Result<f64> {
        let v = self.number(field)?;
        if range.contains(&v) {
            Ok(v)
        } else {
            Err(self.error(
                field,
                format!("{v} is outside {}..={} {unit}", range.start(), range.end()),
            ))
        }
    }

    /// The raw value of an optional field.
    pub fn get(&self, field: &str) -> Option<&'a Value> {
        self.map.get(field).filter(|v| !v.is_null())
    }

    /// A required field's raw value.
    pub fn required(&self, field: &str) -> Result<&'a Value> {
        self.get(field).ok_or_else(|| self.error(field, "missing"))
    }

    /// A required finite number.
    pub fn number(&self, field: &str) -> Result<f64> {
        let v = self.required(field)?;
        finite(v)
            .ok_or_else(|| self.error(field, format!("expected a finite number, got {}", kind(v))))
    }

    /// A required array of finite numbers, of length `len` when given.
    pub fn numbers(&self, field: &str, len: Option<usize>) -> Result<Vec<f64>> {
        let v = self.required(field)?;
        numbers_of(v, len).map_err(|reason| self.error(field, reason))
    }

    /// A required 3-vector.
    pub fn vector3(&self, field: &str) -> Result<[f64; 3]> {
        let v = self.numbers(field, Some(3))?;
        Ok([v[0], v[1], v[2]])
    }

    /// A required 3×3 rotation matrix (rows), checked to be orthonormal with determinant +1.
    pub fn rotation(&self, field: &str) -> Result<[[f64; 3]; 3]> {
        let v = self.required(field)?;
        let rows = v
            .as_array()
            .filter(|rows| rows.len() == 3)
            .ok_or_else(|| self.error(field, "expected 3 rows of 3 numbers"))?;
        let mut m = [[0.0; 3]; 3];
        for (r, row) in rows.iter().enumerate() {
            let values = numbers_of(row, Some(3))
                .map_err(|reason| self.error(&format!("{field}[{r}]"), reason))?;
            m[r].copy_from_slice(&values);
        }
        let mat = nalgebra::Matrix3::from_fn(|r, c| m[r][c]);
        let orthogonality = (mat.transpose() * mat - nalgebra::Matrix3::identity()).norm();
        if orthogonality > 1e-6 || mat.determinant() < 0.0 {
            return Err(self.error(
                field,
                format!(
                    "not a rotation matrix (‖RᵀR − I‖ = {orthogonality:.2e}, det = {:.3})",
                    mat.determinant()
                ),
            ));
        }
        Ok(m)
    }

    /// A pose from `translation` (m) and `rotation` fields of this object.
    pub fn pose(&self) -> Result<Pose> {
        Ok(self.pose_spec()?.to_pose(&self.location)?)
    }

    /// This object as a pose's written form (`translation`, `rotation`), its rotation checked.
    pub fn pose_spec(&self) -> Result<crate::PoseSpec> {
        Ok(crate::PoseSpec {
            translation: self.vector3("translation")?,
            rotation: self.rotation("rotation")?,
        })
    }

    /// A nested object field.
    pub fn object(&self, field: &str) -> Result<JsonObject<'a>> {
        JsonObject::new(self.required(field)?, format!("{}.{field}", self.location))
    }
}

fn finite(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

fn numbers_of(v: &Value, len: Option<usize>) -> Result<Vec<f64>, String> {
    let items = v
        .as_array()
        .ok_or_else(|| format!("expected an array of numbers, got {}", kind(v)))?;
    if let Some(n) = len {
        if items.len() != n {
            return Err(format!("expected {n} numbers, got {}", items.len()));
        }
    }
    items
        .iter()
        .enumerate()
        .map(|(i, x)| {
            finite(x).ok_or_else(|| format!("element {i} is {}, not a finite number", kind(x)))
        })
        .collect()
}

/// A short description of a JSON value's type for messages.
pub fn kind(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("the boolean {b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}
