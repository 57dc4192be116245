//! The labelling job: every candidate of every object of a world (or of one shard of it) into a
//! dataset directory, resumable after a kill and safe to run beside other shards or a second
//! run into the same directory.
//!
//! - **Identity**: the directory's manifest must match this run's world hash, Θ, SeqIK substeps
//!   and mpao version, or the job refuses to start (naming what differs); object files carry the
//!   same identity in their metadata.
//! - **Resume**: an object whose file exists is done; files are written whole (a uniquely named
//!   temporary, then a rename), so a killed run leaves complete files or none.
//! - **Concurrency**: shards partition the objects; two runs given the same objects (a requeued
//!   cluster task beside the original) compute the same bytes and rename them into place, so
//!   the loser's rename replaces a file with an identical one. An object another run finished
//!   while this one was busy is skipped.

use std::path::{Path, PathBuf};

use mpao_check::Robot;
use mpao_decode::whole_body::BaseMotion;
use mpao_world::World;

use crate::dataset::{self, DatasetError, Manifest};
use crate::error::format as format_err;
use crate::search::TargetScene;
use crate::theta::ThetaSet;

/// One shard of a world's objects: those whose index modulo `count` is `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// How many shards the world is split into.
    pub count: usize,
}

impl Shard {
    /// The whole world as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (0 ≤ I < N), as `--shard` takes it; the error says what is accepted.
    pub fn parse(text: &str) -> Result<Self, String> {
        let parsed = text.split_once('/').and_then(|(i, n)| {
            Some((
                i.trim().parse::<usize>().ok()?,
                n.trim().parse::<usize>().ok()?,
            ))
        });
        match parsed {
            Some((index, count)) if index < count => Ok(Self { index, count }),
            _ => Err(format!(
                "{text:?} is not a shard I/N with whole numbers 0 ≤ I < N (e.g. 0/4)"
            )),
        }
    }

    /// Whether the object at `position` in the world's order belongs to this shard.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count == self.index
    }
}

/// How a job labels each object.
#[derive(Clone, Copy, Debug)]
pub struct LabelSettings {
    /// SeqIK's IK solves per interval between waypoints (recorded in the manifest).
    pub substeps: usize,
    /// Skip candidates that cannot pass before decoding them (the feasibility labels are
    /// identical either way; the failure reasons of rejected candidates differ).
    pub early_rejection: bool,
    /// Whether the base moves during execution (whole-body SeqIK; recorded in the manifest).
    pub base_motion: BaseMotion,
}

/// What a job reports as it goes.
#[derive(Clone, Copy, Debug)]
pub enum LabelEvent<'a> {
    /// About to label `todo` objects of the shard's `in_shard` (`in_shard − todo` were done).
    Start {
        /// Objects to label in this run.
        todo: usize,
        /// Objects in the shard.
        in_shard: usize,
    },
    /// One object labelled, in `seconds`.
    Labelled {
        /// Its id.
        object: &'a str,
        /// Time to label its 7040 candidates.
        seconds: f64,
    },
    /// An object another run finished first.
    SkippedDoneElsewhere {
        /// Its id.
        object: &'a str,
    },
}

/// A labelling job over one shard of a world, checked against its output directory.
pub struct LabelJob<'w> {
    world: &'w World,
    out: PathBuf,
    manifest: Manifest,
    shard: Shard,
    settings: LabelSettings,
}

impl<'w> LabelJob<'w> {
    /// Prepares the job: refuses a directory whose manifest records another world, Θ, SeqIK or
    /// mpao version; otherwise writes the manifest (first run) and clears stale temporaries.
    pub fn prepare(
        world: &'w World,
        world_dir: &Path,
        theta: &ThetaSet,
        out: &Path,
        shard: Shard,
        settings: LabelSettings,
    ) -> Result<Self, DatasetError> {
        let objects = world
            .scenes
            .iter()
            .flat_map(|s| s.objects.iter().map(|o| o.id.clone()))
            .collect();
        let mut manifest = Manifest::new(
            dataset::world_hash(world_dir)?,
            theta.clone(),
            objects,
            settings.substeps,
        );
        manifest.early_rejection = settings.early_rejection;
        manifest.base_motion = settings.base_motion;
        let manifest_path = out.join("manifest.json");
        if manifest_path.exists() {
            let mut existing = Manifest::read(out)?;
            existing.world_dir = None;
            // Θ is identified by its arms (its hash); the provenance is a note.
            if existing.theta.hash() == manifest.theta.hash() {
                existing.theta.provenance = manifest.theta.provenance.clone();
            }
            if existing != manifest {
                return Err(format_err(
                    &manifest_path,
                    format!(
                        "was made {}; use a new --out",
                        manifest_differences(&existing, &manifest).join(", ")
                    ),
                ));
            }
        } else {
            manifest.world_dir = Some(world_dir.display().to_string());
            let json = serde_json::to_string_pretty(&manifest).map_err(|e| {
                crate::error::caused(&manifest_path, "cannot serialise the manifest", e)
            })?;
            dataset::write_atomic(&manifest_path, json.as_bytes())?;
        }
        dataset::remove_stale_temporaries(out)?;
        Ok(Self {
            world,
            out: out.to_path_buf(),
            manifest,
            shard,
            settings,
        })
    }

    /// The dataset's manifest.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// (scene, object) indices of the shard's objects, in world order.
    fn shard_objects(&self) -> Vec<(usize, usize)> {
        self.world
            .scenes
            .iter()
            .enumerate()
            .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
            .enumerate()
            .filter(|(k, _)| self.shard.holds(*k))
            .map(|(_, so)| so)
            .collect()
    }

    fn is_done(&self, si: usize, oi: usize) -> bool {
        dataset::object_path(&self.out, &self.world.scenes[si].objects[oi].id).exists()
    }

    /// Labels every object of the shard not yet done with `robot` (the one Θ is for), reporting
    /// each through `report`; candidates of one object are labelled in parallel on the current
    /// rayon pool.
    pub fn run(
        &self,
        robot: &Robot,
        mut report: impl FnMut(LabelEvent<'_>),
    ) -> Result<(), DatasetError> {
        self.run_while(robot, |event| {
            report(event);
            true
        })
        .map(drop)
    }

    /// [`LabelJob::run`], asking `report` after each event whether to go on: when it says no,
    /// the job stops after the object it has just written (each object's file is whole, so a
    /// later run resumes losing nothing). Returns whether it went through the whole shard.
    pub fn run_while(
        &self,
        robot: &Robot,
        mut report: impl FnMut(LabelEvent<'_>) -> bool,
    ) -> Result<bool, DatasetError> {
        self.manifest
            .theta
            .check_robot(&self.out.join("manifest.json"), robot)?;
        let (chain, model) = (&robot.chain, &robot.spheres);
        let whole_body = robot
            .whole_body(self.settings.base_motion)
            .map_err(|e| crate::error::caused(&self.out, "cannot build the whole-body chain", e))?;
        let shard = self.shard_objects();
        let todo: Vec<(usize, usize)> = shard
            .iter()
            .copied()
            .filter(|&(si, oi)| !self.is_done(si, oi))
            .collect();
        if !report(LabelEvent::Start {
            todo: todo.len(),
            in_shard: shard.len(),
        }) {
            return Ok(false);
        }
        for (si, oi) in todo {
            let scene = &self.world.scenes[si];
            let object = &scene.objects[oi];
            if self.is_done(si, oi) {
                if !report(LabelEvent::SkippedDoneElsewhere { object: &object.id }) {
                    return Ok(false);
                }
                continue;
            }
            let start = std::time::Instant::now();
            let target = TargetScene::new(scene, oi);
            let mut labeler = target.labeler(chain, model, &self.manifest.theta);
            labeler.early_rejection = self.settings.early_rejection;
            labeler.substeps = self.settings.substeps;
            labeler.whole_body = whole_body.as_ref();
            let labels = labeler.label_all();
            let seconds = start.elapsed().as_secs_f64();
            dataset::write_object(&self.out, &self.manifest, &object.id, &labels)?;
            if !report(LabelEvent::Labelled {
                object: &object.id,
                seconds,
            }) {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

/// What differs between the manifest of an existing label directory and this run's, field by field.
fn manifest_differences(existing: &Manifest, now: &Manifest) -> Vec<String> {
    let mut out = Vec::new();
    if existing.world_hash != now.world_hash {
        out.push(format!(
            "for another world (world_hash {} vs {})",
            existing.world_hash, now.world_hash
        ));
    }
    if existing.theta.robot != now.theta.robot {
        let name = |r: &Option<mpao_check::RobotIdentity>| {
            r.as_ref()
                .map_or("the built-in Panda".to_string(), |r| r.to_string())
        };
        out.push(format!(
            "for {} (this run: {})",
            name(&existing.theta.robot),
            name(&now.theta.robot)
        ));
    } else if existing.theta != now.theta {
        out.push(format!(
            "with another Θ (theta hash {} vs {})",
            existing.theta.hash(),
            now.theta.hash()
        ));
    }
    if existing.early_rejection != now.early_rejection {
        out.push(format!(
            "with early rejection {} (this run: {}; the failure reasons differ)",
            if existing.early_rejection {
                "on"
            } else {
                "off"
            },
            if now.early_rejection { "on" } else { "off" }
        ));
    }
    if existing.seqik_substeps != now.seqik_substeps {
        out.push(format!(
            "by another SeqIK (seqik_substeps {} vs {})",
            existing.seqik_substeps, now.seqik_substeps
        ));
    }
    if existing.base_motion != now.base_motion {
        out.push(format!(
            "with base motion {} (this run: {})",
            existing.base_motion.as_str(),
            now.base_motion.as_str()
        ));
    }
    if existing.code_version != now.code_version {
        out.push(format!(
            "by another mpao version (code_version {} vs {})",
            existing.code_version, now.code_version
        ));
    }
    if out.is_empty() {
        out.push("with another grid, reason list, object list or format".into());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_only_when_the_index_is_below_the_count() {
        assert_eq!(
            Shard::parse("3/16"),
            Ok(Shard {
                index: 3,
                count: 16
            })
        );
        assert_eq!(Shard::parse(" 0 / 1 "), Ok(Shard::ALL));
        for bad in ["4/4", "1/0", "a/2", "2", "-1/3", ""] {
            assert!(
                Shard::parse(bad).unwrap_err().contains("0 ≤ I < N"),
                "{bad}"
            );
        }
        let s = Shard { index: 1, count: 3 };
        let held: Vec<usize> = (0..9).filter(|k| s.holds(*k)).collect();
        assert_eq!(held, vec![1, 4, 7]);
    }

    #[test]
    fn a_directory_labelled_with_another_base_motion_is_named_as_such() {
        let theta = ThetaSet {
            arms: vec![vec![0.0; 7]],
            provenance: "test".into(),
            ..Default::default()
        };
        let fixed = Manifest::new("fnv1a64:0".into(), theta, vec!["s000_o000".into()], 3);
        let mut moving = fixed.clone();
        moving.base_motion = BaseMotion::Holonomic;
        assert_eq!(
            manifest_differences(&fixed, &moving),
            vec!["with base motion fixed (this run: holonomic)".to_string()]
        );
    }
}
