//! An imitation-learning baseline's training run, label dataset in, model directory out: the
//! labels' base motion and robot checked, views and ground-truth plans made into samples, the
//! network trained, its loss curve drawn. What `mpao train --kind imitation` runs.

use std::path::Path;

use mpao_check::Robot;
use mpao_search::dataset::LabelSet;
use mpao_world::{Split, World};

use crate::imitation_train::{build_imitation_samples, train_imitation, ImitationEpoch};
use crate::model::RankNetConfig;
use crate::options::TrainOptions;
use crate::train_job::{labels_substeps, JobEvent};
use crate::RankError;

/// How the imitation baseline is trained.
#[derive(Clone, Debug)]
pub struct ImitationSettings {
    /// Architecture and input resolution.
    pub config: RankNetConfig,
    /// Epochs, batch size, learning rate and seed (the hashes and substeps are filled in from the
    /// labels).
    pub options: TrainOptions,
    /// Training views per object.
    pub views: usize,
}

/// Trains the imitation baseline on `labels` (of `world`, made for `robot`) into `out`; `rendered` is called once per object whose views and plans are made, `report` hears
/// the sample counts and the loop's events.
pub fn train_imitation_run(
    world: &World,
    labels: &LabelSet,
    out: &Path,
    settings: &ImitationSettings,
    robot: &Robot,
    rendered: &(dyn Fn() + Sync),
    report: &mut dyn FnMut(JobEvent<'_>),
) -> Result<Vec<ImitationEpoch>, RankError> {
    let data = labels.dir();
    let manifest_path = data.join("manifest.json");
    let motion = labels.manifest().base_motion;
    if !motion.is_fixed() {
        return Err(RankError::Model {
            path: manifest_path,
            reason: format!("records base motion {}; the imitation baseline regresses arm trajectories of a fixed base (label with `--base-motion fixed`)", motion.as_str()),
        });
    }
    let substeps = labels_substeps(labels, data)?;
    let theta = labels.manifest().theta.clone();
    theta.check_robot(&manifest_path, robot)?;
    let decoder = (&robot.chain, &robot.spheres, &theta);
    let (config, seed) = (settings.config, settings.options.seed);
    let train_set = build_imitation_samples(
        world,
        labels,
        Split::Train,
        settings.views,
        seed,
        &config,
        decoder,
        substeps,
        rendered,
    )?;
    let val = build_imitation_samples(
        world,
        labels,
        Split::Val,
        1,
        seed,
        &config,
        decoder,
        substeps,
        rendered,
    )?;
    report(JobEvent::ImitationSamples {
        train: train_set.len(),
        with_plan: train_set.iter().filter(|s| !s.truths.is_empty()).count(),
        val: val.len(),
    });
    std::fs::create_dir_all(out).map_err(|e| crate::file_error(out, e))?;
    let options = TrainOptions {
        seqik_substeps: substeps,
        theta_hash: Some(theta.hash()),
        labels_world_hash: Some(labels.manifest().world_hash.clone()),
        ..settings.options.clone()
    };
    let metrics = train_imitation(out, config, &options, &train_set, &val, &mut |e| {
        report(JobEvent::Train(e))
    })?;
    let points: Vec<(f64, f64)> = metrics
        .iter()
        .map(|m| (m.epoch as f64, m.train_loss))
        .collect();
    mpao_render::plot::line_chart_fitted(
        &out.join("loss.png"),
        "Training of the imitation baseline",
        "epoch",
        "loss (matched L2 + error head)",
        &[("train".into(), points)],
    )?;
    Ok(metrics)
}
