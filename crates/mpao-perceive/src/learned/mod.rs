//! The learned detector (paper §V-C): a small encoder–decoder trained on ArtObjSim's views finds
//! the part under the target pixel (its mask), its kind (category and articulation type) and a
//! side-hinged door's hinge side; the face's rectangle and plane come from the mask and the
//! depth, and the answer is the same 2D annotation, lifted, as the geometric detector's.
//!
//! - [`net`]: the network and the kinds it tells apart;
//! - [`input`]: its input (RGB-D and a target channel) and training targets;
//! - [`output`]: its output map read back;
//! - [`options`]: how the detector trains and each epoch's figures;
//! - [`train`]: training on a world's views, checkpoints and resume;
//! - [`store`]: the detector directory's files;
//! - [`detect`]: a loaded detector on one frame.

pub mod detect;
pub mod input;
pub mod net;
pub mod options;
pub mod output;
pub mod store;
pub mod train;

use std::path::PathBuf;

pub use detect::LearnedDetector;

/// Tests that build networks take turns: burn's device draws initial weights from one global
/// stream, which a test seeding it must have to itself.
#[cfg(test)]
pub(crate) static DEVICE_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Errors of the learned detector's training and files.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The architecture cannot be built.
    #[error("detector architecture: {0}")]
    Config(String),
    /// A detector file is malformed or of another kind.
    #[error("{path}: {reason}")]
    Detector {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A checkpoint does not belong to this run.
    #[error("{path}: {reason}")]
    Checkpoint {
        /// The checkpoint's state file.
        path: PathBuf,
        /// Why it is refused.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{path}")]
    File {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The checkpoint or weight machinery failed.
    #[error(transparent)]
    Training(#[from] mpao_rank::RankError),
    /// A training curve could not be drawn.
    #[error(transparent)]
    Plot(#[from] mpao_render::plot::PlotError),
    /// A split has no object to learn from.
    #[error("the world's {0} split has no object")]
    NoSamples(String),
}
