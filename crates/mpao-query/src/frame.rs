//! A query from one camera frame alone, with no world: the detector finds the part under the
//! pixel, the detected part is the only object the query knows, the depth image (the part's own
//! pixels left out) is the scene, and the plan is returned unjudged, in the camera's floor frame.
//! What `mpao plan --rgbd` without `--world`, `mpao serve` and Python's `Model.plan_frame` run.

use std::time::Instant;

use mpao_check::{Candidate, Robot};
use mpao_perceive::{Detection, Detector, Frame};
use mpao_rank::ranker::Ranker;
use mpao_render::rgbd::{RgbdImage, NO_HIT};
use mpao_render::view_files::FrameFiles;
use mpao_render::views::View;
use mpao_search::theta::ThetaSet;
use mpao_world::{Scene, Split};
use serde::Serialize;

use crate::observation::Observation;
use crate::query::{decode_in_order, mark_target, DecodeSettings, PlanCore};
use crate::QueryError;

/// The id the detected part gets.
pub const DETECTED_ID: &str = "detected_o000";

/// What the plan's base pose and trajectory are expressed in.
pub const FRAME_NAME: &str = "camera floor frame";

/// How a query on a camera frame runs.
#[derive(Clone, Copy)]
pub struct FrameSettings<'a> {
    /// The detector that finds the part under the pixel.
    pub detector: &'a Detector,
    /// The robot; it must be the one the model's Θ is for.
    pub robot: &'a Robot,
    /// Tries before giving up.
    pub max_tries: usize,
    /// Whether the internal check assumes the base support under seen horizontal surfaces.
    pub base_support: bool,
}

/// A plan made from a camera frame (the JSON of `mpao plan --rgbd` without `--world`).
#[derive(Clone, Debug, Serialize)]
pub struct FramePlanOutput {
    /// The detected part's id.
    pub object: String,
    /// What the base pose and the trajectory are in: the frame the camera's pose is given in.
    pub frame: &'static str,
    /// The frame's files, when it was read from files.
    pub view_files: Option<String>,
    /// The target pixel the detector was asked about.
    pub pixel: [f64; 2],
    /// The plan.
    #[serde(flatten)]
    pub plan: PlanCore,
    /// What the detector found (as `mpao detect --json` prints it).
    pub detection: Detection,
}

/// One frame query's result with what pictures of it need.
pub struct FrameRun {
    /// The outcome.
    pub output: FramePlanOutput,
    /// The frame as a view (the target pixel its marker; the detected part's pixels marked).
    pub view: View,
    /// The network's logits, shifted by the task prior.
    pub scores: Vec<f32>,
    /// The returned plan's candidate.
    pub candidate: Option<Candidate>,
    /// The partial observation the plans were checked against.
    pub observation: Observation,
}

/// The part `detector` finds under `pixel` of `files` (default: the frame's marked pixel), with
/// id [`DETECTED_ID`]: what `POST /v1/detect` answers and [`plan_frame`] plans from.
pub fn detect_frame(
    files: &FrameFiles,
    pixel: Option<[f64; 2]>,
    detector: &Detector,
) -> Result<Detection, QueryError> {
    let pixel = pixel
        .or(files.marked_pixel)
        .ok_or(QueryError::NoTargetPixel)?;
    Ok(detector.detect(&Frame::of_files(files), pixel, DETECTED_ID)?)
}

/// Plans from `files` alone: detects the part under `pixel` (default: the frame's marked pixel),
/// ranks `theta` with `ranker`, and decodes in ranking order until a plan passes the check
/// against what the depth image shows. Nothing judges the plan: there is no world.
pub fn plan_frame(
    files: &FrameFiles,
    pixel: Option<[f64; 2]>,
    theta: &ThetaSet,
    ranker: &Ranker,
    settings: FrameSettings<'_>,
) -> Result<FrameRun, QueryError> {
    let start = Instant::now();
    let detection = detect_frame(files, pixel, settings.detector)?;
    let pixel = detection.pixel;
    let scene = Scene {
        id: "frame".into(),
        split: Split::Test,
        rooms: Vec::new(),
        static_elements: Vec::new(),
        objects: vec![detection.object.clone()],
    };
    let camera = files.camera;
    let mut view = View {
        camera,
        handle_pixel: pixel,
        image: RgbdImage {
            width: camera.width,
            height: camera.height,
            rgb: files.rgb.clone(),
            depth: files.depth.clone(),
            ids: vec![NO_HIT; files.rgb.len()],
        },
    };
    mark_target(&mut view, 0, &scene.objects[0]);
    let decoded = decode_in_order(
        &scene,
        0,
        theta,
        ranker,
        &view,
        DecodeSettings {
            robot: settings.robot,
            max_tries: settings.max_tries,
            base_support: settings.base_support,
            start,
        },
    )?;
    Ok(FrameRun {
        output: FramePlanOutput {
            object: DETECTED_ID.into(),
            frame: FRAME_NAME,
            view_files: None,
            pixel,
            plan: decoded.core,
            detection,
        },
        view,
        scores: decoded.scores,
        candidate: decoded.candidate,
        observation: decoded.observation,
    })
}
