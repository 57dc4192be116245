//! What a label dataset says about a split: per articulation type, the objects, the share with a
//! feasible candidate, and how often each verdict was reached (what `mpao label stats` prints).

use std::path::Path;

use mpao_world::{ArticulationType, Split, World};

use crate::dataset::{read_object_of, Manifest};
use crate::label::Reason;
use crate::DatasetError;

/// Label counts of one split, per articulation type (index order of [`ArticulationType::ALL`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LabelStats {
    /// Per type, the labels of each verdict (index order of [`Reason::ALL`]).
    pub counts: Vec<[usize; Reason::ALL.len()]>,
    /// Per type, the objects with at least one feasible candidate.
    pub objects_with_success: [usize; ArticulationType::ALL.len()],
    /// Per type, the objects.
    pub objects: [usize; ArticulationType::ALL.len()],
}

/// Counts the labels in `dir` (of the world in `world_dir`, which the dataset's manifest must
/// name) of every object of `split`.
pub fn label_stats(
    world: &World,
    world_dir: &Path,
    split: Split,
    dir: &Path,
) -> Result<LabelStats, DatasetError> {
    let manifest = Manifest::read(dir)?;
    manifest.check_world(dir, world_dir)?;
    let mut stats = LabelStats {
        counts: vec![[0usize; Reason::ALL.len()]; ArticulationType::ALL.len()],
        objects_with_success: [0; ArticulationType::ALL.len()],
        objects: [0; ArticulationType::ALL.len()],
    };
    for scene in world.scenes.iter().filter(|s| s.split == split) {
        for o in &scene.objects {
            let labels = read_object_of(dir, &manifest, &o.id)?;
            let t = o.articulation as usize;
            for l in &labels {
                stats.counts[t][l.reason as usize] += 1;
            }
            stats.objects[t] += 1;
            stats.objects_with_success[t] += usize::from(labels.iter().any(|l| l.feasible()));
        }
    }
    Ok(stats)
}

impl LabelStats {
    /// The table: per type shown, its objects, the share with a feasible candidate and each
    /// verdict's share of its labels.
    pub fn markdown(&self) -> String {
        let mut md = String::from("| type | objects | with a feasible candidate |");
        for r in Reason::ALL {
            md.push_str(&format!(" {} |", r.as_str()));
        }
        md.push_str(&format!(
            "\n|---|---|---|{}\n",
            "---|".repeat(Reason::ALL.len())
        ));
        let shown = ArticulationType::reported(
            ArticulationType::ALL
                .iter()
                .copied()
                .filter(|t| self.objects[*t as usize] > 0),
        );
        for &t in shown {
            let (i, row) = (t as usize, &self.counts[t as usize]);
            let total: usize = row.iter().sum::<usize>().max(1);
            md.push_str(&format!(
                "| {} | {} | {:.1}% |",
                t.as_str(),
                self.objects[i],
                100.0 * self.objects_with_success[i] as f64 / self.objects[i].max(1) as f64
            ));
            for c in row {
                md.push_str(&format!(" {:.2}% |", 100.0 * *c as f64 / total as f64));
            }
            md.push('\n');
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_gives_each_types_shares_of_its_labels_and_objects() {
        let mut stats = LabelStats {
            counts: vec![[0; Reason::ALL.len()]; ArticulationType::ALL.len()],
            objects_with_success: [0; ArticulationType::ALL.len()],
            objects: [0; ArticulationType::ALL.len()],
        };
        // Two drawers, one with a feasible candidate: 1 feasible label of 4.
        stats.objects[0] = 2;
        stats.objects_with_success[0] = 1;
        stats.counts[0][Reason::Feasible as usize] = 1;
        stats.counts[0][Reason::ALL.len() - 1] = 3;
        let md = stats.markdown();
        let lines: Vec<&str> = md.lines().collect();
        // Header, rule and the paper's four types (no sliding panel present).
        assert_eq!(lines.len(), 2 + 4, "{md}");
        assert!(
            lines[2].starts_with("| prismatic | 2 | 50.0% | 25.00% |"),
            "{}",
            lines[2]
        );
        assert!(lines[2].ends_with(" 75.00% |"), "{}", lines[2]);
        assert!(
            lines[3].starts_with("| vertical_hinge | 0 | 0.0% |"),
            "{}",
            lines[3]
        );
    }
}
