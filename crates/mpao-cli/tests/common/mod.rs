//! What the end-to-end tests share: running the real binary and reading what it printed.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `mpao ARGS…` and returns what it printed and its status.
pub fn mpao(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mpao"))
        .args(args)
        .output()
        .expect("mpao runs")
}

/// The stdout of a run that must have succeeded (its stderr in the failure message).
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "mpao failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Writes the `small` preset's world of seed `seed` into `dir`.
#[allow(dead_code)] // Not every test binary writes a world.
pub fn small_world(seed: &str, dir: &Path) {
    ok(&mpao(&[
        "world",
        "generate",
        "--preset",
        "small",
        "--seed",
        seed,
        "--out",
        s(dir),
    ]));
}

/// A path as the `&str` an argument list takes.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The full search's success (%) on the objects of `articulation` in an `eval.json`: the ceiling
/// every method's curve stays under.
#[allow(dead_code)] // Only the binaries that evaluate call it.
pub fn full_search_ceiling(eval: &serde_json::Value, articulation: &str) -> f64 {
    let of: Vec<&serde_json::Value> = eval["full_search"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["articulation"] == articulation)
        .collect();
    100.0 * of.iter().filter(|f| f["feasible"] == true).count() as f64 / of.len() as f64
}

/// A running `mpao serve` on a free loopback port, stopped (SIGKILL) when dropped.
#[allow(dead_code)] // Only the service's tests start one.
pub struct Server {
    /// The process.
    pub child: std::process::Child,
    /// Its port.
    pub port: u16,
}

#[allow(dead_code)]
impl Server {
    /// Starts `mpao serve --port 0 ARGS…` and waits for the line that says it listens.
    pub fn start(args: &[&str]) -> Self {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_mpao"))
            .args(["serve", "--port", "0"])
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::inherit())
            .spawn()
            .expect("mpao serve starts");
        let stdout = child.stdout.take().expect("piped");
        let mut line = String::new();
        std::io::BufReader::new(stdout)
            .read_line(&mut line)
            .expect("mpao serve prints where it listens");
        let port = line
            .split("http://127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no port in {line:?}"));
        Self { child, port }
    }

    /// `http://127.0.0.1:PORT/PATH`.
    pub fn url(&self, path: &str) -> String {
        format!("http://127.0.0.1:{}{path}", self.port)
    }

    /// POSTs `body` to `path` and returns the status and the JSON answer.
    pub fn post(&self, agent: &ureq::Agent, path: &str, body: &str) -> (u16, serde_json::Value) {
        let answer = agent
            .post(&self.url(path))
            .set("Content-Type", "application/json")
            .send_string(body);
        let response = match answer {
            Ok(r) => r,
            Err(ureq::Error::Status(_, r)) => r,
            Err(e) => panic!("POST {path}: {e}"),
        };
        let status = response.status();
        let text = response.into_string().expect("a body");
        (
            status,
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}")),
        )
    }

    /// Sends SIGTERM.
    pub fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success());
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The body of a plan request for the frame `PREFIX_*` (its camera file as the `camera`).
#[allow(dead_code)]
pub fn frame_request(prefix: &Path) -> serde_json::Value {
    use base64::Engine;
    let read = |suffix: &str| {
        std::fs::read(format!("{}_{suffix}", prefix.display()))
            .unwrap_or_else(|e| panic!("{}_{suffix}: {e}", prefix.display()))
    };
    let b64 = |bytes: Vec<u8>| base64::engine::general_purpose::STANDARD.encode(bytes);
    serde_json::json!({
        "rgb_png": b64(read("rgb.png")),
        "depth_png": b64(read("depth.png")),
        "camera": serde_json::from_slice::<serde_json::Value>(&read("camera.json")).unwrap(),
    })
}
