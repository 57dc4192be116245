//! Typed errors of the robot model.

use std::path::PathBuf;

/// What can go wrong while building or querying a robot model.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The URDF file could not be read.
    #[error("{path}: cannot read URDF")]
    UrdfFile {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The URDF text could not be parsed.
    #[error("{path}: cannot read URDF: {reason}")]
    Urdf {
        /// File the URDF came from (`<string>` for in-memory text).
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
        /// The parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// A link named by the caller is not in the URDF.
    #[error("link `{name}` is not in robot `{robot}` (links: {available})")]
    LinkNotFound {
        /// Requested link.
        name: String,
        /// Robot name from the URDF.
        robot: String,
        /// Comma-separated list of the links that exist.
        available: String,
    },
    /// The tip link does not descend from the base link.
    #[error("no serial chain from `{base}` to `{tip}`: `{tip}` does not descend from `{base}`")]
    NoChain {
        /// Base link of the requested chain.
        base: String,
        /// Tip link of the requested chain.
        tip: String,
    },
    /// The chain from the base to the tip has no revolute or prismatic joint (e.g. a tip link
    /// not connected to the URDF's root).
    #[error("no moving joint between `{base}` and `{tip}`: the tip is not connected to the robot's root by a revolute, continuous or prismatic joint")]
    NoMovingJoint {
        /// Base link of the requested chain.
        base: String,
        /// Tip link of the requested chain.
        tip: String,
    },
    /// The URDF has a joint type mpao cannot put in a serial chain.
    #[error("joint `{joint}`: type {kind} is not supported in a serial chain (revolute, continuous, prismatic and fixed are)")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// URDF joint type.
        kind: String,
    },
    /// A joint field is NaN, infinite where it must be finite, or inconsistent.
    #[error("joint `{joint}`, field `{field}`: {reason}")]
    InvalidJoint {
        /// Joint name.
        joint: String,
        /// Offending field (e.g. `limit.lower`, `axis`).
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// The URDF's tree is malformed (a link with two parents, a cycle).
    #[error("malformed kinematic tree: {reason}")]
    MalformedTree {
        /// Description of the defect.
        reason: String,
    },
}
