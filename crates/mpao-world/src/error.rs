//! Typed errors of world loading and validation: every one names the file, and where it can the
//! field, and says why.

use std::path::PathBuf;

/// What can be wrong with a world on disk.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// A file could not be read or written.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A manifest is not valid JSON or has a field of the wrong type (serde's message, which
    /// names the field and the position, is the source).
    #[error("{path}")]
    Json {
        /// The manifest.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// serde's error.
        #[source]
        source: serde_json::Error,
    },
    /// A value parses but makes no sense (NaN, wrong units, degenerate face, axis off the face…).
    #[error("{path}: field `{field}`: {reason}")]
    Invalid {
        /// The manifest.
        path: PathBuf,
        /// Dotted path of the field, e.g. `objects[3].face.width`.
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A mesh file's container cannot be parsed (the glTF or JSON parser's error is the source).
    #[error("{path}: not a readable glTF/GLB")]
    MeshFormat {
        /// The mesh file.
        path: PathBuf,
        /// The parser's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A mesh file is malformed or does not match the manifest.
    #[error("{path}: {reason}")]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong (with the line number where there is one).
        reason: String,
    },
}

impl WorldError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// A JSON error on `path`.
    pub fn json(path: impl Into<PathBuf>, source: serde_json::Error) -> Self {
        Self::Json {
            path: path.into(),
            line: source.line(),
            column: source.column(),
            source,
        }
    }

    /// An invalid field of `path`.
    pub fn invalid(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            path: path.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// An error and every cause under it, as `anyhow` prints them: `outer: cause: root cause`
/// (errors here keep their causes as sources rather than in their own message).
pub fn with_causes(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}
