//! Generated worlds: Table I counts, determinism, save/load round trips and malformed files.

use mpao_world::error::with_causes;
use mpao_world::generate::{generate_world, Preset};
use mpao_world::io::{load_world, save_world};
use mpao_world::stats::world_stats;
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("mpao-world-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn dir_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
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

#[test]
fn paper_preset_has_exactly_table_one() {
    let world = generate_world(Preset::Paper, 0);
    let stats = world_stats(&world);
    let expect = [
        ("train", 65, 2538, [865, 1325, 146, 202]),
        ("val", 17, 590, [191, 335, 40, 24]),
        ("test", 15, 630, [211, 332, 40, 47]),
    ];
    for (split, scenes, objects, types) in expect {
        let s = &stats.splits[split];
        assert_eq!((s.scenes, s.objects), (scenes, objects), "{split}");
        assert_eq!(
            [s.prismatic, s.vertical_hinge, s.down_hinge, s.up_hinge],
            types,
            "{split}"
        );
    }
    assert_eq!(stats.total.objects, 3758);
    assert_eq!(
        stats.total.categories.len(),
        10,
        "{:?}",
        stats.total.categories
    );
}

#[test]
fn same_seed_same_bytes_other_seed_other_world() {
    let (a, b, c) = (temp_dir("a"), temp_dir("b"), temp_dir("c"));
    save_world(&generate_world(Preset::Small, 5), &a).unwrap();
    save_world(&generate_world(Preset::Small, 5), &b).unwrap();
    save_world(&generate_world(Preset::Small, 6), &c).unwrap();
    assert_eq!(dir_bytes(&a), dir_bytes(&b));
    assert_ne!(dir_bytes(&a), dir_bytes(&c));
}

#[test]
fn a_directory_holding_another_world_is_refused_and_kept() {
    let dir = temp_dir("other");
    save_world(&generate_world(Preset::Small, 5), &dir).unwrap();
    let before = dir_bytes(&dir);
    // The same world again is written again; another seed is refused before anything is written.
    save_world(&generate_world(Preset::Small, 5), &dir).unwrap();
    let e = with_causes(&save_world(&generate_world(Preset::Small, 6), &dir).unwrap_err());
    assert!(
        e.contains("world.json") && e.contains("another world") && e.contains("seed 5"),
        "{e}"
    );
    assert_eq!(dir_bytes(&dir), before);
}

#[test]
fn saved_world_loads_back_equal() {
    let dir = temp_dir("rt");
    let world = generate_world(Preset::Small, 9);
    save_world(&world, &dir).unwrap();
    let loaded = load_world(&dir).unwrap();
    assert_eq!(loaded.scenes.len(), world.scenes.len());
    for (x, y) in loaded.scenes.iter().zip(&world.scenes) {
        assert_eq!(x.objects, y.objects);
        assert_eq!(x.static_elements, y.static_elements);
    }
}

/// Saves a small world, lets `corrupt` edit scene s000's manifest text, and returns the load error.
fn load_error_after(name: &str, corrupt: impl Fn(&str) -> String) -> String {
    let dir = temp_dir(name);
    save_world(&generate_world(Preset::Small, 1), &dir).unwrap();
    let manifest = dir.join("scenes/s000/scene.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, corrupt(&text)).unwrap();
    with_causes(&load_world(&dir).expect_err("corrupt world must not load"))
}

#[test]
fn malformed_manifests_name_file_field_and_reason() {
    let e = load_error_after("trunc", |t| t[..t.len() / 2].to_string());
    assert!(e.contains("scene.json") && e.contains("line"), "{e}");
    let e = load_error_after("type", |t| {
        t.replacen("\"width\": ", "\"width\": \"wide\", \"x\": ", 1)
    });
    assert!(
        e.contains("scene.json") && e.contains("invalid type"),
        "{e}"
    );
    let e = load_error_after("units", |t| {
        t.replacen("\"units\": \"m\"", "\"units\": \"mm\"", 1)
    });
    assert!(e.contains("units") && e.contains("metres"), "{e}");
    // Inverted rectangle: a negative width.
    let e = load_error_after("inverted", |t| {
        let i = t.find("\"width\": ").unwrap() + 9;
        format!("{}-{}", &t[..i], &t[i..])
    });
    assert!(
        e.contains("objects[0].face.width") && e.contains("degenerate or inverted"),
        "{e}"
    );
    // NaN cannot be written in JSON; a huge number is the nearest a file gets (and 1e999 is rejected by the parser).
    let e = load_error_after("nan", |t| {
        t.replacen("\"range\": ", "\"range\": 1e999, \"was\": ", 1)
    });
    assert!(e.contains("scene.json"), "{e}");
}

#[test]
fn missing_or_mismatched_mesh_is_reported() {
    let dir = temp_dir("mesh");
    save_world(&generate_world(Preset::Small, 1), &dir).unwrap();
    let mesh = dir.join("scenes/s001/static.obj");
    std::fs::remove_file(&mesh).unwrap();
    let e = load_world(&dir).unwrap_err().to_string();
    assert!(e.contains("s001/static.obj"), "{e}");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\no floor\nf 1 2 3\n").unwrap();
    let e = load_world(&dir).unwrap_err().to_string();
    assert!(e.contains("static.obj"), "{e}");
}
