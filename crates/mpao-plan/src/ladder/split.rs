//! The ladder over many objects of a world, in parallel (results in the order given, the same for
//! any thread count), and its per-type summary.

use mpao_check::Robot;
use mpao_search::search::{median, TargetScene};
use mpao_search::theta::ThetaSet;
use mpao_world::{ArticulationType, World};
use rayon::prelude::*;
use serde::ser::SerializeMap;
use serde::Serialize;

use super::planner::{plan_object, LadderResult};
use super::settings::LadderSettings;

/// Plans each of `objects` (scene index, object index in `world`) with the ladder for `robot`; `progress` is
/// called once per finished object.
pub fn plan_objects(
    robot: &Robot,
    world: &World,
    objects: &[(usize, usize)],
    theta: &ThetaSet,
    order: &[usize],
    settings: &LadderSettings,
    progress: &(dyn Fn() + Sync),
) -> Vec<LadderResult> {
    objects
        .par_iter()
        .map(|&(si, oi)| {
            let target = TargetScene::new(&world.scenes[si], oi);
            let result = plan_object(
                &robot.chain,
                &robot.spheres,
                &target.collider,
                &target.scene,
                &target.scene.objects[oi],
                theta,
                order,
                settings,
            );
            progress();
            result
        })
        .collect()
}

/// One type's line of the ladder's report.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TypeSummary {
    /// Objects of the type.
    pub objects: usize,
    /// Of them, solved.
    pub solved: usize,
    /// Share solved (%).
    pub solved_percent: f64,
    /// Median wall time per object (s).
    pub median_seconds: f64,
}

/// Per-type summaries in report order (serialized as a map keyed by the type's name).
#[derive(Clone, Debug, PartialEq)]
pub struct TypeSummaries(pub Vec<(ArticulationType, TypeSummary)>);

impl Serialize for TypeSummaries {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (t, s) in &self.0 {
            map.serialize_entry(t.as_str(), s)?;
        }
        map.end()
    }
}

/// Solved objects and median times per articulation type.
pub fn summarize(results: &[LadderResult]) -> TypeSummaries {
    TypeSummaries(
        ArticulationType::reported(results.iter().map(|r| r.articulation))
            .iter()
            .map(|&t| {
                let of_type: Vec<&LadderResult> =
                    results.iter().filter(|r| r.articulation == t).collect();
                let solved = of_type.iter().filter(|r| r.solved).count();
                let summary = TypeSummary {
                    objects: of_type.len(),
                    solved,
                    solved_percent: if of_type.is_empty() {
                        f64::NAN
                    } else {
                        100.0 * solved as f64 / of_type.len() as f64
                    },
                    median_seconds: median(of_type.iter().map(|r| r.seconds).collect()),
                };
                (t, summary)
            })
            .collect(),
    )
}
