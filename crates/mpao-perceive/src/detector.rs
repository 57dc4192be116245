//! Which detector runs: the geometric one (no model) or a trained one from its directory.

use std::path::Path;

use crate::detection::{DetectError, Detection};
use crate::frame::Frame;
use crate::learned::{LearnError, LearnedDetector};

/// A detector ready to run on frames.
#[derive(Debug)]
pub enum Detector {
    /// [`crate::geometric`]: depth alone, no model.
    Geometric,
    /// A trained network ([`crate::learned`]).
    Learned(Box<LearnedDetector>),
}

impl Detector {
    /// `geometric`, or the detector directory at `choice` (what `mpao detect train` wrote).
    pub fn open(choice: &str) -> Result<Self, LearnError> {
        if choice == "geometric" {
            return Ok(Self::Geometric);
        }
        Ok(Self::Learned(Box::new(LearnedDetector::load(Path::new(
            choice,
        ))?)))
    }

    /// `geometric` or `learned`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Geometric => "geometric",
            Self::Learned(_) => "learned",
        }
    }

    /// The part under `pixel` of `frame`, lifted with id `id`.
    pub fn detect(
        &self,
        frame: &Frame,
        pixel: [f64; 2],
        id: &str,
    ) -> Result<Detection, DetectError> {
        match self {
            Self::Geometric => crate::geometric::detect(frame, pixel, id),
            Self::Learned(d) => d.detect(frame, pixel, id),
        }
    }
}
