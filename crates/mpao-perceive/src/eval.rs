//! A detection against the world's annotation: how far the waypoints it gives are from the true
//! ones, and the per-type summary `mpao detect eval` prints.

use mpao_check::task::scene_task_path;
use mpao_world::{ArticulatedObject, ArticulationType};
use serde::Serialize;

/// The waypoint error of a detected object against the true one (paper §V-C).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WaypointError {
    /// Mean over the waypoints of the distance between predicted and true grasp positions (m).
    pub translation_m: f64,
    /// Mean over the waypoints of the angle between predicted and true grasp orientations (rad).
    pub rotation_rad: f64,
}

/// [`waypoint_error`] of `detected` with its range replaced by `truth`'s.
pub fn waypoint_error_at_true_range(
    detected: &ArticulatedObject,
    truth: &ArticulatedObject,
) -> WaypointError {
    let mut known = detected.clone();
    known.range = truth.range;
    waypoint_error(&known, truth)
}

/// The paper's waypoints per task path.
const WAYPOINTS: usize = 10;

/// [`WaypointError`] of `detected` against `truth`, over the paper's 10 waypoints of each.
pub fn waypoint_error(detected: &ArticulatedObject, truth: &ArticulatedObject) -> WaypointError {
    let ours = scene_task_path(detected).waypoints(WAYPOINTS);
    let true_ones = scene_task_path(truth).waypoints(WAYPOINTS);
    let n = ours.len() as f64;
    let (mut t, mut r) = (0.0, 0.0);
    for (a, b) in ours.iter().zip(&true_ones) {
        t += (a.translation.vector - b.translation.vector).norm() / n;
        r += a.rotation.rotation_to(&b.rotation).angle() / n;
    }
    WaypointError {
        translation_m: t,
        rotation_rad: r,
    }
}

/// One evaluated target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetResult {
    /// Object id.
    pub object: String,
    /// Its true articulation type.
    pub articulation: ArticulationType,
    /// The detected type, if something was detected.
    pub detected_articulation: Option<ArticulationType>,
    /// The waypoint error of the detection.
    pub error: Option<WaypointError>,
    /// The same with the detection's range replaced by the true one: what the rest of the
    /// detection is worth once the range is known.
    pub error_at_true_range: Option<WaypointError>,
    /// The detector's confidence.
    pub confidence: Option<f64>,
    /// Why nothing was detected.
    pub failure: Option<String>,
    /// The detected object.
    pub detected: Option<ArticulatedObject>,
    /// The MPAO plan made from the detection, judged against the true task path (when the
    /// evaluation plans).
    pub plan: Option<PlanFigures>,
    /// The MPAO plan made from the world's annotation on the same view (known waypoints), the
    /// reference the detection's plan is compared with (when the evaluation plans).
    pub known_plan: Option<PlanFigures>,
}

/// An MPAO plan made from a detection, judged in the full scene against the true object.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct PlanFigures {
    /// Whether a plan passed the query's own check within its tries.
    pub found: bool,
    /// Its largest distance from the true task path (m), when one was returned.
    pub max_translation_deviation_m: Option<f64>,
    /// Whether it passes the paper's full metric on the true object (0.01 m / 0.01 rad, the
    /// goal reached, no collision).
    pub full_metric_success: bool,
    /// Candidates the query decoded (its tries).
    pub tries: usize,
}

/// The figures of one articulation type (`mpao detect eval --json`'s `types.<type>`).
#[derive(Clone, Debug, Default, Serialize)]
pub struct TypeSummary {
    /// Targets of this type.
    pub objects: usize,
    /// Share of them detected (anything returned), 0–1.
    pub detected: f64,
    /// Share of them detected with their true articulation type, 0–1.
    pub type_correct: f64,
    /// Median waypoint error over the detected ones (m).
    pub median_waypoint_error_m: Option<f64>,
    /// Median waypoint error with each detection's range replaced by the true one (m).
    pub median_waypoint_error_at_true_range_m: Option<f64>,
    /// 90th percentile of it (m).
    pub p90_waypoint_error_m: Option<f64>,
    /// Median rotation error over the detected ones (rad).
    pub median_rotation_error_rad: Option<f64>,
    /// Share of the type's targets whose waypoint error is within 0.01 m, 0–1.
    pub waypoints_within_0_01_m: f64,
    /// Share within 0.05 m, 0–1.
    pub waypoints_within_0_05_m: f64,
    /// Share of the type's targets whose plan from the detection stays within 0.01 m of the
    /// true task path, 0–1 (the paper's first §V-C figure; `None` without plans).
    #[serde(rename = "plan_within_0.01_m")]
    pub plan_within_0_01_m: Option<f64>,
    /// Within 0.05 m (the paper's second figure).
    #[serde(rename = "plan_within_0.05_m")]
    pub plan_within_0_05_m: Option<f64>,
    /// Share whose plan passes the full metric on the true object.
    pub full_metric_success: Option<f64>,
}

/// The value at quantile `q` of `sorted` (nearest rank), `None` when empty.
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    (!sorted.is_empty())
        .then(|| sorted[((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1])
}

/// The summary of `results` of one type.
pub fn summarise(results: &[&TargetResult]) -> TypeSummary {
    let n = results.len();
    let share = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let mut t: Vec<f64> = results
        .iter()
        .filter_map(|r| r.error.map(|e| e.translation_m))
        .collect();
    let mut r: Vec<f64> = results
        .iter()
        .filter_map(|r| r.error.map(|e| e.rotation_rad))
        .collect();
    let mut at_true_range: Vec<f64> = results
        .iter()
        .filter_map(|r| r.error_at_true_range.map(|e| e.translation_m))
        .collect();
    t.sort_by(f64::total_cmp);
    r.sort_by(f64::total_cmp);
    at_true_range.sort_by(f64::total_cmp);
    TypeSummary {
        objects: n,
        detected: share(t.len()),
        type_correct: share(
            results
                .iter()
                .filter(|x| x.detected_articulation == Some(x.articulation))
                .count(),
        ),
        median_waypoint_error_m: quantile(&t, 0.5),
        median_waypoint_error_at_true_range_m: quantile(&at_true_range, 0.5),
        p90_waypoint_error_m: quantile(&t, 0.9),
        median_rotation_error_rad: quantile(&r, 0.5),
        waypoints_within_0_01_m: share(t.iter().filter(|e| **e <= 0.01).count()),
        waypoints_within_0_05_m: share(t.iter().filter(|e| **e <= 0.05).count()),
        plan_within_0_01_m: plan_share(results, &|p| within(p, 0.01)),
        plan_within_0_05_m: plan_share(results, &|p| within(p, 0.05)),
        full_metric_success: plan_share(results, &|p| p.full_metric_success),
    }
}

/// Whether a returned plan stays within `tolerance` of the true path.
fn within(p: &PlanFigures, tolerance: f64) -> bool {
    p.found
        && p.max_translation_deviation_m
            .is_some_and(|d| d <= tolerance)
}

/// Share of `results` (all of the type's targets, planned or not) whose plan meets `test`;
/// `None` when the evaluation made no plans.
fn plan_share(results: &[&TargetResult], test: &dyn Fn(&PlanFigures) -> bool) -> Option<f64> {
    if results.iter().all(|r| r.plan.is_none()) {
        return None;
    }
    let met = results
        .iter()
        .filter(|r| r.plan.as_ref().is_some_and(test))
        .count();
    Some(met as f64 / results.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_world::generate::{generate_world, Preset};

    /// A drawer planned for 0.35 m that pulls 0.30 m: its waypoints err by the mean of the
    /// 10 evenly spaced extra pulls, 0.05 · (0 + 1 + … + 9) / 9 / 10 = 0.025 m; at the true range
    /// by nothing.
    #[test]
    fn the_true_range_takes_the_range_out_of_the_error() {
        let world = generate_world(Preset::Small, 0);
        let truth = world
            .scenes
            .iter()
            .flat_map(|s| &s.objects)
            .find(|o| o.articulation == ArticulationType::Prismatic)
            .unwrap()
            .clone();
        let mut truth = truth;
        truth.range = 0.30;
        let mut detected = truth.clone();
        detected.range = 0.35;
        let e = waypoint_error(&detected, &truth);
        assert!((e.translation_m - 0.025).abs() < 1e-12, "{e:?}");
        let known = waypoint_error_at_true_range(&detected, &truth);
        assert!(
            known.translation_m < 1e-12 && known.rotation_rad < 1e-7,
            "{known:?}"
        );
    }

    #[test]
    fn an_object_is_zero_from_itself_and_a_shift_is_its_length() {
        let world = generate_world(Preset::Small, 0);
        for object in world.scenes.iter().flat_map(|s| &s.objects).take(12) {
            let same = waypoint_error(object, object);
            assert!(
                same.translation_m < 1e-12 && same.rotation_rad < 1e-7,
                "{same:?}"
            );
            let mut moved = object.clone();
            let shift = nalgebra::Vector3::new(0.03, -0.04, 0.0);
            moved.face.center += shift;
            moved.handle.position += shift;
            if let Some(axis) = &mut moved.axis {
                axis.point += shift;
            }
            let e = waypoint_error(&moved, object);
            // A rigid shift moves every waypoint by its length and turns none.
            assert!((e.translation_m - 0.05).abs() < 1e-9, "{} {e:?}", object.id);
            assert!(e.rotation_rad < 1e-7, "{} {e:?}", object.id);
        }
    }

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), Some(5.0));
        assert_eq!(quantile(&v, 0.9), Some(9.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
