//! Pictures of ArtObjSim scenes for mpao.
//!
//! - [`raster`]: a small z-buffered triangle rasterizer with flat shading and overlays;
//! - [`overview`]: `mpao world show`'s picture of a scene: an axonometric view and a plan view,
//!   with walls cut away, fronts coloured by articulation type, handles and hinge axes drawn;
//! - [`plot`]: line charts (Fig. 5 and friends) as PNG;
//! - [`camera`], [`rgbd`], [`materials`]: pinhole RGB-D views with metric depth and instance ids;
//! - [`views`]: camera poses a robot would see an object from, occlusion checks, the target marker;
//! - [`observation`]: the partial observation — what one depth image shows, as occupied voxels;
//! - [`support`]: what the base may assume stands under the horizontal surfaces a view shows;
//! - [`lift`]: 2D annotations lifted to 3D articulated objects with the depth image (paper §III).

pub mod camera;
pub mod lift;
pub mod materials;
pub mod observation;
pub mod overview;
pub mod plot;
pub mod raster;
pub mod rgbd;
pub mod support;
pub mod view_files;
pub mod views;

pub use overview::{render_overview, OverviewError};
