//! A z-buffered triangle rasterizer for orthographic views (overview pictures).

use image::{Rgb, RgbImage};
use nalgebra::{Matrix3, Vector3};

/// An orthographic camera: a view rotation and the mapping of view coordinates to pixels.
#[derive(Clone, Copy, Debug)]
pub struct OrthoCamera {
    /// Rows: image right, image up, toward the viewer (world → view).
    pub view: Matrix3<f64>,
    /// Pixels per metre.
    pub scale: f64,
    /// View-space (x, y) of the image centre.
    pub center: [f64; 2],
    /// Panel origin and size in pixels.
    pub panel: [u32; 4],
}

impl OrthoCamera {
    /// A camera looking down at `elevation` (rad) from azimuth `azimuth` (rad), framing the box `lo..hi`.
    pub fn framing(
        azimuth: f64,
        elevation: f64,
        lo: Vector3<f64>,
        hi: Vector3<f64>,
        panel: [u32; 4],
    ) -> Self {
        let toward = Vector3::new(
            azimuth.cos() * elevation.cos(),
            azimuth.sin() * elevation.cos(),
            elevation.sin(),
        );
        let right = Vector3::z()
            .cross(&toward)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x);
        let up = toward.cross(&right);
        let view = Matrix3::from_rows(&[right.transpose(), up.transpose(), toward.transpose()]);
        let mut vlo = [f64::INFINITY; 2];
        let mut vhi = [f64::NEG_INFINITY; 2];
        for i in 0..8 {
            let c = Vector3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let v = view * c;
            for k in 0..2 {
                vlo[k] = vlo[k].min(v[k]);
                vhi[k] = vhi[k].max(v[k]);
            }
        }
        let scale = 0.92
            * (panel[2] as f64 / (vhi[0] - vlo[0]).max(1e-6))
                .min(panel[3] as f64 / (vhi[1] - vlo[1]).max(1e-6));
        Self {
            view,
            scale,
            center: [(vlo[0] + vhi[0]) / 2.0, (vlo[1] + vhi[1]) / 2.0],
            panel,
        }
    }

    /// Pixel coordinates (x right, y down) and depth (larger is nearer) of a world point.
    pub fn project(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        let v = self.view * p;
        let x =
            self.panel[0] as f64 + self.panel[2] as f64 / 2.0 + (v.x - self.center[0]) * self.scale;
        let y =
            self.panel[1] as f64 + self.panel[3] as f64 / 2.0 - (v.y - self.center[1]) * self.scale;
        (x, y, v.z)
    }

    /// Unit vector toward the viewer.
    pub fn toward_viewer(&self) -> Vector3<f64> {
        self.view.row(2).transpose()
    }
}

/// An image with a depth buffer.
pub struct Canvas {
    /// The picture.
    pub image: RgbImage,
    depth: Vec<f64>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        Self {
            image: RgbImage::from_pixel(width, height, Rgb(background)),
            depth: vec![f64::NEG_INFINITY; (width * height) as usize],
        }
    }

    /// Fills a triangle with depth testing, shaded by its normal against a light from the viewer's upper left.
    pub fn triangle(&mut self, cam: &OrthoCamera, tri: [Vector3<f64>; 3], color: [u8; 3]) {
        let normal = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
        let Some(normal) = normal.try_normalize(1e-12) else {
            return;
        };
        let light = (cam.toward_viewer() * 0.6 + Vector3::new(-0.3, 0.2, 0.8)).normalize();
        let shade = 0.35 + 0.65 * normal.dot(&light).abs();
        let c = color.map(|v| (v as f64 * shade).min(255.0) as u8);
        let p: Vec<(f64, f64, f64)> = tri.iter().map(|v| cam.project(v)).collect();
        let (w, h) = (self.image.width() as i64, self.image.height() as i64);
        let (x0, x1) = (
            p.iter()
                .map(|q| q.0)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as i64,
            p.iter()
                .map(|q| q.0)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .min((w - 1) as f64) as i64,
        );
        let (y0, y1) = (
            p.iter()
                .map(|q| q.1)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as i64,
            p.iter()
                .map(|q| q.1)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .min((h - 1) as f64) as i64,
        );
        let area = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
        if area.abs() < 1e-9 {
            return;
        }
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let w0 = ((p[1].0 - px) * (p[2].1 - py) - (p[2].0 - px) * (p[1].1 - py)) / area;
                let w1 = ((p[2].0 - px) * (p[0].1 - py) - (p[0].0 - px) * (p[2].1 - py)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * p[0].2 + w1 * p[1].2 + w2 * p[2].2;
                let i = (y * w + x) as usize;
                if z > self.depth[i] {
                    self.depth[i] = z;
                    self.image.put_pixel(x as u32, y as u32, Rgb(c));
                }
            }
        }
    }

    /// Draws a line on top of everything (overlays: axes, outlines).
    pub fn line(
        &mut self,
        cam: &OrthoCamera,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        color: [u8; 3],
        width: i64,
    ) {
        let (pa, pb) = (cam.project(a), cam.project(b));
        let steps = ((pb.0 - pa.0).abs().max((pb.1 - pa.1).abs()).ceil() as i64).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            self.dot_px(
                pa.0 + (pb.0 - pa.0) * t,
                pa.1 + (pb.1 - pa.1) * t,
                width,
                color,
            );
        }
    }

    /// Draws a filled square dot of half-size `radius` pixels at a world point, on top.
    pub fn dot(&mut self, cam: &OrthoCamera, p: &Vector3<f64>, radius: i64, color: [u8; 3]) {
        let q = cam.project(p);
        self.dot_px(q.0, q.1, radius, color);
    }

    fn dot_px(&mut self, x: f64, y: f64, radius: i64, color: [u8; 3]) {
        let (w, h) = (self.image.width() as i64, self.image.height() as i64);
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (px, py) = (x as i64 + dx, y as i64 + dy);
                if px >= 0 && py >= 0 && px < w && py < h {
                    self.image.put_pixel(px as u32, py as u32, Rgb(color));
                }
            }
        }
    }
}
