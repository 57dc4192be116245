//! Task-prior files: malformed ones are refused with the field named.

use mpao_rank::task_prior::{TaskPrior, FILE};
use mpao_search::theta::SIZE;

#[test]
fn malformed_task_prior_files_name_the_file_and_field() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao_task_prior");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(FILE);
    let mut prior = TaskPrior {
        objects: 4.0,
        successes: vec![2.0; SIZE],
        tasks: [("prismatic".to_string(), (4.0, vec![2.0; SIZE]))].into(),
    };
    std::fs::write(&path, serde_json::to_string(&prior).unwrap()).unwrap();
    assert_eq!(TaskPrior::read(&path).unwrap(), prior, "round trip");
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
