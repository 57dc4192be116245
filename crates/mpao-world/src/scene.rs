//! Scenes and worlds: static geometry plus articulated objects, split into train/val/test by scene.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::object::ArticulatedObject;

/// Dataset split; all objects of a scene share it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// Training scenes.
    Train,
    /// Validation scenes.
    Val,
    /// Test scenes.
    Test,
}

impl Split {
    /// The three splits in order.
    pub const ALL: [Self; 3] = [Self::Train, Self::Val, Self::Test];

    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Train => "train",
            Self::Val => "val",
            Self::Test => "test",
        }
    }

    /// Parses `train`, `val` or `test`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.as_str() == s)
    }
}

/// What a static element is (for rendering and for which checks apply).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementKind {
    /// Floor slab (its top is z = 0).
    Floor,
    /// Room wall.
    Wall,
    /// Counter top or vanity top.
    Counter,
    /// Cabinet carcass, appliance body, toilet bowl or tank, fixed panels.
    Carcass,
    /// Appliance body (fridge, oven, dishwasher, microwave).
    Appliance,
    /// Loose objects: items on counters, stools, tables, bins.
    Clutter,
    /// Bathroom fixtures: toilet bowl and tank, bathtub, sink basin.
    Fixture,
}

/// An oriented box (m): the collision primitive of static geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientedBox {
    /// Centre (scene frame).
    pub center: Vector3<f64>,
    /// Half extents along the box's own axes.
    pub half_extents: Vector3<f64>,
    /// Rotation about the vertical axis (rad); static boxes are upright.
    pub yaw: f64,
}

impl OrientedBox {
    /// An axis-aligned box from its min and max corners.
    pub fn from_min_max(min: Vector3<f64>, max: Vector3<f64>) -> Self {
        Self {
            center: (min + max) / 2.0,
            half_extents: (max - min) / 2.0,
            yaw: 0.0,
        }
    }

    /// Rotation of the box's axes into the scene.
    pub fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw)
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let r = self.rotation();
        let h = self.half_extents;
        let mut out = [Vector3::zeros(); 8];
        for (i, c) in out.iter_mut().enumerate() {
            let s = Vector3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            );
            *c = self.center + r * s;
        }
        out
    }

    /// Signed distance from `p` to the box surface (negative inside).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        let local = self.rotation().inverse() * (p - self.center);
        let q = local.abs() - self.half_extents;
        let outside = Vector3::new(q.x.max(0.0), q.y.max(0.0), q.z.max(0.0)).norm();
        outside + q.x.max(q.y).max(q.z).min(0.0)
    }

    /// Horizontal distance (m) from `p` to the box's footprint (0 above, below or inside it).
    pub fn horizontal_distance(&self, p: &Vector3<f64>) -> f64 {
        let local = self.rotation().inverse() * (p - self.center);
        let q = local.abs() - self.half_extents;
        q.x.max(0.0).hypot(q.y.max(0.0))
    }
}

/// One piece of static scene geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticElement {
    /// Name, unique in the scene; also the object name in the scene's OBJ mesh.
    pub name: String,
    /// What it is.
    pub kind: ElementKind,
    /// Surface material for rendering (`wood`, `laminate`, `metal`, `tile`, `paint`, …).
    pub material: String,
    /// Its collision primitive.
    #[serde(rename = "box")]
    pub shape: OrientedBox,
}

impl StaticElement {
    /// An axis-aligned box element of `kind` between `min` and `max` (m), material `wood`.
    pub fn aligned_box(name: &str, kind: ElementKind, min: [f64; 3], max: [f64; 3]) -> Self {
        Self {
            name: name.into(),
            kind,
            material: "wood".into(),
            shape: OrientedBox::from_min_max(Vector3::from(min), Vector3::from(max)),
        }
    }
}

/// Room type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoomKind {
    /// A kitchen.
    Kitchen,
    /// A bathroom.
    Bathroom,
}

/// A room of a scene (scenes are houses: a kitchen and bathrooms).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// Kitchen or bathroom.
    pub kind: RoomKind,
    /// Floor rectangle min corner (m).
    pub min: [f64; 2],
    /// Floor rectangle max corner (m).
    pub max: [f64; 2],
    /// Ceiling height (m).
    pub height: f64,
    /// Layout name (`straight`, `l_shape`, `u_shape`, `island`, `bathroom`).
    pub layout: String,
}

/// A scene: static geometry and its articulated objects.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Scene id, `s000` … .
    pub id: String,
    /// Split of every object in it.
    pub split: Split,
    /// Rooms, for context and rendering.
    pub rooms: Vec<Room>,
    /// Static geometry.
    #[serde(rename = "static")]
    pub static_elements: Vec<StaticElement>,
    /// Articulated objects.
    pub objects: Vec<ArticulatedObject>,
}

/// A whole ArtObjSim world: scenes with their splits.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Generator preset or `import`.
    pub preset: String,
    /// Seed it was generated from.
    pub seed: u64,
    /// The scenes.
    pub scenes: Vec<Scene>,
}

impl World {
    /// Finds an object by id, with its scene.
    pub fn object(&self, id: &str) -> Option<(&Scene, &ArticulatedObject)> {
        self.object_index(id).map(|(s, i)| (s, &s.objects[i]))
    }

    /// Finds an object by id: its scene and its index there.
    pub fn object_index(&self, id: &str) -> Option<(&Scene, usize)> {
        self.scenes
            .iter()
            .find_map(|s| s.objects.iter().position(|o| o.id == id).map(|i| (s, i)))
    }

    /// Finds a scene by id.
    pub fn scene(&self, id: &str) -> Option<&Scene> {
        self.scenes.iter().find(|s| s.id == id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed form: a 2 m × 1 m footprint turned by 90° spans 1 m along x and 2 m along y.
    #[test]
    fn horizontal_distance_to_a_turned_footprint() {
        let b = OrientedBox {
            center: Vector3::new(1.0, 1.0, 0.5),
            half_extents: Vector3::new(1.0, 0.5, 0.5),
            yaw: std::f64::consts::FRAC_PI_2,
        };
        let at = |x: f64, y: f64, z: f64| b.horizontal_distance(&Vector3::new(x, y, z));
        assert!(at(1.2, 1.9, 7.0).abs() < 1e-12); // inside the footprint, far above
        assert!((at(2.5, 1.0, 0.5) - 1.0).abs() < 1e-12); // 1 m past the 0.5 m half width
        assert!((at(1.0, 3.5, 0.5) - 1.5).abs() < 1e-12); // 1.5 m past the 1 m half length
        assert!((at(4.5, 5.0, -3.0) - 3.0f64.hypot(3.0)).abs() < 1e-12); // off the (1.5, 2) corner
    }
}
