//! `mpao seqik < problem.json`: decode θ0 along waypoints and check the plan against its path.
//! The problem document's form is `mpao_decode::problem_json`'s (lengths in metres, angles in
//! radians, poses in the robot base frame).

use std::io::Read;

use anyhow::{Context, Result};
use clap::Args;
use mpao_check::report::decode_and_report;
use mpao_decode::problem_json::parse_problem;

use crate::robot_arg::RobotArgs;

/// Arguments of `mpao seqik`.
#[derive(Args, Debug)]
pub struct SeqikArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Whether the base moves during execution (holonomic: whole-body SeqIK; each state of the
    /// trajectory is then `[dx, dy, dheading, q1…qn]`, the base's move in θ0's base frame, and
    /// the metric bounds the base's steps by 0.01 m / 0.01 rad as it bounds the joints').
    #[arg(long, value_enum, default_value_t)]
    base_motion: super::BaseMotionArg,
}

/// Runs `mpao seqik`.
pub fn run(args: SeqikArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .context("reading the problem from stdin")?;
    let value: serde_json::Value =
        serde_json::from_str(&text).context("stdin: the problem is not valid JSON")?;
    let problem = parse_problem(&value, chain.dof())?;
    let whole_body = args
        .robot
        .load_whole_body(args.base_motion.motion(), &chain)?;
    let output = decode_and_report(&chain, whole_body.as_ref(), &problem);
    println!("{}", serde_json::to_string(&output)?);
    Ok(())
}
