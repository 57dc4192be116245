//! Task-prior files: malformed ones are refused with the field named.

use mpao_rank::task_prior::{TaskPrior, FILE};
use mpao_search::theta::SIZE;

/// The path of a task-prior file in a fresh directory `name` under the test's temporary folder.
fn fresh_prior_path(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(FILE)
}

#[test]
fn malformed_task_prior_files_name_the_file_and_field() {
    let path = fresh_prior_path("mpao_task_prior");
    let mut prior = TaskPrior {
        objects: 4.0,
        successes: vec![2.0; SIZE],
        tasks: [("prismatic".to_string(), (4.0, vec![2.0; SIZE]))].into(),
        bands: [("prismatic/h1".to_string(), (4.0, vec![2.0; SIZE]))].into(),
    };
    std::fs::write(&path, serde_json::to_string(&prior).unwrap()).unwrap();
    assert_eq!(TaskPrior::read(&path).unwrap(), prior, "round trip");
    prior.bands.get_mut("prismatic/h1").unwrap().0 = -1.0;
    std::fs::write(&path, serde_json::to_string(&prior).unwrap()).unwrap();
    let e = TaskPrior::read(&path).unwrap_err().to_string();
    assert!(e.contains("bands.prismatic/h1"), "{e}");
    prior.bands.get_mut("prismatic/h1").unwrap().0 = 4.0;
    prior.tasks.get_mut("prismatic").unwrap().1[3] = 5.0;
    std::fs::write(&path, serde_json::to_string(&prior).unwrap()).unwrap();
    let e = TaskPrior::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("tasks.prismatic") && e.contains("candidate 3"),
        "{e}"
    );
    prior.successes.pop();
    std::fs::write(&path, serde_json::to_string(&prior).unwrap()).unwrap();
    let e = TaskPrior::read(&path).unwrap_err().to_string();
    assert!(e.contains("successes") && e.contains("7039"), "{e}");
    std::fs::write(&path, "{\"objects\": 1").unwrap();
    assert!(TaskPrior::read(&path)
        .unwrap_err()
        .to_string()
        .contains(FILE));
}

#[test]
fn task_priors_written_before_the_handle_bands_still_read() {
    let path = fresh_prior_path("mpao_task_prior_old");
    let counts = serde_json::to_string(&vec![1.0; SIZE]).unwrap();
    std::fs::write(
        &path,
        format!(
            r#"{{"objects": 2, "successes": {counts}, "tasks": {{"prismatic": [2, {counts}]}}}}"#
        ),
    )
    .unwrap();
    let prior = TaskPrior::read(&path).unwrap();
    assert!(prior.bands.is_empty());
    assert_eq!(prior.tasks["prismatic"].0, 2.0);
}
