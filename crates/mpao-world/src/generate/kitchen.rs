//! Procedural kitchens: straight, L and U runs of base cabinets, wall cabinets above, tall units
//! (fridge, pantry, wall ovens) at run ends, an optional island, and clutter.

use nalgebra::Vector2;
use rand::Rng;

use super::builder::{split_run, uniform, HandlePlace, RunFrame, SceneBuilder};
use super::room::{add_room_shell, room_record, RoomBox};
use crate::category::Category;
use crate::object::ArticulationType::{DownHinge, Prismatic, UpHinge, VerticalHinge};
use crate::scene::{ElementKind, OrientedBox, RoomKind};

/// Shared heights of one kitchen.
struct KitchenStyle {
    counter_height: f64,
    base_depth: f64,
    toe_kick: f64,
    wall_bottom: f64,
    wall_height: f64,
    wall_depth: f64,
    carcass: &'static str,
    top: &'static str,
}

const CARCASS_MATERIALS: [&str; 4] = ["wood", "laminate", "paint", "wood"];
const TOP_MATERIALS: [&str; 3] = ["stone", "laminate", "wood"];

/// Adds a kitchen occupying `room` to the scene.
pub fn add_kitchen<R: Rng>(b: &mut SceneBuilder, rng: &mut R, room: RoomBox) {
    let style = KitchenStyle::draw(rng);
    add_room_shell(b, &room, "paint");
    let layout = match rng.random_range(0..10) {
        0..=2 => "straight",
        3..=6 => "l_shape",
        _ => "u_shape",
    };
    let (w, d) = (room.max.x - room.min.x, room.max.y - room.min.y);
    let island = w > 4.2 && d > 4.0 && rng.random_bool(0.7);
    let layout_name = if island {
        format!("{layout}+island")
    } else {
        layout.to_string()
    };
    b.rooms
        .push(room_record(RoomKind::Kitchen, &room, layout_name));
    let [back, left, right] = wall_frames(&room);
    let depth = style.base_depth;
    let mut features = Features::draw(rng);
    // Where runs meet, the corner is a blind cabinet: the back run's fronts start after it, so no
    // front faces the side of the other run.
    let corner_left = layout != "straight";
    let corner_right = layout == "u_shape";
    add_blind_corners(b, &style, &back, w, corner_left, corner_right);
    let back_span = (
        if corner_left { depth } else { 0.0 },
        if corner_right { w - depth } else { w },
    );
    add_run(b, rng, &style, &back, back_span, true, true, &mut features);
    if layout != "straight" {
        add_run(
            b,
            rng,
            &style,
            &left,
            (depth, (d * 0.75).max(depth + 0.9)),
            false,
            true,
            &mut features,
        );
    }
    if layout == "u_shape" {
        add_run(
            b,
            rng,
            &style,
            &right,
            (depth, (d * 0.7).max(depth + 0.9)),
            false,
            false,
            &mut features,
        );
    }
    if island {
        add_island(b, rng, &style, &room, &mut features);
    } else if w > 3.5 && d > 3.5 && rng.random_bool(0.6) {
        add_table(b, rng, &room);
    }
    // A bin near the end of the back run.
    if rng.random_bool(0.5) {
        add_bin(b, rng, &room, depth);
    }
}

impl KitchenStyle {
    /// Draws a kitchen's heights, depths and materials.
    fn draw<R: Rng>(rng: &mut R) -> Self {
        let counter_height = uniform(rng, 0.86, 0.95);
        Self {
            counter_height,
            base_depth: uniform(rng, 0.56, 0.64),
            toe_kick: uniform(rng, 0.08, 0.12),
            wall_bottom: counter_height + uniform(rng, 0.45, 0.6),
            wall_height: uniform(rng, 0.6, 0.9),
            wall_depth: uniform(rng, 0.3, 0.36),
            carcass: CARCASS_MATERIALS[rng.random_range(0..CARCASS_MATERIALS.len())],
            top: TOP_MATERIALS[rng.random_range(0..TOP_MATERIALS.len())],
        }
    }
}

/// The frames of runs along the back wall (y = max), the left (x = min) and the right (x = max)
/// walls.
fn wall_frames(room: &RoomBox) -> [RunFrame; 3] {
    let back = RunFrame {
        origin: Vector2::new(room.min.x, room.max.y),
        along: Vector2::x(),
        out: -Vector2::y(),
    };
    let left = RunFrame {
        origin: Vector2::new(room.min.x, room.max.y),
        along: -Vector2::y(),
        out: Vector2::x(),
    };
    let right = RunFrame {
        origin: Vector2::new(room.max.x, room.max.y),
        along: -Vector2::y(),
        out: -Vector2::x(),
    };
    [back, left, right]
}

/// Adds the blind corner cabinets (carcass and counter) at the back run's start and end where
/// another run meets it (`corner_left`, `corner_right`; the back wall is `w` long).
fn add_blind_corners(
    b: &mut SceneBuilder,
    style: &KitchenStyle,
    back: &RunFrame,
    w: f64,
    corner_left: bool,
    corner_right: bool,
) {
    let depth = style.base_depth;
    for (at_start, present) in [(true, corner_left), (false, corner_right)] {
        if present {
            let s = if at_start {
                (0.0, depth)
            } else {
                (w - depth, w)
            };
            b.add_static(
                ElementKind::Carcass,
                style.carcass,
                back.cuboid(s, (0.0, depth), (0.0, style.counter_height - 0.04)),
            );
            b.add_static(
                ElementKind::Counter,
                style.top,
                back.cuboid(
                    s,
                    (0.0, depth + 0.025),
                    (style.counter_height - 0.04, style.counter_height),
                ),
            );
        }
    }
}

/// Adds an island run in front of the back run, with one to three stools on its far side.
fn add_island<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    room: &RoomBox,
    features: &mut Features,
) {
    let w = room.max.x - room.min.x;
    let depth = style.base_depth;
    let cx = (room.min.x + room.max.x) / 2.0;
    let cy = room.max.y - depth - uniform(rng, 1.1, 1.4) - depth;
    let len = uniform(rng, 1.4, (w - 2.6).min(2.6));
    let frame = RunFrame {
        origin: Vector2::new(cx + len / 2.0, cy),
        along: -Vector2::x(),
        out: Vector2::y(),
    };
    add_run(b, rng, style, &frame, (0.0, len), false, false, features);
    // Stools on the far side.
    let n = rng.random_range(1..=3);
    for k in 0..n {
        let sx = cx - len / 2.0 + (k as f64 + 0.5) * len / n as f64;
        let sy = cy - uniform(rng, 0.35, 0.5);
        b.add_static(
            ElementKind::Clutter,
            "metal",
            OrientedBox::from_min_max(
                nalgebra::Vector3::new(sx - 0.18, sy - 0.18, 0.0),
                nalgebra::Vector3::new(sx + 0.18, sy + 0.18, uniform(rng, 0.6, 0.75)),
            ),
        );
    }
}

/// Adds a small table in the open floor, near the wall opposite the back run (y = min).
fn add_table<R: Rng>(b: &mut SceneBuilder, rng: &mut R, room: &RoomBox) {
    let tx = uniform(rng, room.min.x + 1.2, room.max.x - 1.2);
    let ty = room.min.y + uniform(rng, 0.6, 1.0);
    b.add_static(
        ElementKind::Clutter,
        "wood",
        OrientedBox::from_min_max(
            nalgebra::Vector3::new(tx - 0.45, ty - 0.4, 0.0),
            nalgebra::Vector3::new(tx + 0.45, ty + 0.4, 0.75),
        ),
    );
}

/// Adds a bin in front of the end of the back run (base cabinets `depth` deep).
fn add_bin<R: Rng>(b: &mut SceneBuilder, rng: &mut R, room: &RoomBox, depth: f64) {
    let bx = room.max.x - uniform(rng, 0.25, 0.5);
    let by = room.max.y - depth - uniform(rng, 0.25, 0.4);
    b.add_static(
        ElementKind::Clutter,
        "metal",
        OrientedBox::from_min_max(
            nalgebra::Vector3::new(bx - 0.15, by - 0.15, 0.0),
            nalgebra::Vector3::new(bx + 0.15, by + 0.15, uniform(rng, 0.45, 0.7)),
        ),
    );
}

/// Which one-off appliances this kitchen still has to place.
struct Features {
    fridge: bool,
    range: bool,
    dishwashers: usize,
    wall_oven: bool,
    pantry: bool,
}

impl Features {
    fn draw<R: Rng>(rng: &mut R) -> Self {
        Self {
            fridge: true,
            range: rng.random_bool(0.85),
            dishwashers: if rng.random_bool(0.3) {
                2
            } else {
                usize::from(rng.random_bool(0.95))
            },
            wall_oven: rng.random_bool(0.65),
            pantry: rng.random_bool(0.6),
        }
    }
}

/// Lays out one run from `s.0` to `s.1`: tall units at the ends, base modules between, wall
/// cabinets above when `walls`.
#[allow(clippy::too_many_arguments)]
fn add_run<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    s: (f64, f64),
    tall_ok: bool,
    walls: bool,
    features: &mut Features,
) {
    let (mut s0, mut s1) = s;
    if tall_ok && features.fridge {
        let w = uniform(rng, 0.75, 0.92);
        add_fridge(b, rng, style, frame, (s1 - w, s1));
        s1 -= w + 0.02;
        features.fridge = false;
    }
    if tall_ok && features.wall_oven && s1 - s0 > 2.5 {
        let w = uniform(rng, 0.66, 0.78);
        add_wall_ovens(b, rng, style, frame, (s0, s0 + w));
        s0 += w;
        features.wall_oven = false;
    } else if walls && features.pantry && s1 - s0 > 2.5 {
        let w = uniform(rng, 0.45, 0.9);
        add_pantry(b, rng, style, frame, (s0, s0 + w));
        s0 += w;
        features.pantry = false;
    }
    let depth = style.base_depth;
    let h = style.counter_height;
    // Counter top over the base run, with a small overhang.
    b.add_static(
        ElementKind::Counter,
        style.top,
        frame.cuboid((s0, s1), (0.0, depth + 0.025), (h - 0.04, h)),
    );
    let widths = split_run(rng, s1 - s0, 0.3, 0.9);
    let mut at = s0;
    for w in widths {
        let span = (at, at + w);
        let kind = rng.random_range(0..10);
        if features.range && w > 0.7 {
            add_range(b, rng, style, frame, span, walls);
            features.range = false;
        } else if features.dishwashers > 0 && w > 0.55 && kind < 4 {
            add_base_shell(b, style, frame, span, 0.05);
            let face = frame.front(span, (style.toe_kick, h - 0.05), depth);
            b.add_front(
                Category::DishwasherDoor,
                DownHinge,
                None,
                face,
                HandlePlace::TopCentre,
                uniform(rng, 0.95, 1.05),
            );
            features.dishwashers -= 1;
        } else if kind < 5 {
            add_drawer_stack(b, rng, style, frame, span);
        } else {
            add_door_cabinet(b, rng, style, frame, span);
        }
        if walls && !(features.range && w > 0.7) {
            add_wall_cabinet(b, rng, style, frame, span);
        }
        at += w;
    }
    // Clutter on the counter.
    for _ in 0..rng.random_range(0..=3) {
        let cs = uniform(rng, s0 + 0.1, (s1 - 0.1).max(s0 + 0.11));
        let (sx, sy, sz) = (
            uniform(rng, 0.08, 0.3),
            uniform(rng, 0.08, 0.25),
            uniform(rng, 0.1, 0.4),
        );
        let ct = uniform(rng, 0.05, depth - sy - 0.02);
        b.add_static(
            ElementKind::Clutter,
            "plastic",
            frame.cuboid((cs, cs + sx), (ct, ct + sy), (h, h + sz)),
        );
    }
}

/// The carcass of a base module behind fronts of thickness `front`, plus its toe kick.
fn add_base_shell(
    b: &mut SceneBuilder,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
    front: f64,
) {
    let depth = style.base_depth;
    b.add_static(
        ElementKind::Carcass,
        style.carcass,
        frame.cuboid(
            span,
            (0.0, depth - front),
            (style.toe_kick, style.counter_height - 0.04),
        ),
    );
    b.add_static(
        ElementKind::Carcass,
        style.carcass,
        frame.cuboid(span, (0.0, depth - 0.06), (0.0, style.toe_kick)),
    );
}

fn add_drawer_stack<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    add_base_shell(b, style, frame, span, 0.02);
    let n = rng.random_range(2..=4);
    let (z0, z1) = (style.toe_kick + 0.005, style.counter_height - 0.045);
    let gap = 0.004;
    let mut z = z1;
    for k in 0..n {
        // Top drawer shallow, the rest share the remaining height.
        let hk = if k == 0 && n > 2 {
            0.16
        } else {
            (z - z0) / (n - k) as f64
        };
        let face = frame.front(
            (span.0 + gap, span.1 - gap),
            (z - hk + gap, z - gap),
            style.base_depth,
        );
        b.add_front(
            Category::Drawer,
            Prismatic,
            None,
            face,
            HandlePlace::TopCentre,
            uniform(rng, 0.85, 1.1),
        );
        z -= hk;
    }
}

fn add_door_cabinet<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    add_base_shell(b, style, frame, span, 0.02);
    let top_drawer = rng.random_bool(0.5);
    let mut z1 = style.counter_height - 0.045;
    if top_drawer {
        let face = frame.front(
            (span.0 + 0.003, span.1 - 0.003),
            (z1 - 0.15, z1 - 0.003),
            style.base_depth,
        );
        b.add_front(
            Category::Drawer,
            Prismatic,
            None,
            face,
            HandlePlace::TopCentre,
            uniform(rng, 0.85, 1.1),
        );
        z1 -= 0.153;
    }
    let z = (style.toe_kick + 0.005, z1);
    add_doors(
        b,
        rng,
        frame,
        span,
        z,
        style.base_depth,
        Category::BaseCabinetDoor,
        z.1 - 0.05,
    );
}

/// One door, or two meeting in the middle for wide spans.
#[allow(clippy::too_many_arguments)]
pub fn add_doors<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    frame: &RunFrame,
    span: (f64, f64),
    z: (f64, f64),
    t: f64,
    category: Category,
    handle_z: f64,
) {
    let gap = 0.003;
    let jitter = uniform(rng, 0.9, 1.05);
    if span.1 - span.0 > 0.6 {
        let mid = (span.0 + span.1) / 2.0;
        b.add_front(
            category,
            VerticalHinge,
            Some(frame.side_at_start(true)),
            frame.front((span.0 + gap, mid - gap), (z.0 + gap, z.1 - gap), t),
            HandlePlace::FreeEdge(handle_z),
            jitter,
        );
        b.add_front(
            category,
            VerticalHinge,
            Some(frame.side_at_start(false)),
            frame.front((mid + gap, span.1 - gap), (z.0 + gap, z.1 - gap), t),
            HandlePlace::FreeEdge(handle_z),
            jitter,
        );
    } else {
        let side = frame.side_at_start(rng.random_bool(0.5));
        b.add_front(
            category,
            VerticalHinge,
            Some(side),
            frame.front((span.0 + gap, span.1 - gap), (z.0 + gap, z.1 - gap), t),
            HandlePlace::FreeEdge(handle_z),
            jitter,
        );
    }
}

fn add_wall_cabinet<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    if rng.random_bool(0.15) {
        return; // open wall (window, shelf)
    }
    let z = (style.wall_bottom, style.wall_bottom + style.wall_height);
    let d = style.wall_depth;
    b.add_static(
        ElementKind::Carcass,
        style.carcass,
        frame.cuboid(span, (0.0, d - 0.02), z),
    );
    if rng.random_bool(0.18) && span.1 - span.0 > 0.45 {
        // Flip-up door, hinged at the top.
        let face = frame.front(
            (span.0 + 0.003, span.1 - 0.003),
            (z.0 + 0.003, z.1 - 0.003),
            d,
        );
        b.add_front(
            Category::WallCabinetDoor,
            UpHinge,
            None,
            face,
            HandlePlace::BottomCentre,
            uniform(rng, 0.9, 1.05),
        );
    } else {
        add_doors(
            b,
            rng,
            frame,
            span,
            z,
            d,
            Category::WallCabinetDoor,
            z.0 + 0.06,
        );
    }
}

fn add_range<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
    walls: bool,
) {
    let h = style.counter_height;
    let depth = style.base_depth;
    b.add_static(
        ElementKind::Appliance,
        "metal",
        frame.cuboid(span, (0.0, depth - 0.05), (0.0, h - 0.04)),
    );
    // The oven drawer, close to the floor.
    let drawer_top = 0.05 + uniform(rng, 0.12, 0.16);
    let face = frame.front((span.0 + 0.01, span.1 - 0.01), (0.05, drawer_top), depth);
    b.add_front(
        Category::Drawer,
        Prismatic,
        None,
        face,
        HandlePlace::TopCentre,
        uniform(rng, 0.8, 1.0),
    );
    let face = frame.front(
        (span.0 + 0.01, span.1 - 0.01),
        (drawer_top + 0.01, h - 0.1),
        depth,
    );
    b.add_front(
        Category::OvenDoor,
        DownHinge,
        None,
        face,
        HandlePlace::TopCentre,
        uniform(rng, 0.95, 1.05),
    );
    if walls {
        if rng.random_bool(0.5) {
            // Over-the-range microwave.
            let z = (style.wall_bottom, style.wall_bottom + 0.4);
            b.add_static(
                ElementKind::Appliance,
                "metal",
                frame.cuboid(span, (0.0, 0.34), z),
            );
            let face = frame.front(
                (span.0 + 0.01, span.1 - 0.2),
                (z.0 + 0.02, z.1 - 0.02),
                0.38,
            );
            let side = frame.side_at_start(false);
            b.add_front(
                Category::MicrowaveDoor,
                VerticalHinge,
                Some(side),
                face,
                HandlePlace::FreeEdge(z.0 + 0.2),
                uniform(rng, 0.95, 1.05),
            );
        } else {
            b.add_static(
                ElementKind::Appliance,
                "metal",
                frame.cuboid(
                    span,
                    (0.0, 0.45),
                    (style.wall_bottom + 0.1, style.wall_bottom + 0.3),
                ),
            );
        }
    }
}

fn add_fridge<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    _style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    let height = uniform(rng, 1.72, 1.85);
    let depth = uniform(rng, 0.66, 0.74);
    b.add_static(
        ElementKind::Appliance,
        "metal",
        frame.cuboid(span, (0.0, depth - 0.07), (0.0, height)),
    );
    let gap = 0.005;
    match rng.random_range(0..3) {
        0 => {
            // Top freezer: two stacked doors hinged on the same side.
            let split = height * 0.7;
            let side = frame.side_at_start(rng.random_bool(0.5));
            b.add_front(
                Category::FridgeDoor,
                VerticalHinge,
                Some(side),
                frame.front((span.0 + gap, span.1 - gap), (0.02, split - gap), depth),
                HandlePlace::FreeEdge(1.1),
                1.0,
            );
            b.add_front(
                Category::FridgeDoor,
                VerticalHinge,
                Some(side),
                frame.front(
                    (span.0 + gap, span.1 - gap),
                    (split + gap, height - gap),
                    depth,
                ),
                HandlePlace::FreeEdge(split + 0.1),
                1.0,
            );
        }
        1 => {
            // French doors over a freezer drawer.
            let split = height * 0.38;
            add_doors(
                b,
                rng,
                frame,
                span,
                (split, height),
                depth,
                Category::FridgeDoor,
                split + 0.5,
            );
            let face = frame.front((span.0 + gap, span.1 - gap), (0.05, split - gap), depth);
            b.add_front(
                Category::Drawer,
                Prismatic,
                None,
                face,
                HandlePlace::TopCentre,
                1.0,
            );
        }
        _ => add_doors(
            b,
            rng,
            frame,
            span,
            (0.02, height),
            depth,
            Category::FridgeDoor,
            1.1,
        ),
    }
}

fn add_pantry<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    let top = style.wall_bottom + style.wall_height;
    b.add_static(
        ElementKind::Carcass,
        style.carcass,
        frame.cuboid(span, (0.0, style.base_depth - 0.02), (0.0, top)),
    );
    let split = uniform(rng, 1.3, 1.6);
    add_doors(
        b,
        rng,
        frame,
        span,
        (style.toe_kick, split),
        style.base_depth,
        Category::PantryDoor,
        1.05,
    );
    add_doors(
        b,
        rng,
        frame,
        span,
        (split, top),
        style.base_depth,
        Category::PantryDoor,
        split + 0.08,
    );
}

fn add_wall_ovens<R: Rng>(
    b: &mut SceneBuilder,
    rng: &mut R,
    style: &KitchenStyle,
    frame: &RunFrame,
    span: (f64, f64),
) {
    let top = style.wall_bottom + style.wall_height;
    let depth = style.base_depth;
    b.add_static(
        ElementKind::Carcass,
        style.carcass,
        frame.cuboid(span, (0.0, depth - 0.05), (0.0, top)),
    );
    // A drawer at the bottom, one or two ovens, a cabinet above.
    let face = frame.front(
        (span.0 + 0.005, span.1 - 0.005),
        (style.toe_kick, style.toe_kick + 0.25),
        depth,
    );
    b.add_front(
        Category::Drawer,
        Prismatic,
        None,
        face,
        HandlePlace::TopCentre,
        1.0,
    );
    let mut z = style.toe_kick + 0.27;
    for _ in 0..if rng.random_bool(0.6) { 2 } else { 1 } {
        let face = frame.front((span.0 + 0.01, span.1 - 0.01), (z, z + 0.55), depth);
        b.add_front(
            Category::OvenDoor,
            DownHinge,
            None,
            face,
            HandlePlace::TopCentre,
            uniform(rng, 0.95, 1.05),
        );
        z += 0.58;
    }
    if top - z > 0.25 {
        add_doors(
            b,
            rng,
            frame,
            span,
            (z, top),
            depth,
            Category::WallCabinetDoor,
            z + 0.06,
        );
    }
}
