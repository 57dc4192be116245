//! The worker pool: a bounded queue of decoded requests and a fixed number of threads, each with
//! its own network and detector (loaded once, when the service starts), so that requests never
//! pay for loading and never wait on each other's network.

use std::panic::AssertUnwindSafe;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use mpao_check::Robot;
use mpao_perceive::{DetectError, Detector};
use mpao_query::{detect_frame, plan_frame, FrameSettings, QueryError};
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_search::theta::ThetaSet;
use tokio::sync::oneshot;

use crate::request::{error_chain, ApiError, FrameRequest, PlanRequest};
use crate::ServeError;

/// What a worker does for one request.
#[derive(Debug)]
pub enum Job {
    /// `POST /v1/plan`.
    Plan(PlanRequest),
    /// `POST /v1/detect`.
    Detect(FrameRequest),
}

/// A job's answer: the JSON to send, or the error.
pub type Answer = Result<serde_json::Value, ApiError>;

/// A job and where its answer goes.
struct Task {
    job: Job,
    reply: oneshot::Sender<Answer>,
}

/// What every worker shares (read only).
pub struct Shared {
    /// The model's directory (each worker loads its network from it).
    pub model: ModelDir,
    /// The detector asked for.
    pub detector: String,
    /// The robot.
    pub robot: Robot,
    /// The Θ the model ranks.
    pub theta: ThetaSet,
}

/// The queue and the threads behind it.
pub struct Pool {
    sender: Mutex<Option<SyncSender<Task>>>,
    handles: Mutex<Vec<JoinHandle<()>>>,
}

/// One worker's own network and detector.
struct Worker {
    ranker: Ranker,
    detector: Detector,
    shared: Arc<Shared>,
}

impl Pool {
    /// Starts `workers` threads behind a queue of `queue` waiting requests; returns once every
    /// worker has loaded its network and detector, or with the first one's error.
    pub fn start(shared: Arc<Shared>, workers: usize, queue: usize) -> Result<Self, ServeError> {
        let (sender, receiver) = sync_channel::<Task>(queue);
        let receiver = Arc::new(Mutex::new(receiver));
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let mut handles = Vec::with_capacity(workers);
        for k in 0..workers {
            let (shared, receiver, ready) = (shared.clone(), receiver.clone(), ready_tx.clone());
            let handle = std::thread::Builder::new()
                .name(format!("mpao-worker-{k}"))
                .spawn(move || match Worker::load(shared) {
                    Ok(worker) => {
                        let _ = ready.send(Ok(()));
                        worker.serve(&receiver);
                    }
                    Err(e) => {
                        let _ = ready.send(Err(e));
                    }
                })
                .map_err(|e| ServeError::Runtime(format!("worker thread: {e}")))?;
            handles.push(handle);
        }
        drop(ready_tx);
        for _ in 0..workers {
            match ready_rx.recv() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => return Err(e),
                Err(_) => return Err(ServeError::Runtime("a worker stopped while loading".into())),
            }
        }
        Ok(Self {
            sender: Mutex::new(Some(sender)),
            handles: Mutex::new(handles),
        })
    }

    /// Queues `job`; a 503 when the queue is full or the service is stopping.
    pub fn submit(&self, job: Job) -> Result<oneshot::Receiver<Answer>, ApiError> {
        let (reply, answer) = oneshot::channel();
        let guard = self.sender.lock().unwrap_or_else(|p| p.into_inner());
        let Some(sender) = guard.as_ref() else {
            return Err(ApiError::new(503, "the service is stopping"));
        };
        match sender.try_send(Task { job, reply }) {
            Ok(()) => Ok(answer),
            Err(TrySendError::Full(_)) => Err(ApiError::new(
                503,
                "every worker is busy and the queue is full: retry later",
            )),
            Err(TrySendError::Disconnected(_)) => {
                Err(ApiError::new(503, "the service is stopping"))
            }
        }
    }

    /// Closes the queue, lets the workers finish what they hold, and waits for them.
    pub fn stop(&self) {
        self.sender.lock().unwrap_or_else(|p| p.into_inner()).take();
        let handles = std::mem::take(&mut *self.handles.lock().unwrap_or_else(|p| p.into_inner()));
        for h in handles {
            let _ = h.join();
        }
    }
}

impl Worker {
    /// Loads this worker's network and detector.
    fn load(shared: Arc<Shared>) -> Result<Self, ServeError> {
        let ranker = Ranker::open(&shared.model)?;
        let detector = Detector::open(&shared.detector).map_err(|e| ServeError::Detector {
            choice: shared.detector.clone(),
            source: Box::new(e),
        })?;
        Ok(Self {
            ranker,
            detector,
            shared,
        })
    }

    /// Answers tasks until the queue closes; a request whose client has gone is skipped, and a
    /// panic in one request answers 500 and leaves the worker serving.
    fn serve(self, receiver: &Mutex<Receiver<Task>>) {
        loop {
            let task = {
                let guard = receiver.lock().unwrap_or_else(|p| p.into_inner());
                guard.recv()
            };
            let Ok(task) = task else {
                return;
            };
            if task.reply.is_closed() {
                continue;
            }
            let answer = std::panic::catch_unwind(AssertUnwindSafe(|| self.run(task.job)))
                .unwrap_or_else(|_| Err(ApiError::new(500, "internal error while planning")));
            let _ = task.reply.send(answer);
        }
    }

    /// One job's answer.
    fn run(&self, job: Job) -> Answer {
        match job {
            Job::Plan(request) => self.plan(request),
            Job::Detect(request) => self.detect(request),
        }
    }

    /// `POST /v1/plan`: the frame planned as `mpao plan --rgbd` without `--world` plans it.
    fn plan(&self, request: PlanRequest) -> Answer {
        let (frame, max_tries) = request.split()?;
        let (files, pixel) = frame.decode()?;
        let run = plan_frame(
            &files,
            pixel,
            &self.shared.theta,
            &self.ranker,
            FrameSettings {
                detector: &self.detector,
                robot: &self.shared.robot,
                max_tries,
                base_support: true,
            },
        )
        .map_err(query_error)?;
        serde_json::to_value(&run.output).map_err(|e| ApiError::new(500, e.to_string()))
    }

    /// `POST /v1/detect`: the part under the pixel, as `mpao detect --json` prints it.
    fn detect(&self, request: FrameRequest) -> Answer {
        let (files, pixel) = request.decode()?;
        let detection = detect_frame(&files, pixel, &self.detector).map_err(query_error)?;
        serde_json::to_value(&detection).map_err(|e| ApiError::new(500, e.to_string()))
    }
}

/// A query's error as an answer: the request's fault (4xx) or the service's (500).
fn query_error(e: QueryError) -> ApiError {
    match e {
        QueryError::Detect(d) => detect_error(d),
        QueryError::NoTargetPixel => ApiError::bad_request(format!("pixel: {e}")),
        // Well-formed requests whose frame or target cannot be planned for.
        QueryError::NoDepth { .. }
        | QueryError::NoDepthNearTarget { .. }
        | QueryError::HandDoesNotFit(_) => ApiError::new(422, e.to_string()),
        other => ApiError::new(500, error_chain(&other)),
    }
}

/// A detection's failure: a pixel outside the image is a bad request; a frame with no part
/// under the pixel cannot be processed (422).
fn detect_error(e: DetectError) -> ApiError {
    match e {
        DetectError::PixelOutside { .. } => ApiError::bad_request(e.to_string()),
        other => ApiError::new(
            422,
            format!("detecting the target: {}", error_chain(&other)),
        ),
    }
}
