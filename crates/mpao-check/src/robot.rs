//! A robot as every stage uses it: its chain, its sphere model with the self-collision pairs,
//! its grasp frame and the links that may touch the part, its base footprint and mount heights.
//!
//! On disk a robot is a directory (what `mpao robot import` writes): `robot.urdf` and
//! `robot.json` ([`RobotFile`]). The built-in Panda is the same description made from embedded
//! files ([`Robot::panda`]). A robot's [`Robot::hash`] covers both files: label manifests, Θ files
//! and model files record it and refuse another robot's data.

use std::path::Path;

use mpao_robot::{panda, SerialChain};
use serde::{Deserialize, Serialize};

use crate::sphere_model::{SphereFileLink, PANDA_SPHERES_JSON, PANDA_SRDF};
use crate::{BaseBox, CheckError, SphereModel};

/// The `format` field of a `robot.json`.
pub const ROBOT_FORMAT: &str = "mpao-robot-1";
/// The robot directory's description file.
pub const ROBOT_FILE: &str = "robot.json";
/// The robot directory's URDF.
pub const ROBOT_URDF: &str = "robot.urdf";
/// The name the built-in Panda records.
pub const PANDA_NAME: &str = "panda";
/// Largest `robot.json` or `robot.urdf` read (bytes): a robot's files are kilobytes.
pub const MAX_ROBOT_FILE_BYTES: u64 = 16 << 20;

/// One self-collision pair left out, and why (`adjacent`, `always`, `never`, `srdf`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkippedPair {
    /// The two link names.
    pub links: [String; 2],
    /// Why it is not checked.
    pub reason: String,
}

/// How well the spheres cover the collision geometry they were fitted to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitReport {
    /// Surface points sampled per link to fit the spheres.
    pub points_per_link: usize,
    /// Largest distance (m) of a point of an independent, denser sample of the collision
    /// surfaces outside every sphere of its link.
    pub coverage_error_m: f64,
    /// Largest distance (m) a sphere reaches beyond its link's collision geometry's bounding box.
    pub max_overreach_m: f64,
}

/// The contents of `robot.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Always [`ROBOT_FORMAT`].
    pub format: String,
    /// The robot's name (an id: letters, digits, `_`, `-`, `.`).
    pub name: String,
    /// The chain's root link (mounted on the base, at a mount height above the floor).
    pub root: String,
    /// The grasp frame: its z axis points into the part's face, its y axis is the fingers'
    /// closing direction (the Panda's `panda_hand_tcp` convention).
    pub tip: String,
    /// Links allowed to touch the articulated part (the fingers holding the handle).
    pub grasp_links: Vec<String>,
    /// The base column's footprint (m): along the base's forward axis, across it.
    pub base_footprint_m: [f64; 2],
    /// The four mount heights (m) of Θ: the chain root's height above the floor.
    pub mount_heights_m: [f64; 4],
    /// How far the tip can get from the shoulder (m; [`reach_bound`]'s radius, derived from the
    /// chain).
    pub reach_m: f64,
    /// Spheres per link, each in the frame of a link on the chain.
    pub spheres: Vec<SphereFileLink>,
    /// The link pairs checked for self-collision.
    pub self_collision_pairs: Vec<[String; 2]>,
    /// The pairs left out, with the reason.
    pub skipped_pairs: Vec<SkippedPair>,
    /// The sphere fit's coverage (absent for a hand-made model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitReport>,
    /// What the import decided that a user should know (links off the chain, joints held still).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// How far apart the fingers open (m), when known: plans then record how wide the hand can
    /// open as it arrives (`finger_opening_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger_stroke_m: Option<f64>,
}

/// What identifies a robot in manifests, Θ files and model files.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotIdentity {
    /// [`RobotFile::name`].
    pub name: String,
    /// [`Robot::hash`].
    pub hash: String,
}

impl std::fmt::Display for RobotIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "robot {} ({})", self.name, self.hash)
    }
}

/// A robot ready for every stage: the description, its chain and its sphere model.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The description.
    pub file: RobotFile,
    /// The URDF's text.
    pub urdf: String,
    /// The chain from [`RobotFile::root`] to [`RobotFile::tip`].
    pub chain: SerialChain,
    /// The sphere model bound to [`Robot::chain`].
    pub spheres: SphereModel,
    hash: String,
    builtin: bool,
}

/// Why a robot directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum RobotFileError {
    /// A file cannot be read.
    #[error("{path}: cannot read")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A file is there but wrong.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong and what would be accepted.
        reason: String,
    },
    /// The URDF's chain cannot be built.
    #[error("{path}: the chain {root} → {tip}")]
    Chain {
        /// The URDF.
        path: std::path::PathBuf,
        /// Root link.
        root: String,
        /// Tip link.
        tip: String,
        /// The cause.
        #[source]
        source: Box<mpao_robot::RobotError>,
    },
    /// The sphere model does not fit the chain.
    #[error("{path}: field `spheres`")]
    Spheres {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        #[source]
        source: CheckError,
    },
}

/// Reads a file of at most [`MAX_ROBOT_FILE_BYTES`] as text.
pub fn read_bounded_text(path: &Path) -> Result<String, RobotFileError> {
    let io = |source| RobotFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() || meta.len() > MAX_ROBOT_FILE_BYTES {
        return Err(RobotFileError::Invalid {
            path: path.to_path_buf(),
            reason: format!(
                "expected a regular file of at most {MAX_ROBOT_FILE_BYTES} bytes ({} bytes{})",
                meta.len(),
                if meta.is_file() { "" } else { ", not a file" }
            ),
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

impl Robot {
    /// The built-in Franka Panda: its URDF, the spheres fitted to its meshes, the SRDF's pairs,
    /// the fingers as grasp links, a 0.6 m square base and the paper's mount heights.
    pub fn panda() -> Result<Self, CheckError> {
        let chain = panda::chain(panda::TCP_LINK)
            .map_err(|e| CheckError::SphereModel(format!("the built-in Panda: {e}")))?;
        let spheres = SphereModel::panda(&chain)?;
        let links: Vec<SphereFileLink> =
            serde_json::from_str::<crate::sphere_model::SphereFile>(PANDA_SPHERES_JSON)
                .map_err(CheckError::SphereFile)?
                .links();
        let names = |(a, b): &(usize, usize)| {
            [
                spheres.links[*a].name.clone(),
                spheres.links[*b].name.clone(),
            ]
        };
        let skipped = crate::sphere_model::disabled_pairs(PANDA_SRDF)
            .into_iter()
            .map(|(a, b)| SkippedPair {
                links: [a, b],
                reason: "srdf".into(),
            })
            .collect();
        let footprint = BaseBox::default();
        let file = RobotFile {
            format: ROBOT_FORMAT.into(),
            name: PANDA_NAME.into(),
            root: chain.base_link.clone(),
            tip: chain.tip_link.clone(),
            grasp_links: vec!["panda_leftfinger".into(), "panda_rightfinger".into()],
            base_footprint_m: [footprint.length, footprint.width],
            mount_heights_m: crate::base::PAPER_MOUNT_HEIGHTS,
            reach_m: chain_reach(&chain),
            self_collision_pairs: spheres.self_pairs.iter().map(names).collect(),
            spheres: links,
            skipped_pairs: skipped,
            fit: None,
            notes: Vec::new(),
            // The built-in Panda's stroke comes from `Robot::finger_stroke_m`, so that its
            // file, and the hash every dataset records, stay as they were.
            finger_stroke_m: None,
        };
        let hash = robot_hash(panda::URDF, &file);
        Ok(Self {
            file,
            urdf: panda::URDF.to_string(),
            chain,
            spheres,
            hash,
            builtin: true,
        })
    }

    /// A robot from its description and URDF text; `path` names the description in errors.
    pub fn from_parts(file: RobotFile, urdf: String, path: &Path) -> Result<Self, RobotFileError> {
        check_file(&file, path)?;
        let chain =
            SerialChain::from_urdf_str(&urdf, Some(&file.root), &file.tip).map_err(|source| {
                RobotFileError::Chain {
                    path: path.with_file_name(ROBOT_URDF),
                    root: file.root.clone(),
                    tip: file.tip.clone(),
                    source: Box::new(source),
                }
            })?;
        let grasping: Vec<&str> = file.grasp_links.iter().map(String::as_str).collect();
        let pairs: Vec<(&str, &str)> = file
            .self_collision_pairs
            .iter()
            .map(|[a, b]| (a.as_str(), b.as_str()))
            .collect();
        let mut spheres = SphereModel::from_links(&chain, &file.spheres, &pairs, &grasping)
            .map_err(|source| RobotFileError::Spheres {
                path: path.to_path_buf(),
                source,
            })?;
        spheres.base = BaseBox {
            length: file.base_footprint_m[0],
            width: file.base_footprint_m[1],
        };
        let hash = robot_hash(&urdf, &file);
        Ok(Self {
            file,
            urdf,
            chain,
            spheres,
            hash,
            builtin: false,
        })
    }

    /// Reads and checks the robot directory `dir` (`robot.json` and `robot.urdf`).
    pub fn load(dir: &Path) -> Result<Self, RobotFileError> {
        let path = dir.join(ROBOT_FILE);
        let text = read_bounded_text(&path)?;
        let file: RobotFile = serde_json::from_str(&text).map_err(|e| RobotFileError::Invalid {
            path: path.clone(),
            reason: format!("not a robot description ({e}); `mpao robot import` writes one"),
        })?;
        let urdf = read_bounded_text(&dir.join(ROBOT_URDF))?;
        let mut robot = Self::from_parts(file, urdf, &path)?;
        // The built-in Panda's own directory (`mpao robot export`) is the built-in Panda.
        robot.builtin = Self::panda().is_ok_and(|p| p.hash == robot.hash);
        Ok(robot)
    }

    /// Writes `robot.urdf` and `robot.json` into `dir` (atomically, each).
    pub fn write(&self, dir: &Path) -> Result<(), CheckError> {
        let json = serde_json::to_string_pretty(&self.file).map_err(CheckError::SphereFile)?;
        for (name, bytes) in [
            (ROBOT_URDF, self.urdf.as_bytes()),
            (ROBOT_FILE, json.as_bytes()),
        ] {
            mpao_world::io::write_atomic(&dir.join(name), bytes)
                .map_err(|e| CheckError::SphereModel(format!("writing {name}: {e}")))?;
        }
        Ok(())
    }

    /// The hash over both files that identifies this robot.
    pub fn hash(&self) -> &str {
        &self.hash
    }

    /// How far apart the hand's fingers open (m): the Panda's 8 cm for the built-in robot, a robot
    /// directory's `finger_stroke_m` otherwise (`None` when it does not say).
    pub fn finger_stroke_m(&self) -> Option<f64> {
        if self.builtin {
            Some(crate::finger_opening::PANDA_FINGER_STROKE_M)
        } else {
            self.file.finger_stroke_m
        }
    }

    /// Whether this is the built-in Panda (whose data record no robot, as before robots were
    /// described).
    pub fn is_builtin_panda(&self) -> bool {
        self.builtin
    }

    /// The name and hash other files record.
    pub fn identity(&self) -> RobotIdentity {
        RobotIdentity {
            name: self.file.name.clone(),
            hash: self.hash.clone(),
        }
    }

    /// The identity data of this robot record: `None` for the built-in Panda.
    pub fn recorded_identity(&self) -> Option<RobotIdentity> {
        (!self.builtin).then(|| self.identity())
    }

    /// The base column's footprint.
    pub fn base_box(&self) -> BaseBox {
        self.spheres.base
    }

    /// The whole-body chain (a planar base ahead of the chain's root) when `motion` moves the
    /// base; `None` when it stands still.
    pub fn whole_body(
        &self,
        motion: mpao_decode::whole_body::BaseMotion,
    ) -> Result<Option<SerialChain>, mpao_robot::RobotError> {
        if motion.is_fixed() {
            return Ok(None);
        }
        mpao_decode::whole_body::whole_body_chain(&self.urdf, &self.file.root, &self.file.tip)
            .map(Some)
    }
}

/// The radius of [`reach_bound`]: how far the tip can get from the shoulder (a bound).
pub fn chain_reach(chain: &SerialChain) -> f64 {
    reach_bound(chain).1
}

pub use mpao_robot::reach::reach_bound;

fn robot_hash(urdf: &str, file: &RobotFile) -> String {
    let json = serde_json::to_string(file).unwrap_or_default();
    mpao_robot::hash::fnv1a64([urdf.as_bytes(), b"\n", json.as_bytes()])
}

/// Refuses a base footprint or mount heights a robot cannot have (`path` names the file).
pub fn check_base(
    footprint: [f64; 2],
    heights: [f64; 4],
    path: &Path,
) -> Result<(), RobotFileError> {
    let bad = |field: &str, reason: String| RobotFileError::Invalid {
        path: path.to_path_buf(),
        reason: format!("field `{field}`: {reason}"),
    };
    let [l, w] = footprint;
    if !(0.05..=3.0).contains(&l) || !(0.05..=3.0).contains(&w) {
        return Err(bad(
            "base_footprint_m",
            format!("[{l}, {w}]: expected two lengths between 0.05 and 3 m"),
        ));
    }
    if heights.iter().any(|h| !(0.0..=3.0).contains(h)) || heights.windows(2).any(|p| p[0] >= p[1])
    {
        return Err(bad(
            "mount_heights_m",
            format!("{heights:?}: expected four increasing heights between 0 and 3 m"),
        ));
    }
    Ok(())
}

fn check_file(file: &RobotFile, path: &Path) -> Result<(), RobotFileError> {
    let bad = |field: &str, reason: String| RobotFileError::Invalid {
        path: path.to_path_buf(),
        reason: format!("field `{field}`: {reason}"),
    };
    if file.format != ROBOT_FORMAT {
        return Err(bad(
            "format",
            format!("{:?}: expected {ROBOT_FORMAT:?}", file.format),
        ));
    }
    mpao_world::id::check_id(&file.name).map_err(|r| bad("name", r))?;
    check_base(file.base_footprint_m, file.mount_heights_m, path)?;
    if !(0.0..=10.0).contains(&file.reach_m) {
        return Err(bad(
            "reach_m",
            format!("{}: expected a length in [0, 10] m", file.reach_m),
        ));
    }
    if let Some(stroke) = file.finger_stroke_m.filter(|s| !(*s > 0.0 && *s <= 0.5)) {
        return Err(bad(
            "finger_stroke_m",
            format!("{stroke}: expected a length in (0, 0.5] m"),
        ));
    }
    let names: Vec<&str> = file.spheres.iter().map(|l| l.link.as_str()).collect();
    for g in &file.grasp_links {
        if !names.contains(&g.as_str()) {
            return Err(bad(
                "grasp_links",
                format!(
                    "{g:?} has no spheres; links with spheres: {}",
                    names.join(", ")
                ),
            ));
        }
    }
    for [a, b] in &file.self_collision_pairs {
        for x in [a, b] {
            if !names.contains(&x.as_str()) {
                return Err(bad(
                    "self_collision_pairs",
                    format!(
                        "{x:?} has no spheres; links with spheres: {}",
                        names.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_panda_round_trips_through_a_robot_directory() {
        let panda = Robot::panda().unwrap();
        assert!(panda.is_builtin_panda());
        assert_eq!(panda.spheres.self_pairs.len(), 20);
        assert!(panda.recorded_identity().is_none());
        let dir = std::env::temp_dir().join(format!("mpao_robot_{}", std::process::id()));
        panda.write(&dir).unwrap();
        let loaded = Robot::load(&dir).unwrap();
        // The same description and URDF: the same hash, and the built-in Panda's identity.
        assert_eq!(loaded.hash(), panda.hash());
        assert!(loaded.is_builtin_panda());
        // Any change makes it another robot, which its data record.
        let mut file = panda.file.clone();
        file.name = "my_panda".into();
        let renamed = Robot::from_parts(file, panda.urdf.clone(), &dir.join(ROBOT_FILE)).unwrap();
        assert!(!renamed.is_builtin_panda());
        assert!(renamed.recorded_identity().is_some());
        assert_eq!(loaded.spheres.self_pairs, panda.spheres.self_pairs);
        assert_eq!(loaded.spheres.sphere_count(), panda.spheres.sphere_count());
        let touching =
            |r: &Robot| -> Vec<bool> { r.spheres.links.iter().map(|l| l.touches_part).collect() };
        assert_eq!(touching(&loaded), touching(&panda));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_descriptions_name_the_file_and_field() {
        let panda = Robot::panda().unwrap();
        let path = Path::new("/robots/x/robot.json");
        type Spoil = fn(&mut RobotFile);
        let cases: [(Spoil, &str); 7] = [
            (
                |f| f.finger_stroke_m = Some(2.0),
                "field `finger_stroke_m`: 2: expected a length in (0, 0.5] m",
            ),
            (
                |f| f.finger_stroke_m = Some(f64::NAN),
                "field `finger_stroke_m`",
            ),
            (|f| f.format = "v0".into(), "field `format`"),
            (|f| f.name = "../up".into(), "field `name`"),
            (
                |f| f.mount_heights_m = [1.0, 0.5, 1.2, 1.3],
                "field `mount_heights_m`",
            ),
            (
                |f| f.grasp_links = vec!["claw".into()],
                "field `grasp_links`",
            ),
            (
                |f| f.base_footprint_m = [0.0, 0.6],
                "field `base_footprint_m`",
            ),
        ];
        for (spoil, says) in cases {
            let mut file = panda.file.clone();
            spoil(&mut file);
            let e = Robot::from_parts(file, panda.urdf.clone(), path).unwrap_err();
            assert!(
                e.to_string().contains("robot.json") && e.to_string().contains(says),
                "{e}"
            );
        }
        let mut file = panda.file.clone();
        file.tip = "hand_of_god".into();
        let e = Robot::from_parts(file, panda.urdf.clone(), path).unwrap_err();
        let chain = format!("{e}: {}", std::error::Error::source(&e).unwrap());
        assert!(
            chain.contains("robot.urdf") && chain.contains("hand_of_god"),
            "{chain}"
        );
    }
}
