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
