//! The pinhole camera of RGB-D views.
//!
//! Conventions (OpenCV): the camera frame has x to the right of the image, y down, z forward
//! along the optical axis; pixel (u, v) has its centre at (u + 0.5, v + 0.5); a camera point
//! (x, y, z) projects to (fx·x/z + cx, fy·y/z + cy). Depth is the camera-frame z in metres (not
//! the distance along the ray). Poses are `scene_from_camera`.

use mpao_robot::pose::Pose;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Intrinsics and pose of a pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
    /// Camera pose in the scene (camera frame: x right, y down, z forward).
    pub scene_from_camera: Pose,
}

/// Default resolution: 320 × 240.
pub const DEFAULT_SIZE: (u32, u32) = (320, 240);
/// Default horizontal field of view: 70° (a typical RGB-D sensor's).
pub const DEFAULT_HFOV_DEG: f64 = 70.0;

impl Camera {
    /// A camera at `eye` looking at `target` (z up in the scene), with a horizontal field of view.
    pub fn look_at(
        eye: Vector3<f64>,
        target: Vector3<f64>,
        width: u32,
        height: u32,
        hfov_deg: f64,
    ) -> Self {
        let forward = (target - eye).normalize();
        let mut right = forward.cross(&Vector3::z());
        if right.norm() < 1e-9 {
            right = Vector3::x();
        }
        let right = right.normalize();
        let down = forward.cross(&right);
        let rotation =
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
        let fx = width as f64 / 2.0 / (hfov_deg.to_radians() / 2.0).tan();
        Self {
            width,
            height,
            fx,
            fy: fx,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            scene_from_camera: Pose::from_parts(eye.into(), rotation),
        }
    }

    /// Pixel coordinates and depth of a scene point (`None` behind the camera).
    pub fn project(&self, p: &Vector3<f64>) -> Option<(f64, f64, f64)> {
        let c = self.scene_from_camera.inverse_transform_point(&(*p).into());
        (c.z > 1e-9).then(|| {
            (
                self.fx * c.x / c.z + self.cx,
                self.fy * c.y / c.z + self.cy,
                c.z,
            )
        })
    }

    /// The scene-frame ray (origin, unit direction) through the centre of pixel (u, v).
    pub fn ray(&self, u: u32, v: u32) -> (Vector3<f64>, Vector3<f64>) {
        let d = Vector3::new(
            (u as f64 + 0.5 - self.cx) / self.fx,
            (v as f64 + 0.5 - self.cy) / self.fy,
            1.0,
        );
        (
            self.scene_from_camera.translation.vector,
            (self.scene_from_camera.rotation * d).normalize(),
        )
    }

    /// The scene point seen at the centre of pixel (u, v) at camera-frame depth `depth` (m): where
    /// a depth image's pixel lifts to.
    pub fn pixel_point(&self, u: u32, v: u32, depth: f64) -> Vector3<f64> {
        let (origin, dir) = self.ray(u, v);
        origin + dir * (depth / dir.dot(&self.forward()))
    }

    /// The camera-frame optical axis in the scene.
    pub fn forward(&self) -> Vector3<f64> {
        self.scene_from_camera.rotation * Vector3::z()
    }
}
