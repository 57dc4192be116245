//! A detection drawn over its frame's RGB image: the face tinted green with its outline, the
//! handle as a red dot, a hinge's axis as a blue line.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::detection::Detection;
use crate::frame::Frame;

const FACE: [u8; 3] = [40, 220, 90];
const HANDLE: [u8; 3] = [235, 30, 30];
const AXIS: [u8; 3] = [40, 110, 255];

/// The frame's RGB with `detection` drawn over it.
pub fn draw(frame: &Frame, detection: &Detection) -> RgbImage {
    let (w, h) = frame.size();
    let mut image = RgbImage::from_fn(w as u32, h as u32, |u, v| {
        Rgb(frame.rgb[v as usize * w + u as usize])
    });
    let polygon = &detection.annotation.face_polygon;
    tint_inside(&mut image, polygon, FACE, 0.35);
    for (a, b) in polygon.iter().zip(polygon.iter().cycle().skip(1)) {
        line(&mut image, *a, *b, FACE, 1);
    }
    if let Some(axis) = detection.object.hinge_axis() {
        let half = 0.5
            * detection
                .object
                .face
                .height
                .max(detection.object.face.width);
        let ends = [-half, half].map(|s| axis.point + axis.direction.normalize() * s);
        if let [Some((ua, va, _)), Some((ub, vb, _))] = ends.map(|p| frame.camera.project(&p)) {
            line(&mut image, [ua, va], [ub, vb], AXIS, 1);
        }
    }
    dot(&mut image, detection.pixel, 3, HANDLE);
    image
}

/// Writes [`draw`]'s picture as a PNG.
pub fn write(frame: &Frame, detection: &Detection, path: &Path) -> Result<(), image::ImageError> {
    draw(frame, detection).save(path)
}

fn put(image: &mut RgbImage, x: i64, y: i64, color: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < image.width() && (y as u32) < image.height() {
        image.put_pixel(x as u32, y as u32, Rgb(color));
    }
}

fn dot(image: &mut RgbImage, [x, y]: [f64; 2], radius: i64, color: [u8; 3]) {
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if dx * dx + dy * dy <= radius * radius {
                put(image, x as i64 + dx, y as i64 + dy, color);
            }
        }
    }
}

/// A line between two pixel positions, `half_width` pixels either side; clipped to the image
/// (a corner may lie outside it) and at most a few image sizes long.
fn line(image: &mut RgbImage, a: [f64; 2], b: [f64; 2], color: [u8; 3], half_width: i64) {
    let limit = 4.0 * f64::from(image.width().max(image.height()));
    let steps = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil()).min(limit) as i64;
    for s in 0..=steps.max(1) {
        let t = s as f64 / steps.max(1) as f64;
        let (x, y) = (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t);
        for d in -half_width..=half_width {
            put(image, x as i64 + d, y as i64, color);
            put(image, x as i64, y as i64 + d, color);
        }
    }
}

/// Blends `color` at `alpha` into the pixels inside `polygon`.
fn tint_inside(image: &mut RgbImage, polygon: &[[f64; 2]], color: [u8; 3], alpha: f64) {
    for y in 0..image.height() {
        for x in 0..image.width() {
            if inside(polygon, f64::from(x) + 0.5, f64::from(y) + 0.5) {
                let p = image.get_pixel_mut(x, y);
                for k in 0..3 {
                    p.0[k] =
                        (f64::from(p.0[k]) * (1.0 - alpha) + f64::from(color[k]) * alpha) as u8;
                }
            }
        }
    }
}

/// Even-odd point-in-polygon test.
fn inside(polygon: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    for (a, b) in polygon.iter().zip(polygon.iter().cycle().skip(1)) {
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_even_odd_rule_holds_for_a_square() {
        let square = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        assert!(inside(&square, 5.0, 5.0));
        assert!(!inside(&square, 15.0, 5.0));
        assert!(!inside(&square, 5.0, -1.0));
    }
}
