//! The label dataset on disk.
//!
//! ```text
//! DATA/manifest.json                 {"format":"mpao-labels","version":1,"world_hash":"fnv1a64:…",
//!                                     "code_version":"0.1.0","theta":{…},"grid":{…},"reasons":[…],
//!                                     "objects":["s000_o000",…]}   (every object of the world, in order)
//! DATA/objects/<object id>.safetensors   one object: four tensors of 7040 values, indexed like Θ:
//!     feasible u8 (0/1), reason u8 (index into "reasons"),
//!     translation_deviation f32 (m), rotation_deviation f32 (rad)  (NaN when not decoded)
//! DATA/labels.safetensors            after `mpao label merge`: the same four tensors, shape [objects, 7040]
//! ```
//! Each object file is written atomically (temporary name, then rename), so a killed run leaves
//! only complete files; a rerun skips them. No timestamps or host names: the same world and code
//! give the same bytes.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::label::{CandidateLabel, Reason};
use crate::theta::{ThetaSet, COLS, FIRST_ROW, HEIGHTS, ROWS, SIZE, SPACING};

/// Errors of reading or writing a dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// I/O on a file.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        reason: String,
    },
    /// A file is not what the format says.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

fn io(path: &Path, e: impl std::fmt::Display) -> DatasetError {
    DatasetError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// The dataset manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Every object of the world, in order.
    pub objects: Vec<String>,
    /// The world directory the labels were made from, as given (not part of the identity check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_dir: Option<String>,
}

impl Manifest {
    /// Reads `dir/manifest.json` (a label dataset's manifest).
    pub fn read(dir: &Path) -> Result<Self, DatasetError> {
        let path = dir.join("manifest.json");
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        serde_json::from_str(&text).map_err(|e| DatasetError::Format {
            path,
            reason: format!("not a label manifest: {e}"),
        })
    }

    /// A manifest for `objects` labelled against a world with hash `world_hash` by SeqIK with
    /// `seqik_substeps`.
    pub fn new(
        world_hash: String,
        theta: ThetaSet,
        objects: Vec<String>,
        seqik_substeps: usize,
    ) -> Self {
        Self {
            format: "mpao-labels".into(),
            version: 1,
            world_hash,
            code_version: env!("CARGO_PKG_VERSION").into(),
            theta,
            grid: serde_json::json!({
                "rows": ROWS, "cols": COLS, "spacing_m": SPACING, "first_row_m": FIRST_ROW,
                "heights_m": HEIGHTS, "index": "((arm * 4 + height) * 11 + row) * 16 + col",
            }),
            reasons: Reason::ALL.iter().map(|r| r.as_str().to_string()).collect(),
            seqik_substeps,
            objects,
            world_dir: None,
        }
    }
}

/// FNV-1a 64 over the world's files (`world.json`, then every file under `scenes/` in sorted
/// order, each preceded by its relative path), as `fnv1a64:<hex>`.
pub fn world_hash(dir: &Path) -> Result<String, DatasetError> {
    let mut files = vec![dir.join("world.json")];
    let mut stack = vec![dir.join("scenes")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).map_err(|e| io(&d, e))? {
            let p = e.map_err(|e| io(&d, e))?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files[1..].sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in &files {
        let rel = f
            .strip_prefix(dir)
            .unwrap_or(f)
            .to_string_lossy()
            .into_owned();
        for b in rel.bytes().chain(std::fs::read(f).map_err(|e| io(f, e))?) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    Ok(format!("fnv1a64:{h:016x}"))
}

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), DatasetError> {
    mpao_world::io::write_atomic(path, contents).map_err(|e| io(path, e))
}

/// The file of one object's labels.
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
fn serialize(
    rows: Option<usize>,
    parts: [(String, Vec<u8>, Dtype); 4],
    path: &Path,
) -> Result<Vec<u8>, DatasetError> {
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
                    .map_err(|e| io(path, format!("{e:?}")))?,
            ))
        })
        .collect::<Result<_, DatasetError>>()?;
    safetensors::serialize(views, &None::<HashMap<String, String>>)
        .map_err(|e| io(path, format!("{e:?}")))
}

/// Writes one object's labels atomically.
pub fn write_object(
    dir: &Path,
    object: &str,
    labels: &[CandidateLabel],
) -> Result<(), DatasetError> {
    let path = object_path(dir, object);
    let bytes = serialize(None, tensors(labels), &path)?;
    write_atomic(&path, &bytes)
}

/// Reads one object's labels back.
pub fn read_object(path: &Path) -> Result<Vec<CandidateLabel>, DatasetError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    let bad = |reason: String| DatasetError::Format {
        path: path.to_path_buf(),
        reason,
    };
    let st = SafeTensors::deserialize(&bytes)
        .map_err(|e| bad(format!("not a safetensors file: {e:?}")))?;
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

/// Removes temporary files a killed run left behind.
pub fn remove_stale_temporaries(dir: &Path) -> Result<(), DatasetError> {
    let objects = dir.join("objects");
    if !objects.exists() {
        return Ok(());
    }
    for e in std::fs::read_dir(&objects).map_err(|e| io(&objects, e))? {
        let p = e.map_err(|e| io(&objects, e))?.path();
        if p.extension().is_some_and(|x| x == "tmp") {
            std::fs::remove_file(&p).map_err(|e| io(&p, e))?;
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
        return Err(DatasetError::Format {
            path: dir.join("objects"),
            reason: format!(
                "{} of {} objects are not labelled yet (e.g. {}); run the remaining shards first",
                missing.len(),
                manifest.objects.len(),
                missing[0]
            ),
        });
    }
    let mut all = Vec::with_capacity(manifest.objects.len() * SIZE);
    for o in &manifest.objects {
        all.extend(read_object(&object_path(dir, o))?);
    }
    let path = dir.join("labels.safetensors");
    let bytes = serialize(Some(manifest.objects.len()), tensors(&all), &path)?;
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
}
