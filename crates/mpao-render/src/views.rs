//! Views of an object as a robot would see it: camera poses, visibility checks and the target
//! marker, and writing a view to disk.
//!
//! Cameras stand 1.0–2.2 m from the handle (horizontally), within ±35° of the object's outward
//! direction, 1.0–1.6 m above the floor (a head camera), looking at the handle with up to 5 cm
//! of jitter. A view is kept when the camera is in free space (≥ 10 cm from static geometry), the
//! handle projects at least 10 px inside the image, and the pixel there sees this object (its
//! id) no more than 3 cm in front of the handle's depth.

use std::path::Path;

use image::{ImageBuffer, Luma, Rgb};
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

/// Errors of writing or reading a view's files: the file and what is wrong with it.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct ViewFileError {
    /// The file.
    pub path: String,
    /// What failed.
    pub reason: String,
}

/// Writes `view` as `<stem>_rgb.png` (with the red target marker), `<stem>_depth.png` (16-bit,
/// millimetres, 0 where nothing is seen or beyond 65.535 m), `<stem>_ids.png` (16-bit instance
/// ids) and `<stem>_camera.json` into `dir`.
pub fn write_view(view: &View, dir: &Path, stem: &str) -> Result<(), ViewFileError> {
    let err = |p: &Path, e: &dyn std::fmt::Display| ViewFileError {
        path: p.display().to_string(),
        reason: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| err(dir, &e))?;
    let img = &view.image;
    let (w, h) = (img.width, img.height);
    let marked = view.rgb_with_marker();
    let rgb = ImageBuffer::from_fn(w, h, |x, y| Rgb(marked[(y * w + x) as usize]));
    let depth: ImageBuffer<Luma<u16>, Vec<u16>> = ImageBuffer::from_fn(w, h, |x, y| {
        let d = img.depth[(y * w + x) as usize];
        Luma([if d.is_finite() && d * 1000.0 < 65535.0 {
            (d * 1000.0).round() as u16
        } else {
            0
        }])
    });
    let ids: ImageBuffer<Luma<u16>, Vec<u16>> =
        ImageBuffer::from_fn(w, h, |x, y| Luma([img.ids[(y * w + x) as usize]]));
    for (suffix, result) in [
        ("rgb.png", rgb.save(dir.join(format!("{stem}_rgb.png")))),
        (
            "depth.png",
            depth.save(dir.join(format!("{stem}_depth.png"))),
        ),
        ("ids.png", ids.save(dir.join(format!("{stem}_ids.png")))),
    ] {
        result.map_err(|e| err(&dir.join(format!("{stem}_{suffix}")), &e))?;
    }
    let cam = &view.camera;
    let pose = &cam.scene_from_camera;
    let json = serde_json::json!({
        "width": cam.width, "height": cam.height, "fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy,
        "convention": "OpenCV: x right, y down, z forward; depth = camera-frame z in metres; PNG depth in millimetres",
        "scene_from_camera": {"translation": pose.translation.vector.as_slice(), "rotation": mpao_robot::pose::rotation_rows(pose)},
        "handle_pixel": view.handle_pixel,
    });
    let path = dir.join(format!("{stem}_camera.json"));
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&json).expect("serialises"),
    )
    .map_err(|e| err(&path, &e))
}

/// What `<stem>_camera.json` holds (as [`write_view`] writes it).
#[derive(serde::Deserialize)]
struct CameraFile {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    scene_from_camera: PoseFile,
}

/// A pose in `<stem>_camera.json`: translation (m) and rotation matrix rows.
#[derive(serde::Deserialize)]
struct PoseFile {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

/// Reads a view written by [`write_view`], or a camera's own frame in the same files:
/// `<stem>_camera.json` (intrinsics, `scene_from_camera` in the scene frame, floor at z = 0),
/// `<stem>_rgb.png` (8-bit RGB), `<stem>_depth.png` (16-bit, millimetres, 0 where nothing is
/// seen) and, if present, `<stem>_ids.png` (16-bit instance ids; without it every pixel reads
/// [`crate::rgbd::NO_HIT`]). The marker goes where `handle` projects. Every failure names the
/// file and, for the camera, the field.
pub fn read_view(dir: &Path, stem: &str, handle: &Vector3<f64>) -> Result<View, ViewFileError> {
    let err = |p: &Path, reason: String| ViewFileError {
        path: p.display().to_string(),
        reason,
    };
    let path = dir.join(format!("{stem}_camera.json"));
    let text = std::fs::read_to_string(&path).map_err(|e| err(&path, e.to_string()))?;
    let file: CameraFile = serde_json::from_str(&text).map_err(|e| err(&path, e.to_string()))?;
    let (w, h) = (file.width, file.height);
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(err(
            &path,
            format!("width × height {w} × {h} is not an image size in 1…8192"),
        ));
    }
    for (field, v) in [("fx", file.fx), ("fy", file.fy)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(err(
                &path,
                format!("{field}: {v} is not a positive focal length (pixels)"),
            ));
        }
    }
    for (field, v) in [("cx", file.cx), ("cy", file.cy)] {
        if !v.is_finite() {
            return Err(err(&path, format!("{field}: {v} is not a finite number")));
        }
    }
    let pose = &file.scene_from_camera;
    if pose
        .translation
        .iter()
        .chain(pose.rotation.iter().flatten())
        .any(|v| !v.is_finite())
    {
        return Err(err(
            &path,
            "scene_from_camera: not every number is finite".into(),
        ));
    }
    let r = nalgebra::Matrix3::from_fn(|i, j| pose.rotation[i][j]);
    let orthonormality = (r * r.transpose() - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if orthonormality > 1e-6 || r.determinant() < 0.0 {
        return Err(err(
            &path,
            format!("scene_from_camera.rotation: not a rotation matrix (R Rᵀ − I up to {orthonormality:.1e}, det {:.3})", r.determinant()),
        ));
    }
    let camera = Camera {
        width: w,
        height: h,
        fx: file.fx,
        fy: file.fy,
        cx: file.cx,
        cy: file.cy,
        scene_from_camera: mpao_robot::pose::pose_from_parts(pose.translation, pose.rotation),
    };
    let open = |suffix: &str| -> Result<image::DynamicImage, ViewFileError> {
        let p = dir.join(format!("{stem}_{suffix}"));
        let img = image::open(&p).map_err(|e| err(&p, e.to_string()))?;
        if (img.width(), img.height()) != (w, h) {
            return Err(err(
                &p,
                format!(
                    "{} × {} pixels, but the camera says {w} × {h}",
                    img.width(),
                    img.height()
                ),
            ));
        }
        Ok(img)
    };
    let sixteen_bit = |img: image::DynamicImage, suffix: &str| -> Result<Vec<u16>, ViewFileError> {
        match img {
            image::DynamicImage::ImageLuma16(b) => Ok(b.into_raw()),
            other => Err(err(
                &dir.join(format!("{stem}_{suffix}")),
                format!("{:?} pixels, expected 16-bit greyscale", other.color()),
            )),
        }
    };
    let rgb = match open("rgb.png")? {
        image::DynamicImage::ImageRgb8(b) => b.pixels().map(|p| p.0).collect(),
        other => {
            return Err(err(
                &dir.join(format!("{stem}_rgb.png")),
                format!("{:?} pixels, expected 8-bit RGB", other.color()),
            ))
        }
    };
    let depth = sixteen_bit(open("depth.png")?, "depth.png")?
        .into_iter()
        .map(|mm| {
            if mm == 0 {
                f32::INFINITY
            } else {
                f32::from(mm) / 1000.0
            }
        })
        .collect();
    let ids = if dir.join(format!("{stem}_ids.png")).exists() {
        sixteen_bit(open("ids.png")?, "ids.png")?
    } else {
        vec![crate::rgbd::NO_HIT; w as usize * h as usize]
    };
    let Some((u, v, _)) = camera.project(handle) else {
        return Err(err(&path, "the handle is behind the camera".into()));
    };
    if !(0.0..f64::from(w)).contains(&u) || !(0.0..f64::from(h)).contains(&v) {
        return Err(err(
            &path,
            format!("the handle projects outside the image, at pixel ({u:.1}, {v:.1})"),
        ));
    }
    Ok(View {
        camera,
        handle_pixel: [u, v],
        image: RgbdImage {
            width: w,
            height: h,
            rgb,
            depth,
            ids,
        },
    })
}

/// Gives `id` to every pixel of `view` whose seen point lies within `margin` of one of `boxes`
/// and returns how many: the target's pixels of a camera frame that has no instance ids, taken
/// from the object's annotated (closed) geometry, so the partial observation can leave them out.
pub fn mark_pixels_near(
    view: &mut View,
    boxes: &[mpao_world::OrientedBox],
    margin: f64,
    id: u16,
) -> usize {
    let cam = view.camera;
    let forward = cam.forward();
    let img = &mut view.image;
    let mut marked = 0;
    for v in 0..img.height {
        for u in 0..img.width {
            let i = (v * img.width + u) as usize;
            let d = f64::from(img.depth[i]);
            if !d.is_finite() {
                continue;
            }
            let (o, dir) = cam.ray(u, v);
            let p = o + dir * (d / dir.dot(&forward));
            if boxes.iter().any(|b| b.signed_distance(&p) <= margin) {
                img.ids[i] = id;
                marked += 1;
            }
        }
    }
    marked
}
