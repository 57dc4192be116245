//! A returned plan read back from its file (`mpao plan --json`'s output), as `mpao check --plan`
//! checks it: its base, θ0 and trajectory, every number finite, the sizes the robot has.

use std::path::{Path, PathBuf};

use mpao_check::Candidate;
use mpao_decode::whole_body::BaseMotion;
use mpao_world::ArticulatedObject;

/// Largest plan file read (bytes): a plan of 10⁵ states of 10 joints is about 20 MB.
pub const MAX_PLAN_FILE: u64 = 64 * 1024 * 1024;

/// Why a plan file was refused; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum PlanFileError {
    /// The file cannot be read.
    #[error("{path}: cannot be read")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_PLAN_FILE`].
    #[error("{path}: {size} bytes, larger than the {MAX_PLAN_FILE} a plan file may have")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size (bytes).
        size: u64,
    },
    /// The file is not a plan's JSON.
    #[error("{path}: not `mpao plan --json`'s output")]
    NotAPlan {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
    /// The query that wrote it found no plan.
    #[error("{path}: the plan has no base or arm: its query found no plan")]
    NoPlan {
        /// The file.
        path: PathBuf,
    },
    /// θ0 or the trajectory does not fit the robot.
    #[error("{path}: θ0 has {joints} joints and the trajectory {states} states; expected {dof} joints and at least one state")]
    Shape {
        /// The file.
        path: PathBuf,
        /// θ0's joints.
        joints: usize,
        /// The trajectory's states.
        states: usize,
        /// The robot's joints.
        dof: usize,
    },
    /// A number is NaN or infinite.
    #[error("{path}: not every number is finite")]
    NotFinite {
        /// The file.
        path: PathBuf,
    },
    /// A state has another size than the robot's with the plan's base motion.
    #[error(
        "{path}: a state has {values} values; this robot with base motion {motion} has {state_dof}"
    )]
    StateSize {
        /// The file.
        path: PathBuf,
        /// The state's values.
        values: usize,
        /// The plan's base motion.
        motion: &'static str,
        /// The values a state has.
        state_dof: usize,
    },
}

/// The fields of `mpao plan --json` that make a plan.
#[derive(serde::Deserialize)]
struct PlanJson {
    /// x, y, height, heading.
    base: Option<[f64; 4]>,
    /// θ0.
    arm: Option<Vec<f64>>,
    /// One state per SeqIK target.
    trajectory: Vec<Vec<f64>>,
    /// Whether the base moves.
    #[serde(default)]
    base_motion: BaseMotion,
}

/// A plan read from a file.
#[derive(Clone, Debug)]
pub struct PlanFile {
    /// The file it was read from.
    pub path: PathBuf,
    /// x, y, height, heading.
    pub base: [f64; 4],
    /// θ0.
    pub arm: Vec<f64>,
    /// One state per SeqIK target.
    pub trajectory: Vec<Vec<f64>>,
    /// Whether the base moves.
    pub base_motion: BaseMotion,
}

impl PlanFile {
    /// Reads the plan in `path`, with θ0 of `dof` joints and at least one state.
    pub fn read(path: &Path, dof: usize) -> Result<Self, PlanFileError> {
        let path = path.to_path_buf();
        let read = |source| PlanFileError::Read {
            path: path.clone(),
            source,
        };
        let size = std::fs::metadata(&path).map_err(read)?.len();
        if size > MAX_PLAN_FILE {
            return Err(PlanFileError::TooLarge { path, size });
        }
        let text = std::fs::read_to_string(&path).map_err(read)?;
        let file: PlanJson = match serde_json::from_str(&text) {
            Ok(file) => file,
            Err(source) => return Err(PlanFileError::NotAPlan { path, source }),
        };
        let (Some(base), Some(arm)) = (file.base, file.arm) else {
            return Err(PlanFileError::NoPlan { path });
        };
        if arm.len() != dof || file.trajectory.is_empty() {
            return Err(PlanFileError::Shape {
                path,
                joints: arm.len(),
                states: file.trajectory.len(),
                dof,
            });
        }
        let numbers = base
            .iter()
            .chain(&arm)
            .chain(file.trajectory.iter().flatten());
        if numbers.clone().any(|v| !v.is_finite()) {
            return Err(PlanFileError::NotFinite { path });
        }
        Ok(Self {
            path,
            base,
            arm,
            trajectory: file.trajectory,
            base_motion: file.base_motion,
        })
    }

    /// The plan's θ0 at its base, heading included.
    pub fn candidate(&self, object: &ArticulatedObject) -> Candidate {
        let [x, y, h, yaw] = self.base;
        let mut c = Candidate::facing(object, x, y, h, self.arm.clone());
        c.yaw = yaw;
        c
    }

    /// The trajectory state after state, each of `state_dof` values.
    pub fn flat_trajectory(&self, state_dof: usize) -> Result<Vec<f64>, PlanFileError> {
        if let Some(s) = self.trajectory.iter().find(|s| s.len() != state_dof) {
            return Err(PlanFileError::StateSize {
                path: self.path.clone(),
                values: s.len(),
                motion: self.base_motion.as_str(),
                state_dof,
            });
        }
        Ok(self.trajectory.concat())
    }
}
