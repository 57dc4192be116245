//! A model directory — `model.json`, `model.safetensors`, the Θ it ranks (`theta.json`), the
//! training-split priors (`prior.json`, `task_prior.json`) — read and checked from disk, or from
//! the model that ships inside mpao ([`crate::shipped`]). The one place that knows its files.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use burn::tensor::Device;
use mpao_decode::whole_body::BaseMotion;
use mpao_search::theta::{ThetaSet, SIZE};

use crate::model::RankNet;
use crate::shipped::Shipped;
use crate::store::{load_weights_from_bytes, parse_info, ModelInfo, THETA_FILE};
use crate::task_prior::{TaskPrior, FILE as TASK_PRIOR_FILE};
use crate::RankError;

/// File of the model directory holding the training split's success count per candidate, the
/// ranking of "MPAO (No NN)".
pub const PRIOR_FILE: &str = "prior.json";

/// Where a model's files come from.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Source {
    Disk(PathBuf),
    Shipped(Shipped),
}

/// A trained model's directory: on disk, or the shipped one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelDir {
    source: Source,
}

impl ModelDir {
    /// The model directory at `path` (nothing is read yet).
    pub fn at(path: impl Into<PathBuf>) -> Self {
        Self {
            source: Source::Disk(path.into()),
        }
    }

    /// The fixed-base model that ships inside mpao (trained on the `paper` preset, seed 0).
    pub fn shipped() -> Self {
        Self::shipped_for(BaseMotion::Fixed)
    }

    /// The shipped model trained on labels made with `motion`.
    pub fn shipped_for(motion: BaseMotion) -> Self {
        Self {
            source: Source::Shipped(Shipped::for_motion(motion)),
        }
    }

    /// `path`, or the fixed-base shipped model when none is given.
    pub fn or_shipped(path: Option<&Path>) -> Self {
        path.map_or_else(Self::shipped, Self::at)
    }

    /// `path`, or when none is given the shipped model for the base motion asked for (the fixed
    /// base when none is): the default of `--model` beside `--base-motion`.
    pub fn or_shipped_for(path: Option<&Path>, motion: Option<BaseMotion>) -> Self {
        path.map_or_else(|| Self::shipped_for(motion.unwrap_or_default()), Self::at)
    }

    /// Whether this is one of the shipped models.
    pub fn is_shipped(&self) -> bool {
        matches!(self.source, Source::Shipped(_))
    }

    /// What to call the directory in messages.
    pub fn describe(&self) -> String {
        match &self.source {
            Source::Disk(p) => p.display().to_string(),
            Source::Shipped(m) => format!("the shipped model ({})", m.name),
        }
    }

    /// The name of file `name` in messages: its path, or `shipped:<model>/<name>`.
    pub fn file(&self, name: &str) -> PathBuf {
        match &self.source {
            Source::Disk(p) => p.join(name),
            Source::Shipped(m) => PathBuf::from(format!("shipped:{}/{name}", m.name)),
        }
    }

    /// Whether the directory holds file `name`.
    pub fn has(&self, name: &str) -> bool {
        match &self.source {
            Source::Disk(p) => p.join(name).is_file(),
            Source::Shipped(m) => m.file(name).is_some(),
        }
    }

    /// The bytes of file `name`; `None` when it is absent.
    fn read(&self, name: &str) -> Result<Option<Cow<'static, [u8]>>, RankError> {
        match &self.source {
            Source::Disk(p) => {
                let path = p.join(name);
                if !path.exists() {
                    return Ok(None);
                }
                std::fs::read(&path)
                    .map(|b| Some(Cow::Owned(b)))
                    .map_err(|e| crate::file_error(&self.file(name), e))
            }
            Source::Shipped(m) => Ok(m.file(name).map(Cow::Borrowed)),
        }
    }

    /// The text of file `name`; `None` when it is absent.
    fn read_text(&self, name: &str) -> Result<Option<String>, RankError> {
        match self.read(name)? {
            None => Ok(None),
            Some(bytes) => String::from_utf8(bytes.into_owned())
                .map(Some)
                .map_err(|_| self.error(name, "not UTF-8 text")),
        }
    }

    /// The text of file `name`, which must be present.
    fn required_text(&self, name: &str) -> Result<String, RankError> {
        self.read_text(name)?
            .ok_or_else(|| self.error(name, "file not found"))
    }

    fn error(&self, name: &str, reason: impl std::fmt::Display) -> RankError {
        RankError::Model {
            path: self.file(name),
            reason: reason.to_string(),
        }
    }

    /// The content hash of what the model ranks with: `model.json`, its weights, its Θ and its
    /// priors (each file's name and bytes, in a fixed order; absent files are skipped).
    pub fn content_hash(&self) -> Result<String, RankError> {
        let names = [
            "model.json",
            "model.safetensors",
            crate::store::THETA_FILE,
            PRIOR_FILE,
            crate::task_prior::FILE,
        ];
        let mut chunks: Vec<(&str, Cow<'static, [u8]>)> = Vec::new();
        for name in names {
            if let Some(bytes) = self.read(name)? {
                chunks.push((name, bytes));
            }
        }
        Ok(mpao_robot::hash::fnv1a64(chunks.iter().flat_map(
            |(name, bytes)| [name.as_bytes(), bytes.as_ref()],
        )))
    }

    /// Reads and checks `model.json`.
    pub fn info(&self) -> Result<ModelInfo, RankError> {
        parse_info(&self.required_text("model.json")?, &self.file("model.json"))
    }

    /// The network with its weights on `device`, and `model.json`.
    pub fn network(&self, device: &Device) -> Result<(RankNet, ModelInfo), RankError> {
        let info = self.info()?;
        let name = "model.safetensors";
        let bytes = self
            .read(name)?
            .ok_or_else(|| self.error(name, "file not found"))?;
        let model = load_weights_from_bytes(
            info.config.init(device),
            bytes.into_owned(),
            &self.file(name),
            false,
        )?;
        Ok((model, info))
    }

    /// The SeqIK substeps the model's labels were made with (the default for a directory of
    /// priors only, from `mpao train --priors-only`, which has no `model.json`).
    pub fn substeps(&self) -> Result<usize, RankError> {
        if self.has("model.json") {
            Ok(self.info()?.options.seqik_substeps)
        } else {
            Ok(mpao_decode::DEFAULT_SUBSTEPS)
        }
    }

    /// How the base moved in the model's labels (fixed for a directory of priors only).
    pub fn base_motion(&self) -> Result<mpao_decode::whole_body::BaseMotion, RankError> {
        if self.has("model.json") {
            Ok(self.info()?.options.base_motion)
        } else {
            Ok(mpao_decode::whole_body::BaseMotion::Fixed)
        }
    }

    /// The robot the model's Θ is for (`None`: the built-in Panda, or no `theta.json`), read
    /// before the arm configurations are checked against a robot's joints.
    pub fn robot(&self) -> Result<Option<mpao_check::RobotIdentity>, RankError> {
        #[derive(serde::Deserialize)]
        struct RobotOnly {
            #[serde(default)]
            robot: Option<mpao_check::RobotIdentity>,
        }
        let Some(text) = self.read_text(THETA_FILE)? else {
            return Ok(None);
        };
        serde_json::from_str::<RobotOnly>(&text)
            .map(|r| r.robot)
            .map_err(|e| self.error(THETA_FILE, format!("field `robot`: {e}")))
    }

    /// The Θ the model ranks, checked against the hash `model.json` records; `None` for a model
    /// trained before models carried their Θ. A directory of priors only has its `theta.json`
    /// without a `model.json`.
    pub fn theta(&self, dof: usize) -> Result<Option<ThetaSet>, RankError> {
        let recorded = if self.has("model.json") {
            self.info()?.options.theta_hash
        } else {
            None
        };
        let Some(text) = self.read_text(THETA_FILE)? else {
            return match recorded {
                None => Ok(None),
                Some(h) => Err(self.error(
                    THETA_FILE,
                    format!(
                        "missing: model.json records Θ {h}, but its theta.json is not beside it"
                    ),
                )),
            };
        };
        let path = self.file(THETA_FILE);
        let theta = ThetaSet::parse(&text, &path, dof)?;
        match recorded {
            Some(h) if h != theta.hash() => Err(mpao_search::DatasetError::Mismatch {
                path,
                what: "a Θ that is not the one model.json records".into(),
                recorded: h,
                expected: theta.hash(),
                advice: "restore the theta.json the model was trained with, or retrain".into(),
            }
            .into()),
            _ => Ok(Some(theta)),
        }
    }

    /// `prior.json`: the training split's success count per candidate (7040 finite numbers ≥ 0).
    pub fn prior(&self) -> Result<Vec<f64>, RankError> {
        let text = self.required_text(PRIOR_FILE)?;
        let prior: Vec<f64> = serde_json::from_str(&text).map_err(|e| {
            self.error(
                PRIOR_FILE,
                format!("expected an array of {SIZE} numbers: {e}"),
            )
        })?;
        if prior.len() != SIZE || prior.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(self.error(
                PRIOR_FILE,
                format!(
                    "expected {SIZE} finite numbers ≥ 0, got {} numbers",
                    prior.len()
                ),
            ));
        }
        Ok(prior)
    }

    /// `task_prior.json`, if the model has one (models trained before it was written have not:
    /// `mpao train --priors-only` adds it).
    pub fn task_prior(&self) -> Result<Option<TaskPrior>, RankError> {
        self.read_text(TASK_PRIOR_FILE)?
            .map(|text| TaskPrior::parse(&text, &self.file(TASK_PRIOR_FILE)))
            .transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_is_named_with_its_directory() {
        let dir = std::env::temp_dir().join(format!("mpao_model_dir_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = ModelDir::at(&dir).prior().unwrap_err().to_string();
        assert!(
            e.contains(&dir.join("prior.json").display().to_string()) && e.contains("not found"),
            "{e}"
        );
        std::fs::write(dir.join("prior.json"), "[1, 2]").unwrap();
        let e = ModelDir::at(&dir).prior().unwrap_err().to_string();
        assert!(
            e.contains("expected 7040 finite numbers") && e.contains("got 2"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_shipped_model_names_its_files_as_shipped() {
        let m = ModelDir::shipped();
        assert!(m.is_shipped());
        assert!(m
            .file("model.json")
            .display()
            .to_string()
            .starts_with("shipped:"));
        assert_eq!(ModelDir::or_shipped(None), m);
    }
}
