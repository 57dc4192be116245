//! The ten object categories and their realistic defaults.

use serde::{Deserialize, Serialize};

use crate::articulation::{ArticulationType, HingeOffset};

/// Object category (the paper has 10 across kitchens and bathrooms).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// Kitchen or vanity drawer, including the drawer under an oven.
    Drawer,
    /// Door of a kitchen base cabinet.
    BaseCabinetDoor,
    /// Door of a wall cabinet (side-hinged or flip-up) or a bathroom mirror cabinet.
    WallCabinetDoor,
    /// Door of a tall pantry or linen cabinet.
    PantryDoor,
    /// Fridge or freezer door.
    FridgeDoor,
    /// Oven door (hinged at the bottom).
    OvenDoor,
    /// Dishwasher door (hinged at the bottom).
    DishwasherDoor,
    /// Microwave door (side-hinged).
    MicrowaveDoor,
    /// Door of a bathroom vanity.
    VanityDoor,
    /// Toilet lid (lifts about its own axis at the back).
    ToiletLid,
    /// Sliding cabinet or wardrobe door (slides sideways in its plane); not in the paper.
    SlidingDoor,
    /// Sliding window sash (slides up or sideways in its plane); not in the paper.
    SlidingWindow,
}

/// Documented per-category defaults used by the generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CategoryDefaults {
    /// Opening range: pull distance (m) or angle (rad).
    pub range: f64,
    /// Depth of the moving part behind the face (m): drawer box depth, door/lid thickness.
    pub part_depth: f64,
    /// How far the grasp point stands off the face (m).
    pub handle_standoff: f64,
    /// Where the hinge's pivot sits relative to the hinge edge of the face (hinged categories;
    /// zero for the others): a barrel hinge's knuckle at the door's edge, its pin at the door's
    /// mid-thickness behind the face and as far beyond the edge (so the door clears its
    /// neighbour up to 90°); a microwave's pin 3 cm beyond its edge, so the door can pass 90°
    /// next to the appliance's body. Oven and dishwasher doors pivot on their lower front edge
    /// (the hinge arm runs into the cavity), toilet lids about their own explicit axis.
    pub hinge_offset: HingeOffset,
}

impl Category {
    /// Every category: the paper's ten, then the sliding panels.
    pub const ALL: [Self; 12] = [
        Self::Drawer,
        Self::BaseCabinetDoor,
        Self::WallCabinetDoor,
        Self::PantryDoor,
        Self::FridgeDoor,
        Self::OvenDoor,
        Self::DishwasherDoor,
        Self::MicrowaveDoor,
        Self::VanityDoor,
        Self::ToiletLid,
        Self::SlidingDoor,
        Self::SlidingWindow,
    ];

    /// snake_case name used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Drawer => "drawer",
            Self::BaseCabinetDoor => "base_cabinet_door",
            Self::WallCabinetDoor => "wall_cabinet_door",
            Self::PantryDoor => "pantry_door",
            Self::FridgeDoor => "fridge_door",
            Self::OvenDoor => "oven_door",
            Self::DishwasherDoor => "dishwasher_door",
            Self::MicrowaveDoor => "microwave_door",
            Self::VanityDoor => "vanity_door",
            Self::ToiletLid => "toilet_lid",
            Self::SlidingDoor => "sliding_door",
            Self::SlidingWindow => "sliding_window",
        }
    }

    /// Whether `articulation` is one this category can have.
    pub fn allows(self, articulation: ArticulationType) -> bool {
        use ArticulationType::*;
        match self {
            Self::Drawer => articulation == Prismatic,
            Self::WallCabinetDoor => matches!(articulation, VerticalHinge | UpHinge),
            Self::OvenDoor | Self::DishwasherDoor => articulation == DownHinge,
            Self::ToiletLid => articulation == UpHinge,
            Self::SlidingDoor | Self::SlidingWindow => articulation == Sliding,
            _ => articulation == VerticalHinge,
        }
    }

    /// Realistic defaults: drawers pull out 0.35 m (about 75% of a 0.5 m runner); side-hinged
    /// doors open 90°, microwave doors 120° (their stop); oven and dishwasher doors lower 85° to
    /// nearly flat; flip-up cabinet doors and toilet lids lift 100° and rest past vertical;
    /// sliding doors and sashes slide 0.3 m (half of a typical 0.6 m panel).
    pub fn defaults(self) -> CategoryDefaults {
        let deg = std::f64::consts::PI / 180.0;
        let (range, part_depth, handle_standoff) = match self {
            Self::Drawer => (0.35, 0.45, 0.035),
            Self::BaseCabinetDoor | Self::VanityDoor => (90.0 * deg, 0.019, 0.035),
            Self::WallCabinetDoor => (90.0 * deg, 0.019, 0.035),
            Self::PantryDoor => (90.0 * deg, 0.022, 0.035),
            Self::FridgeDoor => (90.0 * deg, 0.07, 0.05),
            Self::OvenDoor => (85.0 * deg, 0.05, 0.05),
            Self::DishwasherDoor => (85.0 * deg, 0.05, 0.035),
            Self::MicrowaveDoor => (120.0 * deg, 0.04, 0.03),
            Self::ToiletLid => (100.0 * deg, 0.02, 0.0),
            Self::SlidingDoor => (0.3, 0.019, 0.0),
            Self::SlidingWindow => (0.3, 0.03, 0.0),
        };
        let half = part_depth / 2.0;
        let hinge_offset = match self {
            Self::MicrowaveDoor => HingeOffset {
                behind: 0.015,
                beyond_edge: 0.03,
            },
            Self::Drawer
            | Self::ToiletLid
            | Self::SlidingDoor
            | Self::SlidingWindow
            | Self::OvenDoor
            | Self::DishwasherDoor => HingeOffset::default(),
            _ => HingeOffset {
                behind: half,
                beyond_edge: half,
            },
        };
        CategoryDefaults {
            range,
            part_depth,
            handle_standoff,
            hinge_offset,
        }
    }
}
