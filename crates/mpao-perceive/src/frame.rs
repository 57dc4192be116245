//! The frame a detector reads: one camera's intrinsics and pose, its RGB image and its depth,
//! with every hole (0, NaN, ±∞, negative) made one explicit "no depth".

use std::path::Path;

use mpao_render::camera::Camera;
use mpao_render::view_files::{read_frame, FrameFiles, ViewFileError};
use mpao_render::views::View;
use nalgebra::Vector3;

/// One RGB-D frame posed in the scene (floor at z = 0).
#[derive(Clone, Debug)]
pub struct Frame {
    /// The camera.
    pub camera: Camera,
    /// RGB, row-major.
    pub rgb: Vec<[u8; 3]>,
    /// Camera-frame depth (m), row-major; `None` where the sensor saw nothing usable.
    pub depth: Vec<Option<f32>>,
    /// The pixel a file marked as the target (`handle_pixel` of a rendered view), if any.
    pub marked_pixel: Option<[f64; 2]>,
}

/// Whether a depth value is a measurement (finite and positive).
fn valid(z: f32) -> Option<f32> {
    (z.is_finite() && z > 0.0).then_some(z)
}

impl Frame {
    /// The frame of a rendered view, its marker pixel the target.
    pub fn of_view(view: &View) -> Self {
        Self {
            camera: view.camera,
            rgb: view.image.rgb.clone(),
            depth: view.image.depth.iter().map(|&z| valid(z)).collect(),
            marked_pixel: Some(view.handle_pixel),
        }
    }

    /// Reads `DIR/STEM_camera.json`, `_rgb.png` and `_depth.png` (as `mpao render` writes them,
    /// or a camera's own frame in the same files).
    pub fn read(dir: &Path, stem: &str) -> Result<Self, ViewFileError> {
        Ok(Self::of_files(&read_frame(dir, stem)?))
    }

    /// The frame a camera's files (or a request's images) hold.
    pub fn of_files(files: &FrameFiles) -> Self {
        Self {
            camera: files.camera,
            rgb: files.rgb.clone(),
            depth: files.depth.iter().map(|&z| valid(z)).collect(),
            marked_pixel: files.marked_pixel,
        }
    }

    /// `Ok` when `pixel` lies in the image, else why not.
    pub fn check_pixel(&self, [u, v]: [f64; 2]) -> Result<(), crate::DetectError> {
        let (w, h) = self.size();
        if u.is_finite()
            && v.is_finite()
            && (0.0..w as f64).contains(&u)
            && (0.0..h as f64).contains(&v)
        {
            return Ok(());
        }
        Err(crate::DetectError::PixelOutside {
            u,
            v,
            width: self.camera.width,
            height: self.camera.height,
        })
    }

    /// Width and height (pixels).
    pub fn size(&self) -> (usize, usize) {
        (self.camera.width as usize, self.camera.height as usize)
    }

    /// The scene point seen at pixel (u, v), when it has depth.
    pub fn point(&self, u: usize, v: usize) -> Option<Vector3<f64>> {
        let (w, h) = self.size();
        if u >= w || v >= h {
            return None;
        }
        let z = self.depth[v * w + u]?;
        Some(self.camera.pixel_point(u as u32, v as u32, f64::from(z)))
    }

    /// The luminance (0–255, Rec. 601) of pixel (u, v).
    pub fn luminance(&self, u: usize, v: usize) -> f64 {
        let (w, _) = self.size();
        let [r, g, b] = self.rgb[v * w + u];
        0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b)
    }

    /// The depth image as `lift` reads it (m; 0 where there is none).
    pub fn depth_for_lift(&self) -> Vec<f32> {
        self.depth.iter().map(|z| z.unwrap_or(0.0)).collect()
    }

    /// The pixel a scene point projects to, when it is in front of the camera and in the image.
    pub fn pixel_of(&self, p: &Vector3<f64>) -> Option<[f64; 2]> {
        let (u, v, _) = self.camera.project(p)?;
        let (w, h) = self.size();
        ((0.0..w as f64).contains(&u) && (0.0..h as f64).contains(&v)).then_some([u, v])
    }
}
