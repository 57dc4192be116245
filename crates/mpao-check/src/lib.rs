//! Feasibility checking for mpao: the paper's plan metric (§V-A) in an ArtObjSim scene.
//!
//! - [`sphere_model`]: the Panda as spheres fitted to its collision meshes, with the SRDF's
//!   self-collision pairs;
//! - [`posed_spheres`]: the spheres placed at one state, and self-collision;
//! - [`scene_collider`]: the static scene as exact boxes behind a clearance grid;
//! - [`moving_part`]: the articulated part placed at an articulation value;
//! - [`base`]: the mobile base (a box from the floor to the mount height) and candidate poses;
//! - [`feasibility`]: SeqIK from a candidate θ0, densify, deviation, goal, collisions;
//! - [`report`]: failures as the JSON the front ends print.

pub mod base;
mod error;
pub mod feasibility;
pub mod moving_base;
pub mod moving_part;
pub mod posed_spheres;
pub mod report;
pub mod scene_collider;
pub mod sphere_model;
pub mod task;

pub use base::{BaseBox, BaseModel, Candidate};
pub use error::CheckError;
pub use feasibility::{CandidateFailure, CandidateOutcome, FeasibilityChecker};
pub use scene_collider::SceneCollider;
pub use sphere_model::SphereModel;
