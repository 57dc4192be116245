//! Procedural bathrooms: a toilet, a vanity with doors and drawers, maybe a mirror cabinet, a
//! linen cabinet and a bathtub, in a tight room.

use nalgebra::{Vector2, Vector3};
use rand::Rng;

use super::builder::{uniform, HandlePlace, RunFrame, SceneBuilder};
use super::kitchen::add_doors;
use super::room::{add_room_shell, room_record, RoomBox};
use crate::category::Category;
use crate::object::{ArticulationType::Prismatic, Face};
use crate::scene::{ElementKind, OrientedBox, RoomKind};

/// Adds a bathroom occupying `room` to the scene.
pub fn add_bathroom<R: Rng>(b: &mut SceneBuilder, rng: &mut R, room: RoomBox) {
    add_room_shell(b, &room, "tile");
    b.rooms
        .push(room_record(RoomKind::Bathroom, &room, "bathroom".into()));
    let w = room.max.x - room.min.x;
    // Along the back wall: vanity from the left, toilet after a gap.
    let back = RunFrame {
        origin: Vector2::new(room.min.x, room.max.y),
        along: Vector2::x(),
        out: -Vector2::y(),
    };
    let vanity_w = uniform(rng, 0.6, (w - 0.9).clamp(0.61, 1.5));
    let vanity_s = (uniform(rng, 0.0, 0.15), 0.0);
    let span = (vanity_s.0, vanity_s.0 + vanity_w);
    add_vanity(b, rng, &back, span);
    let toilet_center = (span.1 + uniform(rng, 0.4, 0.55)).min(w - 0.25);
    add_toilet(b, rng, &back, toilet_center);
    // Mirror cabinet above the vanity.
    if rng.random_bool(0.5) {
        let z = (uniform(rng, 1.35, 1.5), uniform(rng, 1.95, 2.1));
        let mw = (vanity_w * 0.8).min(0.8);
        let c = (span.0 + span.1) / 2.0;
        let ms = (c - mw / 2.0, c + mw / 2.0);
        b.add_static(
            ElementKind::Carcass,
            "paint",
            back.cuboid(ms, (0.0, 0.13), z),
        );
        add_doors(
            b,
            rng,
            &back,
            ms,
            z,
            0.15,
            Category::WallCabinetDoor,
            z.0 + 0.1,
        );
    }
    // A bathtub along the front wall, or a linen cabinet on the left wall.
    let d = room.max.y - room.min.y;
    if d > 2.2 && rng.random_bool(0.6) {
        b.add_static(
            ElementKind::Fixture,
            "ceramic",
            OrientedBox::from_min_max(
                Vector3::new(room.min.x, room.min.y, 0.0),
                Vector3::new(
                    room.min.x + w.min(1.6),
                    room.min.y + 0.72,
                    uniform(rng, 0.5, 0.6),
                ),
            ),
        );
    }
    if d > 1.9 && rng.random_bool(0.35) {
        let left = RunFrame {
            origin: Vector2::new(room.min.x, room.max.y),
            along: -Vector2::y(),
            out: Vector2::x(),
        };
        let s = (0.75, 0.75 + uniform(rng, 0.4, 0.6));
        let depth = 0.4;
        b.add_static(
            ElementKind::Carcass,
            "paint",
            left.cuboid(s, (0.0, depth - 0.02), (0.0, 1.9)),
        );
        add_doors(
            b,
            rng,
            &left,
            s,
            (0.1, 1.9),
            depth,
            Category::PantryDoor,
            1.0,
        );
    }
    // Clutter: a bin and things on the vanity top.
    if rng.random_bool(0.5) {
        let x = room.max.x - 0.2;
        let y = room.min.y + 0.2;
        b.add_static(
            ElementKind::Clutter,
            "plastic",
            OrientedBox::from_min_max(
                Vector3::new(x - 0.12, y - 0.12, 0.0),
                Vector3::new(x + 0.12, y + 0.12, 0.35),
            ),
        );
    }
}

fn add_vanity<R: Rng>(b: &mut SceneBuilder, rng: &mut R, frame: &RunFrame, span: (f64, f64)) {
    let h = uniform(rng, 0.78, 0.88);
    let depth = uniform(rng, 0.45, 0.55);
    let material = ["wood", "paint", "laminate"][rng.random_range(0..3)];
    b.add_static(
        ElementKind::Carcass,
        material,
        frame.cuboid(span, (0.0, depth - 0.02), (0.1, h - 0.03)),
    );
    b.add_static(
        ElementKind::Carcass,
        material,
        frame.cuboid(span, (0.0, depth - 0.06), (0.0, 0.1)),
    );
    b.add_static(
        ElementKind::Counter,
        "stone",
        frame.cuboid(span, (0.0, depth + 0.02), (h - 0.03, h)),
    );
    b.add_static(
        ElementKind::Fixture,
        "ceramic",
        frame.cuboid(
            ((span.0 + span.1) / 2.0 - 0.2, (span.0 + span.1) / 2.0 + 0.2),
            (0.1, depth - 0.05),
            (h, h + 0.12),
        ),
    );
    // Drawers on one side for wide vanities, doors in the rest.
    let mut door_span = span;
    if span.1 - span.0 > 0.9 {
        let ds = (span.1 - uniform(rng, 0.35, 0.45), span.1);
        let n = rng.random_range(2..=3);
        let hk = (h - 0.035 - 0.1) / n as f64;
        for k in 0..n {
            let z1 = h - 0.035 - k as f64 * hk;
            let face = frame.front(
                (ds.0 + 0.003, ds.1 - 0.003),
                (z1 - hk + 0.003, z1 - 0.003),
                depth,
            );
            b.add_front(
                Category::Drawer,
                Prismatic,
                None,
                face,
                HandlePlace::TopCentre,
                uniform(rng, 0.7, 0.9),
            );
        }
        door_span = (span.0, ds.0);
    } else if rng.random_bool(0.5) {
        let z1 = h - 0.035;
        let face = frame.front(
            (span.0 + 0.003, span.1 - 0.003),
            (z1 - 0.14, z1 - 0.003),
            depth,
        );
        b.add_front(
            Category::Drawer,
            Prismatic,
            None,
            face,
            HandlePlace::TopCentre,
            uniform(rng, 0.7, 0.9),
        );
    }
    let top = if door_span == span
        && b.objects.last().is_some_and(|o| {
            o.category == Category::Drawer && (o.face.center.z - (h - 0.1)).abs() < 0.1
        }) {
        h - 0.18
    } else {
        h - 0.035
    };
    add_doors(
        b,
        rng,
        frame,
        door_span,
        (0.105, top),
        depth,
        Category::VanityDoor,
        top - 0.06,
    );
}

fn add_toilet<R: Rng>(b: &mut SceneBuilder, rng: &mut R, frame: &RunFrame, s: f64) {
    let tank_w = uniform(rng, 0.42, 0.52);
    let tank_d = uniform(rng, 0.17, 0.22);
    b.add_static(
        ElementKind::Fixture,
        "ceramic",
        frame.cuboid(
            (s - tank_w / 2.0, s + tank_w / 2.0),
            (0.0, tank_d),
            (0.0, uniform(rng, 0.72, 0.8)),
        ),
    );
    let bowl_w = uniform(rng, 0.34, 0.4);
    let bowl_len = uniform(rng, 0.45, 0.52);
    let bowl_h = uniform(rng, 0.37, 0.42);
    b.add_static(
        ElementKind::Fixture,
        "ceramic",
        frame.cuboid(
            (s - bowl_w / 2.0, s + bowl_w / 2.0),
            (tank_d, tank_d + bowl_len),
            (0.0, bowl_h),
        ),
    );
    // The lid lies on the bowl: horizontal face, `up` from the hinge (at the tank) to the tip.
    let lid_len = bowl_len - 0.03;
    let center = frame.point(s, tank_d + 0.02 + lid_len / 2.0, bowl_h + 0.02);
    let face = Face {
        center,
        width: bowl_w,
        height: lid_len,
        normal: Vector3::z(),
        up: Vector3::new(frame.out.x, frame.out.y, 0.0),
    };
    b.add_toilet_lid(face, uniform(rng, 0.95, 1.05));
}
