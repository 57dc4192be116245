//! A detector directory: `detector.safetensors` (the weights, tensor names the module paths)
//! and `detector.json` (format, architecture, training options, the world it learned from,
//! per-epoch figures).

use std::path::Path;

use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use super::net::{DetectNet, DetectNetConfig};
use super::train::{DetectEpoch, DetectOptions};
use super::LearnError;

/// `detector.json`'s `format`.
pub const FORMAT: &str = "mpao-detector";
/// The weights' file in a detector directory.
pub const WEIGHTS_FILE: &str = "detector.safetensors";
/// The description's file in a detector directory.
pub const INFO_FILE: &str = "detector.json";
/// Largest `detector.json` read (bytes).
const MAX_INFO_BYTES: u64 = 1 << 20;
/// Largest weights file read (bytes).
const MAX_WEIGHTS_BYTES: u64 = 256 << 20;

/// What `detector.json` records.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorInfo {
    /// [`FORMAT`].
    pub format: String,
    /// Architecture and input size.
    pub config: DetectNetConfig,
    /// How it was trained.
    pub options: DetectOptions,
    /// Hash of the world it was trained on (for the record: it detects in any frame).
    pub world_hash: String,
    /// Per-epoch figures.
    pub metrics: Vec<DetectEpoch>,
}

fn file_err(
    path: &Path,
    source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
) -> LearnError {
    LearnError::File {
        path: path.to_path_buf(),
        source: source.into(),
    }
}

/// Writes `detector.safetensors` and `detector.json` into `dir` (each atomically).
pub fn save_detector(dir: &Path, net: &DetectNet, info: &DetectorInfo) -> Result<(), LearnError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let weights = dir.join(WEIGHTS_FILE);
    let tmp = dir.join(format!("{WEIGHTS_FILE}.tmp"));
    let mut store = SafetensorsStore::from_file(&tmp);
    net.save_into(&mut store)
        .map_err(|e| file_err(&weights, e))?;
    std::fs::rename(&tmp, &weights).map_err(|e| file_err(&weights, e))?;
    let json_path = dir.join(INFO_FILE);
    let json = serde_json::to_vec_pretty(info).map_err(|e| file_err(&json_path, e))?;
    mpao_world::io::write_atomic(&json_path, &json).map_err(|e| file_err(&json_path, e))
}

/// Reads a file of at most `limit` bytes.
fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, LearnError> {
    let meta = std::fs::metadata(path).map_err(|e| file_err(path, e))?;
    if !meta.is_file() || meta.len() > limit {
        return Err(LearnError::Detector {
            path: path.to_path_buf(),
            reason: format!("not a regular file of at most {limit} bytes"),
        });
    }
    std::fs::read(path).map_err(|e| file_err(path, e))
}

/// Loads the weights of `path` into `net`. With `partial`, tensors the file lacks keep their
/// values; otherwise every tensor must be there with its shape.
pub fn load_weights(net: DetectNet, path: &Path, partial: bool) -> Result<DetectNet, LearnError> {
    let bytes = read_bounded(path, MAX_WEIGHTS_BYTES)?;
    mpao_rank::store::check_finite_weights(&bytes, path)?;
    let mut store = SafetensorsStore::from_bytes(Some(bytes)).allow_partial(partial);
    let mut net = net;
    let result = net
        .load_from(&mut store)
        .map_err(|e| LearnError::Detector {
            path: path.to_path_buf(),
            reason: format!(
                "the weights do not fit the architecture {INFO_FILE} describes: {}",
                e.to_string().chars().take(300).collect::<String>()
            ),
        })?;
    if (!partial && !result.missing.is_empty()) || result.applied.is_empty() {
        return Err(LearnError::Detector {
            path: path.to_path_buf(),
            reason: format!(
                "{} of the network's tensors are missing from the file",
                result.missing.len()
            ),
        });
    }
    Ok(net)
}

/// Reads and checks `dir/detector.json`.
pub fn read_info(dir: &Path) -> Result<DetectorInfo, LearnError> {
    let path = dir.join(INFO_FILE);
    if !path.exists() {
        return Err(LearnError::Detector {
            path,
            reason: "no such file: a detector directory is what `mpao detect train --out DET` writes (or pass `geometric`)".into(),
        });
    }
    let bytes = read_bounded(&path, MAX_INFO_BYTES)?;
    let info: DetectorInfo = serde_json::from_slice(&bytes).map_err(|e| file_err(&path, e))?;
    if info.format != FORMAT {
        return Err(LearnError::Detector {
            path,
            reason: format!("field `format`: expected {FORMAT:?}, got {:?}", info.format),
        });
    }
    if let Some(problem) = info.config.problem() {
        return Err(LearnError::Detector {
            path,
            reason: format!("field {problem}"),
        });
    }
    Ok(info)
}

/// The network of detector directory `dir` on `device`, with its description.
pub fn load_detector(dir: &Path, device: &Device) -> Result<(DetectNet, DetectorInfo), LearnError> {
    let info = read_info(dir)?;
    let net = load_weights(info.config.init(device), &dir.join(WEIGHTS_FILE), false)?;
    Ok((net, info))
}
