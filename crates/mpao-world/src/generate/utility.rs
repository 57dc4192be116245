//! A utility room with sliding panels (the `small` preset's extra test scene): a sideboard with
//! two sliding doors on front and back tracks, a wardrobe with a sliding door, and a window whose
//! lower sash slides up. These are not of the paper's types, so the `paper` preset has none.

use nalgebra::{Vector2, Vector3};
use rand::Rng;

use super::builder::{uniform, RunFrame, SceneBuilder};
use super::room::{add_room_shell, room_record, RoomBox};
use crate::category::Category;
use crate::object::{ArticulatedObject, ArticulationType, Face, Handle, PartShape};
use crate::scene::{ElementKind, RoomKind};

/// Adds the utility room occupying `room`.
pub fn add_utility_room<R: Rng>(b: &mut SceneBuilder, rng: &mut R, room: RoomBox) {
    add_room_shell(b, &room, "plaster");
    b.rooms
        .push(room_record(RoomKind::Kitchen, &room, "utility".into()));
    let back = RunFrame {
        origin: Vector2::new(room.min.x, room.max.y),
        along: Vector2::x(),
        out: -Vector2::y(),
    };
    // A sideboard 0.45 m deep: the left door slides on the front track, the right one behind it.
    let (s0, width, height) = (0.4, uniform(rng, 1.4, 1.7), uniform(rng, 0.75, 0.85));
    b.add_static(
        ElementKind::Carcass,
        "wood",
        back.cuboid((s0, s0 + width), (0.0, 0.43), (0.0, height)),
    );
    b.add_static(
        ElementKind::Counter,
        "stone",
        back.cuboid(
            (s0 - 0.01, s0 + width + 0.01),
            (0.0, 0.46),
            (height, height + 0.03),
        ),
    );
    let half = width / 2.0;
    let (z0, z1) = (0.08, height - 0.02);
    let front = back.front((s0, s0 + half), (z0, z1), 0.45);
    add_panel(b, rng, Category::SlidingDoor, front, back.along);
    let rear = back.front((s0 + half, s0 + width), (z0, z1), 0.435);
    add_panel(b, rng, Category::SlidingDoor, rear, -back.along);
    // A wardrobe at the right of the back wall, its door sliding left.
    let (w0, w1) = (s0 + width + 0.3, s0 + width + 1.2);
    b.add_static(
        ElementKind::Carcass,
        "wood",
        back.cuboid((w0, w1), (0.0, 0.58), (0.0, 2.1)),
    );
    let door = back.front((w0 + 0.45, w1 - 0.02), (0.05, 2.05), 0.6);
    add_panel(b, rng, Category::SlidingDoor, door, -back.along);
    // A window in the left wall: the frame is static, the lower sash slides up in front of it.
    let left = RunFrame {
        origin: Vector2::new(room.min.x, room.min.y),
        along: Vector2::y(),
        out: Vector2::x(),
    };
    let (sill, sash_h) = (uniform(rng, 0.9, 1.0), 0.45);
    b.add_static(
        ElementKind::Fixture,
        "white",
        left.cuboid((0.8, 1.8), (0.0, 0.06), (sill - 0.05, sill)),
    );
    let sash = left.front((0.85, 1.75), (sill, sill + sash_h), 0.09);
    add_panel(b, rng, Category::SlidingWindow, sash, Vector2::zeros());
}

/// A sliding panel: it slides along `along` (in the floor plane; zero: straight up) by the
/// category's range (× 0.95–1.05). Doors have a recessed pull near their trailing edge, 0.35 of
/// the height below the centre; sashes a lift rail along their bottom.
fn add_panel<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    category: Category,
    face: Face,
    along: Vector2<f64>,
) {
    let defaults = category.defaults();
    let direction = if along.norm() > 0.5 {
        Vector3::new(along.x, along.y, 0.0)
    } else {
        Vector3::z()
    };
    let (w, h) = (face.width / 2.0, face.height / 2.0);
    let trailing = -direction.dot(&face.right()).signum();
    let (x, y, bar) = if category == Category::SlidingWindow {
        (0.0, -h + 0.05, face.right())
    } else {
        (trailing * 0.75 * w, -0.35 * h, face.up)
    };
    let range = defaults.range * uniform(rng, 0.95, 1.05);
    let id = format!("{}_o{:03}", b.id, b.objects.len());
    b.objects.push(ArticulatedObject {
        id,
        category,
        articulation: ArticulationType::Sliding,
        hinge_side: None,
        hinge_offset: None,
        direction: Some(direction),
        handle: Handle {
            position: face.point(x, y) + face.normal * 0.02,
            direction: bar,
        },
        face,
        axis: None,
        range,
        part: PartShape::Box {
            depth: defaults.part_depth,
        },
    });
}
