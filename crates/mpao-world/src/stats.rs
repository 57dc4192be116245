//! Table I of a world: scenes and objects per split and articulation type.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::articulation::ArticulationType;
use crate::scene::{Split, World};

/// Counts for one split (or the total).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SplitStats {
    /// Number of scenes.
    pub scenes: usize,
    /// Number of articulated objects.
    pub objects: usize,
    /// Prismatic objects (drawers).
    pub prismatic: usize,
    /// Vertical hinges (cabinet doors, fridges, microwaves).
    pub vertical_hinge: usize,
    /// Horizontal down-hinges (ovens, dishwashers).
    pub down_hinge: usize,
    /// Horizontal up-hinges (toilet lids, flip-up cabinets).
    pub up_hinge: usize,
    /// Sliding panels (sliding cabinet doors, window sashes): not one of the paper's types.
    pub sliding: usize,
    /// Objects per category.
    pub categories: BTreeMap<&'static str, usize>,
}

impl SplitStats {
    /// The count for one articulation type.
    pub fn of_type(&self, t: ArticulationType) -> usize {
        match t {
            ArticulationType::Prismatic => self.prismatic,
            ArticulationType::VerticalHinge => self.vertical_hinge,
            ArticulationType::DownHinge => self.down_hinge,
            ArticulationType::UpHinge => self.up_hinge,
            ArticulationType::Sliding => self.sliding,
        }
    }
}

/// Table I: per split and in total.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct WorldStats {
    /// `train`, `val`, `test`.
    pub splits: BTreeMap<&'static str, SplitStats>,
    /// All splits together.
    pub total: SplitStats,
}

/// Counts a world's scenes and objects.
pub fn world_stats(world: &World) -> WorldStats {
    let mut stats = WorldStats::default();
    for split in Split::ALL {
        stats.splits.insert(split.as_str(), SplitStats::default());
    }
    for scene in &world.scenes {
        for target in [
            stats
                .splits
                .get_mut(scene.split.as_str())
                .expect("all splits present"),
            &mut stats.total,
        ] {
            target.scenes += 1;
            for o in &scene.objects {
                target.objects += 1;
                match o.articulation {
                    ArticulationType::Prismatic => target.prismatic += 1,
                    ArticulationType::VerticalHinge => target.vertical_hinge += 1,
                    ArticulationType::DownHinge => target.down_hinge += 1,
                    ArticulationType::UpHinge => target.up_hinge += 1,
                    ArticulationType::Sliding => target.sliding += 1,
                }
                *target.categories.entry(o.category.as_str()).or_default() += 1;
            }
        }
    }
    stats
}

/// Table I as markdown, in the paper's layout.
pub fn stats_markdown(stats: &WorldStats) -> String {
    let cols: Vec<&SplitStats> = ["train", "val", "test"]
        .iter()
        .map(|s| &stats.splits[s])
        .chain([&stats.total])
        .collect();
    let row = |name: &str, f: &dyn Fn(&SplitStats) -> usize| {
        format!(
            "| {name} | {} |\n",
            cols.iter()
                .map(|c| f(c).to_string())
                .collect::<Vec<_>>()
                .join(" | ")
        )
    };
    let mut out = String::from("| | Train | Val | Test | Total |\n|---|---|---|---|---|\n");
    out += &row("# Scenes", &|c| c.scenes);
    out += &row("# Unique Object Instances", &|c| c.objects);
    out += &row("# Prismatic (e.g. Drawer)", &|c| c.prismatic);
    out += &row("# Vertical Hinge (e.g. Cabinet)", &|c| c.vertical_hinge);
    out += &row("# Horizontal Down-hinge (e.g. Oven)", &|c| c.down_hinge);
    out += &row("# Horizontal Up-hinge (e.g. Toilet lid)", &|c| c.up_hinge);
    // Not a row of the paper's table: shown only for worlds that have sliding panels.
    if stats.total.sliding > 0 {
        out += &row("# Sliding (e.g. sliding door, window sash)", &|c| c.sliding);
    }
    out
}
