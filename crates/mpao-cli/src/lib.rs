//! The `mpao` command line as a library: [`run_with_args`] parses flags, calls one library
//! operation and prints. The binary (`main.rs`) and the Python package's `mpao` command both run it.
//!
//! It is a thin layer of argument parsing and JSON glue over the library crates.

mod commands;
mod robot_arg;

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
    /// Robots: forward and inverse kinematics as JSON lines, and robot directories made from a
    /// URDF (import).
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
    /// The articulated part under a pixel of an RGB-D frame (`detect eval`: against a world).
    Detect(commands::detect::DetectArgs),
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
    /// MPAO as an HTTP JSON service on 127.0.0.1: camera frames in, plans out (`POST /v1/plan`).
    Serve(commands::serve::ServeArgs),
    /// Serve an output directory's 3D plan view (plan.html) on 127.0.0.1 and print its URL.
    View(commands::view::ViewArgs),
    /// Run the main job on the built-in problems and print the result.
    Demo(commands::demo::DemoArgs),
}

/// Exit status of a Unix tool killed by SIGPIPE (128 + 13): what `mpao … | head` ends with.
const BROKEN_PIPE_STATUS: i32 = 141;

/// Whether `err`'s chain holds a write to a closed pipe.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    let broken = Some(std::io::ErrorKind::BrokenPipe);
    err.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().map(|e| e.kind()) == broken
            || cause
                .downcast_ref::<serde_json::Error>()
                .and_then(|e| e.io_error_kind())
                == broken
    })
}

/// Ends the process quietly with [`BROKEN_PIPE_STATUS`] when `print!` panics on a closed stdout.
/// Rust ignores SIGPIPE, so `print!` panics where a C tool would die of the signal; restoring the
/// signal's default needs `unsafe` libc calls, which this crate forbids.
fn end_quietly_on_broken_pipe() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(BROKEN_PIPE_STATUS);
        }
        default_hook(info);
    }));
}

/// Runs the `mpao` command line `args` (the program name first, as `std::env::args_os` gives it)
/// and returns its exit status: 0, 2 after an error (printed to stderr), or 141 when stdout
/// closed early. `--help`, `--version` and flag errors print and end the process, as clap does.
pub fn run_with_args<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    end_quietly_on_broken_pipe();
    let cli = Cli::parse_from(args);
    let result = match cli.command {
        Command::Robot { command } => commands::robot::run(command),
        Command::Seqik(args) => commands::seqik::run(args),
        Command::World { command } => commands::world::run(command),
        Command::Render(args) => commands::render::run(args),
        Command::Annotate { command } => commands::annotate::run(command),
        Command::Detect(args) => commands::detect::run(args),
        Command::Check(args) => commands::check::run(args),
        Command::Theta { command } => commands::search::run_theta(command),
        Command::Search(args) => commands::search::run_search(args),
        Command::Label(args) => commands::label::run(args),
        Command::Baseline { command } => commands::baseline::run(command),
        Command::Demo(args) => commands::demo::run(args),
        Command::Train(args) => commands::train::run(args),
        Command::Plan(args) => commands::plan::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Serve(args) => commands::serve::run(args),
        Command::View(args) => commands::view::run(args),
    };
    match result {
        Ok(()) => 0,
        Err(err) if is_broken_pipe(&err) => BROKEN_PIPE_STATUS as u8,
        Err(err) => {
            eprintln!("error: {err:#}");
            2
        }
    }
}
