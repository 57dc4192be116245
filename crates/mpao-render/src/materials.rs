//! Surface materials with procedural textures, a per-scene palette, and the lighting model.
//!
//! Lighting: a hemisphere ambient term (brighter for upward faces), a key light from a ceiling
//! direction, and a weak fill from the viewer, so box faces of different orientation read apart;
//! textures modulate the albedo (wood grain, tile grout, brushed metal, laminate speckle).

use mpao_world::{Category, ElementKind, StaticElement};
use nalgebra::Vector3;

/// What a surface is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    /// Floor (tile or wood by the element's material).
    Floor(bool),
    /// Wall paint.
    Wall,
    /// Counter top (stone).
    Counter,
    /// Cabinet carcass and fixed panels (wood-like).
    Cabinet,
    /// Appliance body (metal).
    Metal,
    /// Bathroom fixture (ceramic).
    Ceramic,
    /// Loose clutter (plastic, one of several colours).
    Clutter,
    /// The moving part of an articulated object.
    Front(Category),
    /// A handle bar.
    Handle,
    /// The robot arm (pictures of plans).
    Robot,
    /// The robot's base column.
    RobotBase,
    /// A box of a partial observation's voxels (pictures of what the robot knew).
    Observed,
    /// A column of a partial observation's base support.
    Support,
}

impl Material {
    /// The material of a static element.
    pub fn of_element(e: &StaticElement) -> Self {
        match e.kind {
            ElementKind::Floor => Self::Floor(e.material == "wood"),
            ElementKind::Wall => Self::Wall,
            ElementKind::Counter => Self::Counter,
            ElementKind::Carcass => {
                if e.material == "ceramic" {
                    Self::Ceramic
                } else {
                    Self::Cabinet
                }
            }
            ElementKind::Appliance => Self::Metal,
            ElementKind::Fixture => Self::Ceramic,
            ElementKind::Clutter => Self::Clutter,
        }
    }
}

/// Colours of one scene (varied across scenes so images differ like real homes do).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Palette {
    /// Wall paint.
    pub wall: [f64; 3],
    /// Cabinet wood / laminate.
    pub cabinet: [f64; 3],
    /// Cabinet fronts.
    pub front: [f64; 3],
    /// Counter stone.
    pub counter: [f64; 3],
    /// Floor.
    pub floor: [f64; 3],
    /// What pixels that see nothing show.
    pub background: [u8; 3],
}

const WALLS: [[f64; 3]; 5] = [
    [0.92, 0.9, 0.85],
    [0.85, 0.88, 0.9],
    [0.9, 0.86, 0.78],
    [0.8, 0.85, 0.8],
    [0.95, 0.95, 0.95],
];
const WOODS: [[f64; 3]; 5] = [
    [0.62, 0.45, 0.3],
    [0.75, 0.6, 0.42],
    [0.45, 0.32, 0.22],
    [0.9, 0.9, 0.88],
    [0.35, 0.38, 0.42],
];
const STONES: [[f64; 3]; 4] = [
    [0.3, 0.3, 0.32],
    [0.85, 0.85, 0.82],
    [0.55, 0.5, 0.45],
    [0.15, 0.15, 0.17],
];
const FLOORS: [[f64; 3]; 4] = [
    [0.7, 0.68, 0.62],
    [0.55, 0.42, 0.3],
    [0.8, 0.8, 0.8],
    [0.45, 0.45, 0.48],
];
const CLUTTER: [[f64; 3]; 5] = [
    [0.8, 0.2, 0.2],
    [0.2, 0.5, 0.8],
    [0.9, 0.75, 0.2],
    [0.3, 0.65, 0.35],
    [0.6, 0.3, 0.6],
];

fn hash(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Palette {
    /// The palette of scene `id`.
    pub fn for_scene(id: &str) -> Self {
        let h = hash(id);
        let pick = |shift: u32, n: usize| ((h >> shift) % n as u64) as usize;
        let cabinet = WOODS[pick(8, WOODS.len())];
        let front = if pick(40, 3) == 0 {
            WOODS[pick(16, WOODS.len())]
        } else {
            cabinet
        };
        Self {
            wall: WALLS[pick(0, WALLS.len())],
            cabinet,
            front,
            counter: STONES[pick(24, STONES.len())],
            floor: FLOORS[pick(32, FLOORS.len())],
            background: [20, 20, 24],
        }
    }
}

/// Cheap value noise in [0, 1) from a lattice point.
fn noise(x: i64, y: i64, z: i64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 32;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The albedo of `material` at scene point `p` on a face with normal `n` (linear RGB, 0–1).
pub fn albedo(
    palette: &Palette,
    material: Material,
    p: &Vector3<f64>,
    n: &Vector3<f64>,
) -> [f64; 3] {
    // In-plane coordinates of the face: the two axes other than its dominant normal axis.
    let (a, b) = if n.z.abs() > 0.7 {
        (p.x, p.y)
    } else if n.x.abs() > n.y.abs() {
        (p.y, p.z)
    } else {
        (p.x, p.z)
    };
    let scale = |c: [f64; 3], f: f64| [c[0] * f, c[1] * f, c[2] * f];
    match material {
        Material::Floor(wood) => {
            if wood {
                let plank = (a / 0.15).floor();
                let grain = 0.9 + 0.1 * ((b * 25.0 + 4.0 * noise(plank as i64, 0, 7)).sin());
                scale(
                    palette.floor,
                    grain * (0.85 + 0.15 * noise(plank as i64, (b / 0.9).floor() as i64, 1)),
                )
            } else {
                let (fa, fb) = ((a / 0.3).rem_euclid(1.0), (b / 0.3).rem_euclid(1.0));
                let grout = fa < 0.03 || fb < 0.03;
                if grout {
                    [0.35, 0.35, 0.35]
                } else {
                    scale(
                        palette.floor,
                        0.92 + 0.08 * noise((a / 0.3).floor() as i64, (b / 0.3).floor() as i64, 3),
                    )
                }
            }
        }
        Material::Wall => scale(
            palette.wall,
            0.97 + 0.03 * noise((a * 50.0) as i64, (b * 50.0) as i64, 5),
        ),
        Material::Counter => scale(
            palette.counter,
            0.85 + 0.15 * noise((a * 80.0) as i64, (b * 80.0) as i64, 9),
        ),
        Material::Cabinet => scale(
            palette.cabinet,
            0.88 + 0.12 * ((a * 60.0 + 3.0 * (b * 4.0).sin()).sin() * 0.5 + 0.5),
        ),
        Material::Front(category) => {
            let base = match category {
                Category::FridgeDoor
                | Category::OvenDoor
                | Category::DishwasherDoor
                | Category::MicrowaveDoor => [0.78, 0.79, 0.8],
                Category::ToiletLid => [0.95, 0.95, 0.93],
                Category::SlidingWindow => [0.72, 0.84, 0.9],
                _ => palette.front,
            };
            scale(
                base,
                0.9 + 0.1 * ((b * 70.0 + 2.0 * (a * 3.0).sin()).sin() * 0.5 + 0.5),
            )
        }
        Material::Metal => scale(
            [0.72, 0.74, 0.77],
            0.9 + 0.1 * noise(0, (b * 400.0) as i64, 11),
        ),
        Material::Ceramic => [0.95, 0.95, 0.94],
        Material::Clutter => {
            CLUTTER[((noise((p.x * 3.0).floor() as i64, (p.y * 3.0).floor() as i64, 13)
                * CLUTTER.len() as f64) as usize)
                .min(CLUTTER.len() - 1)]
        }
        Material::Handle => [0.25, 0.25, 0.27],
        Material::Robot => [0.93, 0.55, 0.15],
        Material::RobotBase => [0.2, 0.25, 0.35],
        Material::Observed => [0.62, 0.66, 0.72],
        Material::Support => [0.95, 0.78, 0.25],
    }
}

/// The shaded colour of a surface point seen along `view` (unit, camera → point).
pub fn shade(
    palette: &Palette,
    material: Material,
    p: &Vector3<f64>,
    normal: &Vector3<f64>,
    view: &Vector3<f64>,
) -> [u8; 3] {
    // Faces are seen from the side the camera is on.
    let n = if normal.dot(view) > 0.0 {
        -normal
    } else {
        *normal
    };
    let key = Vector3::new(0.35, 0.25, 0.9).normalize();
    let ambient = 0.35 + 0.15 * n.z;
    let diffuse = 0.55 * n.dot(&key).max(0.0) + 0.15 * (-view).dot(&n).max(0.0);
    let specular = if matches!(
        material,
        Material::Metal | Material::Ceramic | Material::Counter
    ) {
        let half = (key - view).normalize();
        0.25 * n.dot(&half).max(0.0).powi(24)
    } else {
        0.0
    };
    let c = albedo(palette, material, p, &n);
    c.map(|v| ((v * (ambient + diffuse) + specular).clamp(0.0, 1.0) * 255.0).round() as u8)
}
