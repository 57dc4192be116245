//! What a detector returns, and why it may return nothing.

use mpao_render::lift::{Annotation, LiftError};
use mpao_world::ArticulatedObject;
use serde::Serialize;

/// One articulated part found in a frame.
#[derive(Clone, Debug, Serialize)]
pub struct Detection {
    /// Which detector found it (`geometric`).
    pub detector: &'static str,
    /// The target pixel it was asked about.
    pub pixel: [f64; 2],
    /// The part in the image: what `mpao annotate lift` reads.
    pub annotation: Annotation,
    /// The annotation lifted to 3D with the frame's depth: an ordinary articulated object.
    pub object: ArticulatedObject,
    /// How sure the detector is, in 0–1 (for the geometric detector: the share of depth points
    /// around the pixel on the face's plane times the share of the face's edges found at a gap).
    pub confidence: f64,
    /// How far the part is taken to open (m or rad): `object.range`.
    pub range: f64,
    /// Where that range comes from.
    pub range_source: RangeSource,
}

/// Where a detection's range (how far the part opens) comes from: a closed part does not show it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RangeSource {
    /// The detected category's documented default (`Category::defaults`: 0.35 m for a drawer,
    /// 90° for a cabinet door, …), whatever the frame shows beside the part.
    CategoryDefault,
}

/// Why a frame gives no detection at a pixel.
#[derive(Debug, thiserror::Error)]
pub enum DetectError {
    /// The pixel is not in the image.
    #[error("pixel ({u}, {v}) is outside the {width} × {height} image (expected 0 ≤ u < {width}, 0 ≤ v < {height})")]
    PixelOutside {
        /// Column asked for.
        u: f64,
        /// Row asked for.
        v: f64,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// Nothing that looks like an articulated part's face lies under the pixel.
    #[error("no articulated part found at ({u:.0}, {v:.0}): {reason}")]
    NothingFound {
        /// Column.
        u: f64,
        /// Row.
        v: f64,
        /// What was missing.
        reason: String,
    },
    /// The part's annotation could not be lifted to 3D.
    #[error("the part found at ({u:.0}, {v:.0}) cannot be lifted to 3D")]
    Lift {
        /// Column.
        u: f64,
        /// Row.
        v: f64,
        /// Why.
        #[source]
        source: LiftError,
    },
}
