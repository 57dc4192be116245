//! Fuzz targets for every parser and loader, on the stable toolchain: proptest mutates valid seed
//! inputs (byte flips, insertions, deletions, truncations, splices of JSON tokens) and each
//! reader must return `Ok` or a typed error — never panic, hang or allocate without bound.
//!
//! CI runs proptest's default 256 cases per target. The long run (docs/hostile_input.md) sets
//! `PROPTEST_CASES`, e.g. `PROPTEST_CASES=200000 cargo test --release -p mpao-cli --test fuzz`.

use std::path::Path;

use proptest::prelude::*;

/// One edit of a byte string.
#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Truncate(usize),
}

/// Tokens that turn valid JSON, XML, OBJ or PLY into its nearest invalid neighbours.
const TOKENS: &[&[u8]] = &[
    b"NaN",
    b"-1",
    b"1e308",
    b"-0",
    b"null",
    b"\"\"",
    b"[]",
    b"{}",
    b"0",
    b"4294967296",
    b"18446744073709551616",
    b"\"../x\"",
    b"\xff\xfe",
    b"</",
    b">",
    b"\n",
    b"/",
    b"\"",
    b",",
    b"-",
    b"1e-300",
    b"99999999",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Flip(p, b)),
        (any::<usize>(), prop::sample::select(TOKENS))
            .prop_map(|(p, t)| Edit::Insert(p, t.to_vec())),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(p, b)| Edit::Insert(p, b)),
        (any::<usize>(), 1usize..16).prop_map(|(p, n)| Edit::Delete(p, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn mutate(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for e in edits {
        let len = v.len().max(1);
        match e {
            Edit::Flip(p, b) if !v.is_empty() => {
                let i = p % v.len();
                v[i] ^= b | 1;
            }
            Edit::Flip(..) => {}
            Edit::Insert(p, bytes) => {
                let at = p % (v.len() + 1);
                v.splice(at..at, bytes.iter().copied());
            }
            Edit::Delete(p, n) => {
                let at = p % len;
                let end = (at + n).min(v.len());
                if at < end {
                    v.drain(at..end);
                }
            }
            Edit::Truncate(p) => v.truncate(p % len),
        }
    }
    v
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec(edit(), 1..6)
}

/// A valid scene of the `small` world, made once.
fn seed_world() -> &'static Path {
    static DIR: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("fuzz-seed-world-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut world =
            mpao_world::generate::generate_world(mpao_world::generate::Preset::Small, 1);
        world.scenes.truncate(1);
        mpao_world::io::save_world(&world, &dir).unwrap();
        dir
    })
}

fn seed_file(rel: &str) -> Vec<u8> {
    std::fs::read(seed_world().join(rel)).unwrap()
}

fn corpus(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/corpus/files")
            .join(name),
    )
    .unwrap()
}

/// A scratch directory per target and process (long runs start several processes).
fn scratch(target: &str) -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fuzz-{target}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

proptest! {
    #[test]
    fn obj_meshes(e in edits()) {
        let text = String::from_utf8_lossy(&mutate(&seed_file("scenes/s000/static.obj"), &e)).into_owned();
        let _ = mpao_world::mesh_obj::parse_obj(&text, Path::new("fuzz.obj"));
    }

    #[test]
    fn ply_meshes(e in edits()) {
        let seed = corpus("negative_index.ply");
        let seed = String::from_utf8(seed).unwrap().replace("3 0 1 -1", "3 0 1 2").into_bytes();
        let _ = mpao_world::mesh_ply::read_ply(&mutate(&seed, &e), Path::new("fuzz.ply"));
    }

    #[test]
    fn glb_scans(e in edits()) {
        let _ = mpao_world::mesh_glb::read_glb(&mutate(&corpus("deep.glb"), &e), Path::new("fuzz.glb"));
    }

    #[test]
    fn world_and_scene_manifests(e in edits(), which in 0usize..3) {
        let dir = scratch("world");
        let _ = std::fs::remove_dir_all(dir.join("w"));
        let w = dir.join("w");
        std::fs::create_dir_all(w.join("scenes/s000")).unwrap();
        let files = ["world.json", "scenes/s000/scene.json", "scenes/s000/static.obj"];
        for (k, f) in files.iter().enumerate() {
            let bytes = seed_file(f);
            let bytes = if k == which { mutate(&bytes, &e) } else { bytes };
            std::fs::write(w.join(f), bytes).unwrap();
        }
        let _ = mpao_world::io::load_world(&w);
    }

    #[test]
    fn articulated_objects(e in edits()) {
        // The objects `mpao world import` reads, as `mpao annotate lift` prints them.
        let scene: serde_json::Value = serde_json::from_slice(&seed_file("scenes/s000/scene.json")).unwrap();
        let object = serde_json::to_vec(&scene["objects"][0]).unwrap();
        if let Ok(o) = serde_json::from_slice::<mpao_world::ArticulatedObject>(&mutate(&object, &e)) {
            let _ = mpao_world::validate::validate_object(&o, "objects[0]", Path::new("fuzz.json"));
            let _ = o.waypoints(10);
        }
    }

    #[test]
    fn urdfs(e in edits()) {
        let text = String::from_utf8_lossy(&mutate(mpao_robot::panda::URDF.as_bytes(), &e)).into_owned();
        if let Ok(chain) = mpao_robot::SerialChain::from_urdf_str(&text, None, mpao_robot::panda::TCP_LINK) {
            let mut data = mpao_robot::KinematicsData::new(&chain);
            chain.forward_kinematics(&mut data, &vec![0.0; chain.dof()]);
        }
    }

    #[test]
    fn camera_files(e in edits()) {
        let path = scratch("camera").join("c_camera.json");
        std::fs::write(&path, mutate(&corpus("camera_32x24.json"), &e)).unwrap();
        let _ = mpao_render::view_files::read_camera(&path);
    }

    #[test]
    fn depth_images(e in edits()) {
        let path = scratch("depth").join("d.png");
        std::fs::write(&path, mutate(&corpus("depth_1m.png"), &e)).unwrap();
        let _ = mpao_render::view_files::read_depth_png(&path, 32, 24);
    }

    #[test]
    fn label_files_and_manifests(e in edits(), which in 0usize..3) {
        let dir = scratch("labels");
        let theta = mpao_search::theta::ThetaSet {
            arms: vec![mpao_robot::panda::READY.to_vec(); 10],
            provenance: "fuzz".into(),
    ..Default::default()
        };
        let manifest = mpao_search::dataset::Manifest::new("fnv1a64:0".into(), theta.clone(), vec!["o1".into()], 3);
        let labels = vec![mpao_search::label::CandidateLabel {
            reason: mpao_search::label::Reason::ALL[0],
            translation_deviation: 0.001,
            rotation_deviation: 0.002,
        }; mpao_search::theta::SIZE];
        mpao_search::dataset::write_object(&dir, &manifest, "o1", &labels).unwrap();
        let object = mpao_search::dataset::object_path(&dir, "o1");
        match which {
            0 => {
                std::fs::write(&object, mutate(&std::fs::read(&object).unwrap(), &e)).unwrap();
                let _ = mpao_search::dataset::read_object_of(&dir, &manifest, "o1");
            }
            1 => {
                let text = serde_json::to_vec(&manifest).unwrap();
                std::fs::write(dir.join("manifest.json"), mutate(&text, &e)).unwrap();
                let _ = mpao_search::dataset::Manifest::read(&dir);
            }
            _ => {
                let path = dir.join("theta.json");
                std::fs::write(&path, mutate(&serde_json::to_vec(&theta).unwrap(), &e)).unwrap();
                let _ = mpao_search::theta::ThetaSet::read(&path, 7);
            }
        }
    }

    #[test]
    fn model_directories(e in edits()) {
        let dir = scratch("model");
        std::fs::write(dir.join("model.json"), mutate(&corpus("nan_model/model.json"), &e)).unwrap();
        let _ = mpao_rank::store::read_info(&dir);
        let weights = dir.join("model.safetensors");
        std::fs::write(&weights, mutate(&corpus("nan_model/model.safetensors"), &e)).unwrap();
        let _ = mpao_rank::store::check_finite_weights(&std::fs::read(&weights).unwrap(), &weights);
        std::fs::write(dir.join("theta.json"), mutate(&corpus("nan_model/theta.json"), &e)).unwrap();
        let _ = mpao_rank::model_dir::ModelDir::at(&dir).theta(7);
    }
}
