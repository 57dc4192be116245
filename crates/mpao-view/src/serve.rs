//! `mpao view DIR`: the files of one output directory over HTTP on 127.0.0.1.
//!
//! Written on `std::net` rather than a server crate: it answers `GET` for the plain files
//! directly in one directory, one connection at a time, on loopback only; an async runtime
//! (hyper, axum) would be most of the binary's build for that, and the small blocking servers
//! are unmaintained. Every request is hostile: the path is one file name of an allowed type,
//! no `/`, `\`, `..`, `%` or control characters, the request line and headers are bounded, and
//! a silent client times out.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::ViewError;

/// Longest request head read (bytes).
const MAX_HEAD: u64 = 16 * 1024;
/// How long a client may stay silent.
const CLIENT_TIMEOUT: Duration = Duration::from_secs(5);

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
        let mut reader = BufReader::new((&stream).take(MAX_HEAD));
        let mut line = String::new();
        reader.read_line(&mut line)?;
        // Drain the headers (bounded by MAX_HEAD).
        let mut header = String::new();
        while reader.read_line(&mut header)? > 2 {
            header.clear();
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
        let mut s = TcpStream::connect(addr).unwrap();
        write!(s, "GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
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
