//! Pictures of ArtObjSim scenes for mpao.
//!
//! - [`raster`]: a small z-buffered triangle rasterizer with flat shading and overlays;
//! - [`overview`]: `mpao world show`'s picture of a scene: an axonometric view and a plan view,
//!   with walls cut away, fronts coloured by articulation type, handles and hinge axes drawn;
//! - [`plot`]: line charts (Fig. 5 and friends) as PNG.

pub mod overview;
pub mod plot;
pub mod raster;

pub use overview::{render_overview, OverviewError};
