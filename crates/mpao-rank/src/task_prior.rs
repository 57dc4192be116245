//! The task prior: training-split success rates of every candidate per task (articulation type,
//! hinge side and handle height), which the query adds to f's logits.
//!
//! The task is known at query time — it is what the waypoints describe — but f sees only the
//! image, where a door's hinge side is a few pixels of edge and the handle's height above the
//! floor is implicit in the perspective. f's last bias starts at the log-odds of the success rate
//! over all training objects (`model::prior_logits`); the query shifts each logit by
//! [`TASK_PRIOR_WEIGHT`] × (log-odds of the rate among training objects of the same task − that
//! global log-odds). The task is the object's handle band ([`band_key`]: type, hinge side, handle
//! height band) when the prior has training objects in it, otherwise its [`task_key`] (priors
//! written before the bands have only those). Chosen on the validation split
//! (`docs/learning.md`).

use std::collections::BTreeMap;
use std::path::Path;

use mpao_search::theta::SIZE;
use mpao_world::{ArticulatedObject, Split, World};
use serde::{Deserialize, Serialize};

use mpao_search::dataset::LabelSet;

use crate::data::read_labels;
use crate::RankError;

/// Weight of the task prior's shift of the logits (validation split of the `paper` preset: 0.5
/// solved the most objects within 10 tries, 0 and 1 fewer; see `docs/learning.md`).
pub const TASK_PRIOR_WEIGHT: f32 = 0.5;

/// Edges of the handle-height bands (m): Θ's arm mount heights above the lowest (0.25 m). A
/// handle's height decides which mounts reach it; the bands split the training objects of a task
/// at these heights.
pub const HANDLE_BANDS: [f64; 3] = [0.5, 1.0, 1.5];

/// The file a trained model keeps its task prior in.
pub const FILE: &str = "task_prior.json";

/// Per-candidate training-split success counts, overall and per task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskPrior {
    /// Training objects.
    pub objects: f64,
    /// Per candidate: training objects it solves.
    pub successes: Vec<f64>,
    /// Per task (see [`task_key`]): its training objects and per-candidate successes.
    pub tasks: BTreeMap<String, (f64, Vec<f64>)>,
    /// Per task and handle band (see [`band_key`]): the same counts split by handle height
    /// (empty in priors written before the bands).
    #[serde(default)]
    pub bands: BTreeMap<String, (f64, Vec<f64>)>,
}

/// The task of an object: its articulation type, and for vertical hinges the hinge side
/// (`"prismatic"`, `"vertical_hinge/left"`, …).
pub fn task_key(object: &ArticulatedObject) -> String {
    match object.hinge_side {
        Some(side) => format!(
            "{}/{}",
            object.articulation.as_str(),
            match side {
                mpao_world::HingeSide::Left => "left",
                mpao_world::HingeSide::Right => "right",
            }
        ),
        None => object.articulation.as_str().to_string(),
    }
}

/// The task and handle band of an object: [`task_key`] and the number of [`HANDLE_BANDS`] edges
/// below its handle (`"prismatic/h1"`, `"vertical_hinge/left/h2"`, …).
pub fn band_key(object: &ArticulatedObject) -> String {
    let z = object.handle.position.z;
    let band = HANDLE_BANDS.iter().filter(|&&edge| z > edge).count();
    format!("{}/h{band}", task_key(object))
}

/// Log-odds of `successes` out of `objects` with half a success and half a failure added, as
/// `model::prior_logits` smooths them.
fn log_odds(successes: f64, objects: f64) -> f64 {
    let p = (successes + 0.5) / (objects + 1.0);
    (p / (1.0 - p)).ln()
}

impl TaskPrior {
    /// Counts the training split of `world` in the label dataset `labels`.
    pub fn from_labels(world: &World, labels: &LabelSet) -> Result<Self, RankError> {
        let mut prior = Self {
            objects: 0.0,
            successes: vec![0.0; SIZE],
            tasks: BTreeMap::new(),
            bands: BTreeMap::new(),
        };
        let add = |map: &mut BTreeMap<String, (f64, Vec<f64>)>, key: String, solved: &[u8]| {
            let (n, counts) = map.entry(key).or_insert_with(|| (0.0, vec![0.0; SIZE]));
            *n += 1.0;
            for (c, &l) in counts.iter_mut().zip(solved) {
                *c += f64::from(l);
            }
        };
        for scene in world.scenes.iter().filter(|s| s.split == Split::Train) {
            for object in &scene.objects {
                let solved = read_labels(labels, &object.id)?;
                add(&mut prior.tasks, task_key(object), &solved);
                add(&mut prior.bands, band_key(object), &solved);
                prior.objects += 1.0;
                for (g, &l) in prior.successes.iter_mut().zip(&solved) {
                    *g += f64::from(l);
                }
            }
        }
        Ok(prior)
    }

    /// Reads and checks `path` (counts finite, non-negative, at most the object counts; 7040 per
    /// list).
    pub fn read(path: &Path) -> Result<Self, RankError> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::file_error(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses and checks the text of a task-prior file; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, RankError> {
        let bad = |reason: String| RankError::Model {
            path: path.to_path_buf(),
            reason,
        };
        let prior: Self = serde_json::from_str(text).map_err(|e| crate::file_error(path, e))?;
        let check = |name: &str, n: f64, counts: &[f64]| -> Result<(), RankError> {
            if !(n.is_finite() && n >= 0.0) {
                return Err(bad(format!("{name}: object count {n} is not a number ≥ 0")));
            }
            if counts.len() != SIZE {
                return Err(bad(format!(
                    "{name}: {} success counts, expected {SIZE}",
                    counts.len()
                )));
            }
            match counts
                .iter()
                .position(|c| !(c.is_finite() && (0.0..=n).contains(c)))
            {
                Some(i) => Err(bad(format!(
                    "{name}: success count {} of candidate {i} is not within 0…{n}",
                    counts[i]
                ))),
                None => Ok(()),
            }
        };
        check("successes", prior.objects, &prior.successes)?;
        for (task, (n, counts)) in &prior.tasks {
            check(&format!("tasks.{task}"), *n, counts)?;
        }
        for (band, (n, counts)) in &prior.bands {
            check(&format!("bands.{band}"), *n, counts)?;
        }
        Ok(prior)
    }

    /// Shifts f's `logits` for `object` by the task prior at [`TASK_PRIOR_WEIGHT`]: its handle
    /// band's counts, its task's where the band had no training object (unchanged for a task no
    /// training object had).
    pub fn condition(&self, logits: &mut [f32], object: &ArticulatedObject) {
        self.condition_with(logits, object, TASK_PRIOR_WEIGHT);
    }

    /// [`TaskPrior::condition`] at another `weight` (to choose it).
    pub fn condition_with(&self, logits: &mut [f32], object: &ArticulatedObject, weight: f32) {
        let Some((n, counts)) = self
            .bands
            .get(&band_key(object))
            .or_else(|| self.tasks.get(&task_key(object)))
        else {
            return;
        };
        for ((l, &c), &g) in logits.iter_mut().zip(counts).zip(&self.successes) {
            *l += weight * (log_odds(c, *n) - log_odds(g, self.objects)) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prior(tasks: &[(&str, f64, f64)]) -> TaskPrior {
        // Every candidate has the same counts; the global counts are the tasks' sums.
        let mut p = TaskPrior {
            objects: 0.0,
            successes: vec![0.0; SIZE],
            tasks: BTreeMap::new(),
            bands: BTreeMap::new(),
        };
        for &(name, n, c) in tasks {
            p.objects += n;
            p.successes.iter_mut().for_each(|g| *g += c);
            p.tasks.insert(name.into(), (n, vec![c; SIZE]));
        }
        p
    }

    fn door(side: mpao_world::HingeSide) -> ArticulatedObject {
        let mut o = mpao_world::generate::generate_world(mpao_world::generate::Preset::Small, 0)
            .scenes
            .iter()
            .flat_map(|s| s.objects.clone())
            .find(|o| o.hinge_side.is_some())
            .expect("the small preset has a door");
        o.hinge_side = Some(side);
        o
    }

    #[test]
    fn the_shift_is_the_weighted_log_odds_ratio() {
        use mpao_world::HingeSide::{Left, Right};
        // Left doors: 9 of 10 solved; right doors: 1 of 10. Global: 10 of 20.
        let p = prior(&[
            ("vertical_hinge/left", 10.0, 9.0),
            ("vertical_hinge/right", 10.0, 1.0),
        ]);
        let mut logits = vec![0.25f32; SIZE];
        p.condition(&mut logits, &door(Left));
        let expected = 0.5 * ((9.5f64 / 1.5).ln() - 0.0);
        assert!(
            (f64::from(logits[7]) - 0.25 - expected).abs() < 1e-5,
            "{}",
            logits[7]
        );
        let mut logits = vec![0.25f32; SIZE];
        p.condition(&mut logits, &door(Right));
        assert!(
            (f64::from(logits[7]) - 0.25 + expected).abs() < 1e-5,
            "{}",
            logits[7]
        );
    }

    #[test]
    fn the_band_counts_the_edges_below_the_handle() {
        let mut o = door(mpao_world::HingeSide::Left);
        for (z, band) in [(0.3, 0), (0.7, 1), (1.2, 2), (1.8, 3)] {
            o.handle.position.z = z;
            assert_eq!(
                band_key(&o),
                format!("vertical_hinge/left/h{band}"),
                "z = {z}"
            );
        }
    }

    #[test]
    fn the_handle_band_counts_come_first_and_the_task_is_the_fallback() {
        use mpao_world::HingeSide::Left;
        // Left doors: 5 of 10 solved (log-odds 0, no shift); those with a handle in band 1: 9 of 10.
        let mut p = prior(&[("vertical_hinge/left", 10.0, 5.0)]);
        p.bands
            .insert("vertical_hinge/left/h1".into(), (10.0, vec![9.0; SIZE]));
        let mut o = door(Left);
        o.handle.position.z = 0.8;
        let mut logits = vec![0.0f32; SIZE];
        p.condition(&mut logits, &o);
        let expected = 0.5 * (9.5f64 / 1.5).ln();
        assert!(
            (f64::from(logits[9]) - expected).abs() < 1e-5,
            "{}",
            logits[9]
        );
        // A handle in band 2, which no training object had: the task's counts, no shift.
        o.handle.position.z = 1.2;
        let mut logits = vec![0.0f32; SIZE];
        p.condition(&mut logits, &o);
        assert!(logits.iter().all(|&l| l.abs() < 1e-6), "{}", logits[9]);
    }

    #[test]
    fn a_task_without_training_objects_keeps_the_logits() {
        let p = prior(&[("prismatic", 4.0, 2.0)]);
        let mut logits = vec![0.5f32; SIZE];
        p.condition(&mut logits, &door(mpao_world::HingeSide::Left));
        assert!(logits.iter().all(|&l| l == 0.5));
    }
}
