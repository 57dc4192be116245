//! `mpao serve` and `mpao plan --rgbd` without a world, end to end: frames rendered from the
//! `paper` world's test split planned from the CLI, from the service and with the world, the
//! same plans and the same verdicts; every bad request of the corpus (`corpus/requests.json`)
//! answered with its status and message while the service goes on; a load of 2000 plans from
//! 8 clients, then 504 more beside a client sending garbage; slow clients; SIGTERM during a
//! request.

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use common::{frame_request, mpao, ok, s, Server};

/// Frames of the `paper` world's test split, rendered once per test binary, without ids files
/// (a camera gives none).
struct Frames {
    world: PathBuf,
    /// Object id and frame prefix, four of each articulation type.
    frames: Vec<(String, PathBuf)>,
}

fn frames() -> &'static Frames {
    static FRAMES: OnceLock<Frames> = OnceLock::new();
    FRAMES.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("serve_cli");
        let _ = std::fs::remove_dir_all(&dir);
        let world = dir.join("world");
        ok(&mpao(&[
            "world",
            "generate",
            "--preset",
            "paper",
            "--seed",
            "0",
            "--out",
            s(&world),
        ]));
        let mut picked: Vec<(String, String)> = Vec::new();
        let mut scenes: Vec<_> = std::fs::read_dir(world.join("scenes"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        scenes.sort();
        for scene in scenes {
            let text = std::fs::read_to_string(scene.join("scene.json")).unwrap();
            let scene: serde_json::Value = serde_json::from_str(&text).unwrap();
            if scene["split"] != "test" {
                continue;
            }
            for o in scene["objects"].as_array().unwrap() {
                let kind = o["articulation"].as_str().unwrap().to_string();
                if picked.iter().filter(|(_, k)| *k == kind).count() < 4 {
                    picked.push((o["id"].as_str().unwrap().to_string(), kind));
                }
            }
        }
        let out = dir.join("frames");
        let frames = picked
            .into_iter()
            .map(|(id, _)| {
                ok(&mpao(&[
                    "render",
                    "--world",
                    s(&world),
                    "--object",
                    &id,
                    "--views",
                    "1",
                    "--out",
                    s(&out),
                ]));
                let prefix = out.join(format!("{id}_view0"));
                std::fs::remove_file(format!("{}_ids.png", prefix.display())).unwrap();
                (id, prefix)
            })
            .collect();
        Frames { world, frames }
    })
}

/// What must agree between two plans of one frame.
fn plan_key(v: &serde_json::Value) -> serde_json::Value {
    serde_json::json!([
        v["found"],
        v["tries"],
        v["candidate_index"],
        v["base"],
        v["arm"],
        v["trajectory"]
    ])
}

#[test]
fn a_frame_plans_the_same_from_the_cli_the_service_and_with_the_world_and_is_judged_alike() {
    let f = frames();
    let server = Server::start(&["--workers", "2"]);
    let (mut planned, mut judged_feasible) = (0, 0);
    for (id, prefix) in &f.frames {
        let cli = mpao(&[
            "plan",
            "--rgbd",
            s(prefix),
            "--detect",
            "geometric",
            "--json",
        ]);
        let with_world = mpao(&[
            "plan",
            "--world",
            s(&f.world),
            "--object",
            id,
            "--rgbd",
            s(prefix),
            "--detect",
            "geometric",
            "--json",
        ]);
        let (status, served) = server.post("/v1/plan", &frame_request(prefix).to_string());
        if !cli.status.success() {
            // Nothing detected: the same for all three.
            assert!(
                !with_world.status.success(),
                "{id}: detected with the world only"
            );
            assert_eq!(status, 422, "{id}: {served}");
            continue;
        }
        let cli: serde_json::Value = serde_json::from_slice(&cli.stdout).unwrap();
        let world: serde_json::Value = serde_json::from_str(&ok(&with_world)).unwrap();
        assert_eq!(status, 200, "{id}: {served}");
        assert_eq!(cli["frame"], "camera floor frame");
        assert_eq!(
            plan_key(&cli),
            plan_key(&served),
            "{id}: CLI and service differ"
        );
        assert_eq!(
            plan_key(&cli),
            plan_key(&world),
            "{id}: without and with the world differ"
        );
        assert_eq!(cli["detection"], served["detection"], "{id}");
        assert!(
            cli.get("full_check_feasible").is_none(),
            "{id}: a frame plan is not judged"
        );
        if cli["found"] != true {
            continue;
        }
        planned += 1;
        let plan_file = prefix.with_extension("plan.json");
        std::fs::write(&plan_file, served.to_string()).unwrap();
        let check: serde_json::Value = serde_json::from_str(&ok(&mpao(&[
            "check",
            "--world",
            s(&f.world),
            "--object",
            id,
            "--plan",
            s(&plan_file),
            "--json",
        ])))
        .unwrap();
        assert_eq!(
            check["feasible"], world["full_check_feasible"],
            "{id}: mpao check and the query's judge differ"
        );
        judged_feasible += usize::from(check["feasible"] == true);
    }
    assert!(
        planned >= 3,
        "only {planned} of {} frames planned",
        f.frames.len()
    );
    eprintln!(
        "{planned} of {} frames planned, {judged_feasible} judged feasible in the world",
        f.frames.len()
    );
}

#[test]
fn health_names_the_model_the_robot_and_their_hashes() {
    let server = Server::start(&["--workers", "1"]);
    let (status, text) = server.get("/v1/health");
    assert_eq!(status, 200, "{text}");
    let health: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(health["robot"], "panda");
    assert_eq!(health["detector"], "geometric");
    assert_eq!(health["workers"], 1);
    for key in ["model_hash", "robot_hash", "theta_hash"] {
        let h = health[key].as_str().unwrap();
        assert!(h.starts_with("fnv1a64:") && h.len() == 24, "{key}: {h}");
    }
    assert!(health["model"].as_str().unwrap().contains("shipped"));
}

/// One case of `corpus/requests.json`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RequestCase {
    name: String,
    #[allow(dead_code)]
    why: String,
    #[serde(default)]
    route: Option<String>,
    #[serde(default)]
    raw: Option<String>,
    #[serde(default)]
    edits: Vec<serde_json::Value>,
    status: u16,
    error: Vec<String>,
}

/// A PNG of `w` × `h` pixels: 8-bit grey, or 16-bit zeros.
fn png(w: u32, h: u32, sixteen_bit: bool) -> String {
    use base64::Engine;
    let mut bytes = std::io::Cursor::new(Vec::new());
    if sixteen_bit {
        image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(w, h)
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
    } else {
        image::GrayImage::from_pixel(w, h, image::Luma([90]))
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
    }
    base64::engine::general_purpose::STANDARD.encode(bytes.into_inner())
}

/// The body of `case`: the good request with its edits applied.
fn body_of(case: &RequestCase, good: &serde_json::Value) -> String {
    if let Some(raw) = &case.raw {
        return raw.clone();
    }
    let mut body = good.clone();
    let mut raw = None;
    for edit in &case.edits {
        let pointer = edit["pointer"].as_str().unwrap();
        let (parent, key) = pointer.rsplit_once('/').unwrap();
        let target = body.pointer_mut(parent).unwrap();
        let current = target.get(key).cloned().or_else(|| {
            key.parse::<usize>()
                .ok()
                .and_then(|i| target.get(i).cloned())
        });
        let new = if edit["remove"] == true {
            target.as_object_mut().unwrap().remove(key);
            continue;
        } else if let Some(n) = edit["truncate"].as_u64() {
            serde_json::json!(current.unwrap().as_str().unwrap()[..n as usize])
        } else if let Some(n) = edit["repeat"].as_u64() {
            serde_json::json!("A".repeat(n as usize))
        } else if let Some(from) = edit["copy_from"].as_str() {
            good.pointer(from).unwrap().clone()
        } else if edit["luma8"] == true {
            serde_json::json!(png(320, 240, false))
        } else if edit["blank16"] == true {
            serde_json::json!(png(320, 240, true))
        } else if let Some(text) = edit["raw"].as_str() {
            raw = Some(text.to_string());
            serde_json::json!("__RAW__")
        } else {
            edit["value"].clone()
        };
        match target {
            serde_json::Value::Array(a) => a[key.parse::<usize>().unwrap()] = new,
            serde_json::Value::Object(o) => {
                o.insert(key.to_string(), new);
            }
            _ => panic!("{}: {pointer} is not in an array or object", case.name),
        }
    }
    let text = body.to_string();
    match raw {
        Some(r) => text.replace("\"__RAW__\"", &r),
        None => text,
    }
}

/// The frame every request case edits: the first one that plans.
fn good_frame() -> &'static Path {
    &frames().frames[0].1
}

#[test]
fn every_bad_request_gets_its_status_and_message_and_the_service_goes_on() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/requests.json"),
    )
    .unwrap();
    let cases: Vec<RequestCase> = serde_json::from_str(&text).unwrap();
    let server = Server::start(&["--workers", "1"]);
    let good = frame_request(good_frame());
    for case in &cases {
        let route = case.route.as_deref().unwrap_or("/v1/plan");
        let body = body_of(case, &good);
        let (status, answer) = if body.len() > 32 * 1024 * 1024 {
            // Refused from its Content-Length before the body is sent: a client that keeps
            // sending it into a closed connection sees a reset instead of the answer.
            head_only(server.port, route, body.len())
        } else {
            server.post(route, &body)
        };
        assert_eq!(status, case.status, "{}: {answer}", case.name);
        let message = answer["error"].as_str().unwrap_or_default();
        for word in &case.error {
            assert!(
                message.contains(word.as_str()),
                "{}: {message:?} lacks {word:?}",
                case.name
            );
        }
        let (status, answer) = server.post("/v1/plan", &good.to_string());
        assert_eq!(status, 200, "after {}: {answer}", case.name);
    }
}

/// Sends only the head of a POST of `length` bytes and returns the answer's status and JSON.
fn head_only(port: u16, route: &str, length: usize) -> (u16, serde_json::Value) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let head = format!("POST {route} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {length}\r\n\r\n");
    stream.write_all(head.as_bytes()).unwrap();
    let mut answer = Vec::new();
    let _ = stream.read_to_end(&mut answer);
    let text = String::from_utf8_lossy(&answer);
    let status = text.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0);
    let json = text.split("\r\n\r\n").nth(1).unwrap_or("null");
    (
        status,
        serde_json::from_str(json).unwrap_or(serde_json::Value::Null),
    )
}

/// `q` of sorted `values`.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Sends garbage on fresh connections until `stop`, counting the answers that were 4xx.
fn send_garbage(port: u16, stop: &std::sync::atomic::AtomicBool) -> usize {
    let garbage: [&[u8]; 4] = [
        b"\x00\xff\x13GARBAGE\r\n\r\n",
        b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Length: 9\r\n\r\n{\"rgb_png",
        b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nConnection: close\r\n\r\nhello",
        b"GET /../../etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
    ];
    let mut refused = 0;
    let mut k = 0;
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        let Ok(mut stream) = TcpStream::connect(("127.0.0.1", port)) else {
            continue;
        };
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        let _ = stream.write_all(garbage[k % garbage.len()]);
        let _ = stream.shutdown(std::net::Shutdown::Write);
        let mut answer = String::new();
        let _ = stream.read_to_string(&mut answer);
        refused += usize::from(answer.starts_with("HTTP/1.1 4"));
        k += 1;
        std::thread::sleep(Duration::from_millis(5));
    }
    refused
}

/// What a load of `n` plans from `clients` clients measured.
struct Load {
    seconds: f64,
    sorted_latencies: Vec<f64>,
    garbage_refused: usize,
}

/// Sends `n` plan requests of `body` from `clients` clients at once, each waiting for its answer
/// before the next; with `garbage`, one more client sends garbage meanwhile. Every plan must
/// succeed.
fn load(server: &Server, body: &str, n: usize, clients: usize, garbage: bool) -> Load {
    let stop = std::sync::atomic::AtomicBool::new(false);
    let start = Instant::now();
    let (sorted_latencies, garbage_refused) = std::thread::scope(|scope| {
        let sender = garbage.then(|| scope.spawn(|| send_garbage(server.port, &stop)));
        let workers: Vec<_> = (0..clients)
            .map(|_| {
                scope.spawn(|| {
                    (0..n / clients)
                        .map(|_| {
                            let t = Instant::now();
                            let (status, answer) = server.post("/v1/plan", body);
                            assert_eq!(status, 200, "{answer}");
                            t.elapsed().as_secs_f64()
                        })
                        .collect::<Vec<f64>>()
                })
            })
            .collect();
        let mut all: Vec<f64> = workers
            .into_iter()
            .flat_map(|c| c.join().unwrap())
            .collect();
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        all.sort_by(f64::total_cmp);
        (all, sender.map_or(0, |g| g.join().unwrap()))
    });
    Load {
        seconds: start.elapsed().as_secs_f64(),
        sorted_latencies,
        garbage_refused,
    }
}

impl Load {
    /// One line of figures.
    fn report(&self, what: &str) -> String {
        let n = self.sorted_latencies.len();
        format!(
            "{what}: {n} plans in {:.1} s ({:.1} plans/s), p50 {:.1} ms, p99 {:.1} ms, {} garbage requests refused",
            self.seconds,
            n as f64 / self.seconds,
            1e3 * quantile(&self.sorted_latencies, 0.5),
            1e3 * quantile(&self.sorted_latencies, 0.99),
            self.garbage_refused
        )
    }
}

#[test]
fn two_thousand_plans_from_eight_clients_all_succeed_and_again_beside_a_client_sending_garbage() {
    let server = Server::start(&[]);
    let body = frame_request(good_frame()).to_string();
    let single = load(&server, &body, 50, 1, false);
    let clean = load(&server, &body, 2000, 8, false);
    // The repeat beside garbage is shorter, to keep CI's run short.
    let dirty = load(&server, &body, 504, 8, true);
    assert_eq!(
        clean.sorted_latencies.len() + dirty.sorted_latencies.len(),
        2504
    );
    assert!(
        dirty.garbage_refused > 0,
        "no garbage was answered with a 4xx"
    );
    let status =
        std::fs::read_to_string(format!("/proc/{}/status", server.child.id())).unwrap_or_default();
    let peak = status
        .lines()
        .find(|l| l.starts_with("VmHWM"))
        .unwrap_or("VmHWM: ?")
        .to_string();
    eprintln!("{}", single.report("one client"));
    eprintln!("{}", clean.report("8 clients"));
    eprintln!("{}", dirty.report("8 clients beside garbage"));
    eprintln!(
        "peak RSS of the service: {}",
        peak.trim_start_matches("VmHWM:").trim()
    );
}

/// A request head for a `/v1/plan` body of `length` bytes.
fn head(length: usize) -> String {
    format!("POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {length}\r\nConnection: close\r\n\r\n")
}

#[test]
fn slow_clients_are_cut_off_while_others_are_served() {
    let server = Server::start(&["--workers", "1", "--receive-timeout", "1"]);
    let body = frame_request(good_frame()).to_string();
    // One client stops halfway through its head, another halfway through its body.
    let mut in_head = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    in_head
        .write_all(b"POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        .unwrap();
    let mut in_body = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    in_body.write_all(head(body.len()).as_bytes()).unwrap();
    in_body.write_all(&body.as_bytes()[..100]).unwrap();
    let (status, answer) = server.post("/v1/plan", &body);
    assert_eq!(status, 200, "{answer}");
    for stream in [&mut in_head, &mut in_body] {
        stream
            .set_read_timeout(Some(Duration::from_secs(10)))
            .unwrap();
    }
    let t = Instant::now();
    let mut answer = String::new();
    in_body.read_to_string(&mut answer).unwrap();
    assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    assert!(answer.contains("did not arrive within 1 s"), "{answer}");
    let mut rest = Vec::new();
    let closed = in_head.read_to_end(&mut rest);
    assert!(
        closed.is_ok() || t.elapsed() < Duration::from_secs(10),
        "the slow head was never cut off"
    );
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "cut off only after {:?}",
        t.elapsed()
    );
    let (status, _) = server.post("/v1/plan", &body);
    assert_eq!(status, 200);
}

#[test]
fn sigterm_during_a_request_completes_it_and_exits_0() {
    let mut server = Server::start(&["--workers", "1"]);
    let body = frame_request(good_frame()).to_string();
    let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    stream.write_all(head(body.len()).as_bytes()).unwrap();
    stream
        .write_all(&body.as_bytes()[..body.len() / 2])
        .unwrap();
    std::thread::sleep(Duration::from_millis(200));
    server.terminate();
    std::thread::sleep(Duration::from_millis(300));
    stream
        .write_all(&body.as_bytes()[body.len() / 2..])
        .unwrap();
    let mut answer = String::new();
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    stream.read_to_string(&mut answer).unwrap();
    assert!(
        answer.starts_with("HTTP/1.1 200"),
        "{}",
        &answer[..answer.len().min(300)]
    );
    assert!(answer.contains("\"candidate_index\""));
    let status = server.child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    assert!(
        TcpStream::connect(("127.0.0.1", server.port)).is_err(),
        "still listening"
    );
}
