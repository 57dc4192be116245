//! `mpao`: predict motion plans for a mobile manipulator to articulate everyday objects.
//!
//! The binary is a thin layer of argument parsing and JSON glue over the library crates.

mod commands;
mod json_input;
mod robot_arg;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Command-line interface of mpao.
#[derive(Parser, Debug)]
#[command(
    name = "mpao",
    version,
    about = "Motion plans to articulate everyday objects (SeqIK+θ0, ArtObjSim, MPAO)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Robot kinematics as JSON lines: forward kinematics and inverse kinematics.
    Robot {
        #[command(subcommand)]
        command: commands::robot::RobotCommand,
    },
    /// Decode one SeqIK problem (θ0, waypoints, task path) read as JSON from stdin.
    Seqik(commands::seqik::SeqikArgs),
    /// ArtObjSim worlds: generate, Table I statistics, overview pictures.
    World {
        #[command(subcommand)]
        command: commands::world::WorldCommand,
    },
    /// Render RGB-D views of one object (RGB with the target marker, depth, ids, camera JSON).
    Render(commands::render::RenderArgs),
    /// Annotations: lift a 2D annotation to a 3D articulated object with a view's depth.
    Annotate {
        #[command(subcommand)]
        command: commands::annotate::AnnotateCommand,
    },
    /// Run the paper's feasibility check on one candidate θ0 for one object.
    Check(commands::check::CheckArgs),
    /// The candidate set Θ: choose its arm configurations.
    Theta {
        #[command(subcommand)]
        command: commands::search::ThetaCommand,
    },
    /// Full-information search over Θ per object: Table II and Fig. 5.
    Search(commands::search::SearchArgs),
    /// Label every candidate of every object (resumable, shardable); `label merge` combines.
    Label(commands::label::LabelArgs),
    /// Train MPAO's ranking network on a label dataset (resumable).
    Train(commands::train::TrainArgs),
    /// One MPAO query: rank Θ from a view, decode in order, return the first plan that passes.
    Plan(commands::plan::PlanArgs),
    /// MPAO and its baselines on a split: success vs number of tries (Fig. 6).
    Eval(commands::eval::EvalArgs),
    /// Planning baselines on a split (RRT-Connect), rows beside Table II.
    Baseline {
        #[command(subcommand)]
        command: commands::baseline::BaselineCommand,
    },
    /// Run the main job on the built-in problems and print the result.
    Demo(commands::demo::DemoArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Robot { command } => commands::robot::run(command),
        Command::Seqik(args) => commands::seqik::run(args),
        Command::World { command } => commands::world::run(command),
        Command::Render(args) => commands::render::run(args),
        Command::Annotate { command } => commands::annotate::run(command),
        Command::Check(args) => commands::check::run(args),
        Command::Theta { command } => commands::search::run_theta(command),
        Command::Search(args) => commands::search::run_search(args),
        Command::Label(args) => commands::label::run(args),
        Command::Baseline { command } => commands::baseline::run(command),
        Command::Demo(args) => commands::demo::run(args),
        Command::Train(args) => commands::train::run(args),
        Command::Plan(args) => commands::plan::run(args),
        Command::Eval(args) => commands::eval::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
