//! The content hashes that identify a world, a Θ and a label set in manifests and model files
//! (the same FNV-1a 64 that identifies a robot, [`mpao_robot::hash`]).

pub use mpao_robot::hash::fnv1a64;
