//! `mpao world show`: an overview picture of one scene.
//!
//! Left panel: an axonometric view from the front-left; right panel: the plan from above. Walls
//! are cut down to 0.3 m so the rooms can be seen into. Colours: floor grey, walls pale, counters
//! and carcasses beige, appliances steel, fixtures white, clutter purple; articulated fronts by
//! type: prismatic green, vertical hinge blue, down-hinge orange, up-hinge magenta. Handles are
//! red dots, hinge axes yellow lines, and each front's opening direction a short black line from
//! its handle along the normal.

use std::path::Path;

use mpao_world::mesh_obj::BOX_TRIANGLES;
use mpao_world::{ArticulationType, ElementKind, OrientedBox, PartShape, Scene};
use nalgebra::Vector3;

use crate::raster::{Canvas, OrthoCamera};

/// Errors of writing an overview.
#[derive(Debug, thiserror::Error)]
pub enum OverviewError {
    /// The PNG could not be written.
    #[error("{path}: cannot write PNG")]
    Write {
        /// Output file.
        path: String,
        /// The encoder's or the file system's error.
        #[source]
        source: image::ImageError,
    },
}

fn element_color(kind: ElementKind) -> [u8; 3] {
    match kind {
        ElementKind::Floor => [150, 150, 145],
        ElementKind::Wall => [215, 210, 200],
        ElementKind::Counter => [120, 110, 100],
        ElementKind::Carcass => [205, 180, 140],
        ElementKind::Appliance => [170, 175, 185],
        ElementKind::Clutter => [150, 90, 170],
        ElementKind::Fixture => [240, 240, 240],
    }
}

/// The colour of a front in the overview, by articulation type (sRGB).
pub fn type_color(t: ArticulationType) -> [u8; 3] {
    match t {
        ArticulationType::Prismatic => [60, 170, 80],
        ArticulationType::VerticalHinge => [60, 110, 210],
        ArticulationType::DownHinge => [235, 140, 40],
        ArticulationType::UpHinge => [200, 60, 190],
        ArticulationType::Sliding => [0, 170, 170],
    }
}

fn box_triangles(b: &OrientedBox) -> impl Iterator<Item = [Vector3<f64>; 3]> {
    let c = b.corners();
    BOX_TRIANGLES
        .into_iter()
        .map(move |t| [c[t[0]], c[t[1]], c[t[2]]])
}

/// Renders `scene` to a `width × height` PNG at `out`.
pub fn render_overview(
    scene: &Scene,
    out: &Path,
    width: u32,
    height: u32,
) -> Result<(), OverviewError> {
    let mut canvas = Canvas::new(width, height, [250, 250, 250]);
    for cam in &panel_cameras(scene, width, height) {
        draw_static_elements(&mut canvas, cam, scene);
        draw_closed_parts(&mut canvas, cam, scene);
        draw_front_marks(&mut canvas, cam, scene);
    }
    draw_legend(&mut canvas, width, height);
    canvas
        .image
        .save(out)
        .map_err(|source| OverviewError::Write {
            path: out.display().to_string(),
            source,
        })
}

/// The cameras of the two panels framing the static elements: the axonometric view on the left
/// half, the plan on the right.
fn panel_cameras(scene: &Scene, width: u32, height: u32) -> [OrthoCamera; 2] {
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for e in &scene.static_elements {
        for c in e.shape.corners() {
            lo = lo.inf(&c);
            hi = hi.sup(&c);
        }
    }
    let half = width / 2;
    [
        OrthoCamera::framing(-2.2, 0.6, lo, hi, [0, 0, half, height]),
        OrthoCamera::framing(
            -std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_2 - 1e-3,
            lo,
            hi,
            [half, 0, width - half, height],
        ),
    ]
}

/// Draws the static elements in their kinds' colours, walls cut down to 0.3 m.
fn draw_static_elements(canvas: &mut Canvas, cam: &OrthoCamera, scene: &Scene) {
    for e in &scene.static_elements {
        let mut shape = e.shape;
        if e.kind == ElementKind::Wall {
            // Cut walls down so the rooms show.
            let top = (shape.center.z + shape.half_extents.z).min(0.3);
            shape.half_extents.z = top / 2.0;
            shape.center.z = top / 2.0;
        }
        for tri in box_triangles(&shape) {
            canvas.triangle(cam, tri, element_color(e.kind));
        }
    }
}

/// Draws each object's closed part in its type's colour.
fn draw_closed_parts(canvas: &mut Canvas, cam: &OrthoCamera, scene: &Scene) {
    for o in &scene.objects {
        let f = &o.face;
        let color = type_color(o.articulation);
        let depth = o.part.depth().min(0.05);
        let corners = match &o.part {
            PartShape::Prism { outline, .. } => outline
                .iter()
                .map(|v| f.point(v[0], v[1]))
                .collect::<Vec<_>>(),
            PartShape::Box { .. } => f.corners().to_vec(),
        };
        // The closed part as a thin slab behind its face.
        for k in 1..corners.len() - 1 {
            let (a, b, c) = (corners[0], corners[k], corners[k + 1]);
            canvas.triangle(
                cam,
                [
                    a + f.normal * 0.003,
                    b + f.normal * 0.003,
                    c + f.normal * 0.003,
                ],
                color,
            );
            canvas.triangle(
                cam,
                [
                    a - f.normal * depth,
                    c - f.normal * depth,
                    b - f.normal * depth,
                ],
                color,
            );
        }
    }
}

/// Draws each object's hinge axis, opening direction and handle.
fn draw_front_marks(canvas: &mut Canvas, cam: &OrthoCamera, scene: &Scene) {
    for o in &scene.objects {
        if let Some(axis) = o.hinge_axis() {
            let half_len = if o.articulation == ArticulationType::VerticalHinge {
                o.face.height
            } else {
                o.face.width
            } / 2.0;
            let d = axis.direction.normalize() * half_len;
            canvas.line(cam, &(axis.point - d), &(axis.point + d), [230, 200, 0], 1);
        }
        canvas.line(
            cam,
            &o.handle.position,
            &(o.handle.position + o.face.normal * 0.12),
            [20, 20, 20],
            0,
        );
        canvas.dot(cam, &o.handle.position, 2, [220, 30, 30]);
    }
}

/// Draws the legend, top-left: a swatch and the name of each articulation type, then the axis,
/// handle and approach marks.
fn draw_legend(canvas: &mut Canvas, width: u32, height: u32) {
    let mut entries: Vec<([u8; 3], &str)> = ArticulationType::ALL
        .iter()
        .map(|t| (type_color(*t), t.as_str()))
        .collect();
    entries.extend([
        ([230, 200, 0], "hinge axis"),
        ([220, 30, 30], "handle"),
        ([20, 20, 20], "approach"),
    ]);
    for (k, (color, _)) in entries.iter().enumerate() {
        let y0 = 10 + 18 * k as u32;
        for y in y0..(y0 + 12).min(height) {
            for x in 10..(22).min(width) {
                canvas.image.put_pixel(x, y, image::Rgb(*color));
            }
        }
    }
    let labels: Vec<(i32, &str)> = entries
        .iter()
        .enumerate()
        .map(|(k, (_, name))| (10 + 18 * k as i32, *name))
        .collect();
    crate::plot::draw_labels(&mut canvas.image, 28, &labels);
}
