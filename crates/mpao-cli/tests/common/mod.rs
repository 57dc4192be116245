//! What the end-to-end tests share: running the real binary and reading what it printed.

// Each test binary uses some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `mpao ARGS…` and returns what it printed and its status.
pub fn mpao(args: &[&str]) -> Output {
    mpao_command().args(args).output().expect("mpao runs")
}

/// The `mpao` binary under test, as a command to add arguments to.
pub fn mpao_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mpao"))
}

/// Runs `mpao ARGS…` with `stdin` on its standard input.
pub fn mpao_with_stdin(args: &[&str], stdin: &str) -> Output {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = mpao_command()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpao starts");
    // A run refused at its flags exits without reading its input: a closed pipe is its answer.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    child.wait_with_output().unwrap()
}

/// An empty directory `NAME` of this test binary under cargo's temporary directory (removed
/// first if a run before left it).
pub fn temp(name: &str) -> PathBuf {
    let d =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{}-{name}", env!("CARGO_CRATE_NAME")));
    let _ = std::fs::remove_dir_all(&d);
    d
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
pub struct Server {
    /// The process.
    pub child: std::process::Child,
    /// Its port.
    pub port: u16,
}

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

    /// POSTs `body` to `path` and returns the status and the JSON answer.
    pub fn post(&self, path: &str, body: &str) -> (u16, serde_json::Value) {
        let (status, text) = http(self.port, "POST", path, body);
        (
            status,
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}")),
        )
    }

    /// GETs `path` and returns the status and the body.
    pub fn get(&self, path: &str) -> (u16, String) {
        http(self.port, "GET", path, "")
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

/// One HTTP/1.1 exchange with the service on a fresh loopback connection (`Connection: close`,
/// so the answer ends where the stream does): the status and the body. Written on `std::net`
/// rather than with an HTTP client crate, whose URL stack would change the features of crates the
/// binary shares with the tests and rebuild them.
pub fn http(port: u16, method: &str, path: &str, body: &str) -> (u16, String) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).expect("connects");
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).expect("the head is sent");
    // The service may answer (and close) before reading a body it refuses: read its answer anyway.
    let _ = stream.write_all(body.as_bytes());
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).expect("an answer");
    let text = String::from_utf8_lossy(&raw).into_owned();
    let (head, payload) = text
        .split_once("\r\n\r\n")
        .unwrap_or_else(|| panic!("{method} {path}: no end of head in {text:?}"));
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{method} {path}: no status in {head:?}"));
    let chunked = head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked");
    let payload = if chunked {
        dechunk(payload)
    } else {
        payload.to_owned()
    };
    (status, payload)
}

/// The body of a chunked transfer encoding.
fn dechunk(mut rest: &str) -> String {
    let mut body = String::new();
    while let Some((size, after)) = rest.split_once("\r\n") {
        let size = usize::from_str_radix(size.split(';').next().unwrap().trim(), 16)
            .unwrap_or_else(|_| panic!("bad chunk size {size:?}"));
        if size == 0 {
            break;
        }
        body.push_str(&after[..size]);
        rest = &after[size + 2..];
    }
    body
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The body of a plan request for the frame `PREFIX_*` (its camera file as the `camera`).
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
