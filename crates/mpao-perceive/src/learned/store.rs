//! A detector directory: `detector.safetensors` (the weights, tensor names the module paths)
//! and `detector.json` (format, architecture, training options, the world it learned from,
//! per-epoch figures).

use std::path::Path;

use burn::store::{FloatCastAdapter, ModuleSnapshot, SafetensorsStore};
use burn::tensor::{DType, Device};
use serde::{Deserialize, Serialize};

use super::net::{DetectNet, DetectNetConfig};
use super::options::{DetectEpoch, DetectOptions};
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
    let mut store = SafetensorsStore::from_bytes(Some(bytes))
        .allow_partial(partial)
        .with_from_adapter(FloatCastAdapter::to(DType::F32));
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
        let names: Vec<&str> = result.missing.iter().map(|(p, _)| p.as_str()).collect();
        return Err(LearnError::Detector {
            path: path.to_path_buf(),
            reason: format!(
                "{} of the network's tensors are missing from the file: {}",
                names.len(),
                names.join(", ")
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `detector.json` of the default network after `edit`, in a fresh directory.
    fn info_dir(name: &str, edit: impl Fn(&mut serde_json::Value)) -> std::path::PathBuf {
        let info = DetectorInfo {
            format: FORMAT.into(),
            config: DetectNetConfig::default(),
            options: DetectOptions::default(),
            world_hash: "h".into(),
            metrics: Vec::new(),
        };
        let mut json = serde_json::to_value(&info).unwrap();
        edit(&mut json);
        let dir = std::env::temp_dir().join(format!("mpao_detector_{name}_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(INFO_FILE), json.to_string()).unwrap();
        dir
    }

    #[test]
    fn a_ranking_model_or_a_huge_network_is_refused_naming_the_field() {
        let dir = info_dir("format", |j| j["format"] = "mpao-ranknet".into());
        let e = read_info(&dir).unwrap_err().to_string();
        assert!(e.contains("detector.json") && e.contains("format"), "{e}");
        let dir = info_dir("huge", |j| j["config"]["widths"][3] = 100_000.into());
        let e = read_info(&dir).unwrap_err().to_string();
        assert!(e.contains("config.widths"), "{e}");
        let dir = info_dir("typo", |j| j["config"]["widthz"] = 3.into());
        assert!(read_info(&dir).is_err());
    }

    #[test]
    fn weights_of_another_shape_are_refused() {
        let _turn = crate::learned::DEVICE_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        let device = Device::flex();
        let small = DetectNetConfig {
            widths: [4, 4, 4, 4],
            ..DetectNetConfig::default()
        };
        let dir = info_dir("shape", |_| {});
        let info = read_info(&dir).unwrap();
        save_detector(&dir, &small.init(&device), &info).unwrap();
        let e = load_detector(&dir, &device).unwrap_err().to_string();
        assert!(e.contains("detector.safetensors"), "{e}");
    }
}
