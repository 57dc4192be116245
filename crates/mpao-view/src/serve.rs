//! `mpao view DIR`: the files of one output directory over HTTP on 127.0.0.1.
//!
//! Written on `std::net` rather than a server crate: it answers `GET` for the plain files
//! directly in one directory, one connection at a time, on loopback only; an async runtime
//! (hyper, axum) would be most of the binary's build for that, and the small blocking servers
//! are unmaintained. Every request is hostile: the path is one file name of an allowed type,
//! no `/`, `\`, `..`, `%` or control characters, the request line and headers are bounded, a
//! client has [`CLIENT_DEADLINE`] for its whole request however slowly it sends, the `Host` must
//! be this machine (a web page cannot rebind a name of its own to the server), and files larger
//! than [`MAX_FILE`] are not served.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::ViewError;

/// Longest request head read (bytes).
const MAX_HEAD: u64 = 16 * 1024;
/// How long a client may stay silent.
const CLIENT_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a client may take over its whole request head.
pub const CLIENT_DEADLINE: Duration = Duration::from_secs(10);
/// Largest file served (bytes); the views are a few MB.
pub const MAX_FILE: u64 = 512 * 1024 * 1024;

/// A reader that fails once its deadline has passed (a per-read timeout alone lets a client
/// trickle one byte at a time forever).
struct Deadline<R> {
    inner: R,
    until: std::time::Instant,
}

impl<R: Read> Read for Deadline<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if std::time::Instant::now() > self.until {
            return Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "request too slow",
            ));
        }
        self.inner.read(buf)
    }
}

/// A bound server for one directory.
pub struct DirServer {
    listener: TcpListener,
    dir: PathBuf,
}

impl DirServer {
    /// Binds 127.0.0.1:`port` (0: any free port) for the files of `dir`.
    pub fn bind(dir: &Path, port: u16) -> Result<Self, ViewError> {
        if !dir.is_dir() {
            return Err(ViewError::Input(format!(
                "{}: not a directory (expected an output directory of `mpao plan --out`)",
                dir.display()
            )));
        }
        let listener = TcpListener::bind(("127.0.0.1", port)).map_err(|source| ViewError::Io {
            path: format!("127.0.0.1:{port}"),
            action: "cannot listen on",
            source,
        })?;
        Ok(Self {
            listener,
            dir: dir.to_path_buf(),
        })
    }

    /// The address it listens on.
    pub fn address(&self) -> Result<SocketAddr, ViewError> {
        self.listener.local_addr().map_err(|source| ViewError::Io {
            path: "the listening socket".into(),
            action: "cannot read the address of",
            source,
        })
    }

    /// Answers requests until the process ends.
    pub fn run(&self) -> ! {
        loop {
            if let Ok((stream, _)) = self.listener.accept() {
                // A broken connection concerns that client only.
                let _ = self.answer(stream);
            }
        }
    }

    fn answer(&self, mut stream: TcpStream) -> std::io::Result<()> {
        stream.set_read_timeout(Some(CLIENT_TIMEOUT))?;
        stream.set_write_timeout(Some(CLIENT_TIMEOUT))?;
        let deadline = Deadline {
            inner: (&stream).take(MAX_HEAD),
            until: std::time::Instant::now() + CLIENT_DEADLINE,
        };
        let mut reader = BufReader::new(deadline);
        let mut line = String::new();
        reader.read_line(&mut line)?;
        // The headers (bounded by MAX_HEAD): only `Host` matters.
        let mut header = String::new();
        let mut host_ok = true;
        while reader.read_line(&mut header)? > 2 {
            if let Some((name, value)) = header.split_once(':') {
                if name.trim().eq_ignore_ascii_case("host") {
                    host_ok = is_loopback_host(value.trim());
                }
            }
            header.clear();
        }
        if !host_ok {
            return respond(
                &mut stream,
                403,
                "text/plain",
                b"this server answers 127.0.0.1 and localhost only\n",
                false,
            );
        }
        let mut parts = line.split_whitespace();
        let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        if method != "GET" && method != "HEAD" {
            return respond(
                &mut stream,
                405,
                "text/plain",
                b"only GET is served\n",
                false,
            );
        }
        let Some((path, kind)) = self.resolve(target) else {
            return respond(&mut stream, 404, "text/plain", b"no such file\n", false);
        };
        let size = std::fs::metadata(&path)
            .map(|m| m.len())
            .unwrap_or(u64::MAX);
        if size > MAX_FILE {
            return respond(&mut stream, 404, "text/plain", b"no such file\n", false);
        }
        match std::fs::read(&path) {
            Ok(body) => respond(&mut stream, 200, kind, &body, method == "HEAD"),
            Err(_) => respond(&mut stream, 404, "text/plain", b"no such file\n", false),
        }
    }

    /// The file a request target names, and its content type, if it is one this serves.
    fn resolve(&self, target: &str) -> Option<(PathBuf, &'static str)> {
        let name = target.strip_prefix('/')?;
        let name = name.split('?').next()?;
        let name = if name.is_empty() { "plan.html" } else { name };
        let safe = name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !safe || name.starts_with('.') || name.contains("..") {
            return None;
        }
        let kind = content_type(name)?;
        let path = self.dir.join(name);
        std::fs::symlink_metadata(&path)
            .ok()
            .filter(|m| m.is_file())
            .map(|_| (path, kind))
    }
}

/// Whether a `Host` header names this machine's loopback (`127.0.0.1` or `localhost`, any port).
fn is_loopback_host(host: &str) -> bool {
    let name = host.rsplit_once(':').map_or(host, |(name, port)| {
        if port.chars().all(|c| c.is_ascii_digit()) {
            name
        } else {
            host
        }
    });
    name == "127.0.0.1" || name.eq_ignore_ascii_case("localhost")
}

/// The content type of the files served, by extension.
fn content_type(name: &str) -> Option<&'static str> {
    let ext = name.rsplit_once('.')?.1;
    Some(match ext {
        "html" => "text/html; charset=utf-8",
        "glb" => "model/gltf-binary",
        "png" => "image/png",
        "json" => "application/json",
        "csv" => "text/csv; charset=utf-8",
        "md" => "text/markdown; charset=utf-8",
        _ => return None,
    })
}

fn respond(
    stream: &mut TcpStream,
    status: u16,
    kind: &str,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    let reason = match status {
        200 => "OK",
        403 => "Forbidden",
        404 => "Not Found",
        _ => "Method Not Allowed",
    };
    write!(
        stream,
        "HTTP/1.1 {status} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if !head_only {
        stream.write_all(body)?;
    }
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn get(addr: SocketAddr, target: &str) -> String {
        get_from(addr, target, "127.0.0.1")
    }

    fn get_from(addr: SocketAddr, target: &str, host: &str) -> String {
        let mut s = TcpStream::connect(addr).unwrap();
        write!(
            s,
            "GET {target} HTTP/1.1\r\nHost: {host}:{}\r\n\r\n",
            addr.port()
        )
        .unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    }

    #[test]
    fn serves_files_of_its_directory_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("mpao-serve-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("plan.html"), "<p>plan</p>").unwrap();
        std::fs::write(dir.join("secret.txt"), "no").unwrap();
        std::fs::write(dir.join("sub/inner.html"), "no").unwrap();
        let server = DirServer::bind(&dir, 0).unwrap();
        let addr = server.address().unwrap();
        std::thread::spawn(move || server.run());
        assert!(get(addr, "/").ends_with("<p>plan</p>"));
        assert!(get(addr, "/plan.html?x=1").starts_with("HTTP/1.1 200"));
        for bad in [
            "/secret.txt",
            "/sub/inner.html",
            "/../plan.html",
            "/%2e%2e/plan.html",
            "/.plan.html",
            "/missing.png",
        ] {
            assert!(get(addr, bad).starts_with("HTTP/1.1 404"), "{bad}");
        }
        assert!(get_from(addr, "/plan.html", "localhost").starts_with("HTTP/1.1 200"));
        // A name that resolves to this machine through someone else's DNS: refused.
        assert!(get_from(addr, "/plan.html", "attacker.example").starts_with("HTTP/1.1 403"));
        let mut s = TcpStream::connect(addr).unwrap();
        write!(s, "POST /plan.html HTTP/1.1\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        assert!(out.starts_with("HTTP/1.1 405"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_a_missing_directory() {
        let err = DirServer::bind(Path::new("/nonexistent/mpao-view"), 0)
            .err()
            .unwrap();
        assert!(err.to_string().contains("not a directory"));
    }
}
