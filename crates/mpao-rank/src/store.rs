//! Model files: weights as safetensors (`model.safetensors`, tensor names are the module paths,
//! e.g. `blocks.0.conv1.weight`) and `model.json` (architecture, input, training metrics).

use std::collections::BTreeMap;
use std::path::Path;

use burn::store::{FloatCastAdapter, HalfPrecisionAdapter, ModuleSnapshot, SafetensorsStore};
use burn::tensor::DType;
use serde::{Deserialize, Serialize};

use mpao_search::theta::ThetaSet;

use crate::model::{RankNet, RankNetConfig};
use crate::options::{EpochMetrics, TrainOptions};
use crate::RankError;

/// What `model.json` records.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInfo {
    /// `mpao-ranknet`.
    pub format: String,
    /// Architecture and input resolution.
    pub config: RankNetConfig,
    /// How it was trained.
    pub options: TrainOptions,
    /// Per-epoch metrics.
    pub metrics: Vec<EpochMetrics>,
}

fn err(path: &Path, reason: impl std::fmt::Display) -> RankError {
    RankError::Model {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Writes `model.safetensors` and `model.json` into `dir` (each atomically).
pub fn save_model(dir: &Path, model: &RankNet, info: &ModelInfo) -> Result<(), RankError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::file_error(dir, e))?;
    let weights = dir.join("model.safetensors");
    let tmp = dir.join("model.safetensors.tmp");
    let mut store = SafetensorsStore::from_file(&tmp);
    model
        .save_into(&mut store)
        .map_err(|e| crate::file_error(&weights, e))?;
    std::fs::rename(&tmp, &weights).map_err(|e| crate::file_error(&weights, e))?;
    let json_path = dir.join("model.json");
    let json = serde_json::to_vec_pretty(info).map_err(|e| crate::file_error(&json_path, e))?;
    let tmp = dir.join("model.json.tmp");
    std::fs::write(&tmp, json).map_err(|e| crate::file_error(&json_path, e))?;
    std::fs::rename(&tmp, &json_path).map_err(|e| crate::file_error(&json_path, e))
}

/// Loads weights from a safetensors file into `model`. With `partial`, tensors missing from the
/// file keep their values (e.g. pretrained backbone weights without the head); otherwise every
/// tensor must be present with the right shape.
pub fn load_weights(model: RankNet, path: &Path, partial: bool) -> Result<RankNet, RankError> {
    if !path.exists() {
        return Err(err(path, "file not found"));
    }
    let bytes = std::fs::read(path).map_err(|e| crate::file_error(path, e))?;
    load_weights_from_bytes(model, bytes, path, partial)
}

/// [`load_weights`] from the bytes of a safetensors file; `path` names it in errors. Half-precision
/// tensors (the shipped model's) are widened to f32.
pub fn load_weights_from_bytes(
    mut model: RankNet,
    bytes: Vec<u8>,
    path: &Path,
    partial: bool,
) -> Result<RankNet, RankError> {
    check_finite_weights(&bytes, path)?;
    let found = tensor_shapes(&bytes).map_err(|e| crate::file_error(path, e))?;
    let mut store = SafetensorsStore::from_bytes(Some(bytes))
        .allow_partial(partial)
        .with_from_adapter(FloatCastAdapter::to(DType::F32))
        .with_key_remapping(r"^(stem|stem_bn|pool|blocks)\.", "backbone.$1.");
    let loaded = model.load_from(&mut store);
    let misfit = match &loaded {
        Err(_) => true,
        Ok(result) => !result.errors.is_empty() || (!partial && !result.missing.is_empty()),
    };
    if misfit {
        return Err(err(path, weights_misfit(&model, &found, path, partial)));
    }
    let result = loaded.map_err(|e| crate::file_error(path, e))?;
    if result.applied.is_empty() {
        return Err(err(path, "no tensor of the file matches the network"));
    }
    Ok(model)
}

/// The names and shapes of a safetensors file's tensors, with the names of files written before
/// the backbone became its own module (`stem.…`, `blocks.…`) mapped to `backbone.…`, as loading
/// maps them.
fn tensor_shapes(
    bytes: &[u8],
) -> Result<BTreeMap<String, Vec<usize>>, safetensors::SafeTensorError> {
    let tensors = safetensors::SafeTensors::deserialize(bytes)?;
    let current = |name: &str| match name.split('.').next() {
        Some("stem" | "stem_bn" | "pool" | "blocks") => format!("backbone.{name}"),
        _ => name.to_string(),
    };
    Ok(tensors
        .tensors()
        .into_iter()
        .map(|(name, view)| (current(&name), view.shape().to_vec()))
        .collect())
}

/// Why weights with tensors `found` do not load into `model`: the first tensor (by name) that
/// the architecture needs and the file lacks or holds in another shape, with both shapes and
/// both files.
fn weights_misfit(
    model: &RankNet,
    found: &BTreeMap<String, Vec<usize>>,
    path: &Path,
    partial: bool,
) -> String {
    let files = format!(
        "the architecture in {} and the weights in {} come from different models, or one was \
         edited",
        path.with_file_name("model.json").display(),
        path.display()
    );
    let mut store = SafetensorsStore::from_bytes(None);
    let needed = model
        .save_into(&mut store)
        .ok()
        .and_then(|()| store.get_bytes().ok())
        .and_then(|bytes| tensor_shapes(&bytes).ok())
        .unwrap_or_default();
    let first = needed.iter().find_map(|(name, shape)| match found.get(name) {
        Some(held) if held != shape => Some(format!(
            "tensor `{name}` has shape {held:?} in the weights, but the architecture needs {shape:?}"
        )),
        None if !partial => Some(format!(
            "tensor `{name}` (shape {shape:?}) is missing from the weights"
        )),
        _ => None,
    });
    match first {
        Some(what) => format!("{what}: {files}"),
        None => format!("the weights do not fit the architecture: {files}"),
    }
}

/// Writes `model`'s weights as `path` in half precision (batch-norm statistics stay f32, which
/// would underflow), atomically: how the shipped model is stored at half the size.
pub fn save_weights_f16(model: &RankNet, path: &Path) -> Result<(), RankError> {
    let mut store = SafetensorsStore::from_bytes(None).with_to_adapter(HalfPrecisionAdapter::new());
    model
        .save_into(&mut store)
        .map_err(|e| crate::file_error(path, e))?;
    let bytes = store.get_bytes().map_err(|e| crate::file_error(path, e))?;
    mpao_world::io::write_atomic(path, &bytes).map_err(|e| crate::file_error(path, e))
}

/// Refuses a weights file with a NaN or infinite value: such a network ranks nothing, and a
/// query with it would report "no plan found" as if it had searched; `path` names the file in errors.
pub fn check_finite_weights(bytes: &[u8], path: &Path) -> Result<(), RankError> {
    use safetensors::tensor::Dtype;
    let tensors =
        safetensors::SafeTensors::deserialize(bytes).map_err(|e| crate::file_error(path, e))?;
    for (name, view) in tensors.tensors() {
        let data = view.data();
        let finite = match view.dtype() {
            Dtype::F32 => data
                .chunks_exact(4)
                .all(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]).is_finite()),
            Dtype::F64 => data.chunks_exact(8).all(|c| {
                f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]).is_finite()
            }),
            // f16/bf16: the exponent bits all set means NaN or infinity.
            Dtype::F16 => data
                .chunks_exact(2)
                .all(|c| u16::from_le_bytes([c[0], c[1]]) & 0x7c00 != 0x7c00),
            Dtype::BF16 => data
                .chunks_exact(2)
                .all(|c| u16::from_le_bytes([c[0], c[1]]) & 0x7f80 != 0x7f80),
            _ => true,
        };
        if !finite {
            return Err(err(
                path,
                format!("tensor `{name}` holds NaN or infinite weights: the model is broken (retrain it)"),
            ));
        }
    }
    Ok(())
}

/// Reads and checks a model directory's `model.json` (without loading the weights).
pub fn read_info(dir: &Path) -> Result<ModelInfo, RankError> {
    let json_path = dir.join("model.json");
    let text = std::fs::read_to_string(&json_path).map_err(|e| crate::file_error(&json_path, e))?;
    parse_info(&text, &json_path)
}

/// The `format` field of a `model.json`'s text, if it has one (read before the rest, so that a
/// model of the other kind is named as such rather than by the first field it lacks).
pub fn format_of(text: &str) -> Option<String> {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()?
        .get("format")?
        .as_str()
        .map(str::to_string)
}

/// Parses and checks the text of a `model.json`; `json_path` names it in errors.
pub fn parse_info(text: &str, json_path: &Path) -> Result<ModelInfo, RankError> {
    if format_of(text).as_deref() == Some("mpao-imitation") {
        return Err(err(
            json_path,
            "this is an imitation model (format \"mpao-imitation\", from `mpao train --kind imitation`), not a ranking model: pass it as --imitation".to_string(),
        ));
    }
    let info: ModelInfo =
        serde_json::from_str(text).map_err(|e| crate::file_error(json_path, e))?;
    if info.format != "mpao-ranknet" {
        return Err(err(
            json_path,
            format!(
                "field `format`: expected \"mpao-ranknet\", got {:?}",
                info.format
            ),
        ));
    }
    if let Some(problem) = info.config.problem() {
        return Err(err(json_path, format!("field {problem}")));
    }
    if !mpao_decode::SUBSTEPS_RANGE.contains(&info.options.seqik_substeps) {
        return Err(err(
            json_path,
            format!(
                "field `options.seqik_substeps`: {} is not in {:?}",
                info.options.seqik_substeps,
                mpao_decode::SUBSTEPS_RANGE
            ),
        ));
    }
    Ok(info)
}

/// File of the model directory holding the Θ the network ranks.
pub const THETA_FILE: &str = "theta.json";

/// Writes the Θ a model ranks into its directory (beside `model.json`).
pub fn write_theta(dir: &Path, theta: &ThetaSet) -> Result<(), RankError> {
    Ok(theta.write(&dir.join(THETA_FILE))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `info` as JSON in a fresh directory, after `edit`.
    fn info_dir(name: &str, edit: impl Fn(&mut serde_json::Value)) -> std::path::PathBuf {
        let info = ModelInfo {
            format: "mpao-ranknet".into(),
            config: RankNetConfig::cpu_default(),
            options: TrainOptions::default(),
            metrics: Vec::new(),
        };
        let mut json = serde_json::to_value(&info).unwrap();
        edit(&mut json);
        let dir = std::env::temp_dir().join(format!("mpao_store_{name}_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("model.json"), json.to_string()).unwrap();
        dir
    }

    #[test]
    fn a_model_without_recorded_substeps_decodes_with_the_default() {
        let dir = info_dir("no_substeps", |j| {
            j["options"]
                .as_object_mut()
                .unwrap()
                .remove("seqik_substeps");
        });
        let info = read_info(&dir).unwrap();
        assert_eq!(info.options.seqik_substeps, mpao_decode::DEFAULT_SUBSTEPS);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_unknown_base_motion_is_refused_naming_the_file_and_the_values() {
        let dir = info_dir("bad_base_motion", |j| {
            j["options"]["base_motion"] = "sideways".into()
        });
        let e = mpao_world::error::with_causes(&read_info(&dir).unwrap_err());
        assert!(
            e.contains("model.json") && e.contains("sideways") && e.contains("holonomic"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn zero_substeps_are_refused_naming_the_field() {
        let dir = info_dir("zero_substeps", |j| {
            j["options"]["seqik_substeps"] = 0.into()
        });
        let e = read_info(&dir).unwrap_err().to_string();
        assert!(
            e.contains("model.json") && e.contains("options.seqik_substeps"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
