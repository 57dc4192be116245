//! Feasibility checking for mpao: the paper's plan metric (§V-A) in an ArtObjSim scene.
//!
//! - [`sphere_model`]: the Panda as spheres fitted to its collision meshes, with the SRDF's
//!   self-collision pairs;
//! - [`posed_spheres`]: the spheres placed at one state, and self-collision;
//! - [`scene_collider`]: the static scene as exact boxes behind a clearance grid;
//! - [`moving_part`]: the articulated part placed at an articulation value;
//! - [`base`]: the mobile base (a box from the floor to the mount height) and candidate poses;
//! - [`feasibility`]: SeqIK from a candidate θ0, densify, deviation, goal, collisions;
//! - [`collision_validator`]: the per-state collision hook those checks run (self, base, scene, part);
//! - [`hand_fit`]: whether the hand's fingers can close around a handle at all;
//! - [`finger_opening`]: how wide the hand can open at a plan's first state;
//! - [`report`]: failures as the JSON the front ends print;
//! - [`robot`]: a robot as every stage uses it (chain, spheres, grasp links, base, mount
//!   heights), the built-in Panda or a robot directory;

pub mod base;
pub mod collision_validator;
mod error;
pub mod feasibility;
pub mod finger_opening;
pub mod hand_fit;
pub mod moving_base;
pub mod moving_part;
pub mod posed_spheres;
pub mod report;
pub mod robot;
pub mod scene_collider;
pub mod sphere_model;
pub mod task;

pub use base::{BaseBox, BaseModel, Candidate};
pub use error::CheckError;
pub use feasibility::{CandidateFailure, CandidateOutcome, FeasibilityChecker};
pub use hand_fit::{HandFit, HandMisfit};
pub use robot::{Robot, RobotIdentity};
pub use scene_collider::SceneCollider;
pub use sphere_model::SphereModel;
