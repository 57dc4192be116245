//! ArtObjSim for mpao: a kinematic simulator of articulated objects placed in cluttered scenes.
//!
//! - [`articulation`]: the articulation types (the paper's four and sliding panels), hinge axes and
//!   offsets, and the motion as a rotation about any axis or a translation along any direction;
//! - [`object`]: faces, handles, ranges, moving-part shapes, and the kinematics placing the part and
//!   the grasp at any articulation value;
//! - [`category`]: the ten categories and their documented defaults;
//! - [`closed`]: the closed parts and handle bars of the other objects, obstacles while one is
//!   articulated;
//! - [`scene`]: static geometry (oriented boxes, also written as OBJ meshes) and objects, by split;
//! - [`io`]: the on-disk format, with validation that names file, field and reason;
//! - [`furniture`]: real furniture written in the world format (hinges behind the face, sliding
//!   panels), as examples and for the end-to-end tests;
//! - [`generate`]: procedural kitchens and bathrooms, presets `paper` (Table I exactly) and `small`;
//! - [`stats`]: Table I of a world;
//! - [`id`]: the ids that become file names, checked where read and written;
//! - [`import`]: real scans with lifted objects as scenes;
//! - [`import_job`]: a scan and its objects files imported as a one-scene world, sweeps checked;
//! - [`mesh_file`]: a mesh file of any format read (GLB, OBJ, PLY, STL: [`mesh_glb`],
//!   [`mesh_obj`], [`mesh_ply`], [`mesh_stl`], sharing [`mesh`]'s limits).

pub mod articulation;
pub mod category;
pub mod closed;
pub mod error;
pub mod furniture;
pub mod generate;
pub mod id;
pub mod import;
pub mod import_job;
pub mod io;
pub mod mesh;
pub mod mesh_file;
pub mod mesh_glb;
pub mod mesh_obj;
pub mod mesh_ply;
pub mod mesh_stl;
pub mod object;
pub mod scene;
pub mod stats;
pub mod sweep;
pub mod validate;
pub mod voxels;

pub use articulation::{ArticulationType, Axis, HingeOffset, HingeSide, Motion};
pub use category::Category;
pub use error::WorldError;
pub use object::{ArticulatedObject, Face, Handle, PartShape};
pub use scene::{ElementKind, OrientedBox, Room, RoomKind, Scene, Split, StaticElement, World};
