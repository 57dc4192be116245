//! `mpao label` end to end: SIGKILL in the middle and rerun gives the same bytes as an
//! uninterrupted run, on 1 and 2 threads; shards merge into the same dataset.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;

use common::{mpao_command as mpao, temp};

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

fn world(name: &str) -> PathBuf {
    let dir = temp(name);
    assert!(mpao()
        .args([
            "world",
            "generate",
            "--preset",
            "small",
            "--seed",
            "1",
            "--out",
            dir.to_str().unwrap()
        ])
        .status()
        .unwrap()
        .success());
    // Select Θ once here so every run below uses the same one.
    assert!(mpao()
        .args([
            "theta",
            "select",
            "--world",
            dir.to_str().unwrap(),
            "--objects",
            "4"
        ])
        .status()
        .unwrap()
        .success());
    dir
}

/// Runs `mpao label --world WORLD --out OUT EXTRA…` and returns what it printed and its status.
fn label_output(world: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    mpao()
        .args([
            "label",
            "--world",
            world.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .unwrap()
}

fn label(world: &Path, out: &Path, extra: &[&str]) {
    let out = label_output(world, out, extra);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn killed_runs_resume_to_identical_bytes_on_one_and_two_threads() {
    let world = world("world-kill");
    let reference = temp("reference");
    label(&world, &reference, &["--threads", "2"]);
    let objects = files(&reference)
        .iter()
        .filter(|(n, _)| n.starts_with("objects"))
        .count();
    assert_eq!(objects, 44);
    for threads in ["1", "2"] {
        let out = temp(&format!("killed-{threads}"));
        let mut child = mpao()
            .args([
                "label",
                "--world",
                world.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--threads",
                threads,
            ])
            .spawn()
            .unwrap();
        // Kill it once a few objects are done (or give up waiting after 60 s).
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(60) {
            let done = std::fs::read_dir(out.join("objects"))
                .map(|d| d.count())
                .unwrap_or(0);
            if done >= 3 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let partial = std::fs::read_dir(out.join("objects"))
            .map(|d| d.count())
            .unwrap_or(0);
        assert!(
            partial < 44,
            "the run finished before it could be killed ({partial} files)"
        );
        label(&world, &out, &["--threads", threads]);
        assert_eq!(
            files(&out),
            files(&reference),
            "{threads} thread(s): resumed output differs"
        );
    }
}

#[test]
fn shards_merge_into_the_unsharded_dataset() {
    let world = world("world-shards");
    let whole = temp("whole");
    label(&world, &whole, &[]);
    assert!(mpao()
        .args(["label", "merge", "--out", whole.to_str().unwrap()])
        .status()
        .unwrap()
        .success());
    let sharded = temp("sharded");
    label(&world, &sharded, &["--shard", "1/3"]);
    // Merging before every shard is done fails and says how many are missing.
    let out = mpao()
        .args(["label", "merge", "--out", sharded.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not labelled yet"));
    label(&world, &sharded, &["--shard", "0/3"]);
    label(&world, &sharded, &["--shard", "2/3"]);
    assert!(mpao()
        .args(["label", "merge", "--out", sharded.to_str().unwrap()])
        .status()
        .unwrap()
        .success());
    assert_eq!(
        std::fs::read(whole.join("labels.safetensors")).unwrap(),
        std::fs::read(sharded.join("labels.safetensors")).unwrap()
    );
    let bad = label_output(&world, &sharded, &["--shard", "3/3"]);
    assert_eq!(bad.status.code(), Some(2));
    // Labels of another decoder do not mix with these: the manifest records SeqIK's substeps.
    let manifest = std::fs::read_to_string(sharded.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"seqik_substeps\": 3"), "{manifest}");
    let other = label_output(&world, &sharded, &["--seqik-substeps", "1"]);
    assert!(!other.status.success());
    let refusal = String::from_utf8_lossy(&other.stderr);
    assert!(
        refusal.contains("seqik_substeps 3 vs 1") && !refusal.contains("world_hash"),
        "{refusal}"
    );
}

/// Labels with base motion record it in the manifest and in every object file, and a run of the
/// other decoder into the same directory is refused naming both.
#[test]
fn base_motion_labels_are_recorded_and_never_mixed() {
    let world = world("world-base-motion");
    let moving = temp("moving");
    label(
        &world,
        &moving,
        &["--shard", "0/8", "--base-motion", "holonomic"],
    );
    let manifest = std::fs::read_to_string(moving.join("manifest.json")).unwrap();
    assert!(
        manifest.contains("\"base_motion\": \"holonomic\""),
        "{manifest}"
    );
    let objects: Vec<_> = std::fs::read_dir(moving.join("objects")).unwrap().collect();
    assert!(!objects.is_empty());
    for f in objects {
        let bytes = std::fs::read(f.unwrap().path()).unwrap();
        let header = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]).into_owned();
        assert!(
            header.contains("base_motion") && header.contains("holonomic"),
            "{header}"
        );
    }
    let other = label_output(&world, &moving, &["--shard", "1/8"]);
    assert_eq!(other.status.code(), Some(2));
    let refusal = String::from_utf8_lossy(&other.stderr);
    assert!(
        refusal.contains("with base motion holonomic (this run: fixed)"),
        "{refusal}"
    );
    // A fixed-base label set says nothing of base motion: its bytes are those it always had.
    let fixed = temp("fixed-base");
    label(&world, &fixed, &["--shard", "0/8"]);
    let manifest = std::fs::read_to_string(fixed.join("manifest.json")).unwrap();
    assert!(!manifest.contains("base_motion"), "{manifest}");
    let bad = label_output(&world, &fixed, &["--base-motion", "diagonal"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("holonomic"));
}
