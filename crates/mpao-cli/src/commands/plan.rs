//! `mpao plan`: one MPAO query — rank Θ from a view's RGB image, decode in ranking order, return
//! the first plan the view's partial observation accepts; then judge it in the full simulator.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_check::{FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_rank::data::{input_of_view, view_seed};
use mpao_rank::metrics::ranking;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::query::{first_passing_plan, Observation};
use mpao_rank::ranker::Ranker;
use mpao_render::rgbd::{RenderScene, OBJECT_ID_BASE};
use mpao_render::view_files::{mark_pixels_near, read_view, write_view};
use mpao_render::views::{sample_views, ViewSettings};
use mpao_robot::panda;
use mpao_search::search::TargetScene;
use mpao_search::theta::{COLS, ROWS, SIZE};
use mpao_world::io::load_world;
use serde::Serialize;

use super::search::theta_for_model;

/// Arguments of `mpao plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: PathBuf,
    /// Object id.
    #[arg(long)]
    pub(crate) object: String,
    /// View index (views are drawn deterministically from --seed and the object's split).
    #[arg(long, default_value_t = 0)]
    pub(crate) view: usize,
    /// Read the view from files instead of rendering it: `PREFIX_camera.json`, `PREFIX_rgb.png`,
    /// `PREFIX_depth.png` and, if present, `PREFIX_ids.png` (what `--out DIR` writes as
    /// `DIR/view_*`, or a camera's own frame posed in the world's frame, floor at z = 0).
    /// Without ids, the target's pixels are those within 2 cm of its annotated closed geometry.
    #[arg(long, value_name = "PREFIX", conflicts_with = "view")]
    pub(crate) rgbd: Option<PathBuf>,
    /// Trained model directory (from `mpao train`); without it, the model that ships with mpao
    /// (trained on the `paper` preset, seed 0).
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// Tries before giving up.
    #[arg(long, default_value_t = 100, value_parser = super::count_in(1, mpao_search::theta::SIZE))]
    pub(crate) max_tries: usize,
    /// Seed of the views.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Also write the view (RGB with marker, depth, ids, camera), the ranking heat map, the
    /// observation and the plan's states here.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Check plans against the depth image's voxels alone, unseen space free everywhere (the
    /// paper's internal check), without the base support under surfaces seen from above.
    #[arg(long)]
    pub(crate) no_base_support: bool,
}

/// How one query runs: which view, and how it checks plans.
#[derive(Clone, Copy, Debug)]
pub struct QuerySettings<'a> {
    /// View index (views are drawn deterministically from `seed` and the object's split).
    pub view: usize,
    /// Read the view from these files instead (`mpao plan --rgbd`).
    pub view_files: Option<&'a Path>,
    /// Seed of the views.
    pub seed: u64,
    /// Tries before giving up.
    pub max_tries: usize,
    /// Whether the internal check assumes the base support (`mpao_render::support`).
    pub base_support: bool,
}

impl Default for QuerySettings<'_> {
    /// `mpao plan`'s defaults: the first rendered view of seed 0, 100 tries, the base support.
    fn default() -> Self {
        Self {
            view: 0,
            view_files: None,
            seed: 0,
            max_tries: 100,
            base_support: true,
        }
    }
}

/// Timings of one query (s).
#[derive(Serialize)]
pub struct QueryTimes {
    /// Network forward pass.
    pub rank: f64,
    /// Partial observation from the depth image.
    pub observe: f64,
    /// Decoding and checking candidates.
    pub decode: f64,
    /// All of it.
    pub total: f64,
}

/// What `mpao plan` prints.
#[derive(Serialize)]
pub struct PlanOutput {
    /// Object id.
    pub object: String,
    /// View index.
    pub view: usize,
    /// The view's files, when it was read from files (`--rgbd`).
    pub view_files: Option<String>,
    /// Whether the target's pixels came from its annotated geometry (view files without ids).
    pub target_from_annotation: bool,
    /// Whether a plan passed the internal check within --max-tries.
    pub found: bool,
    /// Candidates decoded (the query's tries).
    pub tries: usize,
    /// Candidates looked at, counting those ruled out before decoding (a waypoint out of the
    /// arm's reach, a base column the observation refuses).
    pub examined: usize,
    /// Index into Θ of the returned plan's θ0.
    pub candidate_index: Option<usize>,
    /// Base of the returned plan: x, y, height (m), heading (rad).
    pub base: Option<[f64; 4]>,
    /// Its initial arm configuration θ0.
    pub arm: Option<Vec<f64>>,
    /// The plan: one 7-joint configuration per SeqIK target (the waypoints and the substeps
    /// between them).
    pub trajectory: Vec<Vec<f64>>,
    /// SeqIK's IK solves per interval between waypoints: every `substeps`-th state of
    /// `trajectory` sits at a waypoint.
    pub substeps: usize,
    /// Whether the internal check assumed the base support.
    pub base_support: bool,
    /// Whether the returned plan is feasible in the full simulator.
    pub full_check_feasible: Option<bool>,
    /// The full check's first failure, if any.
    pub full_check_failure: Option<serde_json::Value>,
    /// Max translational deviation of the plan in the full check (m).
    pub max_translation_deviation: Option<f64>,
    /// Max rotational deviation (rad).
    pub max_rotation_deviation: Option<f64>,
    /// Timings.
    pub seconds: QueryTimes,
}

/// One query's result with what the pictures need.
pub struct QueryRun {
    /// What `mpao plan` prints.
    pub output: PlanOutput,
    /// The view the query saw.
    pub view: mpao_render::views::View,
    /// The network's logits (candidate order).
    pub scores: Vec<f32>,
    /// The returned plan's candidate.
    pub candidate: Option<mpao_check::Candidate>,
    /// The partial observation the plans were checked against.
    pub observation: Observation,
}

/// Runs one MPAO query on `object_id` as `settings` say and judges it in the full scene.
pub fn query_object(
    world: &mpao_world::World,
    theta: &mpao_search::theta::ThetaSet,
    ranker: &Ranker,
    object_id: &str,
    settings: QuerySettings<'_>,
) -> Result<QueryRun> {
    let QuerySettings {
        view: view_index,
        view_files,
        seed,
        max_tries,
        base_support,
    } = settings;
    let (scene, object) = world
        .object(object_id)
        .with_context(|| format!("--object {object_id:?}: no such object in the world"))?;
    let index = scene
        .objects
        .iter()
        .position(|o| o.id == object.id)
        .expect("object is in its scene");
    let mut target_from_annotation = false;
    let view = if let Some(prefix) = view_files {
        let (dir, stem) = split_prefix(prefix)?;
        let read = read_view(dir, stem, &object.handle.position)
            .with_context(|| format!("--rgbd {}", prefix.display()))?;
        let mut view = read.view;
        if !read.has_ids {
            target_from_annotation = true;
            let id = OBJECT_ID_BASE + index as u16;
            mark_pixels_near(&mut view, &object.closed_boxes(), 0.02, id);
        }
        view
    } else {
        let views = sample_views(
            scene,
            &RenderScene::new(scene),
            index,
            view_index + 1,
            view_seed(seed, scene.split),
            ViewSettings::default(),
        );
        let Some(view) = views.into_iter().nth(view_index) else {
            bail!(
                "--view {view_index}: object {} has fewer valid views",
                object.id
            );
        };
        view
    };
    let chain = panda::chain(panda::TCP_LINK)?;
    let model = SphereModel::panda(&chain)?;
    let start = Instant::now();
    let (scores, rank_s) = ranker.query_scores(&input_of_view(&view, ranker.config()), object);
    let order = ranking(&scores);
    let t = Instant::now();
    let observation = Observation::from_view_with(scene, index, &view, base_support);
    let observe_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    // Decoded with the SeqIK the model's labels were made with.
    let substeps = ranker.info().options.seqik_substeps;
    let mut labeler = observation.labeler(&chain, &model, index, theta);
    labeler.substeps = substeps;
    let (plan, tries) = first_passing_plan(&labeler, &order, max_tries);
    let decode_s = t.elapsed().as_secs_f64();
    let total = start.elapsed().as_secs_f64();
    let target = TargetScene::new(scene, index);
    let mut judge = FeasibilityChecker::new(
        &chain,
        &model,
        &target.collider,
        &target.scene,
        object,
        PlanTolerances::default(),
    );
    let mut out = PlanOutput {
        object: object.id.clone(),
        view: view_index,
        view_files: view_files.map(|p| p.display().to_string()),
        target_from_annotation,
        found: plan.is_some(),
        tries: tries.decoded,
        examined: tries.examined,
        candidate_index: None,
        base: None,
        arm: None,
        trajectory: Vec::new(),
        substeps,
        base_support,
        full_check_feasible: None,
        full_check_failure: None,
        max_translation_deviation: None,
        max_rotation_deviation: None,
        seconds: QueryTimes {
            rank: rank_s,
            observe: observe_s,
            decode: decode_s,
            total,
        },
    };
    let mut candidate = None;
    if let Some(p) = &plan {
        let c = theta.candidate(object, p.candidate);
        let verdict = judge.check_trajectory(&c, &p.outcome.trajectory);
        out.candidate_index = Some(p.candidate);
        out.base = Some([c.x, c.y, c.height, c.yaw]);
        out.trajectory = p
            .outcome
            .trajectory
            .chunks(chain.dof())
            .map(<[f64]>::to_vec)
            .collect();
        out.arm = Some(c.arm.clone());
        out.full_check_feasible = Some(verdict.failure.is_none());
        out.full_check_failure = verdict
            .failure
            .map(|f| serde_json::to_value(f).unwrap_or_default());
        out.max_translation_deviation = verdict.evaluation.map(|e| e.max_translation_deviation);
        out.max_rotation_deviation = verdict.evaluation.map(|e| e.max_rotation_deviation);
        candidate = Some(c);
    }
    Ok(QueryRun {
        output: out,
        view,
        scores,
        candidate,
        observation,
    })
}

/// Writes the view (`view_*`), the ranking heat map, what the robot knew (`observation.png`) and,
/// when a plan was returned, the robot at four states of it (`plan_states.png`) into `dir`.
pub fn write_pictures(
    run: &QueryRun,
    world: &mpao_world::World,
    dir: &std::path::Path,
) -> Result<()> {
    write_view(&run.view, dir, "view")?;
    let probabilities: Vec<f64> = run
        .scores
        .iter()
        .map(|&s| 1.0 / (1.0 + (-f64::from(s)).exp()))
        .collect();
    mpao_render::plot::heat_map(
        &dir.join("ranking_heatmap.png"),
        &format!(
            "MPAO ranking over the base grid: {} (best over arms and heights, ÷ max)",
            run.output.object
        ),
        "grid column (0.1 m steps across the object)",
        "grid row (0.1 m steps outward)",
        ROWS,
        COLS,
        &relative(&grid_maximum(&probabilities)),
    )?;
    super::plan_picture::draw_observation(
        world,
        &run.output.object,
        &run.observation,
        run.candidate.as_ref(),
        &dir.join("observation.png"),
    )?;
    if let Some(c) = &run.candidate {
        super::plan_picture::draw_plan_states(
            world,
            &run.output.object,
            c,
            &run.output.trajectory,
            &dir.join("plan_states.png"),
        )?;
    }
    Ok(())
}

/// `--rgbd DIR/STEM` as the directory and the files' stem.
fn split_prefix(prefix: &Path) -> Result<(&Path, &str)> {
    let stem = prefix
        .file_name()
        .and_then(|s| s.to_str())
        .with_context(|| {
            format!(
                "--rgbd {}: no file stem (expected DIR/STEM, e.g. p/view)",
                prefix.display()
            )
        })?;
    let dir = prefix
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok((dir, stem))
}

/// Runs `mpao plan`.
pub fn run(args: PlanArgs) -> Result<()> {
    if args.max_tries == 0 {
        bail!("--max-tries must be at least 1");
    }
    let world = load_world(&args.world)
        .with_context(|| format!("loading the world in {}", args.world.display()))?;
    let model_dir = ModelDir::or_shipped(args.model.as_deref());
    let ranker = Ranker::open(&model_dir)?;
    let theta = theta_for_model(&args.world, &model_dir)?;
    let run = query_object(
        &world,
        &theta,
        &ranker,
        &args.object,
        QuerySettings {
            view: args.view,
            view_files: args.rgbd.as_deref(),
            seed: args.seed,
            max_tries: args.max_tries,
            base_support: !args.no_base_support,
        },
    )?;
    if let Some(dir) = &args.out {
        write_pictures(&run, &world, dir)?;
    }
    let out = &run.output;
    let t = &out.seconds;
    if args.json {
        println!("{}", serde_json::to_string_pretty(out)?);
    } else if let (Some(i), Some(b)) = (out.candidate_index, out.base) {
        println!(
            "{}: plan from candidate {i} (base x {:.2} y {:.2} height {:.2} m) after {} tries ({} candidates looked at); full check: {}; {:.1} ms (rank {:.1}, observe {:.1}, decode {:.1})",
            out.object,
            b[0],
            b[1],
            b[2],
            out.tries,
            out.examined,
            if out.full_check_feasible == Some(true) { "feasible" } else { "infeasible" },
            1000.0 * t.total,
            1000.0 * t.rank,
            1000.0 * t.observe,
            1000.0 * t.decode
        );
    } else {
        println!(
            "{}: no plan passed the check within {} tries ({} candidates looked at; {:.1} ms)",
            out.object,
            out.tries,
            out.examined,
            1000.0 * t.total
        );
    }
    Ok(())
}

/// Per base-grid cell, the best value over every arm and height channel.
pub fn grid_maximum(values: &[f64]) -> Vec<f64> {
    let cells = ROWS * COLS;
    (0..cells)
        .map(|cell| {
            (0..SIZE / cells)
                .map(|ch| values[ch * cells + cell])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}

/// `values` divided by their maximum (for colour maps).
fn relative(values: &[f64]) -> Vec<f64> {
    let max = values.iter().copied().fold(0.0f64, f64::max);
    values
        .iter()
        .map(|v| if max > 0.0 { v / max } else { 0.0 })
        .collect()
}
