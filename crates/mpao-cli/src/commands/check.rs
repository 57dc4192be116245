//! `mpao check`: the paper's feasibility check of one candidate θ0 on one object.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use mpao_check::Candidate;
use mpao_decode::whole_body::BASE_DOF;
use mpao_search::check_one::{candidate_from_base, check_candidate, CheckOutput, CheckSettings};
use mpao_search::plan_file::PlanFile;
use mpao_world::io::load_world;

/// Arguments of `mpao check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// World directory.
    #[arg(long)]
    world: PathBuf,
    /// Object id (e.g. `s000_o003`).
    #[arg(long)]
    object: String,
    /// Base position, mount height and heading: `X,Y,H,YAW` in metres and radians, X and Y in
    /// the scene frame (the `base` that `mpao plan` and `mpao search` print); or `X,Y,H`, the
    /// base facing the handle unless `--yaw` is given.
    #[arg(
        long,
        value_name = "X,Y,H[,YAW]",
        allow_hyphen_values = true,
        required_unless_present = "plan"
    )]
    base: Option<String>,
    /// Base heading in radians (default: facing the object's handle), with a 3-number `--base`.
    #[arg(long, allow_hyphen_values = true, value_parser = super::finite_in(-10.0, 10.0))]
    yaw: Option<f64>,
    /// Initial arm configuration θ0: `q1,…,q7` in radians.
    #[arg(
        long,
        value_name = "Q1,…,Q7",
        allow_hyphen_values = true,
        required_unless_present = "plan"
    )]
    arm: Option<String>,
    /// Judge a returned plan instead of decoding θ0: `mpao plan --json`'s output (its `base`,
    /// `arm`, `trajectory` and `base_motion`; a plan from a camera frame alone must have been
    /// made in this world's frame). The trajectory is checked as given: everything but SeqIK.
    #[arg(long, value_name = "PLAN.json", conflicts_with_all = ["base", "arm", "yaw", "seqik_substeps", "base_motion"])]
    plan: Option<PathBuf>,
    /// SeqIK's IK solves per interval between waypoints (1: the paper's SeqIK), as in `mpao label`.
    #[arg(long, default_value_t = mpao_decode::DEFAULT_SUBSTEPS, value_parser = super::parse_substeps)]
    seqik_substeps: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Whether the base moves during execution (holonomic: whole-body SeqIK; the trajectory's
    /// states are then `[dx, dy, dheading, q1…q7]`, the base's move in θ0's base frame).
    #[arg(long, value_enum, default_value_t)]
    base_motion: super::BaseMotionArg,
    /// What the base is checked as: the column, or nothing (floating).
    #[arg(long, value_enum, default_value_t)]
    base_model: super::BaseModelArg,
    /// Write the decoded trajectory's 3D view here (`plan.glb`, `plan.html`; see it with `mpao
    /// view DIR`), feasible or not, when SeqIK decoded one.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The robot (a directory from `mpao robot import`; default: the built-in Panda).
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

/// The candidate `--plan` or `--base`, `--arm` and `--yaw` give for `object`, checked, and the
/// plan read from `--plan`.
fn candidate_of(
    args: &CheckArgs,
    object: &mpao_world::ArticulatedObject,
    dof: usize,
) -> Result<(Candidate, Option<PlanFile>)> {
    let given = args
        .plan
        .as_deref()
        .map(|p| PlanFile::read(p, dof).context("--plan"))
        .transpose()?;
    let candidate = match &given {
        Some(plan) => {
            let mut c = plan.candidate(object);
            if let Some(yaw) = args.yaw {
                c.yaw = yaw;
            }
            c.validate(dof).context("the candidate")?;
            c
        }
        None => {
            let text = args.base.as_deref().unwrap_or("");
            let n = if text.split(',').count() == 4 { 4 } else { 3 };
            let base = super::numbers(text, "--base", n)?;
            let arm = super::numbers(args.arm.as_deref().unwrap_or(""), "--arm", dof)?;
            candidate_from_base(object, &base, args.yaw, arm, dof).context("the candidate")?
        }
    };
    Ok((candidate, given))
}

/// Runs `mpao check`.
pub fn run(args: CheckArgs) -> Result<()> {
    let world = load_world(&args.world)
        .with_context(|| format!("loading the world in {}", args.world.display()))?;
    let Some((scene, index)) = world.object_index(&args.object) else {
        bail!(
            "--object {}: no such object in {}",
            args.object,
            args.world.display()
        );
    };
    let object = &scene.objects[index];
    let robot = args.robot.load()?;
    let chain = &robot.chain;
    let (candidate, given) = candidate_of(&args, object, chain.dof())?;
    let motion = given
        .as_ref()
        .map_or(args.base_motion.motion(), |p| p.base_motion);
    let state_dof = chain.dof() + if motion.is_fixed() { 0 } else { BASE_DOF };
    let trajectory = given
        .as_ref()
        .map(|p| p.flat_trajectory(state_dof).context("--plan"))
        .transpose()?;
    let settings = CheckSettings {
        substeps: args.seqik_substeps,
        base_motion: motion,
        base_model: args.base_model.model(),
    };
    let out = check_candidate(
        &robot,
        scene,
        index,
        &candidate,
        trajectory.as_deref(),
        settings,
    )?;
    let build = std::time::Duration::from_secs_f64(out.build_micros / 1e6);
    if let (Some(dir), false) = (&args.out, out.trajectory.is_empty()) {
        let verdict = if out.feasible {
            "feasible"
        } else {
            "infeasible"
        };
        let title = format!("mpao check: {} from θ0 ({verdict})", out.object);
        super::view::write_plan_view(
            dir,
            &robot,
            scene,
            index,
            mpao_view::drawn_plan::PlanToDraw {
                candidate: &candidate,
                trajectory: &out.trajectory,
                base_moves: out.base_motion == "holonomic",
                feasible: Some(out.feasible),
                title,
            },
        )?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print_human(&out, object.category.as_str(), &scene.id, build);
    }
    Ok(())
}

/// `mpao check`'s answer for people: the object, the verdict, the times.
fn print_human(out: &CheckOutput, category: &str, scene: &str, build: std::time::Duration) {
    println!(
        "object {} ({} in scene {}), base ({:.2}, {:.2}) at {:.2} m, yaw {:.2} rad",
        out.object, category, scene, out.base[0], out.base[1], out.base[2], out.yaw
    );
    match &out.failure {
        None => println!(
            "feasible: {} densified states, max deviation {:.4} m / {:.4} rad",
            out.densified_states,
            out.max_translation_deviation_m.unwrap_or(f64::NAN),
            out.max_rotation_deviation_rad.unwrap_or(f64::NAN)
        ),
        Some(f) => println!("infeasible: {f}"),
    }
    println!(
        "check {:.0} µs (scene collider built in {:.1} ms)",
        out.micros,
        build.as_secs_f64() * 1e3
    );
}
