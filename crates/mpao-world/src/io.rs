//! The on-disk world format.
//!
//! ```text
//! DIR/world.json                 {"format":"mpao-world","version":1,"units":"m","preset":…,"seed":…,
//!                                 "scenes":[{"id":"s000","split":"train","manifest":"scenes/s000/scene.json"},…]}
//! DIR/scenes/<id>/scene.json     the scene manifest: {"id","split","units":"m","mesh":"static.obj",
//!                                 "rooms":[…],"static":[…],"objects":[…]} (see `Scene`)
//! DIR/scenes/<id>/static.obj     static geometry, one OBJ object per `static[].name`
//! ```
//! Lengths are metres, angles radians, the scene frame has z up and the floor at z = 0. Writing is
//! atomic per file (write to a temporary name, then rename) and byte-for-byte deterministic.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::id::{check_id, join_inside};
use crate::mesh_obj::{boxes_to_obj, parse_obj};
use crate::scene::{Room, Scene, Split, StaticElement, World};
use crate::validate::validate_scene;
use crate::{ArticulatedObject, WorldError};

/// Format tag of `world.json`.
pub const FORMAT: &str = "mpao-world";
/// Format version written and read.
pub const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    format: String,
    version: u32,
    units: String,
    preset: String,
    seed: u64,
    scenes: Vec<SceneEntry>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneEntry {
    id: String,
    split: Split,
    manifest: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    id: String,
    split: Split,
    units: String,
    mesh: String,
    rooms: Vec<Room>,
    #[serde(rename = "static")]
    static_elements: Vec<StaticElement>,
    objects: Vec<ArticulatedObject>,
}

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), WorldError> {
    use std::io::Write;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| WorldError::io(dir, e))?;
    }
    // A name of this host, process, call and moment alone, created exclusively: two writers of the
    // same file (two runs, or pods whose process ids coincide) never share a temporary, and
    // whichever renames last leaves a whole file.
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let tmp = path.with_extension(format!(
        "{}.{}-{}-{call}-{nanos:x}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        host_tag(),
        std::process::id()
    ));
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| WorldError::io(&tmp, e))?;
    file.write_all(contents)
        .and_then(|()| file.sync_data())
        .map_err(|e| WorldError::io(&tmp, e))?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| WorldError::io(path, e))
}

/// A short tag of this machine's host name (FNV-1a 32 of `/proc/sys/kernel/hostname`, `h0` where
/// there is none), which temporaries carry so a later run can tell its host's dead writers.
pub fn host_tag() -> String {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let mut h: u32 = 0x811c_9dc5;
    for b in name.trim().bytes() {
        h ^= u32::from(b);
        h = h.wrapping_mul(0x0100_0193);
    }
    format!("h{h:08x}")
}

/// The host tag and process id a temporary of [`write_atomic`] was written by, from its name.
pub fn temporary_writer(path: &Path) -> Option<(String, u32)> {
    let name = path.file_name()?.to_str()?.strip_suffix(".tmp")?;
    let owner = name.rsplit('.').next()?;
    let mut parts = owner.split('-');
    let host = parts.next()?.to_string();
    let pid = parts.next()?.parse().ok()?;
    Some((host, pid))
}

/// Refuses to save a world whose index is `index` into `dir` when `dir` already holds another
/// world: its scenes, labels and models would be mixed with this one's.
fn refuse_other_world(dir: &Path, index: &WorldFile) -> Result<(), WorldError> {
    let path = dir.join("world.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let held: Option<serde_json::Value> = serde_json::from_str(&text).ok();
    if held == serde_json::to_value(index).ok() {
        return Ok(());
    }
    let what = held
        .as_ref()
        .map(|v| format!("preset {}, seed {}", v["preset"], v["seed"]))
        .unwrap_or_else(|| "an unreadable index".into());
    Err(WorldError::invalid(
        &path,
        "world.json",
        format!(
            "the directory already holds another world ({what}); save into an empty or new \
             directory, or delete this one first"
        ),
    ))
}

/// Saves `world` under `dir` (created if needed). A directory that holds another world is
/// refused; one that holds this same world is written again.
pub fn save_world(world: &World, dir: &Path) -> Result<(), WorldError> {
    let mut entries = Vec::new();
    for scene in &world.scenes {
        check_id(&scene.id).map_err(|r| WorldError::invalid(dir, "scene id", r))?;
        entries.push(SceneEntry {
            id: scene.id.clone(),
            split: scene.split,
            manifest: format!("scenes/{}/scene.json", scene.id),
        });
    }
    let index = WorldFile {
        format: FORMAT.into(),
        version: VERSION,
        units: "m".into(),
        preset: world.preset.clone(),
        seed: world.seed,
        scenes: entries,
    };
    refuse_other_world(dir, &index)?;
    for (scene, entry) in world.scenes.iter().zip(&index.scenes) {
        let file = SceneFile {
            id: scene.id.clone(),
            split: scene.split,
            units: "m".into(),
            mesh: "static.obj".into(),
            rooms: scene.rooms.clone(),
            static_elements: scene.static_elements.clone(),
            objects: scene.objects.clone(),
        };
        let json = serde_json::to_vec_pretty(&file).expect("scene serialises");
        write_atomic(&dir.join(&entry.manifest), &json)?;
        let obj = boxes_to_obj(
            scene
                .static_elements
                .iter()
                .map(|e| (e.name.as_str(), &e.shape)),
        );
        write_atomic(
            &dir.join(format!("scenes/{}/static.obj", scene.id)),
            obj.as_bytes(),
        )?;
    }
    write_atomic(
        &dir.join("world.json"),
        &serde_json::to_vec_pretty(&index).expect("index serialises"),
    )
}

fn read(path: &Path) -> Result<String, WorldError> {
    std::fs::read_to_string(path).map_err(|e| WorldError::io(path, e))
}

/// Loads and validates a world saved by [`save_world`] (or written by hand in the same format),
/// refusing one whose parts sweep into their scene ([`crate::sweep::check_world`]).
pub fn load_world(dir: &Path) -> Result<World, WorldError> {
    let index_path = dir.join("world.json");
    let text = read(&index_path)?;
    let index: WorldFile =
        serde_json::from_str(&text).map_err(|e| WorldError::json(&index_path, e))?;
    if index.format != FORMAT {
        return Err(WorldError::invalid(
            &index_path,
            "format",
            format!("{:?} is not {FORMAT:?}", index.format),
        ));
    }
    if index.version != VERSION {
        return Err(WorldError::invalid(
            &index_path,
            "version",
            format!(
                "{} is not supported (this mpao reads {VERSION})",
                index.version
            ),
        ));
    }
    check_units(&index.units, &index_path)?;
    let mut scenes = Vec::with_capacity(index.scenes.len());
    let mut paths = Vec::with_capacity(index.scenes.len());
    for (i, entry) in index.scenes.iter().enumerate() {
        check_id(&entry.id)
            .map_err(|r| WorldError::invalid(&index_path, format!("scenes[{i}].id"), r))?;
        let path = manifest_path(dir, &entry.manifest).ok_or_else(|| {
            WorldError::invalid(
                &index_path,
                format!("scenes[{i}].manifest"),
                format!(
                    "{:?} is not inside the world: manifests are relative paths under scenes/ \
                     (e.g. scenes/{}/scene.json), without `..`",
                    entry.manifest, entry.id
                ),
            )
        })?;
        let scene = load_scene(&path)?;
        if scene.id != entry.id || scene.split != entry.split {
            return Err(WorldError::invalid(
                &index_path,
                format!("scenes[{i}]"),
                format!(
                    "lists {}/{} but {} holds {}/{}",
                    entry.id,
                    entry.split.as_str(),
                    path.display(),
                    scene.id,
                    scene.split.as_str()
                ),
            ));
        }
        scenes.push(scene);
        paths.push(path);
    }
    let mut seen = std::collections::HashSet::new();
    for scene in &scenes {
        for o in &scene.objects {
            if !seen.insert(o.id.as_str()) {
                return Err(WorldError::invalid(
                    &index_path,
                    "scenes",
                    format!("object id {} appears twice", o.id),
                ));
            }
        }
    }
    let world = World {
        preset: index.preset,
        seed: index.seed,
        scenes,
    };
    crate::sweep::check_world(&world, &paths)?;
    Ok(world)
}

/// The manifest's path when it lies under `dir/scenes/`, the part of the world its hash covers.
fn manifest_path(dir: &Path, manifest: &str) -> Option<PathBuf> {
    manifest
        .starts_with("scenes/")
        .then(|| join_inside(dir, manifest))
        .flatten()
}

fn check_units(units: &str, path: &Path) -> Result<(), WorldError> {
    if units == "m" {
        Ok(())
    } else {
        Err(WorldError::invalid(
            path,
            "units",
            format!("{units:?}: mpao worlds are in metres (\"m\"); convert the file"),
        ))
    }
}

/// Loads and validates one scene manifest and its mesh.
pub fn load_scene(path: &Path) -> Result<Scene, WorldError> {
    let text = read(path)?;
    let file: SceneFile = serde_json::from_str(&text).map_err(|e| WorldError::json(path, e))?;
    check_units(&file.units, path)?;
    let scene = Scene {
        id: file.id,
        split: file.split,
        rooms: file.rooms,
        static_elements: file.static_elements,
        objects: file.objects,
    };
    validate_scene(&scene, path)?;
    let scene_dir = path.parent().unwrap_or(Path::new("."));
    let mesh_path = join_inside(scene_dir, &file.mesh)
        .filter(|_| !file.mesh.contains('/') && !file.mesh.contains('\\'))
        .ok_or_else(|| {
            WorldError::invalid(
                path,
                "mesh",
                format!(
                    "{:?} is not a file name in the scene's directory (e.g. \"static.obj\")",
                    file.mesh
                ),
            )
        })?;
    let mesh = parse_obj(&read(&mesh_path)?, &mesh_path)?;
    check_mesh_matches(&scene, &mesh, &mesh_path)?;
    Ok(scene)
}

/// Every static element must have an OBJ object whose vertices lie on its box (within 1 mm).
fn check_mesh_matches(
    scene: &Scene,
    mesh: &crate::mesh_obj::ObjMesh,
    path: &Path,
) -> Result<(), WorldError> {
    let by_object = mesh.vertices_by_object();
    for e in &scene.static_elements {
        let Some(indices) = by_object.get(e.name.as_str()) else {
            return Err(WorldError::Mesh {
                path: path.to_path_buf(),
                reason: format!(
                    "no object named {:?} (static element of the manifest)",
                    e.name
                ),
            });
        };
        for &i in indices {
            let d = e.shape.signed_distance(&mesh.vertices[i]).abs();
            if d > 1e-3 {
                return Err(WorldError::Mesh {
                    path: path.to_path_buf(),
                    reason: format!(
                        "object {:?}: vertex {} is {:.3} m off the box the manifest gives",
                        e.name,
                        i + 1,
                        d
                    ),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_name_their_host_and_process() {
        let name = format!(
            "o1.safetensors.{}-{}-3-1a2b.tmp",
            host_tag(),
            std::process::id()
        );
        let (host, pid) = temporary_writer(Path::new(&name)).unwrap();
        assert_eq!((host, pid), (host_tag(), std::process::id()));
        assert_eq!(temporary_writer(Path::new("o1.safetensors")), None);
        let dir = std::env::temp_dir().join(format!("mpao_atomic_{}", std::process::id()));
        write_atomic(&dir.join("a.json"), b"{}").unwrap();
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(
            names,
            vec![std::ffi::OsString::from("a.json")],
            "no temporary is left"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
