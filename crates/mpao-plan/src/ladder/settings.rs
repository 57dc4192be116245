//! The ladder's resolution, budget and base placements.

use std::time::Duration;

use mpao_check::BaseModel;
use serde::Serialize;

/// Where the planner stands the base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseGrid {
    /// Θ's 704 placements (11 × 16 cells at 10 cm, four mount heights), in the search's order.
    Theta,
    /// Θ's placements first, then the cells halfway between them (5 cm), the same heights.
    Fine,
}

impl BaseGrid {
    /// Parses `theta` or `fine`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "theta" => Some(Self::Theta),
            "fine" => Some(Self::Fine),
            _ => None,
        }
    }
}

/// The planner's resolution and budget.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LadderSettings {
    /// Rungs per interval between waypoints (3: one rung per SeqIK state; more: a finer ladder).
    pub substeps: usize,
    /// Values the redundancy joint is locked at in a sweep.
    pub redundancy_steps: usize,
    /// Random IK seeds per locked value.
    pub sweep_attempts: usize,
    /// A sweep runs at every `sweep_every`-th rung (0: the first rung only).
    pub sweep_every: usize,
    /// How far continuations shift the redundancy joint either way (rad).
    pub shift: f64,
    /// Vertices kept per rung besides SeqIK's own states.
    pub max_vertices: usize,
    /// Largest single-joint move of an edge worth testing (rad).
    pub max_chord: f64,
    /// Vertices closer than this in every joint count as one (rad).
    pub distinct: f64,
    /// Base placements.
    pub bases: BaseGrid,
    /// What the base is checked as.
    pub base_model: BaseModel,
    /// Whether each base is also tried with the grasp turned half a turn about the approach axis
    /// (the Panda's fingers are the same under that turn).
    pub grasp_symmetry: bool,
    /// Wall-clock budget per object.
    #[serde(serialize_with = "seconds")]
    pub budget: Duration,
}

fn seconds<S: serde::Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(d.as_secs_f64())
}

impl Default for LadderSettings {
    fn default() -> Self {
        Self {
            substeps: mpao_decode::DEFAULT_SUBSTEPS,
            redundancy_steps: 16,
            sweep_attempts: 2,
            sweep_every: mpao_decode::DEFAULT_SUBSTEPS,
            shift: 0.15,
            max_vertices: 48,
            max_chord: 0.6,
            distinct: 0.005,
            bases: BaseGrid::Theta,
            base_model: BaseModel::Column,
            grasp_symmetry: true,
            budget: Duration::from_secs(20),
        }
    }
}
