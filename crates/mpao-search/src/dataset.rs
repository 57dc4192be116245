//! The label dataset on disk.
//!
//! ```text
//! DATA/manifest.json                 {"format":"mpao-labels","version":1,"world_hash":"fnv1a64:…",
//!                                     "code_version":"0.1.0","theta":{…},"grid":{…},"reasons":[…],
//!                                     "objects":["s000_o000",…]}   (every object of the world, in order)
//! DATA/objects/<object id>.safetensors   one object: four tensors of 7040 values, indexed like Θ:
//!     feasible u8 (0/1), reason u8 (index into "reasons"),
//!     translation_deviation f32 (m), rotation_deviation f32 (rad)  (NaN when not decoded);
//!     its metadata names the object, the world hash, Θ's hash and the SeqIK substeps, so a
//!     file of another world or Θ is refused wherever it is read
//! DATA/labels.safetensors            after `mpao label merge`: the same four tensors, shape [objects, 7040]
//! ```
//! Each object file is written atomically (temporary name, then rename), so a killed run leaves
//! only complete files; a rerun skips them. No timestamps or host names: the same world and code
//! give the same bytes.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

pub use crate::error::DatasetError;
use crate::error::{format as format_err, io};
use crate::label::{CandidateLabel, Reason};
use crate::theta::{ThetaSet, COLS, FIRST_ROW, ROWS, SIZE, SPACING};
use mpao_decode::whole_body::BaseMotion;

/// The dataset manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// `mpao-labels`.
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// Hash of the world's files (see [`world_hash`]).
    pub world_hash: String,
    /// mpao's version.
    pub code_version: String,
    /// The candidate set used.
    pub theta: ThetaSet,
    /// Grid and heights of Θ.
    pub grid: serde_json::Value,
    /// Reason names, by byte value.
    pub reasons: Vec<String>,
    /// SeqIK's IK solves per interval between waypoints (`SeqIkParams::substeps`; 1 in label
    /// sets made before it existed).
    #[serde(default = "mpao_decode::paper_substeps")]
    pub seqik_substeps: usize,
    /// Whether candidates were rejected early (`mpao label --no-early-rejection` turns it off):
    /// the feasibility labels are the same either way, the failure reasons are not, so a label
    /// set is made one way only.
    #[serde(default = "early_rejection_default")]
    pub early_rejection: bool,
    /// How the base moved during execution (`mpao label --base-motion`; absent: fixed, the
    /// paper's, so a fixed-base label set has the bytes it had before the field existed).
    #[serde(default, skip_serializing_if = "BaseMotion::is_fixed")]
    pub base_motion: BaseMotion,
    /// Every object of the world, in order.
    pub objects: Vec<String>,
    /// The world directory the labels were made from, as given (not part of the identity check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_dir: Option<String>,
}

fn early_rejection_default() -> bool {
    true
}

impl Manifest {
    /// Reads `dir/manifest.json` (a label dataset's manifest).
    pub fn read(dir: &Path) -> Result<Self, DatasetError> {
        let path = dir.join("manifest.json");
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        serde_json::from_str(&text)
            .map_err(|e| crate::error::caused(&path, "not a label manifest", e))
    }

    /// Refuses labels made from another world than the one in `world_dir` (naming both hashes).
    pub fn check_world(&self, dir: &Path, world_dir: &Path) -> Result<(), DatasetError> {
        let here = world_hash(world_dir)?;
        if self.world_hash == here {
            return Ok(());
        }
        Err(DatasetError::Mismatch {
            path: dir.join("manifest.json"),
            what: format!("labels of another world than {}", world_dir.display()),
            recorded: self.world_hash.clone(),
            expected: here,
            advice:
                "label this world with `mpao label`, or pass the world the labels were made from"
                    .into(),
        })
    }

    /// The identity one object file of this dataset must carry (`base_motion` only when the
    /// base moved).
    fn object_identity(&self, object: &str) -> BTreeMap<String, String> {
        let mut identity = BTreeMap::from([
            ("format".to_string(), OBJECT_FORMAT.to_string()),
            ("object".to_string(), object.to_string()),
            ("world_hash".to_string(), self.world_hash.clone()),
            ("theta_hash".to_string(), self.theta.hash()),
            (
                "seqik_substeps".to_string(),
                self.seqik_substeps.to_string(),
            ),
            (
                "early_rejection".to_string(),
                self.early_rejection.to_string(),
            ),
        ]);
        self.add_base_motion(&mut identity);
        identity
    }

    /// Adds `base_motion` to a file identity when the base moved.
    fn add_base_motion(&self, identity: &mut BTreeMap<String, String>) {
        if !self.base_motion.is_fixed() {
            identity.insert("base_motion".into(), self.base_motion.as_str().into());
        }
    }

    /// A manifest for `objects` labelled against a world with hash `world_hash` by SeqIK with
    /// `seqik_substeps`.
    pub fn new(
        world_hash: String,
        theta: ThetaSet,
        objects: Vec<String>,
        seqik_substeps: usize,
    ) -> Self {
        let heights = theta.heights;
        Self {
            format: "mpao-labels".into(),
            version: 1,
            world_hash,
            code_version: env!("CARGO_PKG_VERSION").into(),
            theta,
            grid: serde_json::json!({
                "rows": ROWS, "cols": COLS, "spacing_m": SPACING, "first_row_m": FIRST_ROW,
                "heights_m": heights, "index": "((arm * 4 + height) * 11 + row) * 16 + col",
            }),
            reasons: Reason::ALL.iter().map(|r| r.as_str().to_string()).collect(),
            seqik_substeps,
            early_rejection: true,
            base_motion: BaseMotion::Fixed,
            objects,
            world_dir: None,
        }
    }
}

/// The hash of a world directory: FNV-1a 64 ([`crate::hash::fnv1a64`]) over `world.json`, then
/// every file under `scenes/` in sorted order, each as its relative path and its content, each
/// preceded by its length (a symbolic link is refused). The world's
/// loader reads only files there (manifests must lie under `scenes/`), so the hash covers every
/// byte a world is made of. `theta.json` is not part of it: Θ has its own hash.
pub fn world_hash(dir: &Path) -> Result<String, DatasetError> {
    let mut files = vec![dir.join("world.json")];
    let mut stack = vec![dir.join("scenes")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).map_err(|e| io(&d, e))? {
            let p = e.map_err(|e| io(&d, e))?.path();
            let kind = std::fs::symlink_metadata(&p)
                .map_err(|e| io(&p, e))?
                .file_type();
            if kind.is_symlink() {
                return Err(format_err(
                    &p,
                    "is a symbolic link: a world's files lie in its own directory",
                ));
            }
            if kind.is_dir() {
                stack.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files[1..].sort();
    let mut chunks = Vec::with_capacity(2 * files.len());
    for f in &files {
        let rel = f
            .strip_prefix(dir)
            .unwrap_or(f)
            .to_string_lossy()
            .into_owned();
        chunks.push(rel.into_bytes());
        chunks.push(std::fs::read(f).map_err(|e| io(f, e))?);
    }
    Ok(crate::hash::fnv1a64(chunks.iter().map(Vec::as_slice)))
}

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), DatasetError> {
    mpao_world::io::write_atomic(path, contents)
        .map_err(|e| crate::error::caused(path, "cannot write", e))
}

/// Format tag in an object file's metadata.
const OBJECT_FORMAT: &str = "mpao-labels-object";

/// The file of one object's labels. Object ids are checked where a world is read
/// ([`mpao_world::id`]); [`write_object`] checks again before writing.
pub fn object_path(dir: &Path, object: &str) -> PathBuf {
    dir.join("objects").join(format!("{object}.safetensors"))
}

fn tensors(labels: &[CandidateLabel]) -> [(String, Vec<u8>, Dtype); 4] {
    let feasible: Vec<u8> = labels.iter().map(|l| u8::from(l.feasible())).collect();
    let reason: Vec<u8> = labels.iter().map(|l| l.reason as u8).collect();
    let f32s = |f: &dyn Fn(&CandidateLabel) -> f32| {
        labels
            .iter()
            .flat_map(|l| f(l).to_le_bytes())
            .collect::<Vec<u8>>()
    };
    [
        ("feasible".into(), feasible, Dtype::U8),
        ("reason".into(), reason, Dtype::U8),
        (
            "translation_deviation".into(),
            f32s(&|l| l.translation_deviation),
            Dtype::F32,
        ),
        (
            "rotation_deviation".into(),
            f32s(&|l| l.rotation_deviation),
            Dtype::F32,
        ),
    ]
}

/// Serialises the four tensors with shape `[SIZE]` (`rows: None`) or `[rows, SIZE]`.
/// The safetensors metadata key holding a file's identity, as one JSON object with sorted keys:
/// safetensors keeps its metadata in a `HashMap`, whose order would change the bytes from run to
/// run if each field were a key of its own.
const IDENTITY_KEY: &str = "mpao_identity";

fn serialize(
    rows: Option<usize>,
    parts: [(String, Vec<u8>, Dtype); 4],
    identity: BTreeMap<String, String>,
    path: &Path,
) -> Result<Vec<u8>, DatasetError> {
    let identity = serde_json::to_string(&identity)
        .map_err(|e| crate::error::caused(path, "cannot serialise the identity", e))?;
    let metadata = Some(HashMap::from([(IDENTITY_KEY.to_string(), identity)]));
    let shape = match rows {
        None => vec![SIZE],
        Some(n) => vec![n, SIZE],
    };
    let views: Vec<(String, TensorView<'_>)> = parts
        .iter()
        .map(|(name, data, dtype)| {
            Ok((
                name.clone(),
                TensorView::new(*dtype, shape.clone(), data)
                    .map_err(|e| crate::error::caused(path, "cannot make a tensor", e))?,
            ))
        })
        .collect::<Result<_, DatasetError>>()?;
    safetensors::serialize(views, metadata)
        .map_err(|e| crate::error::caused(path, "cannot serialise the labels", e))
}

/// Writes one object's labels atomically, with the dataset's identity in the file's metadata.
pub fn write_object(
    dir: &Path,
    manifest: &Manifest,
    object: &str,
    labels: &[CandidateLabel],
) -> Result<(), DatasetError> {
    mpao_world::id::check_id(object).map_err(|r| format_err(dir, format!("object id: {r}")))?;
    let path = object_path(dir, object);
    let bytes = serialize(
        None,
        tensors(labels),
        manifest.object_identity(object),
        &path,
    )?;
    write_atomic(&path, &bytes)
}

/// Reads the labels of `object` from the dataset in `dir`, refusing a file whose metadata names
/// another object, world, Θ or SeqIK than `manifest` (a file copied from another dataset).
pub fn read_object_of(
    dir: &Path,
    manifest: &Manifest,
    object: &str,
) -> Result<Vec<CandidateLabel>, DatasetError> {
    let path = object_path(dir, object);
    let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
    let st = deserialize(&bytes, &path)?;
    let (_, metadata) = SafeTensors::read_metadata(&bytes)
        .map_err(|e| crate::error::caused(&path, "not a safetensors file", e))?;
    let recorded: BTreeMap<String, String> = metadata
        .metadata()
        .as_ref()
        .and_then(|m| m.get(IDENTITY_KEY))
        .and_then(|json| serde_json::from_str(json).ok())
        .unwrap_or_default();
    let expected = manifest.object_identity(object);
    for key in [
        "format",
        "object",
        "world_hash",
        "theta_hash",
        "seqik_substeps",
        "base_motion",
    ] {
        let (got, want) = (recorded.get(key), expected.get(key));
        if got != want {
            let fixed = || "nothing (fixed base)".to_string();
            return Err(DatasetError::Mismatch {
                path: path.clone(),
                what: format!("an object file whose `{key}` is not this dataset's"),
                recorded: got.cloned().unwrap_or_else(fixed),
                expected: want.cloned().unwrap_or_else(fixed),
                advice: "it was made for another world, Θ or SeqIK (or before files recorded it): delete it and rerun `mpao label`".into(),
            });
        }
    }
    labels_of(&st, &path)
}

fn deserialize<'a>(bytes: &'a [u8], path: &Path) -> Result<SafeTensors<'a>, DatasetError> {
    SafeTensors::deserialize(bytes)
        .map_err(|e| crate::error::caused(path, "not a safetensors file", e))
}

/// Reads one object file's labels without checking whose they are (for tools that inspect a
/// single file; datasets read through [`read_object_of`]).
pub fn read_object(path: &Path) -> Result<Vec<CandidateLabel>, DatasetError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    let st = deserialize(&bytes, path)?;
    labels_of(&st, path)
}

fn labels_of(st: &SafeTensors<'_>, path: &Path) -> Result<Vec<CandidateLabel>, DatasetError> {
    let bad = |reason: String| format_err(path, reason);
    let get = |name: &str, dtype: Dtype, width: usize| -> Result<Vec<u8>, DatasetError> {
        let t = st
            .tensor(name)
            .map_err(|e| bad(format!("tensor {name}: {e:?}")))?;
        if t.dtype() != dtype || t.shape() != [SIZE] || t.data().len() != SIZE * width {
            return Err(bad(format!(
                "tensor {name}: expected {dtype:?} [{SIZE}], got {:?} {:?}",
                t.dtype(),
                t.shape()
            )));
        }
        Ok(t.data().to_vec())
    };
    let reason = get("reason", Dtype::U8, 1)?;
    let t = get("translation_deviation", Dtype::F32, 4)?;
    let r = get("rotation_deviation", Dtype::F32, 4)?;
    let f32_at =
        |v: &[u8], i: usize| f32::from_le_bytes(v[4 * i..4 * i + 4].try_into().expect("4 bytes"));
    (0..SIZE)
        .map(|i| {
            let code = reason[i] as usize;
            let reason = *Reason::ALL
                .get(code)
                .ok_or_else(|| bad(format!("reason byte {code} at candidate {i} is unknown")))?;
            Ok(CandidateLabel {
                reason,
                translation_deviation: f32_at(&t, i),
                rotation_deviation: f32_at(&r, i),
            })
        })
        .collect()
}

/// A label dataset opened for reading with the world it is used with: the manifest is checked
/// against the world's hash once, each object file against the manifest as it is read.
pub struct LabelSet {
    dir: PathBuf,
    manifest: Manifest,
}

impl LabelSet {
    /// Opens the dataset in `dir` for the world in `world_dir`, refusing labels of another world.
    pub fn open(dir: &Path, world_dir: &Path) -> Result<Self, DatasetError> {
        let manifest = Manifest::read(dir)?;
        manifest.check_world(dir, world_dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            manifest,
        })
    }

    /// The dataset directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The dataset's manifest.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Whether `object` has been labelled.
    pub fn has(&self, object: &str) -> bool {
        object_path(&self.dir, object).exists()
    }

    /// The labels of `object`, checked to be this dataset's.
    pub fn object(&self, object: &str) -> Result<Vec<CandidateLabel>, DatasetError> {
        read_object_of(&self.dir, &self.manifest, object)
    }
}

/// How old a temporary file must be before it counts as left behind by a killed run: a live run
/// renames its temporaries within milliseconds of creating them.
const STALE_TEMPORARY: std::time::Duration = std::time::Duration::from_secs(600);

/// Removes temporary files a killed run left behind: those of a process of this host that no
/// longer runs, and any older than ten minutes (a writer on another host that shares the
/// directory renames its temporaries within milliseconds, so they are left alone until then).
pub fn remove_stale_temporaries(dir: &Path) -> Result<(), DatasetError> {
    let objects = dir.join("objects");
    if !objects.exists() {
        return Ok(());
    }
    for e in std::fs::read_dir(&objects).map_err(|e| io(&objects, e))? {
        let p = e.map_err(|e| io(&objects, e))?.path();
        let old = std::fs::metadata(&p)
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age > STALE_TEMPORARY);
        let dead_here = mpao_world::io::temporary_writer(&p).is_some_and(|(host, pid)| {
            host == mpao_world::io::host_tag()
                && Path::new("/proc/self").exists()
                && !Path::new(&format!("/proc/{pid}")).exists()
        });
        let stale = old || dead_here;
        if p.extension().is_some_and(|x| x == "tmp") && stale {
            // Another cleaner may have removed it first: that is fine.
            match std::fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&p, e)),
                _ => {}
            }
        }
    }
    Ok(())
}

/// Combines every object file of `dir` into `dir/labels.safetensors` (rows in manifest order);
/// fails naming the objects still missing.
pub fn merge(dir: &Path) -> Result<usize, DatasetError> {
    let manifest = Manifest::read(dir)?;
    let missing: Vec<&String> = manifest
        .objects
        .iter()
        .filter(|o| !object_path(dir, o).exists())
        .collect();
    if !missing.is_empty() {
        return Err(format_err(
            &dir.join("objects"),
            format!(
                "{} of {} objects are not labelled yet (e.g. {}); run the remaining shards first",
                missing.len(),
                manifest.objects.len(),
                missing[0]
            ),
        ));
    }
    let mut all = Vec::with_capacity(manifest.objects.len() * SIZE);
    for o in &manifest.objects {
        all.extend(read_object_of(dir, &manifest, o)?);
    }
    let path = dir.join("labels.safetensors");
    let mut identity = BTreeMap::from([
        ("format".to_string(), "mpao-labels".to_string()),
        ("world_hash".to_string(), manifest.world_hash.clone()),
        ("theta_hash".to_string(), manifest.theta.hash()),
        (
            "seqik_substeps".to_string(),
            manifest.seqik_substeps.to_string(),
        ),
    ]);
    manifest.add_base_motion(&mut identity);
    let bytes = serialize(Some(manifest.objects.len()), tensors(&all), identity, &path)?;
    write_atomic(&path, &bytes)?;
    Ok(manifest.objects.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifests_round_trip_and_older_ones_read_as_the_papers_seqik() {
        let theta = ThetaSet {
            arms: vec![vec![0.0; 7]],
            provenance: "test".into(),
            ..Default::default()
        };
        let manifest = Manifest::new(
            "fnv1a64:0".into(),
            theta,
            vec!["s000_o000".into()],
            mpao_decode::DEFAULT_SUBSTEPS,
        );
        assert_eq!(manifest.seqik_substeps, mpao_decode::DEFAULT_SUBSTEPS);
        let text = serde_json::to_string(&manifest).unwrap();
        assert_eq!(serde_json::from_str::<Manifest>(&text).unwrap(), manifest);
        // A manifest written before the field existed: its labels came from one IK per waypoint.
        let mut older: serde_json::Value = serde_json::from_str(&text).unwrap();
        older.as_object_mut().unwrap().remove("seqik_substeps");
        let older: Manifest = serde_json::from_value(older).unwrap();
        assert_eq!(older.seqik_substeps, 1);
        assert_ne!(older, manifest);
    }

    /// A fixed-base manifest and object file carry no `base_motion` (their bytes are those of
    /// label sets made before base motion); a holonomic one records it, and its object files are
    /// refused by a fixed-base dataset.
    #[test]
    fn base_motion_is_recorded_only_when_the_base_moves_and_never_mixed() {
        let theta = ThetaSet {
            arms: vec![vec![0.0; 7]],
            provenance: "test".into(),
            ..Default::default()
        };
        let fixed = Manifest::new("fnv1a64:0".into(), theta, vec!["s000_o000".into()], 3);
        let text = serde_json::to_string(&fixed).unwrap();
        assert!(!text.contains("base_motion"), "{text}");
        let mut moving = fixed.clone();
        moving.base_motion = BaseMotion::Holonomic;
        let text = serde_json::to_string(&moving).unwrap();
        assert!(text.contains("\"base_motion\":\"holonomic\""), "{text}");
        assert_eq!(serde_json::from_str::<Manifest>(&text).unwrap(), moving);
        assert!(!fixed
            .object_identity("s000_o000")
            .contains_key("base_motion"));

        let dir = std::env::temp_dir().join(format!("mpao_base_motion_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let labels = vec![
            CandidateLabel {
                reason: Reason::Feasible,
                translation_deviation: 0.001,
                rotation_deviation: 0.002,
            };
            SIZE
        ];
        write_object(&dir, &moving, "s000_o000", &labels).unwrap();
        assert_eq!(read_object_of(&dir, &moving, "s000_o000").unwrap(), labels);
        let refused = read_object_of(&dir, &fixed, "s000_o000")
            .unwrap_err()
            .to_string();
        assert!(
            refused.contains("base_motion") && refused.contains("holonomic"),
            "{refused}"
        );
        write_object(&dir, &fixed, "s000_o000", &labels).unwrap();
        let refused = read_object_of(&dir, &moving, "s000_o000")
            .unwrap_err()
            .to_string();
        assert!(refused.contains("fixed base"), "{refused}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
