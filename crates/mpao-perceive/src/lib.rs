//! Articulated parts found in one RGB-D frame (paper §V-C), so a robot can plan for the part in
//! front of it without a world file that annotates it.
//!
//! - [`frame`]: the frame a detector reads (camera, RGB, depth with holes made explicit);
//! - [`geometric`]: the detector that needs no model: the planar segment under the target
//!   pixel, its rectangle bounded by the gaps around it, the handle as the protrusion on it,
//!   the articulation type from the handle bar and the face's size and height;
//! - [`learned`]: the detector trained on ArtObjSim's views (mask, kind, hinge side), and its
//!   training;
//! - [`detector`]: which of the two runs;
//! - [`detection`]: what a detector returns — the 2D annotation `mpao annotate lift` reads,
//!   lifted to an ordinary [`mpao_world::ArticulatedObject`], with a confidence;
//! - [`eval`]: detections against the world's annotations: waypoint errors per type;
//! - [`picture`]: a detection drawn over its frame (face, handle, hinge axis).

pub mod detection;
pub mod detector;
pub mod eval;
pub mod frame;
pub mod geometric;
pub mod learned;
pub mod picture;

pub use detection::{DetectError, Detection};
pub use detector::Detector;
pub use frame::Frame;
