//! A robot directory made from a robot's own files (`mpao robot import`), above `mpao-check`,
//! whose [`mpao_check::Robot`] it writes:
//!
//! - [`import`]: [`import_robot`], the URDF's chain, spheres fitted to each link's collision
//!   geometry with their coverage measured, the self-collision pairs, grasp links, base
//!   footprint and mount heights, checked and written as one directory;
//! - [`geometry`]: each carrying link's collision shapes and meshes as triangles;
//! - [`fit`]: spheres fitted to a link's surface points, and their coverage;
//! - [`pairs`]: the self-collision pairs from an SRDF or by sampling;
//! - [`error`]: why an import was refused.

pub mod error;
pub mod fit;
pub mod geometry;
pub mod import;
pub mod pairs;

pub use error::ImportError;
pub use import::{import_robot, ImportSettings};
