//! The procedural world generator: houses made of a kitchen and bathrooms, and the presets.
//!
//! Each scene is one house: a kitchen and one to three bathrooms side by side. Scenes are generated
//! with more objects than a split needs, then objects are dropped at random, per articulation type,
//! until the split has exactly its target counts (`paper`: Table I). A dropped object's part stays
//! in the scene as static geometry, so it still shapes collisions and images. Everything derives
//! from the seed through ChaCha8 streams, so the same seed gives a byte-identical world.

mod bathroom;
mod builder;
mod kitchen;
mod room;
mod utility;

use nalgebra::{Vector2, Vector3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use builder::{uniform, SceneBuilder};
use room::{RoomBox, WALL};

use crate::object::{ArticulatedObject, ArticulationType, PartShape};
use crate::scene::{ElementKind, OrientedBox, Scene, Split, World};

/// A generator preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// 97 scenes split 65/17/15 with exactly Table I's object counts.
    Paper,
    /// 4 small scenes (2 train, 1 val, 1 test) of at most 10 objects each, for tests and the demo.
    Small,
}

impl Preset {
    /// Parses `paper` or `small`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "paper" => Some(Self::Paper),
            "small" => Some(Self::Small),
            _ => None,
        }
    }

    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Small => "small",
        }
    }
}

/// Scenes and per-type object counts of one split (types in [`ArticulationType::PAPER`] order).
#[derive(Clone, Copy, Debug)]
pub struct SplitTarget {
    /// The split.
    pub split: Split,
    /// Number of scenes.
    pub scenes: usize,
    /// Exact object counts per type, or `None` to cap each scene at `per_scene_cap` objects instead.
    pub counts: Option<[usize; 4]>,
    /// For presets without counts: most objects kept per scene.
    pub per_scene_cap: usize,
}

/// Table I of the paper.
pub const PAPER_TARGETS: [SplitTarget; 3] = [
    SplitTarget {
        split: Split::Train,
        scenes: 65,
        counts: Some([865, 1325, 146, 202]),
        per_scene_cap: 0,
    },
    SplitTarget {
        split: Split::Val,
        scenes: 17,
        counts: Some([191, 335, 40, 24]),
        per_scene_cap: 0,
    },
    SplitTarget {
        split: Split::Test,
        scenes: 15,
        counts: Some([211, 332, 40, 47]),
        per_scene_cap: 0,
    },
];

const SMALL_TARGETS: [SplitTarget; 3] = [
    SplitTarget {
        split: Split::Train,
        scenes: 2,
        counts: None,
        per_scene_cap: 10,
    },
    SplitTarget {
        split: Split::Val,
        scenes: 1,
        counts: None,
        per_scene_cap: 10,
    },
    SplitTarget {
        split: Split::Test,
        scenes: 1,
        counts: None,
        per_scene_cap: 10,
    },
];

/// Generates a world from a preset and a seed.
pub fn generate_world(preset: Preset, seed: u64) -> World {
    let targets: &[SplitTarget] = match preset {
        Preset::Paper => &PAPER_TARGETS,
        Preset::Small => &SMALL_TARGETS,
    };
    let mut scenes = Vec::new();
    let mut next_id = 0;
    for (split_index, target) in targets.iter().enumerate() {
        let ids: Vec<String> = (next_id..next_id + target.scenes)
            .map(|i| format!("s{i:03}"))
            .collect();
        next_id += target.scenes;
        scenes.extend(generate_split(
            target,
            &ids,
            seed,
            split_index as u64,
            preset == Preset::Small,
        ));
    }
    if preset == Preset::Small {
        scenes.push(generate_utility_scene(&format!("s{next_id:03}"), seed));
    }
    World {
        preset: preset.as_str().into(),
        seed,
        scenes,
    }
}

/// The `small` preset's test scene of sliding panels (its own random stream, so the other
/// scenes are those of a world without it).
fn generate_utility_scene(id: &str, seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::MAX);
    let mut b = SceneBuilder::new(id);
    let room = RoomBox {
        min: Vector2::new(0.0, 0.0),
        max: Vector2::new(uniform(&mut rng, 3.2, 3.8), uniform(&mut rng, 2.8, 3.4)),
        height: uniform(&mut rng, 2.4, 2.7),
    };
    utility::add_utility_room(&mut b, &mut rng, room);
    finish_scene(b, id, Split::Test)
}

fn generate_split(
    target: &SplitTarget,
    ids: &[String],
    seed: u64,
    split_index: u64,
    small: bool,
) -> Vec<Scene> {
    for attempt in 0u64.. {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(split_index * 1_000_003 + attempt);
        let mut scenes: Vec<Scene> = ids
            .iter()
            .map(|id| generate_house(&mut rng, id, target.split, small))
            .collect();
        match target.counts {
            Some(counts) => {
                let have = count_by_type(&scenes);
                if have.iter().zip(&counts).any(|(h, c)| h < c) {
                    continue; // not enough of some type this time: draw again
                }
                for (t, (&h, &c)) in ArticulationType::PAPER.iter().zip(have.iter().zip(&counts)) {
                    drop_objects(&mut scenes, &mut rng, *t, h - c);
                }
            }
            None => {
                for scene in &mut scenes {
                    cap_scene(scene, &mut rng, target.per_scene_cap);
                }
            }
        }
        for scene in &mut scenes {
            renumber(scene);
        }
        return scenes;
    }
    unreachable!("the attempt loop only ends by returning")
}

fn count_by_type(scenes: &[Scene]) -> [usize; 4] {
    let mut counts = [0; 4];
    for o in scenes.iter().flat_map(|s| &s.objects) {
        counts[ArticulationType::PAPER
            .iter()
            .position(|t| *t == o.articulation)
            .expect("known type")] += 1;
    }
    counts
}

/// Drops `n` objects of type `t`, chosen uniformly over the split, leaving their parts as static boxes.
fn drop_objects(scenes: &mut [Scene], rng: &mut ChaCha8Rng, t: ArticulationType, n: usize) {
    let mut candidates: Vec<(usize, usize)> = scenes
        .iter()
        .enumerate()
        .flat_map(|(si, s)| {
            s.objects
                .iter()
                .enumerate()
                .filter(|(_, o)| o.articulation == t)
                .map(move |(oi, _)| (si, oi))
        })
        .collect();
    candidates.shuffle(rng);
    let mut chosen: Vec<(usize, usize)> = candidates.into_iter().take(n).collect();
    chosen.sort_unstable_by(|a, b| b.cmp(a)); // remove from the back so indices stay valid
    for (si, oi) in chosen {
        let object = scenes[si].objects.remove(oi);
        freeze_part(&mut scenes[si], &object);
    }
}

/// Keeps at most `cap` objects in a scene, at least one of each type it has.
fn cap_scene(scene: &mut Scene, rng: &mut ChaCha8Rng, cap: usize) {
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.shuffle(rng);
    let mut keep = Vec::new();
    for t in ArticulationType::PAPER {
        if let Some(&i) = order.iter().find(|&&i| scene.objects[i].articulation == t) {
            keep.push(i);
        }
    }
    for &i in &order {
        if keep.len() >= cap {
            break;
        }
        if !keep.contains(&i) {
            keep.push(i);
        }
    }
    keep.truncate(cap);
    keep.sort_unstable();
    let objects = std::mem::take(&mut scene.objects);
    for (i, o) in objects.into_iter().enumerate() {
        if keep.contains(&i) {
            scene.objects.push(o);
        } else {
            freeze_part(scene, &o);
        }
    }
}

/// Adds a dropped object's closed part to the static geometry (its bounding box, upright).
fn freeze_part(scene: &mut Scene, o: &ArticulatedObject) {
    let shape = o.closed_part_box();
    let material = match o.part {
        PartShape::Prism { .. } => "ceramic",
        PartShape::Box { .. } => "wood",
    };
    let name = format!("frozen_{}", o.id);
    scene.static_elements.push(crate::scene::StaticElement {
        name,
        kind: ElementKind::Carcass,
        material: material.into(),
        shape,
    });
}

/// Gives objects consecutive ids after dropping.
fn renumber(scene: &mut Scene) {
    for (k, o) in scene.objects.iter_mut().enumerate() {
        o.id = format!("{}_o{k:03}", scene.id);
    }
}

/// One house: a kitchen and bathrooms side by side along x, on one floor slab.
fn generate_house(rng: &mut ChaCha8Rng, id: &str, split: Split, small: bool) -> Scene {
    let mut b = SceneBuilder::new(id);
    let height = uniform(rng, 2.4, 2.8);
    let (kw, kd) = if small {
        (uniform(rng, 3.0, 4.0), uniform(rng, 3.0, 3.8))
    } else {
        (uniform(rng, 3.6, 6.2), uniform(rng, 3.4, 5.5))
    };
    let kitchen = RoomBox {
        min: Vector2::new(0.0, 0.0),
        max: Vector2::new(kw, kd),
        height,
    };
    kitchen::add_kitchen(&mut b, rng, kitchen);
    let baths = if small {
        1
    } else {
        [1, 1, 2, 2, 2, 3][rng.random_range(0..6)]
    };
    let mut x = kw + 2.0 * WALL;
    for _ in 0..baths {
        let (bw, bd) = (uniform(rng, 1.7, 3.0), uniform(rng, 1.7, 3.0));
        let room = RoomBox {
            min: Vector2::new(x, 0.0),
            max: Vector2::new(x + bw, bd),
            height,
        };
        bathroom::add_bathroom(&mut b, rng, room);
        x += bw + 2.0 * WALL;
    }
    finish_scene(b, id, split)
}

/// The scene of builder `b`, with one floor slab per room (its top is z = 0) under the room and
/// its walls.
fn finish_scene(mut b: SceneBuilder, id: &str, split: Split) -> Scene {
    let floors: Vec<crate::scene::StaticElement> = b
        .rooms
        .iter()
        .enumerate()
        .map(|(k, r)| crate::scene::StaticElement {
            name: format!("floor_{k}"),
            kind: ElementKind::Floor,
            material: if r.kind == crate::scene::RoomKind::Kitchen {
                "wood"
            } else {
                "tile"
            }
            .into(),
            shape: OrientedBox::from_min_max(
                Vector3::new(r.min[0] - WALL, r.min[1] - WALL, -0.05),
                Vector3::new(r.max[0] + WALL, r.max[1] + WALL, 0.0),
            ),
        })
        .collect();
    b.elements.splice(0..0, floors);
    Scene {
        id: id.to_string(),
        split,
        rooms: b.rooms,
        static_elements: b.elements,
        objects: b.objects,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::world_stats;

    #[test]
    fn small_preset_is_small_and_has_every_type() {
        let world = generate_world(Preset::Small, 3);
        assert_eq!(world.scenes.len(), 5);
        let stats = world_stats(&world);
        assert!(stats.total.objects <= 44);
        for t in ArticulationType::ALL {
            assert!(stats.total.of_type(t) > 0, "{t:?}");
        }
        // The sliding panels are the last test scene's, and only there.
        let utility = world.scenes.last().unwrap();
        assert_eq!((utility.id.as_str(), utility.split), ("s004", Split::Test));
        assert_eq!(stats.total.sliding, utility.objects.len());
        assert!(utility
            .objects
            .iter()
            .all(|o| o.articulation == ArticulationType::Sliding));
        for o in &utility.objects {
            crate::validate::validate_object(o, &o.id, std::path::Path::new("small"))
                .unwrap_or_else(|e| panic!("{e}"));
        }
    }

    #[test]
    fn the_paper_preset_has_no_sliding_panels_and_its_side_hinges_pivot_behind_the_face() {
        let world = generate_world(Preset::Paper, 0);
        let objects: Vec<&ArticulatedObject> =
            world.scenes.iter().flat_map(|s| &s.objects).collect();
        assert!(objects
            .iter()
            .all(|o| o.articulation != ArticulationType::Sliding));
        let side_hinged =
            |o: &&&ArticulatedObject| o.articulation == ArticulationType::VerticalHinge;
        for o in objects.iter().filter(side_hinged) {
            let axis = o.hinge_axis().unwrap();
            let behind = (o.face.center - axis.point).dot(&o.face.normal);
            assert!(behind > 0.005 && behind <= 0.04, "{}: {behind}", o.id);
        }
    }
}
