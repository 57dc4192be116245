//! `mpao label`: decode and check all 7040 candidates of every object into a dataset, resumable
//! and shardable; `mpao label merge` combines the per-object files.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use mpao_check::SphereModel;
use mpao_robot::panda;
use mpao_search::dataset::{self, Manifest};
use mpao_search::search::TargetScene;
use mpao_world::io::load_world;

use super::progress::bar;
use super::search::load_or_select_theta;

/// Arguments of `mpao label`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct LabelArgs {
    #[command(subcommand)]
    pub(crate) command: Option<LabelCommand>,
    #[command(flatten)]
    pub(crate) run: LabelRunArgs,
}

/// `mpao label` subcommands.
#[derive(Subcommand, Debug)]
pub enum LabelCommand {
    /// Combine the per-object files of DATA into DATA/labels.safetensors.
    Merge(MergeArgs),
    /// Share of candidates per failure reason and articulation type, for one split.
    Stats(StatsArgs),
}

/// Arguments of `mpao label stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// World directory the dataset was made from.
    #[arg(long)]
    world: PathBuf,
    /// Dataset directory.
    #[arg(long)]
    out: PathBuf,
    /// Split to summarise.
    #[arg(long, default_value = "test")]
    split: String,
}

/// Arguments of `mpao label merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Dataset directory.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of a labelling run.
#[derive(Args, Debug)]
pub struct LabelRunArgs {
    /// World directory.
    #[arg(long)]
    pub(crate) world: Option<PathBuf>,
    /// Dataset directory (created; a rerun resumes where a killed run stopped).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Label only shard I of N (objects whose index modulo N is I), e.g. `--shard 3/16`.
    #[arg(long, value_name = "I/N")]
    pub(crate) shard: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Skip the early rejections (slower; the labels are identical).
    #[arg(long)]
    pub(crate) no_early_rejection: bool,
    /// SeqIK's IK solves per interval between waypoints (1: the paper's SeqIK, one state per
    /// waypoint); recorded in the manifest.
    #[arg(long, default_value_t = mpao_decode::DEFAULT_SUBSTEPS, value_parser = super::parse_substeps)]
    pub(crate) seqik_substeps: usize,
}

/// What differs between the manifest of an existing label directory and this run's, field by field.
fn manifest_differences(existing: &Manifest, now: &Manifest) -> Vec<String> {
    let mut out = Vec::new();
    if existing.world_hash != now.world_hash {
        out.push(format!(
            "for another world (world_hash {} vs {})",
            existing.world_hash, now.world_hash
        ));
    }
    if existing.theta != now.theta {
        out.push("with another Θ (theta)".into());
    }
    if existing.seqik_substeps != now.seqik_substeps {
        out.push(format!(
            "by another SeqIK (seqik_substeps {} vs {})",
            existing.seqik_substeps, now.seqik_substeps
        ));
    }
    if existing.code_version != now.code_version {
        out.push(format!(
            "by another mpao version (code_version {} vs {})",
            existing.code_version, now.code_version
        ));
    }
    if out.is_empty() {
        out.push("with another grid, reason list, object list or format".into());
    }
    out
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .with_context(|| format!("--shard {s:?}: expected I/N, e.g. 0/4"))?;
    let (i, n): (usize, usize) = (
        i.trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: I is not a number"))?,
        n.trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: N is not a number"))?,
    );
    if n == 0 || i >= n {
        bail!("--shard {s:?}: need 0 <= I < N");
    }
    Ok((i, n))
}

/// Runs `mpao label …`.
pub fn run(args: LabelArgs) -> Result<()> {
    match args.command {
        Some(LabelCommand::Merge(m)) => {
            let n = dataset::merge(&m.out)?;
            eprintln!(
                "merged {n} objects into {}",
                m.out.join("labels.safetensors").display()
            );
            return Ok(());
        }
        Some(LabelCommand::Stats(st)) => return stats(&st),
        None => {}
    }
    let a = args.run;
    let (Some(world_dir), Some(out)) = (a.world, a.out) else {
        bail!("mpao label needs --world DIR and --out DATA (or the `merge` subcommand)");
    };
    let (shard, shards) = match &a.shard {
        Some(s) => parse_shard(s)?,
        None => (0, 1),
    };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build().context("starting worker threads")?;
    let world = load_world(&world_dir)
        .with_context(|| format!("loading the world in {}", world_dir.display()))?;
    let theta = load_or_select_theta(&world, &world_dir)?;
    let objects: Vec<String> = world
        .scenes
        .iter()
        .flat_map(|s| s.objects.iter().map(|o| o.id.clone()))
        .collect();
    let mut manifest = Manifest::new(
        dataset::world_hash(&world_dir)?,
        theta.clone(),
        objects.clone(),
        a.seqik_substeps,
    );
    let manifest_path = out.join("manifest.json");
    if manifest_path.exists() {
        let mut existing = Manifest::read(&out)?;
        existing.world_dir = None;
        if existing != manifest {
            bail!(
                "{}: was made {}; use a new --out",
                manifest_path.display(),
                manifest_differences(&existing, &manifest).join(", ")
            );
        }
    } else {
        manifest.world_dir = Some(world_dir.display().to_string());
        dataset::write_atomic(
            &manifest_path,
            serde_json::to_string_pretty(&manifest)?.as_bytes(),
        )?;
    }
    dataset::remove_stale_temporaries(&out)?;
    let chain = panda::chain(panda::TCP_LINK)?;
    let model = SphereModel::panda(&chain)?;
    let todo: Vec<(usize, usize, usize)> = world
        .scenes
        .iter()
        .enumerate()
        .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
        .enumerate()
        .filter(|(k, _)| k % shards == shard)
        .map(|(k, (si, oi))| (k, si, oi))
        .filter(|&(_, si, oi)| {
            !dataset::object_path(&out, &world.scenes[si].objects[oi].id).exists()
        })
        .collect();
    let total_in_shard = objects
        .iter()
        .enumerate()
        .filter(|(k, _)| k % shards == shard)
        .count();
    eprintln!(
        "labelling {} of {} objects in shard {shard}/{shards} ({} already done), {} threads",
        todo.len(),
        total_in_shard,
        total_in_shard - todo.len(),
        pool.current_num_threads()
    );
    let pb = bar(todo.len() as u64, "label");
    let mut times = Vec::with_capacity(todo.len());
    let start = Instant::now();
    for &(_, si, oi) in &todo {
        let scene = &world.scenes[si];
        let object = &scene.objects[oi];
        let target = TargetScene::new(scene, oi);
        let t0 = Instant::now();
        let mut labeler = target.labeler(&chain, &model, &theta);
        labeler.early_rejection = !a.no_early_rejection;
        labeler.substeps = a.seqik_substeps;
        let labels = pool.install(|| labeler.label_all());
        times.push(t0.elapsed().as_secs_f64());
        dataset::write_object(&out, &object.id, &labels)?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    times.sort_by(f64::total_cmp);
    if !times.is_empty() {
        eprintln!(
            "labelled {} objects × 7040 candidates in {:.1} s: median {:.3} s per object, {:.1} µs per candidate",
            times.len(),
            start.elapsed().as_secs_f64(),
            times[times.len() / 2],
            1e6 * times.iter().sum::<f64>() / (times.len() * 7040) as f64
        );
    }
    Ok(())
}

fn stats(a: &StatsArgs) -> Result<()> {
    use mpao_search::label::Reason;
    use mpao_world::ArticulationType;
    let Some(split) = mpao_world::Split::parse(&a.split) else {
        bail!("--split {:?}: expected train, val or test", a.split);
    };
    let world = load_world(&a.world)
        .with_context(|| format!("loading the world in {}", a.world.display()))?;
    let mut counts = vec![[0usize; Reason::ALL.len()]; ArticulationType::ALL.len()];
    let mut objects_with_success = [0usize; 4];
    let mut objects = [0usize; 4];
    for scene in world.scenes.iter().filter(|s| s.split == split) {
        for o in &scene.objects {
            let labels = dataset::read_object(&dataset::object_path(&a.out, &o.id))?;
            let t = ArticulationType::ALL
                .iter()
                .position(|x| *x == o.articulation)
                .expect("known type");
            for l in &labels {
                counts[t][l.reason as usize] += 1;
            }
            objects[t] += 1;
            objects_with_success[t] += usize::from(labels.iter().any(|l| l.feasible()));
        }
    }
    print!("| type | objects | with a feasible candidate |");
    for r in Reason::ALL {
        print!(" {} |", r.as_str());
    }
    println!("\n|---|---|---|{}", "---|".repeat(Reason::ALL.len()));
    for (t, row) in counts.iter().enumerate() {
        let total: usize = row.iter().sum::<usize>().max(1);
        print!(
            "| {} | {} | {:.1}% |",
            ArticulationType::ALL[t].as_str(),
            objects[t],
            100.0 * objects_with_success[t] as f64 / objects[t].max(1) as f64
        );
        for c in row {
            print!(" {:.2}% |", 100.0 * *c as f64 / total as f64);
        }
        println!();
    }
    Ok(())
}
