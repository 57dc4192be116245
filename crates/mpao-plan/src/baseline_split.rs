//! A planning baseline over a world's split, object by object in parallel, and its Table II in
//! markdown: what `mpao baseline rrt|constrained` runs and prints.

use mpao_check::Robot;
use mpao_search::search::{fixed_order, TargetScene};
use mpao_search::theta::ThetaSet;
use mpao_world::{Split, World};
use rayon::prelude::*;

use crate::baseline::{run_object, BaselineResult, BaselineRow, BaselineSettings, Method};
use crate::constrained::ConstrainedVariant;

/// Runs the baseline `settings` names on the objects of `split` (the first `limit`, when given),
/// each with Θ's candidates in full search's order; `progress` is called once per object.
pub fn run_split(
    world: &World,
    split: Split,
    robot: &Robot,
    theta: &ThetaSet,
    settings: &BaselineSettings,
    limit: Option<usize>,
    progress: &(dyn Fn() + Sync),
) -> Vec<BaselineResult> {
    let scenes: Vec<_> = world.scenes.iter().filter(|s| s.split == split).collect();
    let mut jobs: Vec<(usize, usize)> = scenes
        .iter()
        .enumerate()
        .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
        .collect();
    if let Some(n) = limit {
        jobs.truncate(n);
    }
    let order = fixed_order(0);
    jobs.par_iter()
        .map(|&(si, oi)| {
            let target = TargetScene::new(scenes[si], oi);
            let r = run_object(
                &robot.chain,
                &robot.spheres,
                &target.collider,
                &target.scene,
                &scenes[si].objects[oi],
                theta,
                &order,
                settings,
            );
            progress();
            r
        })
        .collect()
}

/// The name a baseline's JSON gives its planner (`rrt_connect`, `constrained_projected`, …).
pub fn method_name(settings: &BaselineSettings) -> &'static str {
    match settings.method {
        Method::Rrt => "rrt_connect",
        Method::RrtThroughWaypoints => "rrt_connect_waypoints",
        Method::Constrained => match settings.constrained.variant {
            ConstrainedVariant::Projected => "constrained_projected",
            ConstrainedVariant::TangentBundle => "constrained_tangent_bundle",
        },
    }
}

/// The baseline's Table II rows as a markdown table.
pub fn rows_markdown(rows: &[BaselineRow]) -> String {
    let mut md = String::from("| Articulation type | Objects | Planned (%) | Success rate (%) | Translational deviation (m) | Rotational deviation (rad) | Time per object (s) |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        md += &format!(
            "| {} | {} | {:.1} | {:.1} | {:.4} | {:.4} | {:.2} |\n",
            r.articulation.as_str(),
            r.objects,
            r.planned_percent,
            r.success_rate_percent,
            r.mean_translation_deviation_m,
            r.mean_rotation_deviation_rad,
            r.mean_seconds
        );
    }
    md
}
