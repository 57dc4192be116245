//! Building blocks of the generator: a scene under construction, and the frame of a cabinet run
//! along a wall in which boxes and fronts are laid out.

use nalgebra::{Vector2, Vector3};
use rand::Rng;

use crate::category::Category;
use crate::object::{
    ArticulatedObject, ArticulationType, Axis, Face, Handle, HingeSide, PartShape,
};
use crate::scene::{ElementKind, OrientedBox, Room, StaticElement};

/// A scene being generated: its static elements and objects.
pub struct SceneBuilder {
    /// Scene id (prefix of object ids).
    pub id: String,
    /// Static geometry so far.
    pub elements: Vec<StaticElement>,
    /// Articulated objects so far.
    pub objects: Vec<ArticulatedObject>,
    /// Rooms so far.
    pub rooms: Vec<Room>,
}

/// Where the handle goes on a front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandlePlace {
    /// Near the top edge, centred (drawers, oven and dishwasher doors).
    TopCentre,
    /// Near the bottom edge, centred (flip-up doors).
    BottomCentre,
    /// Vertical bar near the free edge of a side-hinged door, at absolute height `z` (clamped into the face).
    FreeEdge(f64),
}

impl SceneBuilder {
    /// An empty scene.
    pub fn new(id: &str) -> Self {
        Self {
            id: id.to_string(),
            elements: Vec::new(),
            objects: Vec::new(),
            rooms: Vec::new(),
        }
    }

    /// Adds a static box.
    pub fn add_static(&mut self, kind: ElementKind, material: &str, shape: OrientedBox) {
        let name = format!("{}_{}", kind_name(kind), self.elements.len());
        self.elements.push(StaticElement {
            name,
            kind,
            material: material.to_string(),
            shape,
        });
    }

    /// Adds an articulated object with a box-shaped part and a handle placed by `place`.
    #[allow(clippy::too_many_arguments)]
    pub fn add_front(
        &mut self,
        category: Category,
        articulation: ArticulationType,
        hinge_side: Option<HingeSide>,
        face: Face,
        place: HandlePlace,
        range_jitter: f64,
    ) {
        let defaults = category.defaults();
        let (w, h) = (face.width / 2.0, face.height / 2.0);
        let inset = (0.06f64).min(w * 0.4).min(h * 0.4);
        let (x, y, direction) = match place {
            HandlePlace::TopCentre => (0.0, h - inset, face.right()),
            HandlePlace::BottomCentre => (0.0, -h + inset, face.right()),
            HandlePlace::FreeEdge(z) => {
                let y = (z - face.center.z).clamp(-h + inset, h - inset);
                let x = match hinge_side {
                    Some(HingeSide::Left) => w - inset,
                    _ => -w + inset,
                };
                (x, y, face.up)
            }
        };
        let position = face.point(x, y) + face.normal * defaults.handle_standoff;
        let id = format!("{}_o{:03}", self.id, self.objects.len());
        self.objects.push(ArticulatedObject {
            id,
            category,
            articulation,
            hinge_side,
            hinge_offset: articulation.is_hinge().then_some(defaults.hinge_offset),
            direction: None,
            face,
            handle: Handle {
                position,
                direction,
            },
            axis: None,
            range: defaults.range * range_jitter,
            part: PartShape::Box {
                depth: defaults.part_depth,
            },
        });
    }

    /// Adds a toilet lid: horizontal face, explicit axis at its back edge, rounded outline.
    pub fn add_toilet_lid(&mut self, face: Face, range_jitter: f64) {
        let defaults = Category::ToiletLid.defaults();
        let (w, h) = (face.width / 2.0, face.height / 2.0);
        // A rounded lid: straight back edge, elliptical front; counter-clockwise seen from above.
        let mut outline = vec![[-w, -h], [w, -h]];
        for k in 0..=10 {
            let a = std::f64::consts::PI * k as f64 / 10.0;
            outline.push([w * a.cos(), -h * 0.2 + 1.2 * h * a.sin()]);
        }
        outline.dedup();
        // Keep only the convex, in-rectangle part: clamp y to the face.
        for v in &mut outline {
            v[1] = v[1].min(h);
        }
        let back = face.point(0.0, -h);
        let tip = face.point(0.0, h);
        let along = face.right();
        let lever = tip - back;
        let direction = if along.cross(&lever).dot(&face.normal) >= 0.0 {
            along
        } else {
            -along
        };
        let id = format!("{}_o{:03}", self.id, self.objects.len());
        self.objects.push(ArticulatedObject {
            id,
            category: Category::ToiletLid,
            articulation: ArticulationType::UpHinge,
            hinge_side: None,
            hinge_offset: None,
            direction: None,
            handle: Handle {
                position: tip,
                direction: face.right(),
            },
            face,
            axis: Some(Axis {
                point: back,
                direction,
            }),
            range: defaults.range * range_jitter,
            part: PartShape::Prism {
                outline,
                depth: defaults.part_depth,
            },
        });
    }
}

fn kind_name(kind: ElementKind) -> &'static str {
    match kind {
        ElementKind::Floor => "floor",
        ElementKind::Wall => "wall",
        ElementKind::Counter => "counter",
        ElementKind::Carcass => "carcass",
        ElementKind::Appliance => "appliance",
        ElementKind::Clutter => "clutter",
        ElementKind::Fixture => "fixture",
    }
}

/// The frame of a run of cabinets along a wall: `s` along the wall, `t` out from it into the
/// room, `z` up.
#[derive(Clone, Copy, Debug)]
pub struct RunFrame {
    /// Point on the wall face where `s = 0`.
    pub origin: Vector2<f64>,
    /// Unit direction along the wall.
    pub along: Vector2<f64>,
    /// Unit direction into the room.
    pub out: Vector2<f64>,
}

impl RunFrame {
    /// A point of the frame in the scene.
    pub fn point(&self, s: f64, t: f64, z: f64) -> Vector3<f64> {
        let p = self.origin + self.along * s + self.out * t;
        Vector3::new(p.x, p.y, z)
    }

    /// A box spanning `s0..s1`, `t0..t1`, `z0..z1` in the frame.
    pub fn cuboid(&self, s: (f64, f64), t: (f64, f64), z: (f64, f64)) -> OrientedBox {
        let center = self.point((s.0 + s.1) / 2.0, (t.0 + t.1) / 2.0, (z.0 + z.1) / 2.0);
        OrientedBox {
            center,
            half_extents: Vector3::new(
                (s.1 - s.0).abs() / 2.0,
                (t.1 - t.0).abs() / 2.0,
                (z.1 - z.0).abs() / 2.0,
            ),
            yaw: self.along.y.atan2(self.along.x),
        }
    }

    /// A vertical front facing into the room at distance `t` from the wall.
    pub fn front(&self, s: (f64, f64), z: (f64, f64), t: f64) -> Face {
        Face {
            center: self.point((s.0 + s.1) / 2.0, t, (z.0 + z.1) / 2.0),
            width: s.1 - s.0,
            height: z.1 - z.0,
            normal: Vector3::new(self.out.x, self.out.y, 0.0),
            up: Vector3::z(),
        }
    }

    /// The hinge side of a door whose hinge is at the `s0` end (or the `s1` end), as seen facing it.
    pub fn side_at_start(&self, at_start: bool) -> HingeSide {
        // Facing the front (looking against `out`), the viewer's right is −along when out is
        // along rotated +90°, and +along when rotated −90°.
        let right_is_minus_along = self.along.perp(&self.out) > 0.0;
        match (at_start, right_is_minus_along) {
            (true, true) | (false, false) => HingeSide::Right,
            _ => HingeSide::Left,
        }
    }
}

/// A uniform sample in `lo..hi`.
pub fn uniform<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

/// Module widths that add up to `length`, each in `lo..=hi` (the last absorbs the rest).
pub fn split_run<R: Rng>(rng: &mut R, length: f64, lo: f64, hi: f64) -> Vec<f64> {
    let mut widths = Vec::new();
    let mut left = length;
    while left > hi {
        let w = uniform(rng, lo, hi).min(left - lo);
        widths.push(w);
        left -= w;
    }
    if left >= lo * 0.5 {
        widths.push(left);
    } else if let Some(last) = widths.last_mut() {
        *last += left;
    }
    widths
}
