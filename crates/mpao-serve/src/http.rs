//! The routes and the connection loop: hyper serves each connection (HTTP/1.1, a bound on the
//! time to send the request head), axum routes, every body is bounded in size and time, every
//! request in time, and SIGTERM (or Ctrl-C) stops the accepting and drains what is in flight.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::Request;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use mpao_rank::run_setup::model_theta;
use tokio::sync::Semaphore;

use crate::request::{parse_body, ApiError, FrameRequest, PlanRequest};
use crate::workers::{Answer, Job, Pool, Shared};
use crate::{Limits, ServeConfig, ServeError};

/// What the handlers share.
struct App {
    pool: Pool,
    limits: Limits,
    health: serde_json::Value,
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::json!({"error": self.message, "status": self.status});
        (status, Json(body)).into_response()
    }
}

/// Loads the model, the detector and the robot once, listens on `config.address`, calls
/// `on_ready` with the bound address once requests can be served, and serves until SIGTERM or
/// Ctrl-C, after which it answers what is in flight and returns.
pub fn serve(config: ServeConfig, on_ready: impl FnOnce(SocketAddr)) -> Result<(), ServeError> {
    let limits = config.limits;
    check_limits(&limits)?;
    let theta = model_theta(None, &config.model, &config.robot)?.theta;
    let health = serde_json::json!({
        "status": "ok",
        "model": config.model.describe(),
        "model_hash": config.model.content_hash()?,
        "theta_hash": theta.hash(),
        "robot": config.robot.identity().name,
        "robot_hash": config.robot.hash(),
        "detector": config.detector,
        "workers": limits.workers,
        "queue": limits.queue,
        "max_body_bytes": limits.max_body,
        "request_time_limit_s": limits.request.as_secs_f64(),
    });
    let shared = Arc::new(Shared {
        model: config.model,
        detector: config.detector,
        robot: config.robot,
        theta,
    });
    let pool = Pool::start(shared, limits.workers, limits.queue)?;
    let app = Arc::new(App {
        pool,
        limits,
        health,
    });
    let listener =
        std::net::TcpListener::bind(config.address).map_err(|source| ServeError::Bind {
            address: config.address,
            source,
        })?;
    let address = listener.local_addr().map_err(|source| ServeError::Bind {
        address: config.address,
        source,
    })?;
    listener
        .set_nonblocking(true)
        .map_err(|e| ServeError::Runtime(e.to_string()))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| ServeError::Runtime(e.to_string()))?;
    let result = runtime.block_on(async {
        let listener = tokio::net::TcpListener::from_std(listener)
            .map_err(|e| ServeError::Runtime(e.to_string()))?;
        on_ready(address);
        accept_until_stopped(listener, app.clone()).await;
        Ok(())
    });
    app.pool.stop();
    result
}

/// Refuses bounds that would make the service unusable or unbounded.
fn check_limits(l: &Limits) -> Result<(), ServeError> {
    let problems = [
        (
            l.workers == 0 || l.workers > 256,
            format!("workers: {} is not in 1…256", l.workers),
        ),
        (
            l.queue > 100_000,
            format!("queue: {} is not in 0…100000", l.queue),
        ),
        (
            l.max_body == 0 || l.max_body > 256 * 1024 * 1024,
            format!("max body: {} bytes is not in 1 B…256 MiB", l.max_body),
        ),
        (
            l.request.is_zero() || l.request > Duration::from_secs(3600),
            format!("request time limit: {:?} is not in (0, 3600] s", l.request),
        ),
    ];
    match problems.into_iter().find(|(bad, _)| *bad) {
        Some((_, message)) => Err(ServeError::Limit(message)),
        None => Ok(()),
    }
}

/// The routes.
fn router(app: Arc<App>) -> Router {
    Router::new()
        .route("/v1/plan", post(plan))
        .route("/v1/detect", post(detect))
        .route("/v1/health", get(health))
        .fallback(not_found)
        .with_state(app)
}

/// Accepts connections until SIGTERM or Ctrl-C, then waits for those open to finish their
/// requests (at most the request time limit).
async fn accept_until_stopped(listener: tokio::net::TcpListener, app: Arc<App>) {
    let graceful = GracefulShutdown::new();
    let connections = Arc::new(Semaphore::new(app.limits.connections));
    let service = TowerToHyperService::new(router(app.clone()));
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(app.limits.receive)
        .max_buf_size(64 * 1024);
    let stop = stop_signal();
    tokio::pin!(stop);
    loop {
        tokio::select! {
            accepted = listener.accept() => {
                let Ok((stream, _)) = accepted else {
                    // Out of descriptors or a reset before accept: wait, then go on serving.
                    tokio::time::sleep(Duration::from_millis(10)).await;
                    continue;
                };
                let Ok(permit) = connections.clone().try_acquire_owned() else {
                    continue;
                };
                let connection = builder.serve_connection(TokioIo::new(stream), service.clone());
                let connection = graceful.watch(connection);
                tokio::spawn(async move {
                    let _ = connection.await;
                    drop(permit);
                });
            }
            () = &mut stop => break,
        }
    }
    drop(listener);
    let _ = tokio::time::timeout(app.limits.request, graceful.shutdown()).await;
}

/// Resolves on SIGTERM or Ctrl-C.
async fn stop_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = term.recv() => {}
                    _ = tokio::signal::ctrl_c() => {}
                }
            }
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// The body of `request`, within the size and time bounds: 413 when too large (at once when
/// its `Content-Length` says so), 408 when too slow.
async fn read_body(request: Request, limits: &Limits) -> Result<Bytes, ApiError> {
    let too_large = || {
        ApiError::new(
            413,
            format!("the request body is larger than {} bytes", limits.max_body),
        )
    };
    let declared = request
        .headers()
        .get(axum::http::header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limits.max_body as u64) {
        return Err(too_large());
    }
    let body = request.into_body();
    match tokio::time::timeout(limits.receive, axum::body::to_bytes(body, limits.max_body)).await {
        Err(_) => Err(ApiError::new(
            408,
            format!(
                "the request body did not arrive within {} s",
                limits.receive.as_secs_f64()
            ),
        )),
        Ok(Err(e)) => {
            let cause = e.into_inner();
            if cause.is::<http_body_util::LengthLimitError>() {
                Err(too_large())
            } else {
                Err(ApiError::bad_request(format!(
                    "reading the request body: {cause}"
                )))
            }
        }
        Ok(Ok(bytes)) => Ok(bytes),
    }
}

/// Queues `job` and waits for its answer within the request time limit.
async fn answer(app: &App, job: Job) -> Answer {
    let reply = app.pool.submit(job)?;
    match tokio::time::timeout(app.limits.request, reply).await {
        Err(_) => Err(ApiError::new(
            503,
            format!(
                "the request took longer than the service's limit of {} s",
                app.limits.request.as_secs_f64()
            ),
        )),
        Ok(Err(_)) => Err(ApiError::new(500, "the worker stopped before answering")),
        Ok(Ok(answer)) => answer,
    }
}

/// `POST /v1/plan`.
async fn plan(
    State(app): State<Arc<App>>,
    request: Request,
) -> Result<Json<serde_json::Value>, ApiError> {
    let bytes = read_body(request, &app.limits).await?;
    let request: PlanRequest = parse_body(&bytes)?;
    answer(&app, Job::Plan(request)).await.map(Json)
}

/// `POST /v1/detect`.
async fn detect(
    State(app): State<Arc<App>>,
    request: Request,
) -> Result<Json<serde_json::Value>, ApiError> {
    let bytes = read_body(request, &app.limits).await?;
    let request: FrameRequest = parse_body(&bytes)?;
    answer(&app, Job::Detect(request)).await.map(Json)
}

/// `GET /v1/health`: the model, the robot, the detector and their hashes.
async fn health(State(app): State<Arc<App>>) -> Json<serde_json::Value> {
    Json(app.health.clone())
}

/// Any other path (its body read first, within the bounds, so the client sees the answer
/// rather than a connection reset mid-upload).
async fn not_found(State(app): State<Arc<App>>, request: Request) -> ApiError {
    let _ = read_body(request, &app.limits).await;
    ApiError::new(
        404,
        "no such route: the service answers POST /v1/plan, POST /v1/detect and GET /v1/health",
    )
}
