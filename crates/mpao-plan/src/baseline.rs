//! The RRT-Connect baseline on one object: pick a base from Θ's order whose IK endpoints are
//! collision-free, plan between IK solutions of the first and last waypoints (or through all ten),
//! shortcut, then run the paper's metric on the result.

use std::time::{Duration, Instant};

use mpao_check::{FeasibilityChecker, SceneCollider, SphereModel};
use mpao_decode::{IkParams, IkSolver, PlanTolerances};
use mpao_robot::{Pose, SerialChain};
use mpao_search::theta::ThetaSet;
use mpao_world::{ArticulatedObject, ArticulationType, Scene};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::constrained::{constrained_rrt_connect, ConstrainedSettings, TaskManifold};
use crate::rrt::{rrt_connect, shortcut, RrtSettings};

/// Which planner the baseline runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Unconstrained RRT-Connect from the first waypoint's IK solution to the last's.
    Rrt,
    /// Unconstrained RRT-Connect through all ten waypoints' IK solutions.
    RrtThroughWaypoints,
    /// RRT-Connect on the task manifold (projected state space), first to last waypoint.
    Constrained,
}

/// Settings of the baseline.
#[derive(Clone, Copy, Debug)]
pub struct BaselineSettings {
    /// Wall-clock budget per object.
    pub budget: Duration,
    /// The planner.
    pub method: Method,
    /// RRT-Connect settings (unconstrained).
    pub rrt: RrtSettings,
    /// Projected-state-space settings (constrained).
    pub constrained: ConstrainedSettings,
}

/// The baseline's outcome on one object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BaselineResult {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// Whether a collision-free joint path was found within the budget.
    pub planned: bool,
    /// Whether that path passes the paper's metric.
    pub success: bool,
    /// Largest translational deviation of the path from the task path (m).
    pub translation_deviation: Option<f64>,
    /// Largest rotational deviation (rad).
    pub rotation_deviation: Option<f64>,
    /// Wall time (s).
    pub seconds: f64,
}

/// Runs the baseline on `object`, trying bases in `order` (indices into `theta`).
#[allow(clippy::too_many_arguments)]
pub fn run_object(
    chain: &SerialChain,
    model: &SphereModel,
    collider: &SceneCollider,
    scene: &Scene,
    object: &ArticulatedObject,
    theta: &ThetaSet,
    order: &[usize],
    settings: &BaselineSettings,
) -> BaselineResult {
    let start = Instant::now();
    let deadline = start + settings.budget;
    let mut checker = FeasibilityChecker::new(
        chain,
        model,
        collider,
        scene,
        object,
        PlanTolerances::default(),
    );
    checker.set_exhaustive(true);
    let mut rng = object_rng(object);
    let mut solver = IkSolver::new(
        chain,
        IkParams {
            restarts: 20,
            ..IkParams::default()
        },
    );
    let bounds: Vec<(f64, f64)> = chain.lower_limits().zip(chain.upper_limits()).collect();
    let result =
        |planned: bool, eval: Option<mpao_decode::PlanEvaluation>, success: bool| BaselineResult {
            object: object.id.clone(),
            articulation: object.articulation,
            planned,
            success,
            translation_deviation: eval.map(|e| e.max_translation_deviation),
            rotation_deviation: eval.map(|e| e.max_rotation_deviation),
            seconds: start.elapsed().as_secs_f64(),
        };
    let goals: Vec<usize> = if settings.method == Method::RrtThroughWaypoints {
        (0..10).collect()
    } else {
        vec![0, 9]
    };
    for &index in order {
        if Instant::now() >= deadline {
            break;
        }
        let candidate = theta.candidate(object, index);
        if !checker.prepare_configuration_checks(&candidate) {
            continue;
        }
        let base_from_scene = candidate.scene_from_base().inverse();
        let configs = goal_configs(
            &mut checker,
            &mut solver,
            &mut rng,
            &goals,
            &base_from_scene,
        );
        if configs.len() < goals.len() {
            continue;
        }
        let Some(path) = plan_path(
            chain,
            &mut checker,
            &configs,
            &bounds,
            settings,
            &mut rng,
            deadline,
        ) else {
            return result(false, None, false);
        };
        let flat: Vec<f64> = path.into_iter().flatten().collect();
        let outcome = checker.check_trajectory(&candidate, &flat);
        return result(true, outcome.evaluation, outcome.is_feasible());
    }
    result(false, None, false)
}

/// The baseline's random source on `object`, seeded from its id.
fn object_rng(object: &ArticulatedObject) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(
        object
            .id
            .bytes()
            .fold(7u64, |h, b| h.wrapping_mul(131).wrapping_add(u64::from(b))),
    )
}

/// Collision-free IK solutions of the goal waypoints `goals` for the base at
/// `base_from_scene`, in order, up to the first waypoint without one.
fn goal_configs(
    checker: &mut FeasibilityChecker<'_>,
    solver: &mut IkSolver<'_>,
    rng: &mut ChaCha8Rng,
    goals: &[usize],
    base_from_scene: &Pose,
) -> Vec<Vec<f64>> {
    // Each solved on its own from random seeds (as the paper's baseline: a planner gets IK
    // goals, not a SeqIK decode).
    let mut configs: Vec<Vec<f64>> = Vec::new();
    for &w in goals {
        let target = base_from_scene * checker.scene_waypoints()[w];
        let report = solver.solve_cold(&target, rng);
        if !report.converged() || !checker.configuration_is_free(solver.solution()) {
            break;
        }
        configs.push(solver.solution().to_vec());
    }
    configs
}

/// The joint path `settings.method` plans through the goal configurations `configs`; `None`
/// when it finds none before `deadline`.
fn plan_path(
    chain: &SerialChain,
    checker: &mut FeasibilityChecker<'_>,
    configs: &[Vec<f64>],
    bounds: &[(f64, f64)],
    settings: &BaselineSettings,
    rng: &mut ChaCha8Rng,
    deadline: Instant,
) -> Option<Vec<Vec<f64>>> {
    if settings.method == Method::Constrained {
        constrained_path(
            chain,
            checker,
            configs,
            &settings.constrained,
            rng,
            deadline,
        )
    } else {
        waypoint_path(checker, configs, bounds, &settings.rrt, rng, deadline)
    }
}

/// RRT-Connect on the task manifold of the prepared path from `configs[0]` to `configs[1]`
/// (joint values only); `None` when it finds no path before `deadline`.
fn constrained_path(
    chain: &SerialChain,
    checker: &mut FeasibilityChecker<'_>,
    configs: &[Vec<f64>],
    settings: &ConstrainedSettings,
    rng: &mut ChaCha8Rng,
    deadline: Instant,
) -> Option<Vec<Vec<f64>>> {
    let task = checker.prepared_path().expect("prepared above").clone();
    let mut manifold = TaskManifold::new(chain, &task);
    let (mut start, mut goal) = (configs[0].clone(), configs[1].clone());
    start.push(0.0);
    goal.push(task.end());
    let dof = chain.dof();
    let mut valid = |x: &[f64]| checker.configuration_is_free(&x[..dof]);
    let states = constrained_rrt_connect(
        &mut manifold,
        &start,
        &goal,
        &mut valid,
        settings,
        rng,
        deadline,
    )?;
    Some(
        states
            .into_iter()
            .map(|mut x| {
                x.truncate(dof);
                x
            })
            .collect(),
    )
}

/// Unconstrained RRT-Connect through `configs` in turn, each segment shortcut; `None` when a
/// segment is not found before `deadline`.
fn waypoint_path(
    checker: &mut FeasibilityChecker<'_>,
    configs: &[Vec<f64>],
    bounds: &[(f64, f64)],
    settings: &RrtSettings,
    rng: &mut ChaCha8Rng,
    deadline: Instant,
) -> Option<Vec<Vec<f64>>> {
    let mut valid = |q: &[f64]| checker.configuration_is_free(q);
    let mut path: Vec<Vec<f64>> = vec![configs[0].clone()];
    for pair in configs.windows(2) {
        let mut segment = rrt_connect(
            &pair[0], &pair[1], bounds, &mut valid, settings, rng, deadline,
        )?;
        shortcut(&mut segment, &mut valid, settings, rng);
        path.extend(segment.into_iter().skip(1));
    }
    Some(path)
}

/// One Table II row of the baseline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BaselineRow {
    /// Articulation type.
    pub articulation: ArticulationType,
    /// Objects of this type.
    pub objects: usize,
    /// Share with a collision-free joint path within the budget (%).
    pub planned_percent: f64,
    /// Share whose path passes the metric (%).
    pub success_rate_percent: f64,
    /// Mean max translational deviation of the planned paths (m).
    pub mean_translation_deviation_m: f64,
    /// Mean max rotational deviation of the planned paths (rad).
    pub mean_rotation_deviation_rad: f64,
    /// Mean wall time per object (s).
    pub mean_seconds: f64,
}

/// Aggregates per-object results by articulation type.
pub fn rows(results: &[BaselineResult]) -> Vec<BaselineRow> {
    ArticulationType::reported(results.iter().map(|r| r.articulation))
        .iter()
        .map(|&t| {
            let rs: Vec<&BaselineResult> = results.iter().filter(|r| r.articulation == t).collect();
            let planned: Vec<&&BaselineResult> = rs.iter().filter(|r| r.planned).collect();
            let pct = |n: usize| {
                if rs.is_empty() {
                    f64::NAN
                } else {
                    100.0 * n as f64 / rs.len() as f64
                }
            };
            let mean = |v: Vec<f64>| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                }
            };
            BaselineRow {
                articulation: t,
                objects: rs.len(),
                planned_percent: pct(planned.len()),
                success_rate_percent: pct(rs.iter().filter(|r| r.success).count()),
                mean_translation_deviation_m: mean(
                    planned
                        .iter()
                        .filter_map(|r| r.translation_deviation)
                        .collect(),
                ),
                mean_rotation_deviation_rad: mean(
                    planned
                        .iter()
                        .filter_map(|r| r.rotation_deviation)
                        .collect(),
                ),
                mean_seconds: mean(rs.iter().map(|r| r.seconds).collect()),
            }
        })
        .collect()
}
