//! Views of an object as a robot would see it: camera poses, visibility checks and the target
//! marker (writing and reading a view's files: [`crate::view_files`]).
//!
//! Cameras stand 1.0–2.2 m from the handle (horizontally), within ±35° of the object's outward
//! direction, 1.0–1.6 m above the floor (a head camera), looking at the handle with up to 5 cm
//! of jitter. A view is kept when the camera is in free space (≥ 10 cm from static geometry), the
//! handle projects at least 10 px inside the image, and the pixel there sees this object (its
//! id) no more than 3 cm in front of the handle's depth.

use mpao_world::Scene;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use crate::camera::Camera;
use crate::rgbd::{render, RenderScene, RgbdImage, OBJECT_ID_BASE};

/// A kept view: its camera and where the target marker is.
#[derive(Clone, Debug, Serialize)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Pixel of the handle (the target marker's centre).
    pub handle_pixel: [f64; 2],
    /// The rendered image (without the marker).
    #[serde(skip)]
    pub image: RgbdImage,
}

/// Colour of the target marker.
pub const MARKER_RGB: [u8; 3] = [230, 20, 20];
/// Radius of the target marker (pixels of a 320 × 240 image).
pub const MARKER_RADIUS: i64 = 3;

impl View {
    /// The RGB image with the red target marker (a disc of [`MARKER_RADIUS`]) on the handle:
    /// what the robot's ranking network sees.
    pub fn rgb_with_marker(&self) -> Vec<[u8; 3]> {
        let img = &self.image;
        let (w, h) = (img.width as i64, img.height as i64);
        let mut rgb = img.rgb.clone();
        let (mu, mv) = (self.handle_pixel[0] as i64, self.handle_pixel[1] as i64);
        let r = MARKER_RADIUS;
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (mu + dx, mv + dy);
                if dx * dx + dy * dy <= r * r && x >= 0 && y >= 0 && x < w && y < h {
                    rgb[(y * w + x) as usize] = MARKER_RGB;
                }
            }
        }
        rgb
    }
}

/// Render settings of views.
#[derive(Clone, Copy, Debug)]
pub struct ViewSettings {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Horizontal field of view (degrees).
    pub hfov_deg: f64,
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            width: crate::camera::DEFAULT_SIZE.0,
            height: crate::camera::DEFAULT_SIZE.1,
            hfov_deg: crate::camera::DEFAULT_HFOV_DEG,
        }
    }
}

/// Up to `n` views of object `index` of `scene` (deterministic from `seed`), trying at most 60 n poses.
pub fn sample_views(
    scene: &Scene,
    render_scene: &RenderScene,
    index: usize,
    n: usize,
    seed: u64,
    settings: ViewSettings,
) -> Vec<View> {
    let object = &scene.objects[index];
    let id = OBJECT_ID_BASE + index as u16;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
        seed ^ object
            .id
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(131).wrapping_add(u64::from(b))),
    );
    let out = object.outward();
    let h = object.handle.position;
    let mut views = Vec::new();
    for _ in 0..60 * n.max(1) {
        if views.len() >= n {
            break;
        }
        let yaw = rng.random_range(-35f64..35.0).to_radians();
        let dir = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), yaw) * out;
        let d = rng.random_range(1.0..2.2);
        let eye = Vector3::new(h.x, h.y, 0.0) + dir * d + Vector3::z() * rng.random_range(1.0..1.6);
        if scene
            .static_elements
            .iter()
            .any(|e| e.shape.signed_distance(&eye) < 0.1)
        {
            continue;
        }
        let target = h + Vector3::new(
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.05..0.05),
        );
        let camera = Camera::look_at(
            eye,
            target,
            settings.width,
            settings.height,
            settings.hfov_deg,
        );
        let Some((u, v, z)) = camera.project(&h) else {
            continue;
        };
        if u < 10.0
            || v < 10.0
            || u > settings.width as f64 - 10.0
            || v > settings.height as f64 - 10.0
        {
            continue;
        }
        let image = render(render_scene, &camera);
        let i = v as usize * settings.width as usize + u as usize;
        if image.ids[i] != id || (image.depth[i] as f64) < z - 0.03 {
            continue;
        }
        views.push(View {
            camera,
            handle_pixel: [u, v],
            image,
        });
    }
    views
}
