//! The bad-input corpus (`tests/corpus/*.json`, files made by `tools/make_hostile_corpus.py`) run
//! against the real binary: each case's exit status and the words of its message, no panic, and
//! nothing written outside the case's output directory.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::OnceLock;

use serde::Deserialize;

mod common;

/// One case of the corpus.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    /// What used to go wrong (for the reader).
    #[allow(dead_code)]
    why: String,
    /// Edits to a copy of the `small` world: JSON pointer → new value.
    #[serde(default)]
    world_patch: Vec<Patch>,
    args: Vec<String>,
    #[serde(default)]
    stdin: Option<String>,
    exit: i32,
    #[serde(default)]
    stderr: Vec<String>,
    #[serde(default)]
    stdout: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Patch {
    file: String,
    pointer: String,
    value: serde_json::Value,
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

/// The `small` world, generated once per test binary.
fn small_world() -> &'static Path {
    static WORLD: OnceLock<PathBuf> = OnceLock::new();
    WORLD.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile-small-world");
        let _ = std::fs::remove_dir_all(&dir);
        let world = mpao_world::generate::generate_world(mpao_world::generate::Preset::Small, 0);
        mpao_world::io::save_world(&world, &dir).expect("world saved");
        dir
    })
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// Every file under `dir` with its size and modification time.
fn files_under(dir: &Path, out: &mut Vec<(PathBuf, u64, std::time::SystemTime)>) {
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        if e.file_type().unwrap().is_dir() {
            files_under(&e.path(), out);
        } else {
            let m = e.metadata().unwrap();
            out.push((e.path(), m.len(), m.modified().unwrap()));
        }
    }
}

/// The real binary with `args`, its three streams piped.
fn spawn(args: &[String]) -> std::process::Child {
    common::mpao_command()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Runs one case in its own nested directory: `root/a/b/c/d/e/f/{world,out,files}`, so that a
/// path climbing out of `out` with up to six `..` still lands under `root`, where it is found.
fn run_case(class: &str, case: &Case) -> Result<(), String> {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("hostile")
        .join(format!("{class}-{}", case.name));
    let _ = std::fs::remove_dir_all(&root);
    let base = root.join("a/b/c/d/e/f");
    let (world, out, files) = (base.join("world"), base.join("out"), base.join("files"));
    std::fs::create_dir_all(&out).unwrap();
    copy_dir(&corpus_dir().join("files"), &files);
    copy_dir(small_world(), &world);
    for p in &case.world_patch {
        let path = world.join(&p.file);
        let mut doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let (parent, key) = p.pointer.rsplit_once('/').unwrap();
        let target = doc
            .pointer_mut(parent)
            .unwrap_or_else(|| panic!("{}", p.pointer));
        match target {
            serde_json::Value::Object(map) => {
                map.insert(key.to_string(), p.value.clone());
            }
            serde_json::Value::Array(items) => {
                items[key.parse::<usize>().unwrap()] = p.value.clone()
            }
            _ => panic!("{}: not a container", p.pointer),
        }
        std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    }
    let mut before = Vec::new();
    files_under(&root, &mut before);
    let expand = |a: &str| {
        a.replace("{world}", world.to_str().unwrap())
            .replace("{out}", out.to_str().unwrap())
            .replace("{files}", files.to_str().unwrap())
    };
    let args: Vec<String> = case.args.iter().map(|a| expand(a)).collect();
    let mut child = spawn(&args);
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        let _ = stdin.write_all(case.stdin.as_deref().unwrap_or("").as_bytes());
    }
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let mut problems = Vec::new();
    if output.status.code() != Some(case.exit) {
        problems.push(format!(
            "exit {:?}, expected {}",
            output.status.code(),
            case.exit
        ));
    }
    if stderr.contains("panicked") {
        problems.push("panicked".into());
    }
    for w in &case.stderr {
        if !stderr.contains(w.as_str()) {
            problems.push(format!("stderr lacks {w:?}"));
        }
    }
    for w in &case.stdout {
        if !stdout.contains(w.as_str()) {
            problems.push(format!("stdout lacks {w:?}"));
        }
    }
    // A file outside `out` that is new, or changed in size or time, was written by the run.
    let mut after = Vec::new();
    files_under(&root, &mut after);
    for (f, ..) in after.iter().filter(|a| !before.contains(a)) {
        if !f.starts_with(&out) {
            problems.push(format!("wrote {} outside --out", f.display()));
        }
    }
    if problems.is_empty() {
        let _ = std::fs::remove_dir_all(&root);
        Ok(())
    } else {
        Err(format!(
            "{class}/{}: {}\n  args: {args:?}\n  stderr: {stderr}  stdout: {stdout}",
            case.name,
            problems.join("; ")
        ))
    }
}

fn run_class(class: &str) {
    let text = std::fs::read_to_string(corpus_dir().join(format!("{class}.json"))).unwrap();
    let cases: Vec<Case> = serde_json::from_str(&text).unwrap();
    assert!(!cases.is_empty());
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|c| run_case(class, c).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn issue_21_ids_and_paths_cannot_leave_the_output_directory() {
    run_class("paths");
}

#[test]
fn issue_21_former_panics_end_with_an_answer_or_a_message() {
    run_class("panics");
}

#[test]
fn issue_21_inputs_that_hung_are_bounded() {
    run_class("hangs");
}

#[test]
fn issue_21_inputs_accepted_silently_are_refused() {
    run_class("silent");
}

#[test]
fn issue_21_messages_say_what_is_wrong() {
    run_class("messages");
}

#[test]
fn issue_20_files_are_strict_about_their_fields() {
    run_class("strict");
}

/// A closed stdout ends the process quietly (status 0 or 141), as Unix tools do.
#[test]
fn issue_21_broken_pipes_end_quietly() {
    let files = corpus_dir().join("files");
    let problems: String = (0..20).map(|_| "{\"q\":[0,0,0,-1.5,0,1.5,0]}\n").collect();
    for (args, stdin) in [
        (
            vec!["robot".to_string(), "fk".to_string()],
            problems.repeat(500),
        ),
        (
            vec![
                "world".into(),
                "stats".into(),
                small_world().to_str().unwrap().into(),
            ],
            String::new(),
        ),
        (
            vec![
                "annotate".into(),
                "lift".into(),
                "--annotation".into(),
                files.join("annotation.json").to_str().unwrap().into(),
                "--depth".into(),
                files.join("depth_1m.png").to_str().unwrap().into(),
                "--camera".into(),
                files.join("camera_32x24.json").to_str().unwrap().into(),
            ],
            String::new(),
        ),
    ] {
        let mut child = spawn(&args);
        drop(child.stdout.take());
        {
            use std::io::Write;
            let mut input = child.stdin.take().unwrap();
            let _ = input.write_all(stdin.as_bytes());
        }
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        let code = output.status.code();
        assert!(
            matches!(code, Some(0) | Some(141)),
            "{args:?}: {code:?} {stderr}"
        );
    }
}
