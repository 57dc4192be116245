//! Typed errors of the label dataset and Θ files: each names the file and says what is wrong.

use std::path::{Path, PathBuf};

/// Errors of reading or writing a dataset or a Θ file.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// I/O on a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be parsed or written; the cause (JSON, safetensors, the world's atomic
    /// writer) is the source.
    #[error("{path}: {what}")]
    File {
        /// The file.
        path: PathBuf,
        /// What was being done, e.g. "not a label manifest".
        what: &'static str,
        /// The cause.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A file is not what the format says.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Data made from another world, Θ or decoder than the one it is used with.
    #[error("{path}: {what} (recorded {recorded}, here {expected}); {advice}")]
    Mismatch {
        /// The file whose record disagrees.
        path: PathBuf,
        /// What differs, e.g. "labels of another world (world_hash)".
        what: String,
        /// What the file records.
        recorded: String,
        /// What the caller has.
        expected: String,
        /// What to do about it.
        advice: String,
    },
}

/// An I/O error on `path`.
pub(crate) fn io(path: &Path, source: std::io::Error) -> DatasetError {
    DatasetError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A format error on `path`.
pub(crate) fn format(path: &Path, reason: impl Into<String>) -> DatasetError {
    DatasetError::Format {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// A [`DatasetError::File`] on `path`: `what` failed because of `source`.
pub(crate) fn caused(
    path: &Path,
    what: &'static str,
    source: impl Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
) -> DatasetError {
    DatasetError::File {
        path: path.to_path_buf(),
        what,
        source: source.into(),
    }
}
