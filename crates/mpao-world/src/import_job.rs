//! A scan imported as a one-scene world, as `mpao world import` runs it: the objects file read,
//! the mesh read, the scene built, and each part's sweep checked against it (or its range cut
//! back to where the part stays clear).

use std::path::{Path, PathBuf};

use crate::import::{scene_from_scan, ImportSettings};
use crate::sweep::{cap_ranges, check_world, CappedRange};
use crate::{ArticulatedObject, Split, World, WorldError};

/// What to import.
#[derive(Clone, Debug)]
pub struct ScanImport<'a> {
    /// The scene's id (checked by the caller, as a flag).
    pub scene_id: &'a str,
    /// The scene's split.
    pub split: Split,
    /// The mesh file (OBJ, STL, PLY, glTF/GLB).
    pub mesh: &'a Path,
    /// The objects file: one articulated object, or a list of them.
    pub objects: &'a Path,
    /// Voxel edge and up axis.
    pub settings: ImportSettings,
    /// Cut a part's range back where its sweep meets the scene, instead of refusing the import.
    pub cap_ranges: bool,
}

/// An imported scan.
#[derive(Clone, Debug)]
pub struct ImportedScan {
    /// The one-scene world.
    pub world: World,
    /// The mesh's triangles.
    pub triangles: usize,
    /// The ranges cut back (only with [`ScanImport::cap_ranges`]).
    pub capped: Vec<CappedRange>,
}

/// Why a scan was not imported.
#[derive(Debug, thiserror::Error)]
pub enum ScanImportError {
    /// The mesh, the objects or the scene they make is refused.
    #[error(transparent)]
    Input(#[from] WorldError),
    /// A part's sweep meets the scene.
    #[error("the import is refused (--cap-ranges cuts such ranges back instead)")]
    Sweep(#[source] WorldError),
}

/// Imports `request`'s mesh and objects as a one-scene world, refused (naming the files) when a
/// part's sweep meets the scene unless the ranges are to be cut back.
pub fn import_scan(request: &ScanImport<'_>) -> Result<ImportedScan, ScanImportError> {
    let objects = read_objects(request.objects)?;
    let triangles = crate::mesh_file::read_mesh(request.mesh)?;
    let mut scene = scene_from_scan(
        request.scene_id,
        request.split,
        &triangles,
        objects,
        request.settings,
        request.mesh,
    )?;
    let paths: Vec<PathBuf> = vec![request.objects.to_path_buf()];
    let capped = if request.cap_ranges {
        cap_ranges(&mut scene, request.objects)?
    } else {
        Vec::new()
    };
    let world = World {
        preset: "import".into(),
        seed: 0,
        scenes: vec![scene],
    };
    if !request.cap_ranges {
        check_world(&world, &paths).map_err(ScanImportError::Sweep)?;
    }
    Ok(ImportedScan {
        world,
        triangles: triangles.len(),
        capped,
    })
}

/// The articulated objects of `path`: one object, or a list of them.
fn read_objects(path: &Path) -> Result<Vec<ArticulatedObject>, WorldError> {
    let text = std::fs::read_to_string(path).map_err(|e| WorldError::io(path, e))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| WorldError::json(path, e))?;
    let list = if value.is_array() {
        value
    } else {
        serde_json::Value::Array(vec![value])
    };
    serde_json::from_value(list).map_err(|e| {
        WorldError::invalid(
            path,
            "objects",
            format!("not a list of articulated objects: {e}"),
        )
    })
}
