//! mpao as a service a robot calls: an HTTP JSON server that loads the model, the detector and
//! the robot once and plans from camera frames (`POST /v1/plan`), detects parts in them
//! (`POST /v1/detect`) and says what it serves (`GET /v1/health`).
//!
//! - [`request`]: the requests' JSON, decoded and checked into a frame, and the errors they get;
//! - [`workers`]: the bounded queue and the worker threads, each holding its own network;
//! - [`http`]: the routes, the bounded body and time, the connection loop and the drain on
//!   SIGTERM.
//!
//! Every bound is in [`Limits`]: the body, the time a client may take to send its request, the
//! time a request may take in all, the queue, the connections, the workers.

pub mod http;
pub mod request;
pub mod workers;

use std::net::SocketAddr;
use std::time::Duration;

pub use http::serve;

/// The bounds the service keeps.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Largest request body (bytes).
    pub max_body: usize,
    /// How long a client may take to send its request head and body.
    pub receive: Duration,
    /// How long a request may take in all, queue wait and work included.
    pub request: Duration,
    /// Requests waiting for a worker beyond those being worked on; more get 503.
    pub queue: usize,
    /// Open connections; more are closed on accept.
    pub connections: usize,
    /// Worker threads, each with its own network and detector.
    pub workers: usize,
}

impl Default for Limits {
    /// 32 MB bodies, 10 s to send them, 30 s in all, 64 queued, 256 connections, one worker per
    /// core.
    fn default() -> Self {
        Self {
            max_body: 32 * 1024 * 1024,
            receive: Duration::from_secs(10),
            request: Duration::from_secs(30),
            queue: 64,
            connections: 256,
            workers: std::thread::available_parallelism().map_or(1, usize::from),
        }
    }
}

/// What the service loads once and serves.
pub struct ServeConfig {
    /// Where it listens.
    pub address: SocketAddr,
    /// The ranking model.
    pub model: mpao_rank::model_dir::ModelDir,
    /// The detector: `geometric` or a directory from `mpao detect train`.
    pub detector: String,
    /// The robot.
    pub robot: mpao_check::Robot,
    /// Its bounds.
    pub limits: Limits,
}

/// Why the service could not start or stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The address could not be bound.
    #[error("binding {address}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// Why not.
        #[source]
        source: std::io::Error,
    },
    /// The model could not be loaded or does not fit the robot.
    #[error("loading the model")]
    Model(#[source] Box<mpao_rank::RankError>),
    /// The model's Θ or robot does not fit.
    #[error("choosing Θ")]
    Setup(#[source] Box<mpao_rank::run_setup::SetupError>),
    /// The detector could not be opened.
    #[error("opening the detector {choice:?} (`geometric`, or a directory from `mpao detect train --out DET`)")]
    Detector {
        /// What was asked for.
        choice: String,
        /// Why not.
        #[source]
        source: Box<mpao_perceive::learned::LearnError>,
    },
    /// A bound is out of its range.
    #[error("{0}")]
    Limit(String),
    /// The runtime could not start, or a worker could not.
    #[error("starting the service: {0}")]
    Runtime(String),
}

impl From<mpao_rank::run_setup::SetupError> for ServeError {
    fn from(e: mpao_rank::run_setup::SetupError) -> Self {
        Self::Setup(Box::new(e))
    }
}

impl From<mpao_rank::RankError> for ServeError {
    fn from(e: mpao_rank::RankError) -> Self {
        Self::Model(Box::new(e))
    }
}
