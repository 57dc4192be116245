//! The RGB-D renderer: a multi-threaded software rasterizer with metric depth, per-pixel instance
//! ids, procedural materials and directional lighting.
//!
//! Rows are split into bands rendered in parallel (rayon); each band rasterizes every triangle
//! that reaches it with a z-buffer (perspective-correct 1/z), then shades its pixels once
//! (deferred), so the cost is one shading per pixel whatever the overdraw.

use mpao_world::mesh_obj::BOX_TRIANGLES;
use mpao_world::{ArticulatedObject, OrientedBox, PartShape, Scene};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::materials::{shade, Material, Palette};

/// Instance id of pixels that see nothing.
pub const NO_HIT: u16 = 0;
/// Ids of static elements are `1 + index`; ids of articulated objects start here (`+ index`).
pub const OBJECT_ID_BASE: u16 = 1000;
/// Near clipping distance (m).
pub const NEAR: f64 = 0.05;

/// One triangle to draw.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    /// Vertices (scene frame, m).
    pub vertices: [Vector3<f64>; 3],
    /// Instance id written to the id image.
    pub id: u16,
    /// Surface material.
    pub material: Material,
}

/// Everything drawable of a scene, as triangles.
#[derive(Clone, Debug)]
pub struct RenderScene {
    /// The triangles.
    pub triangles: Vec<Triangle>,
    /// Per-scene colours (varied by the scene id).
    pub palette: Palette,
}

fn box_tris(b: &OrientedBox, id: u16, material: Material, out: &mut Vec<Triangle>) {
    let c = b.corners();
    for t in BOX_TRIANGLES {
        out.push(Triangle {
            vertices: [c[t[0]], c[t[1]], c[t[2]]],
            id,
            material,
        });
    }
}

/// Triangles of an object's moving part at articulation `value`, plus its handle bar.
fn object_tris(o: &ArticulatedObject, value: f64, id: u16, out: &mut Vec<Triangle>) {
    let motion = o.part_motion(value);
    let f = &o.face;
    let depth = o.part.depth();
    let outline: Vec<[f64; 2]> = match &o.part {
        PartShape::Box { .. } => {
            let (w, h) = (f.width / 2.0, f.height / 2.0);
            vec![[-w, -h], [w, -h], [w, h], [-w, h]]
        }
        PartShape::Prism { outline, .. } => outline.clone(),
    };
    let at = |v: &[f64; 2], z: f64| {
        motion
            .transform_point(&(f.point(v[0], v[1]) + f.normal * z).into())
            .coords
    };
    let material = Material::Front(o.category);
    let n = outline.len();
    for k in 1..n - 1 {
        out.push(Triangle {
            vertices: [
                at(&outline[0], 0.0),
                at(&outline[k], 0.0),
                at(&outline[k + 1], 0.0),
            ],
            id,
            material,
        });
        out.push(Triangle {
            vertices: [
                at(&outline[0], -depth),
                at(&outline[k + 1], -depth),
                at(&outline[k], -depth),
            ],
            id,
            material,
        });
    }
    for k in 0..n {
        let (a, b) = (&outline[k], &outline[(k + 1) % n]);
        out.push(Triangle {
            vertices: [at(a, 0.0), at(a, -depth), at(b, -depth)],
            id,
            material,
        });
        out.push(Triangle {
            vertices: [at(a, 0.0), at(b, -depth), at(b, 0.0)],
            id,
            material,
        });
    }
    // The handle bar (`ArticulatedObject::handle_bar`; toilet lids have none), moving with the part.
    if let Some(bar) = o.handle_bar() {
        let corners: Vec<Vector3<f64>> = bar
            .corners()
            .iter()
            .map(|c| motion.transform_point(&(*c).into()).coords)
            .collect();
        for t in BOX_TRIANGLES {
            out.push(Triangle {
                vertices: [corners[t[0]], corners[t[1]], corners[t[2]]],
                id,
                material: Material::Handle,
            });
        }
    }
}

/// The triangles of an object's moving part and handle bar at articulation `value` (scene frame).
pub fn part_triangles(o: &ArticulatedObject, value: f64, id: u16) -> Vec<Triangle> {
    let mut out = Vec::new();
    object_tris(o, value, id, &mut out);
    out
}

/// The triangles of a box (scene frame), twelve of them, wound outward.
pub fn box_triangles(b: &OrientedBox, id: u16, material: Material) -> Vec<Triangle> {
    let mut out = Vec::new();
    box_tris(b, id, material, &mut out);
    out
}

impl RenderScene {
    /// A scene with every object closed.
    pub fn new(scene: &Scene) -> Self {
        Self::with_articulation(scene, &[])
    }

    /// A scene with object `i` at articulation `values[i]` (missing values: closed).
    pub fn with_articulation(scene: &Scene, values: &[f64]) -> Self {
        let mut triangles = Vec::new();
        for (i, e) in scene.static_elements.iter().enumerate() {
            box_tris(
                &e.shape,
                1 + i as u16,
                Material::of_element(e),
                &mut triangles,
            );
        }
        for (i, o) in scene.objects.iter().enumerate() {
            object_tris(
                o,
                values.get(i).copied().unwrap_or(0.0),
                OBJECT_ID_BASE + i as u16,
                &mut triangles,
            );
        }
        Self {
            triangles,
            palette: Palette::for_scene(&scene.id),
        }
    }
}

impl RenderScene {
    /// Adds a box (e.g. a robot's base column) drawn with `material` and instance id `id`.
    pub fn push_box(&mut self, b: &OrientedBox, id: u16, material: Material) {
        box_tris(b, id, material, &mut self.triangles);
    }

    /// Adds a sphere (an octahedron subdivided twice: 128 triangles) drawn with `material`.
    pub fn push_sphere(&mut self, center: Vector3<f64>, radius: f64, id: u16, material: Material) {
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let mut faces: Vec<[Vector3<f64>; 3]> = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let (a, b, c) = (axes[0] * sx, axes[1] * sy, axes[2] * sz);
                    // Wind outward.
                    if sx * sy * sz > 0.0 {
                        faces.push([a, b, c]);
                    } else {
                        faces.push([a, c, b]);
                    }
                }
            }
        }
        for _ in 0..2 {
            faces = faces
                .iter()
                .flat_map(|[a, b, c]| {
                    let (ab, bc, ca) = (
                        (a + b).normalize(),
                        (b + c).normalize(),
                        (c + a).normalize(),
                    );
                    [[*a, ab, ca], [ab, *b, bc], [ca, bc, *c], [ab, bc, ca]]
                })
                .collect();
        }
        for f in faces {
            self.triangles.push(Triangle {
                vertices: f.map(|v| center + v * radius),
                id,
                material,
            });
        }
    }
}

/// A rendered view.
#[derive(Clone, Debug)]
pub struct RgbdImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// RGB, row-major.
    pub rgb: Vec<[u8; 3]>,
    /// Camera-frame depth (m), `f32::INFINITY` where nothing is seen.
    pub depth: Vec<f32>,
    /// Instance ids (see [`NO_HIT`], [`OBJECT_ID_BASE`]).
    pub ids: Vec<u16>,
}

/// A triangle in the camera frame, ready for rasterization.
struct Prepared {
    /// Camera-frame vertices.
    cam: [Vector3<f64>; 3],
    id: u16,
    material: Material,
    /// Scene-frame unit normal.
    normal: Vector3<f64>,
}

/// Renders `scene` from `camera`.
pub fn render(scene: &RenderScene, camera: &Camera) -> RgbdImage {
    let camera_from_scene = camera.scene_from_camera.inverse();
    let prepared: Vec<Prepared> = scene
        .triangles
        .iter()
        .filter_map(|t| {
            let n = (t.vertices[1] - t.vertices[0]).cross(&(t.vertices[2] - t.vertices[0]));
            let normal = n.try_normalize(1e-15)?;
            let cam = t
                .vertices
                .map(|v| camera_from_scene.transform_point(&v.into()).coords);
            (cam.iter().any(|v| v.z > NEAR)).then_some(Prepared {
                cam,
                id: t.id,
                material: t.material,
                normal,
            })
        })
        .collect();
    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut rgb = vec![[0u8; 3]; w * h];
    let mut depth = vec![f32::INFINITY; w * h];
    let mut ids = vec![NO_HIT; w * h];
    let band = 16usize;
    rgb.par_chunks_mut(w * band)
        .zip(depth.par_chunks_mut(w * band))
        .zip(ids.par_chunks_mut(w * band))
        .enumerate()
        .for_each(|(b, ((rgb, depth), ids))| {
            let y0 = b * band;
            let rows = depth.len() / w;
            let mut inv_z = vec![0.0f64; w * rows];
            let mut owner = vec![u32::MAX; w * rows];
            for (ti, t) in prepared.iter().enumerate() {
                for tri in clip_near(&t.cam) {
                    raster_triangle(camera, &tri, y0, rows, w, ti as u32, &mut inv_z, &mut owner);
                }
            }
            for r in 0..rows {
                for x in 0..w {
                    let i = r * w + x;
                    let Some(t) = prepared.get(owner[i] as usize) else {
                        rgb[i] = scene.palette.background;
                        continue;
                    };
                    let z = 1.0 / inv_z[i];
                    depth[i] = z as f32;
                    ids[i] = t.id;
                    let (origin, dir) = camera.ray(x as u32, (y0 + r) as u32);
                    let along = dir.dot(&camera.forward());
                    let p = origin + dir * (z / along);
                    rgb[i] = shade(&scene.palette, t.material, &p, &t.normal, &dir);
                }
            }
        });
    ambient_occlusion(&mut rgb, &depth, w, h, camera.fx);
    RgbdImage {
        width: camera.width,
        height: camera.height,
        rgb,
        depth,
        ids,
    }
}

/// Screen-space ambient occlusion: darkens a pixel in a crease — where, along a pair of opposite
/// neighbours about 8 cm away on the surface, the depths bend toward the camera by 2–50 cm in
/// all (a plane, even seen at a grazing angle, bends by nothing). Up to 45% darker with all four
/// pairs bent; runs after all bands, in parallel rows, so shapes read without cast shadows.
fn ambient_occlusion(rgb: &mut [[u8; 3]], depth: &[f32], w: usize, h: usize, fx: f64) {
    const PAIRS: [(f64, f64); 4] = [(1.0, 0.0), (0.707, 0.707), (0.0, 1.0), (-0.707, 0.707)];
    let at = |x: f64, y: f64| -> Option<f64> {
        let (sx, sy) = (x as i64, y as i64);
        if sx < 0 || sy < 0 || sx >= w as i64 || sy >= h as i64 {
            return None;
        }
        Some(f64::from(depth[sy as usize * w + sx as usize])).filter(|d| d.is_finite())
    };
    let bent: Vec<u8> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (x, y) = ((i % w) as f64, (i / w) as f64);
            let z = f64::from(depth[i]);
            if !z.is_finite() {
                return 0;
            }
            let r = (0.08 * fx / z).clamp(2.0, 12.0);
            PAIRS
                .iter()
                .filter(
                    |(dx, dy)| match (at(x + dx * r, y + dy * r), at(x - dx * r, y - dy * r)) {
                        (Some(a), Some(b)) => (0.02..0.5).contains(&(2.0 * z - a - b)),
                        _ => false,
                    },
                )
                .count() as u8
        })
        .collect();
    rgb.par_iter_mut()
        .zip(bent.par_iter())
        .for_each(|(px, &n)| {
            let factor = 1.0 - 0.45 * f64::from(n) / PAIRS.len() as f64;
            *px = px.map(|c| (c as f64 * factor).round() as u8);
        });
}

/// Clips a camera-frame triangle against z = NEAR; 0, 1 or 2 triangles remain.
fn clip_near(v: &[Vector3<f64>; 3]) -> Vec<[Vector3<f64>; 3]> {
    let inside: Vec<bool> = v.iter().map(|p| p.z >= NEAR).collect();
    if inside.iter().all(|&b| b) {
        return vec![*v];
    }
    let mut poly = Vec::with_capacity(4);
    for k in 0..3 {
        let (a, b) = (v[k], v[(k + 1) % 3]);
        let (ia, ib) = (inside[k], inside[(k + 1) % 3]);
        if ia {
            poly.push(a);
        }
        if ia != ib {
            let t = (NEAR - a.z) / (b.z - a.z);
            poly.push(a + (b - a) * t);
        }
    }
    (1..poly.len().saturating_sub(1))
        .map(|k| [poly[0], poly[k], poly[k + 1]])
        .collect()
}

/// Rasterizes one camera-frame triangle into rows `y0..y0 + rows` of a band.
#[allow(clippy::too_many_arguments)]
#[inline]
fn raster_triangle(
    camera: &Camera,
    tri: &[Vector3<f64>; 3],
    y0: usize,
    rows: usize,
    w: usize,
    index: u32,
    inv_z: &mut [f64],
    owner: &mut [u32],
) {
    let s: [(f64, f64, f64); 3] = tri.map(|p| {
        (
            camera.fx * p.x / p.z + camera.cx,
            camera.fy * p.y / p.z + camera.cy,
            1.0 / p.z,
        )
    });
    let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
    if area.abs() < 1e-12 {
        return;
    }
    let min_x = s
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let max_x = (s
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil() as i64)
        .min(w as i64 - 1);
    let min_y = (s.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).floor() as i64).max(y0 as i64);
    let max_y = (s
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil() as i64)
        .min((y0 + rows) as i64 - 1);
    if max_x < 0 || max_y < min_y {
        return;
    }
    let inv_area = 1.0 / area;
    for y in min_y..=max_y {
        let py = y as f64 + 0.5;
        for x in min_x..=max_x as usize {
            let px = x as f64 + 0.5;
            let w0 = ((s[1].0 - px) * (s[2].1 - py) - (s[2].0 - px) * (s[1].1 - py)) * inv_area;
            let w1 = ((s[2].0 - px) * (s[0].1 - py) - (s[0].0 - px) * (s[2].1 - py)) * inv_area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let iz = w0 * s[0].2 + w1 * s[1].2 + w2 * s[2].2;
            let i = (y as usize - y0) * w + x;
            if iz > inv_z[i] {
                inv_z[i] = iz;
                owner[i] = index;
            }
        }
    }
}
