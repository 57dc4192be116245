//! Real furniture written in the world format: one scene per piece, each a front on its carcass,
//! measured after common products (the figures are in docs/world.md). They show how a user writes
//! a real object — a hinge whose pivot sits behind or beyond the face edge, an explicit axis, a
//! panel that slides sideways or up — and the end-to-end tests plan them.

use nalgebra::Vector3;

use crate::articulation::{ArticulationType, Axis, HingeOffset, HingeSide};
use crate::category::Category;
use crate::object::{ArticulatedObject, Face, Handle, PartShape};
use crate::scene::{ElementKind, Scene, Split, StaticElement, World};

/// A front facing −x at x = 1.4 (a robot stands at x < 1.4), `width` × `height`, centred at
/// height `z`.
fn front(z: f64, width: f64, height: f64) -> Face {
    Face {
        center: Vector3::new(1.4, 0.0, z),
        width,
        height,
        normal: -Vector3::x(),
        up: Vector3::z(),
    }
}

/// An object on `face` whose handle is at face coordinates `handle` (m from the centre), 3 cm
/// proud of the face, its bar vertical.
fn piece(
    id: &str,
    category: Category,
    articulation: ArticulationType,
    face: Face,
    handle: (f64, f64),
    range: f64,
    depth: f64,
) -> ArticulatedObject {
    ArticulatedObject {
        id: id.into(),
        category,
        articulation,
        hinge_side: None,
        hinge_offset: None,
        direction: None,
        handle: Handle {
            position: face.point(handle.0, handle.1) + face.normal * 0.03,
            direction: Vector3::z(),
        },
        face,
        axis: None,
        range,
        part: PartShape::Box { depth },
    }
}

/// The pieces: a wall-cabinet door whose concealed hinge pivots 3 cm behind its face, a
/// microwave door opening 120° about a pin 1 cm behind and 3.5 cm beyond its edge, a safe door
/// turning 100° about an explicit axis 5 cm behind the face, a sliding cabinet door and a window
/// sash sliding up.
pub fn pieces() -> Vec<ArticulatedObject> {
    let deg = std::f64::consts::PI / 180.0;
    let mut cabinet = piece(
        "wall_cabinet",
        Category::WallCabinetDoor,
        ArticulationType::VerticalHinge,
        front(1.1, 0.4, 0.6),
        (0.15, -0.2),
        90.0 * deg,
        0.019,
    );
    cabinet.hinge_side = Some(HingeSide::Left);
    cabinet.hinge_offset = Some(HingeOffset {
        behind: 0.03,
        beyond_edge: 0.0,
    });
    let mut microwave = piece(
        "microwave",
        Category::MicrowaveDoor,
        ArticulationType::VerticalHinge,
        front(1.0, 0.45, 0.3),
        (0.18, 0.0),
        120.0 * deg,
        0.04,
    );
    microwave.hinge_side = Some(HingeSide::Left);
    microwave.hinge_offset = Some(HingeOffset {
        behind: 0.01,
        beyond_edge: 0.035,
    });
    let mut safe = piece(
        "safe",
        Category::BaseCabinetDoor,
        ArticulationType::VerticalHinge,
        front(0.8, 0.4, 0.5),
        (0.15, 0.0),
        100.0 * deg,
        0.06,
    );
    let hinge_edge = safe.face.point(-0.2, 0.0);
    // Down: seen from above, turning about −z swings the handle (on the right) out toward −x.
    safe.axis = Some(Axis {
        point: hinge_edge - safe.face.normal * 0.05,
        direction: -Vector3::z(),
    });
    let mut sliding_door = piece(
        "sliding_door",
        Category::SlidingDoor,
        ArticulationType::Sliding,
        front(0.6, 0.5, 0.7),
        (0.2, 0.1),
        0.3,
        0.019,
    );
    sliding_door.direction = Some(-sliding_door.face.right());
    let mut sash = piece(
        "window_sash",
        Category::SlidingWindow,
        ArticulationType::Sliding,
        front(1.05, 0.6, 0.4),
        (0.0, -0.15),
        0.25,
        0.03,
    );
    sash.direction = Some(Vector3::z());
    vec![cabinet, microwave, safe, sliding_door, sash]
}

/// `objects` as a world of test scenes, one per object, each on a floor in front of its own
/// carcass (the box behind its part, at least 2 cm behind its face, 5 cm wider and 3 cm taller on
/// every side).
pub fn world_of(objects: Vec<ArticulatedObject>) -> World {
    let scenes = objects
        .into_iter()
        .enumerate()
        .map(|(k, o)| {
            let (c, w, h) = (o.face.center, o.face.width / 2.0, o.face.height / 2.0);
            Scene {
                id: format!("f{k}"),
                split: Split::Test,
                rooms: vec![],
                static_elements: vec![
                    StaticElement::aligned_box(
                        "floor",
                        ElementKind::Floor,
                        [-1.0, -1.0, -0.05],
                        [2.1, 1.0, 0.0],
                    ),
                    StaticElement::aligned_box(
                        "carcass",
                        ElementKind::Carcass,
                        [
                            c.x + o.part.depth().max(0.02),
                            c.y - w - 0.05,
                            c.z - h - 0.03,
                        ],
                        [2.0, c.y + w + 0.05, c.z + h + 0.03],
                    ),
                ],
                objects: vec![o],
            }
        })
        .collect();
    World {
        preset: "furniture".into(),
        seed: 0,
        scenes,
    }
}

/// The real furniture as a world.
pub fn real_furniture() -> World {
    world_of(pieces())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_piece_is_a_valid_object_whose_handle_moves() {
        for o in pieces() {
            crate::validate::validate_object(&o, &o.id, std::path::Path::new("furniture"))
                .unwrap_or_else(|e| panic!("{e}"));
        }
    }

    #[test]
    fn offsets_put_the_pivot_where_they_say() {
        let p = pieces();
        let cabinet = p[0].hinge_axis().unwrap();
        let edge = p[0].face.point(-0.2, 0.0);
        assert!((cabinet.point - (edge + Vector3::x() * 0.03)).norm() < 1e-12);
        let microwave = p[1].hinge_axis().unwrap();
        let edge = p[1].face.point(-0.225, 0.0);
        // Left edge as seen facing the front (−x normal): `right` is −y, so beyond it is +y.
        let expected = edge + Vector3::x() * 0.01 + Vector3::y() * 0.035;
        assert!((microwave.point - expected).norm() < 1e-12, "{microwave:?}");
    }
}
