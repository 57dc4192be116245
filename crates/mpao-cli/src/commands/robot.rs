//! `mpao robot fk|ik`: kinematics queries as JSON lines on stdin/stdout (`mpao robot import` is
//! in `robot_import`).

use std::io::{BufRead, Write};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use mpao_decode::{IkParams, IkSolver};
use mpao_robot::pose::rotation_rows;
use mpao_robot::KinematicsData;
use rand::SeedableRng;
use serde::Serialize;

use crate::robot_arg::RobotArgs;
use mpao_decode::json_fields::{parse_line, JsonObject};

/// `mpao robot` subcommands.
#[derive(Subcommand, Debug)]
pub enum RobotCommand {
    /// Forward kinematics: `{"q":[…]}` per line in, the link's pose per line out.
    Fk(FkArgs),
    /// Inverse kinematics: `{"translation":[…],"rotation":[[…]×3],"q_seed":[…]?}` per line in
    /// (lines of `robot fk`'s output are accepted: their `q` is not used as a seed).
    Ik(IkArgs),
    /// Make a robot directory from a URDF: spheres fitted to its collision geometry, the
    /// self-collision pairs, grasp links, base footprint and mount heights.
    Import(super::robot_import::ImportArgs),
    /// Write the built-in Panda's robot directory (to start another robot's description from).
    Export(ExportArgs),
}

/// Arguments of `mpao robot export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Robot directory to write (robot.json, robot.urdf).
    #[arg(long)]
    out: std::path::PathBuf,
}

/// Arguments of `mpao robot fk`.
#[derive(Args, Debug)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
}

/// Arguments of `mpao robot ik`.
#[derive(Args, Debug)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Seed of the random restarts (each line uses its own stream derived from it).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Random restarts after the first attempt fails.
    #[arg(long, default_value_t = 100, value_parser = super::count_in(0, 100_000))]
    restarts: usize,
    /// Position tolerance (m).
    #[arg(long, default_value_t = 1e-5, value_parser = super::finite_in(1e-12, 1.0))]
    position_tolerance: f64,
    /// Rotation tolerance (rad).
    #[arg(long, default_value_t = 1e-5, value_parser = super::finite_in(1e-12, 1.0))]
    rotation_tolerance: f64,
    /// Iteration cap per attempt.
    #[arg(long, default_value_t = 60, value_parser = super::count_in(1, 100_000))]
    max_iterations: usize,
}

#[derive(Serialize)]
struct FkOutput<'a> {
    q: &'a [f64],
    link: &'a str,
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct IkOutput<'a> {
    q: Option<&'a [f64]>,
    converged: bool,
    position_error_m: f64,
    rotation_error_rad: f64,
    iterations: usize,
    restarts: usize,
    micros: f64,
    failure: Option<&'static str>,
}

/// Runs a `mpao robot` subcommand.
pub fn run(command: RobotCommand) -> Result<()> {
    match command {
        RobotCommand::Fk(args) => fk(args),
        RobotCommand::Ik(args) => ik(args),
        RobotCommand::Import(args) => super::robot_import::run(args),
        RobotCommand::Export(args) => {
            let panda = mpao_check::Robot::panda()?;
            panda
                .write(&args.out)
                .with_context(|| format!("--out {}", args.out.display()))?;
            println!("{}", args.out.display());
            Ok(())
        }
    }
}

fn for_each_input_line(
    mut handle: impl FnMut(usize, &serde_json::Value) -> Result<()>,
) -> Result<()> {
    let stdin = std::io::stdin();
    for (i, line) in stdin.lock().lines().enumerate() {
        let line_number = i + 1;
        let line = line.with_context(|| format!("reading stdin line {line_number}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let value = parse_line(&line, line_number)?;
        handle(line_number, &value)?;
    }
    Ok(())
}

fn fk(args: FkArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let mut data = KinematicsData::new(&chain);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for_each_input_line(|line, value| {
        let obj = JsonObject::new(value, format!("stdin line {line}"))?;
        obj.only(&["q"])?;
        let q = obj.numbers("q", Some(chain.dof()))?;
        chain.forward_kinematics(&mut data, &q);
        let tip = data.tip();
        let record = FkOutput {
            q: &q,
            link: &chain.tip_link,
            translation: tip.translation.vector.into(),
            rotation: rotation_rows(tip),
        };
        serde_json::to_writer(&mut out, &record)?;
        writeln!(out)?;
        Ok(())
    })?;
    out.flush()?;
    Ok(())
}

fn ik(args: IkArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let params = IkParams {
        position_tolerance: args.position_tolerance,
        rotation_tolerance: args.rotation_tolerance,
        max_iterations: args.max_iterations,
        restarts: args.restarts,
        ..IkParams::default()
    };
    let mut solver = IkSolver::new(&chain, params);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for_each_input_line(|line, value| {
        let obj = JsonObject::new(value, format!("stdin line {line}"))?;
        // A line of `mpao robot fk`'s output is a target too: its `q` is not a seed, and its
        // `link` must be the link solved for.
        obj.only(&["translation", "rotation", "q_seed", "q", "link"])?;
        if let Some(link) = obj.get("link") {
            if link.as_str() != Some(chain.tip_link.as_str()) {
                return Err(obj
                    .error(
                        "link",
                        format!(
                            "{link} is not the link solved for ({}; see --link)",
                            chain.tip_link
                        ),
                    )
                    .into());
            }
        }
        let target = obj.pose()?;
        let seed = match obj.get("q_seed") {
            Some(_) => Some(obj.numbers("q_seed", Some(chain.dof()))?),
            None => None,
        };
        // Each line gets its own random stream, so a line's answer does not depend on the others.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
            args.seed ^ (line as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        let start = std::time::Instant::now();
        let report = match &seed {
            Some(q) => solver.solve(&target, q, &mut rng),
            None => solver.solve_cold(&target, &mut rng),
        };
        let micros = start.elapsed().as_secs_f64() * 1e6;
        let record = IkOutput {
            q: report.converged().then_some(solver.solution()),
            converged: report.converged(),
            position_error_m: report.position_error,
            rotation_error_rad: report.rotation_error,
            iterations: report.iterations,
            restarts: report.restarts,
            micros,
            failure: report.failure.map(|f| f.as_str()),
        };
        serde_json::to_writer(&mut out, &record)?;
        writeln!(out)?;
        Ok(())
    })?;
    out.flush()?;
    Ok(())
}
