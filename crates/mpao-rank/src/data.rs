//! Training samples: views of each object rendered from the world (the same views the evaluation
//! uses, by seed) paired with the object's 7040 feasibility labels from `mpao label`.

use std::path::{Path, PathBuf};

use mpao_render::rgbd::RenderScene;
use mpao_render::views::{sample_views, View, ViewSettings};
use mpao_search::dataset::{object_path, LabelSet};
use mpao_search::theta::SIZE;
use mpao_world::{ArticulationType, Scene, Split, World};
use rayon::prelude::*;

use crate::input::InputImage;
use crate::model::RankNetConfig;
use crate::RankError;

/// One image of one object with its labels.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Object id.
    pub object: String,
    /// Its articulation type.
    pub articulation: ArticulationType,
    /// The network's input image.
    pub image: InputImage,
    /// 1 where the candidate θ0 of that index is feasible, else 0 (`SIZE` entries).
    pub labels: Vec<u8>,
}

/// Seed of the views of a split: training, validation and test views never coincide.
pub fn view_seed(seed: u64, split: Split) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (split as u64 + 1)
}

/// The network input of one view.
pub fn input_of_view(view: &View, config: &RankNetConfig) -> InputImage {
    let img = &view.image;
    InputImage::from_rgb(
        &view.rgb_with_marker(),
        img.width as usize,
        img.height as usize,
        view.handle_pixel,
        config.input_width,
        config.input_height,
    )
}

/// The feasibility labels of `object` in the label dataset `labels`.
pub fn read_labels(labels: &LabelSet, object: &str) -> Result<Vec<u8>, RankError> {
    if !labels.has(object) {
        return Err(RankError::MissingLabels {
            path: object_path(labels.dir(), object),
            object: object.into(),
        });
    }
    let labels = labels.object(object)?;
    Ok(labels.iter().map(|l| u8::from(l.feasible())).collect())
}

/// Calls `f(scene, object index)` for every object of `split`, scenes in parallel; results in
/// world order.
pub fn map_objects<T: Send>(
    world: &World,
    split: Split,
    f: &(dyn Fn(&Scene, &RenderScene, usize) -> T + Sync),
) -> Vec<T> {
    map_objects_in(world, &objects_of(world, split), f)
}

/// The (scene index, object index) of every object of `split`, in world order.
pub fn objects_of(world: &World, split: Split) -> Vec<(usize, usize)> {
    world
        .scenes
        .iter()
        .enumerate()
        .filter(|(_, s)| s.split == split)
        .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
        .collect()
}

/// Calls `f(scene, object index)` for each of `objects` (scene index, object index), scenes in
/// parallel, each scene's renderer built once; results in the order of `objects`.
pub fn map_objects_in<T: Send>(
    world: &World,
    objects: &[(usize, usize)],
    f: &(dyn Fn(&Scene, &RenderScene, usize) -> T + Sync),
) -> Vec<T> {
    let mut by_scene: Vec<(usize, Vec<usize>)> = Vec::new();
    for &(si, oi) in objects {
        match by_scene.last_mut() {
            Some((s, list)) if *s == si => list.push(oi),
            _ => by_scene.push((si, vec![oi])),
        }
    }
    by_scene
        .par_iter()
        .flat_map_iter(|(si, list)| {
            let scene = &world.scenes[*si];
            let render_scene = RenderScene::new(scene);
            list.iter()
                .map(|&i| f(scene, &render_scene, i))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// How [`build_samples`] draws and encodes views.
pub struct SampleSettings<'a> {
    /// Seed of the views.
    pub seed: u64,
    /// The network's input encoding.
    pub config: &'a RankNetConfig,
    /// Set, the objects not yet rendered are skipped and the call ends with
    /// [`RankError::Interrupted`].
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
}

/// Samples of `split`: up to `views` views per object (objects with no valid view are skipped),
/// labels from `labels`. `progress` is called once per object.
pub fn build_samples(
    world: &World,
    labels: &LabelSet,
    split: Split,
    views: usize,
    sampling: &SampleSettings<'_>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Sample>, RankError> {
    let settings = ViewSettings::default();
    let (seed, config) = (sampling.seed, sampling.config);
    let stopped = || {
        sampling
            .stop
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
    };
    let per_object = map_objects(world, split, &|scene, render_scene, i| {
        if stopped() {
            return Err(RankError::Interrupted);
        }
        let object = &scene.objects[i];
        let labels = read_labels(labels, &object.id);
        let images: Vec<InputImage> = sample_views(
            scene,
            render_scene,
            i,
            views,
            view_seed(seed, split),
            settings,
        )
        .iter()
        .map(|v| input_of_view(v, config))
        .collect();
        progress();
        labels.map(|labels| {
            images
                .into_iter()
                .map(|image| Sample {
                    object: object.id.clone(),
                    articulation: object.articulation,
                    image,
                    labels: labels.clone(),
                })
                .collect::<Vec<_>>()
        })
    });
    let mut samples = Vec::new();
    for s in per_object {
        samples.extend(s?);
    }
    debug_assert!(samples.iter().all(|s| s.labels.len() == SIZE));
    Ok(samples)
}

/// Where a label dataset's manifest says its world is, if it recorded it.
pub fn world_of_labels(labels_dir: &Path) -> Option<PathBuf> {
    mpao_search::dataset::Manifest::read(labels_dir)
        .ok()?
        .world_dir
        .map(PathBuf::from)
}
