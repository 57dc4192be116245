//! Ids of scenes, objects and views: they become file and directory names, so they are checked
//! wherever they are read or written.
//!
//! An id is 1–64 characters of ASCII letters, digits, `_`, `-` and `.`, starting with a letter or
//! a digit. That rules out path separators, `.`/`..`, hidden files, and names a shell or a file
//! system treats specially.

use std::path::{Component, Path, PathBuf};

/// The longest id accepted.
pub const MAX_ID_LEN: usize = 64;

/// What an id may look like, for messages.
pub const ID_RULE: &str =
    "1–64 ASCII letters, digits, `_`, `-` or `.`, starting with a letter or a digit";

/// Why `id` cannot be used as a file name, or `None` when it can.
pub fn id_problem(id: &str) -> Option<String> {
    if id.is_empty() {
        return Some("is empty".into());
    }
    if id.len() > MAX_ID_LEN {
        return Some(format!("is {} bytes long (at most {MAX_ID_LEN})", id.len()));
    }
    if !id.as_bytes()[0].is_ascii_alphanumeric() {
        return Some(format!("{id:?} does not start with a letter or a digit"));
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Some(format!("{id:?} holds {c:?}"));
    }
    None
}

/// `Ok` when `id` is a valid id; otherwise the reason with the rule, for an error message.
pub fn check_id(id: &str) -> Result<(), String> {
    match id_problem(id) {
        None => Ok(()),
        Some(p) => Err(format!("{p}: an id is {ID_RULE}")),
    }
}

/// `dir/rel` when `rel` is a relative path of plain components (no `..`, no root, no prefix);
/// `None` otherwise. What a manifest names is joined with this, so it stays inside `dir`.
pub fn join_inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let rel_path = Path::new(rel);
    let plain = !rel.is_empty()
        && rel_path
            .components()
            .all(|c| matches!(c, Component::Normal(_)));
    plain.then(|| dir.join(rel_path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_that_could_leave_a_directory_are_refused() {
        for good in ["s000", "s000_o012", "kitchen-2.v1", "A"] {
            assert!(check_id(good).is_ok(), "{good}");
        }
        for bad in [
            "", ".", "..", "../x", "a/b", "a\\b", ".hidden", "-flag", "a b", "é", "a\0b",
        ] {
            assert!(check_id(bad).is_err(), "{bad:?}");
        }
        assert!(check_id(&"a".repeat(64)).is_ok());
        let long = check_id(&"a".repeat(65)).unwrap_err();
        assert!(long.contains("at most 64"), "{long}");
    }

    #[test]
    fn manifests_are_joined_inside_their_directory_only() {
        let dir = Path::new("/w");
        assert_eq!(
            join_inside(dir, "scenes/s000/scene.json"),
            Some(PathBuf::from("/w/scenes/s000/scene.json"))
        );
        for bad in [
            "../other/scene.json",
            "/etc/passwd",
            "scenes/../../x",
            "",
            "./a/../..",
        ] {
            assert_eq!(join_inside(dir, bad), None, "{bad}");
        }
    }
}
