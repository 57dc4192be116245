//! One answer to "which Θ, which model, which robot and which base motion does this run use",
//! with every check on the way: the CLI, Python and the demo call these and print what they
//! return.
//!
//! - [`planning_robot`]: the robot a run plans for, the built-in Panda or a robot directory whose
//!   reach fits the scenes;
//! - [`world_theta`]: a world's Θ for a robot, chosen (and saved) first when the world has none;
//! - [`model_theta`]: the Θ a model ranks, refused when the model is of another robot;
//! - [`base_motion_for`]: the decoder's base motion, the model's when there is one;
//! - [`query_model`]: all of the model's side at once — directory, network, Θ, base motion.
//!
//! Warnings (a world's Θ that the model does not rank, a model from before models carried Θ)
//! come back as notes for the caller to show; errors name both sides of a mismatch.

use std::path::{Path, PathBuf};

use mpao_check::{Robot, RobotIdentity};
use mpao_decode::whole_body::BaseMotion;
use mpao_search::search::{select_theta, THETA_SELECTION};
use mpao_search::theta::ThetaSet;
use mpao_search::DatasetError;
use mpao_world::{Split, World};

use crate::model_dir::ModelDir;
use crate::RankError;

/// Why a run's robot, Θ, model or decoder cannot be settled.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The built-in Panda cannot be built.
    #[error("the built-in Panda")]
    Builtin(#[from] mpao_check::CheckError),
    /// The robot path is not a directory.
    #[error("{}: expected a robot directory (with robot.json and robot.urdf); make one from a URDF with `mpao robot import --urdf {} --tip LINK --out DIR`", dir.display(), dir.display())]
    NotARobotDirectory {
        /// The path given.
        dir: PathBuf,
    },
    /// The robot directory cannot be read.
    #[error("{}", dir.display())]
    Robot {
        /// The robot directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: mpao_check::robot::RobotFileError,
    },
    /// The robot reaches farther than the scenes keep around a part.
    #[error("{}: {reason}", dir.display())]
    Reach {
        /// The robot directory.
        dir: PathBuf,
        /// The measurement.
        reason: String,
    },
    /// A Θ file could not be read or is of another robot.
    #[error(transparent)]
    Theta(#[from] DatasetError),
    /// A model directory could not be read.
    #[error(transparent)]
    Model(#[from] RankError),
    /// Θ must be chosen but the world has no training objects.
    #[error("{}: no training objects: Θ's arm configurations are chosen by their successes on the train split, so the world needs at least one scene with split \"train\" (or copy theta.json from the world a model was trained on)", dir.display())]
    NoTrainingObjects {
        /// The world directory.
        dir: PathBuf,
    },
    /// The model ranks Θ for another robot.
    #[error("{model} ranks Θ for {trained_for}, but the robot asked for is {asked}: train a model on labels made with that robot")]
    RobotMismatch {
        /// The model, described.
        model: String,
        /// The robot it was trained for.
        trained_for: String,
        /// The robot of this run.
        asked: String,
    },
    /// The model records no Θ and the world has none to fall back on.
    #[error("{model} records no Θ and {}: copy the training world's theta.json into the model directory (or the world), or retrain the model", world.as_ref().map_or("no world is given to fall back on".to_string(), |w| format!("{} has no theta.json", w.display())))]
    NoTheta {
        /// The model, described.
        model: String,
        /// The world directory, when the run has one.
        world: Option<PathBuf>,
    },
    /// The base motion asked for is not the one the model's labels were made with.
    #[error("--base-motion {asked}: the model in {model} was trained on labels with base motion {trained}; use --base-motion {trained} or a model trained on `mpao label --base-motion {asked}` labels")]
    BaseMotionMismatch {
        /// What the run asked for.
        asked: &'static str,
        /// The model, described.
        model: String,
        /// What its labels used.
        trained: &'static str,
    },
}

/// The robot a run plans for: the built-in Panda, or the robot directory `dir` (from `mpao robot
/// import`), refused when it cannot be read or reaches farther than the scenes keep around a part.
pub fn planning_robot(dir: Option<&Path>) -> Result<Robot, SetupError> {
    let Some(dir) = dir else {
        return Ok(Robot::panda()?);
    };
    if !dir.is_dir() {
        return Err(SetupError::NotARobotDirectory {
            dir: dir.to_path_buf(),
        });
    }
    let robot = Robot::load(dir).map_err(|source| SetupError::Robot {
        dir: dir.to_path_buf(),
        source,
    })?;
    mpao_search::search::check_plan_reach(&robot).map_err(|reason| SetupError::Reach {
        dir: dir.to_path_buf(),
        reason,
    })?;
    Ok(robot)
}

/// A Θ and what the caller should be told about how it was found.
#[derive(Clone, Debug)]
pub struct ThetaChoice {
    /// The candidate set.
    pub theta: ThetaSet,
    /// Warnings and what was done on the way (selection, a file written), one line each.
    pub notes: Vec<String>,
}

fn robot_name(r: Option<RobotIdentity>) -> String {
    r.map_or("the built-in Panda".to_string(), |r| r.to_string())
}

/// Chooses Θ's arm configurations for `robot` on `world`'s training split (the given pool,
/// sample and seed; `progress` once per training object) and saves them in `dir`.
pub fn select_and_save(
    robot: &Robot,
    world: &World,
    dir: &Path,
    (pool, objects, seed): (usize, usize, u64),
    progress: &(dyn Fn() + Sync),
) -> Result<ThetaChoice, SetupError> {
    let training = world.scenes.iter().filter(|s| s.split == Split::Train);
    if training.map(|s| s.objects.len()).sum::<usize>() == 0 {
        return Err(SetupError::NoTrainingObjects {
            dir: dir.to_path_buf(),
        });
    }
    let (theta, _) = select_theta(robot, world, pool, objects, seed, progress);
    let path = ThetaSet::path_in(dir, robot);
    theta.write(&path)?;
    Ok(ThetaChoice {
        theta,
        notes: vec![format!("wrote {}", path.display())],
    })
}

/// The world's Θ for `robot` (`DIR/theta.json` for the built-in Panda, `DIR/theta-NAME.json`
/// for another), refused when it is another robot's; when the world has none, selected first
/// with `mpao theta select`'s defaults and saved.
pub fn world_theta(
    robot: &Robot,
    world: &World,
    dir: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<ThetaChoice, SetupError> {
    let path = ThetaSet::path_in(dir, robot);
    if !path.exists() {
        let d = THETA_SELECTION;
        let mut choice = select_and_save(
            robot,
            world,
            dir,
            (d.pool, d.sample_objects, d.seed),
            progress,
        )?;
        choice.notes.insert(
            0,
            format!(
                "{} not found: selected Θ's arm configurations first (mpao theta select)",
                path.display()
            ),
        );
        return Ok(choice);
    }
    // The robot first: another robot's Θ may also have another number of joints.
    let text = std::fs::read_to_string(&path).map_err(|e| DatasetError::Io {
        path: path.clone(),
        source: e,
    })?;
    let robot_of: Option<RobotIdentity> = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| serde_json::from_value(v["robot"].clone()).ok());
    if robot_of.is_some() || !robot.is_builtin_panda() {
        let probe = ThetaSet {
            robot: robot_of,
            heights: robot.file.mount_heights_m,
            ..Default::default()
        };
        probe.check_robot(&path, robot)?;
    }
    let theta = ThetaSet::parse(&text, &path, robot.chain.dof())?;
    theta.check_robot(&path, robot)?;
    Ok(ThetaChoice {
        theta,
        notes: Vec::new(),
    })
}

/// The Θ `model` ranks for `robot`: the one its directory holds (a world's own Θ that differs
/// is named in a note and not used); a model from before models carried Θ ranks the world's,
/// which must then exist. A model of one robot never plans for another. Without a world (a
/// camera frame alone), the model's own Θ.
pub fn model_theta(
    world_dir: Option<&Path>,
    model: &ModelDir,
    robot: &Robot,
) -> Result<ThetaChoice, SetupError> {
    let dof = robot.chain.dof();
    let world_theta_path = world_dir
        .map(|w| ThetaSet::path_in(w, robot))
        .filter(|p| p.exists());
    let trained_for = model.robot()?;
    if trained_for != robot.recorded_identity() {
        return Err(SetupError::RobotMismatch {
            model: model.describe(),
            trained_for: robot_name(trained_for),
            asked: robot_name(robot.recorded_identity()),
        });
    }
    let mut notes = Vec::new();
    match model.theta(dof)? {
        Some(theta) => {
            if let Some(world_theta_path) = &world_theta_path {
                let world_theta = ThetaSet::read(world_theta_path, dof)?;
                if world_theta.hash() != theta.hash() {
                    notes.push(format!(
                        "warning: {} (Θ {}) is not the Θ the model ranks; using the model's, {} (Θ {})",
                        world_theta_path.display(),
                        world_theta.hash(),
                        model.file(crate::store::THETA_FILE).display(),
                        theta.hash()
                    ));
                }
            }
            Ok(ThetaChoice { theta, notes })
        }
        None => {
            let Some(world_theta_path) = world_theta_path else {
                return Err(SetupError::NoTheta {
                    model: model.describe(),
                    world: world_dir.map(Path::to_path_buf),
                });
            };
            notes.push(format!(
                "warning: {} records no Θ (trained before models carried it); ranking {}",
                model.describe(),
                world_theta_path.display()
            ));
            Ok(ThetaChoice {
                theta: ThetaSet::read(&world_theta_path, dof)?,
                notes,
            })
        }
    }
}

/// The base motion a run with `model` decodes with: the one its labels were made with; `asked`,
/// when given, must agree (a ranking learnt for one decoder is not mixed with another). Without
/// a model, `asked` or fixed.
pub fn base_motion_for(
    asked: Option<BaseMotion>,
    model: Option<&ModelDir>,
) -> Result<BaseMotion, SetupError> {
    let Some(dir) = model else {
        return Ok(asked.unwrap_or_default());
    };
    let trained = dir.base_motion()?;
    match asked {
        Some(a) if a != trained => Err(SetupError::BaseMotionMismatch {
            asked: a.as_str(),
            model: dir.describe(),
            trained: trained.as_str(),
        }),
        _ => Ok(trained),
    }
}

/// The model a query ranks with, settled: its directory, network, Θ and decoder.
pub struct QueryModel {
    /// The model directory (given, or shipped).
    pub dir: ModelDir,
    /// Its network.
    pub ranker: crate::ranker::Ranker,
    /// The Θ it ranks ([`model_theta`]).
    pub theta: ThetaSet,
    /// The base motion its labels were made with, which the query decodes with.
    pub base_motion: BaseMotion,
    /// What the caller should be told about how Θ was found.
    pub notes: Vec<String>,
}

/// The model at `path` (the shipped model of `base_motion` when `None`) for `robot`: refused when
/// its labels' base motion is not `base_motion` (when given) or it ranks Θ for another robot; its
/// Θ the one [`model_theta`] gives with `world_dir`.
pub fn query_model(
    path: Option<&Path>,
    base_motion: Option<BaseMotion>,
    world_dir: Option<&Path>,
    robot: &Robot,
) -> Result<QueryModel, SetupError> {
    let dir = ModelDir::or_shipped_for(path, base_motion);
    let base_motion = base_motion_for(base_motion, Some(&dir))?;
    // The network first: a directory without one is named by its missing file.
    let ranker = crate::ranker::Ranker::open(&dir)?;
    let choice = model_theta(world_dir, &dir, robot)?;
    Ok(QueryModel {
        dir,
        ranker,
        theta: choice.theta,
        base_motion,
        notes: choice.notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_planning_robot_is_the_panda_by_default_and_a_file_is_refused_naming_it() {
        let panda = planning_robot(None).unwrap();
        assert!(panda.is_builtin_panda());
        let file =
            std::env::temp_dir().join(format!("mpao-not-a-robot-{}.urdf", std::process::id()));
        std::fs::write(&file, "<robot/>").unwrap();
        let e = planning_robot(Some(&file)).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, SetupError::NotARobotDirectory { .. }), "{text}");
        assert!(
            text.contains(&file.display().to_string()) && text.contains("mpao robot import"),
            "{text}"
        );
        let _ = std::fs::remove_file(&file);
        let empty = std::env::temp_dir().join(format!("mpao-empty-robot-{}", std::process::id()));
        std::fs::create_dir_all(&empty).unwrap();
        let e = planning_robot(Some(&empty)).unwrap_err();
        assert!(matches!(e, SetupError::Robot { .. }), "{e}");
        let _ = std::fs::remove_dir_all(&empty);
    }
}
