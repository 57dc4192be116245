//! `mpao serve`: MPAO as an HTTP JSON service (`mpao_serve`): the model, the detector and the
//! robot loaded once, camera frames planned on request.

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Args;
use mpao_rank::model_dir::ModelDir;
use mpao_serve::{Limits, ServeConfig};

/// Arguments of `mpao serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Address to listen on (loopback unless told otherwise; `0.0.0.0` listens on every interface).
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    bind: IpAddr,
    /// Port (0: any free port, printed when ready).
    #[arg(long, default_value_t = 8700)]
    port: u16,
    /// Trained model directory (default: the model that ships with mpao).
    #[arg(long)]
    model: Option<PathBuf>,
    /// The detector: `geometric` or a directory from `mpao detect train`.
    #[arg(long, value_name = "DET|geometric", default_value = "geometric")]
    detector: String,
    /// Worker threads, each with its own network and detector (default: the cores).
    #[arg(long, value_parser = super::count_in(1, 256))]
    workers: Option<usize>,
    /// Requests that may wait for a worker; more get 503.
    #[arg(long, default_value_t = 64, value_parser = super::count_in(0, 100_000))]
    queue: usize,
    /// Longest a request may take in all, queue wait included (s); longer ones get 503.
    #[arg(long, default_value_t = 30, value_parser = super::count_in(1, 3600))]
    request_timeout: usize,
    /// Longest a client may take to send its request head and body (s); slower ones get 408 or
    /// are disconnected.
    #[arg(long, default_value_t = 10, value_parser = super::count_in(1, 600))]
    receive_timeout: usize,
    /// The robot (a directory from `mpao robot import`; default: the built-in Panda).
    #[command(flatten)]
    robot: crate::robot_arg::RobotDirArg,
}

/// Runs `mpao serve` until SIGTERM or Ctrl-C.
pub fn run(args: ServeArgs) -> Result<()> {
    let start = Instant::now();
    let defaults = Limits::default();
    let limits = Limits {
        workers: args.workers.unwrap_or(defaults.workers),
        queue: args.queue,
        request: Duration::from_secs(args.request_timeout as u64),
        receive: Duration::from_secs(args.receive_timeout as u64),
        ..defaults
    };
    let model = ModelDir::or_shipped(args.model.as_deref());
    let described = model.describe();
    let config = ServeConfig {
        address: SocketAddr::new(args.bind, args.port),
        model,
        detector: args.detector.clone(),
        robot: args.robot.load()?,
        limits,
    };
    mpao_serve::serve(config, |address| {
        println!(
            "mpao serve: listening on http://{address} ({described}, detector {}, {} workers, ready in {:.2} s); POST /v1/plan, POST /v1/detect, GET /v1/health; SIGTERM or Ctrl-C stops it",
            args.detector,
            limits.workers,
            start.elapsed().as_secs_f64()
        );
        let _ = std::io::stdout().flush();
    })
    .context("mpao serve")?;
    eprintln!("mpao serve: stopped");
    Ok(())
}
