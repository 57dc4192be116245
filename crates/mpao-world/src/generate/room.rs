//! Room shells: four walls around a floor rectangle.

use nalgebra::{Vector2, Vector3};

use super::builder::SceneBuilder;
use crate::scene::{ElementKind, OrientedBox, Room, RoomKind};

/// Wall thickness (m).
pub const WALL: f64 = 0.1;

/// The inside of a room: floor rectangle and ceiling height.
#[derive(Clone, Copy, Debug)]
pub struct RoomBox {
    /// Min corner of the floor (m).
    pub min: Vector2<f64>,
    /// Max corner of the floor (m).
    pub max: Vector2<f64>,
    /// Ceiling height (m).
    pub height: f64,
}

/// The scene's record of `room`: its kind, floor rectangle, height and layout name.
pub fn room_record(kind: RoomKind, room: &RoomBox, layout: String) -> Room {
    Room {
        kind,
        min: [room.min.x, room.min.y],
        max: [room.max.x, room.max.y],
        height: room.height,
        layout,
    }
}

/// Adds the four walls of `room` (outside its floor rectangle).
pub fn add_room_shell(b: &mut SceneBuilder, room: &RoomBox, material: &str) {
    let (lo, hi, h) = (room.min, room.max, room.height);
    let walls = [
        (
            Vector3::new(lo.x - WALL, lo.y - WALL, 0.0),
            Vector3::new(hi.x + WALL, lo.y, h),
        ),
        (
            Vector3::new(lo.x - WALL, hi.y, 0.0),
            Vector3::new(hi.x + WALL, hi.y + WALL, h),
        ),
        (
            Vector3::new(lo.x - WALL, lo.y, 0.0),
            Vector3::new(lo.x, hi.y, h),
        ),
        (
            Vector3::new(hi.x, lo.y, 0.0),
            Vector3::new(hi.x + WALL, hi.y, h),
        ),
    ];
    for (min, max) in walls {
        b.add_static(
            ElementKind::Wall,
            material,
            OrientedBox::from_min_max(min, max),
        );
    }
}
