//! Why a robot could not be imported.

use std::path::PathBuf;

use mpao_check::robot::RobotFileError;

/// Why a robot cannot be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The URDF cannot be read or parsed.
    #[error("{path}: not a readable URDF")]
    Urdf {
        /// The URDF.
        path: PathBuf,
        /// The cause.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The chain root → tip cannot be built.
    #[error("{path}: no chain to the tip")]
    Chain {
        /// The URDF.
        path: PathBuf,
        /// The cause.
        #[source]
        source: Box<mpao_robot::RobotError>,
    },
    /// A mesh file named by a link is not found.
    #[error("link {link}: mesh {filename:?} not found as a regular file (package:// paths are looked for in the ancestors of {urdf}'s directory, relative ones beside it, file:// ones as given)")]
    MeshPath {
        /// The link.
        link: String,
        /// The URDF's filename attribute.
        filename: String,
        /// The URDF.
        urdf: PathBuf,
    },
    /// A mesh file cannot be read.
    #[error("link {link}: collision mesh")]
    Mesh {
        /// The link.
        link: String,
        /// The cause.
        #[source]
        source: Box<mpao_world::WorldError>,
    },
    /// A collision shape is unusable, or a setting names something the robot lacks.
    #[error("link {link}: {reason}")]
    Geometry {
        /// The link (or the setting).
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// The SRDF cannot be read or is not one.
    #[error("{path}: not a readable SRDF")]
    Srdf {
        /// The SRDF.
        path: PathBuf,
        /// The cause.
        #[source]
        source: Box<RobotFileError>,
    },
    /// The description made is refused (a bad name, footprint or heights).
    #[error("the robot description")]
    Description(#[source] Box<RobotFileError>),
}
