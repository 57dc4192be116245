//! A view's files: writing a view as PNGs and a camera file, reading them (or a real camera's frame
//! in the same format) back, and finding the target's pixels when a frame has no instance ids.

use std::path::Path;

use image::{ImageBuffer, Luma, Rgb};
use nalgebra::Vector3;

use crate::camera::Camera;
use crate::rgbd::RgbdImage;
use crate::views::View;

/// Errors of writing or reading a view's files: the file and what is wrong with it.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct ViewFileError {
    /// The file.
    pub path: String,
    /// What failed.
    pub reason: String,
    /// The I/O, JSON or image error behind it, if any.
    #[source]
    pub source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
}

/// A [`ViewFileError`] on `p` caused by `source`.
fn caused(
    p: &Path,
    reason: &str,
    source: impl Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
) -> ViewFileError {
    ViewFileError {
        path: p.display().to_string(),
        reason: reason.to_string(),
        source: Some(source.into()),
    }
}

/// Writes `view` as `<stem>_rgb.png` (with the red target marker), `<stem>_depth.png` (16-bit,
/// millimetres, 0 where nothing is seen or beyond 65.535 m), `<stem>_ids.png` (16-bit instance
/// ids) and `<stem>_camera.json` into `dir`.
pub fn write_view(view: &View, dir: &Path, stem: &str) -> Result<(), ViewFileError> {
    // The stem becomes file names in `dir`: nothing may lead out of it.
    mpao_world::id::check_id(stem).map_err(|r| file_error(dir, format!("file stem: {r}")))?;
    std::fs::create_dir_all(dir).map_err(|e| caused(dir, "cannot create the directory", e))?;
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
        result.map_err(|e| caused(&dir.join(format!("{stem}_{suffix}")), "cannot write", e))?;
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
    .map_err(|e| caused(&path, "cannot write", e))
}

/// What `<stem>_camera.json` holds (as [`write_view`] writes it).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    scene_from_camera: PoseFile,
    /// Written for people reading the file; not read.
    #[serde(default)]
    #[allow(dead_code)]
    convention: Option<String>,
    /// Where the target's handle was in the rendered view (the query projects it; detection
    /// takes it as the target pixel when none is given).
    #[serde(default)]
    handle_pixel: Option<[f64; 2]>,
}

/// A pose in `<stem>_camera.json`: translation (m) and rotation matrix rows.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

/// Largest image side read (pixels).
pub const MAX_IMAGE_SIDE: u32 = 8192;

fn file_error(p: &Path, reason: String) -> ViewFileError {
    ViewFileError {
        path: p.display().to_string(),
        reason,
        source: None,
    }
}

/// Reads and checks a camera file (`<stem>_camera.json`, as [`write_view`] writes it, or a real
/// camera's intrinsics and pose in the same fields): image size within 1…8192 pixels, focal
/// lengths between 0.05 and 100 times the image width (a field of view of about 0.6°–170°), the
/// principal point within an image size of the image, and a proper rotation.
pub fn read_camera(path: &Path) -> Result<Camera, ViewFileError> {
    read_camera_file(path).map(|(camera, _)| camera)
}

/// [`read_camera`] and the marker pixel the file records (`handle_pixel`, written by
/// [`write_view`]; not checked here: whoever uses it checks it against the image), if any.
pub fn read_camera_file(path: &Path) -> Result<(Camera, Option<[f64; 2]>), ViewFileError> {
    let text = std::fs::read_to_string(path).map_err(|e| caused(path, "cannot read", e))?;
    let file: CameraFile =
        serde_json::from_str(&text).map_err(|e| caused(path, "not a camera file", e))?;
    checked_camera(file, path)
}

/// A camera given as the JSON a camera file holds (a service's request field): the camera and
/// its marker pixel, checked as [`read_camera_file`] checks a file; errors name `what`.
pub fn camera_from_json(
    value: serde_json::Value,
    what: &str,
) -> Result<(Camera, Option<[f64; 2]>), ViewFileError> {
    let path = Path::new(what);
    let file: CameraFile =
        serde_json::from_value(value).map_err(|e| caused(path, "not a camera file's fields", e))?;
    checked_camera(file, path)
}

/// The camera a camera file's fields describe, once every field is checked.
fn checked_camera(
    file: CameraFile,
    path: &Path,
) -> Result<(Camera, Option<[f64; 2]>), ViewFileError> {
    let err = file_error;
    let (w, h) = (file.width, file.height);
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(err(
            path,
            format!("width × height {w} × {h} is not an image size in 1…{MAX_IMAGE_SIDE}"),
        ));
    }
    intrinsics_problem(w, h, [file.fx, file.fy, file.cx, file.cy])
        .map_or(Ok(()), |p| Err(err(path, p)))?;
    let pose = &file.scene_from_camera;
    if pose
        .translation
        .iter()
        .chain(pose.rotation.iter().flatten())
        .any(|v| !v.is_finite())
    {
        return Err(err(
            path,
            "scene_from_camera: not every number is finite".into(),
        ));
    }
    let r = nalgebra::Matrix3::from_fn(|i, j| pose.rotation[i][j]);
    let orthonormality = (r * r.transpose() - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if orthonormality > 1e-6 || r.determinant() < 0.0 {
        return Err(err(
            path,
            format!("scene_from_camera.rotation: not a rotation matrix (R Rᵀ − I up to {orthonormality:.1e}, det {:.3})", r.determinant()),
        ));
    }
    if let Some(p) = file.handle_pixel {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(err(path, "handle_pixel: not every number is finite".into()));
        }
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
    Ok((camera, file.handle_pixel))
}

/// What is wrong with the intrinsics `[fx, fy, cx, cy]` of a `w` × `h` camera, if anything: focal
/// lengths must lie within 0.05–100 × the width, the principal point within an image size of
/// the image.
pub fn intrinsics_problem(w: u32, h: u32, [fx, fy, cx, cy]: [f64; 4]) -> Option<String> {
    let (lo, hi) = (0.05 * f64::from(w), 100.0 * f64::from(w));
    for (field, v) in [("fx", fx), ("fy", fy)] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Some(format!(
                "{field}: {v} is not a focal length of a {w}-pixel-wide camera: expected \
                 {lo}…{hi} pixels (0.05–100 × the width)"
            ));
        }
    }
    for (field, v, side) in [("cx", cx, w), ("cy", cy, h)] {
        let side = f64::from(side);
        if !(v.is_finite() && (-side..=2.0 * side).contains(&v)) {
            return Some(format!(
                "{field}: {v} is not a principal point of this image (−{side}…{} pixels)",
                2.0 * side
            ));
        }
    }
    None
}

/// A camera frame as a view: the marker where `handle` projects (it must project inside the
/// image); without `ids` every pixel reads [`crate::rgbd::NO_HIT`]. The reason when the handle
/// does not project into the image.
pub fn frame_view(
    camera: Camera,
    rgb: Vec<[u8; 3]>,
    depth: Vec<f32>,
    ids: Option<Vec<u16>>,
    handle: &Vector3<f64>,
) -> Result<View, String> {
    let (w, h) = (camera.width, camera.height);
    let Some((u, v, _)) = camera.project(handle) else {
        return Err("the handle is behind the camera".into());
    };
    if !(0.0..f64::from(w)).contains(&u) || !(0.0..f64::from(h)).contains(&v) {
        return Err(format!(
            "the handle projects outside the image, at pixel ({u:.1}, {v:.1})"
        ));
    }
    let ids = ids.unwrap_or_else(|| vec![crate::rgbd::NO_HIT; w as usize * h as usize]);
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

/// Reads a 16-bit depth PNG in millimetres (0 = no depth, read as +∞) of a `w` × `h` camera, in
/// metres. 8-bit or colour images are refused: their values are not millimetres.
pub fn read_depth_png(path: &Path, w: u32, h: u32) -> Result<Vec<f32>, ViewFileError> {
    depth_of(open_sized(path, w, h)?, path)
}

/// Decodes an image held in memory (a service's request field), its size checked against the
/// camera's and its allocation bounded by [`MAX_IMAGE_SIDE`]; errors name `what`.
fn decode_sized(
    bytes: &[u8],
    w: u32,
    h: u32,
    what: &Path,
) -> Result<image::DynamicImage, ViewFileError> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| caused(what, "cannot read the image", e))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| caused(what, "cannot read the image", e))?;
    check_size(img, w, h, what)
}

/// `img` when it is `w` × `h` pixels, else an error naming `p`.
fn check_size(
    img: image::DynamicImage,
    w: u32,
    h: u32,
    p: &Path,
) -> Result<image::DynamicImage, ViewFileError> {
    if (img.width(), img.height()) != (w, h) {
        return Err(file_error(
            p,
            format!(
                "{} × {} pixels, but the camera says {w} × {h}",
                img.width(),
                img.height()
            ),
        ));
    }
    Ok(img)
}

/// A 16-bit depth image in millimetres as metres (0 = +∞), or why it is not one.
fn depth_of(img: image::DynamicImage, path: &Path) -> Result<Vec<f32>, ViewFileError> {
    match img {
        image::DynamicImage::ImageLuma16(b) => Ok(b
            .into_raw()
            .into_iter()
            .map(|mm| {
                if mm == 0 {
                    f32::INFINITY
                } else {
                    f32::from(mm) / 1000.0
                }
            })
            .collect()),
        other => Err(file_error(
            path,
            format!(
                "{:?} pixels, expected 16-bit greyscale depth in millimetres",
                other.color()
            ),
        )),
    }
}

/// An 8-bit RGB image's pixels, or why it is not one.
fn rgb_of(img: image::DynamicImage, path: &Path) -> Result<Vec<[u8; 3]>, ViewFileError> {
    match img {
        image::DynamicImage::ImageRgb8(b) => Ok(b.pixels().map(|p| p.0).collect()),
        other => Err(file_error(
            path,
            format!("{:?} pixels, expected 8-bit RGB", other.color()),
        )),
    }
}

/// A camera's frame held in memory: the camera (with its marker pixel, if any) and the PNG
/// bytes of its RGB image and 16-bit millimetre depth, each checked as [`read_frame`] checks the
/// files; errors name the fields `rgb_png` and `depth_png`.
pub fn frame_from_png(
    camera: Camera,
    marked_pixel: Option<[f64; 2]>,
    rgb_png: &[u8],
    depth_png: &[u8],
) -> Result<FrameFiles, ViewFileError> {
    let (w, h) = (camera.width, camera.height);
    let rgb_field = Path::new("rgb_png");
    let depth_field = Path::new("depth_png");
    let rgb = rgb_of(decode_sized(rgb_png, w, h, rgb_field)?, rgb_field)?;
    let depth = depth_of(decode_sized(depth_png, w, h, depth_field)?, depth_field)?;
    Ok(FrameFiles {
        camera,
        marked_pixel,
        rgb,
        depth,
    })
}

/// A view read by [`read_view`].
#[derive(Debug)]
pub struct ViewFromFiles {
    /// The view.
    pub view: View,
    /// Whether an ids file was there (otherwise every pixel's id is [`crate::rgbd::NO_HIT`]).
    pub has_ids: bool,
}

/// Reads a view written by [`write_view`], or a camera's own frame in the same files:
/// `<stem>_camera.json` (intrinsics, `scene_from_camera` in the scene frame, floor at z = 0),
/// `<stem>_rgb.png` (8-bit RGB), `<stem>_depth.png` (16-bit, millimetres, 0 where nothing is
/// seen) and, if present, `<stem>_ids.png` (16-bit instance ids; without it every pixel reads
/// [`crate::rgbd::NO_HIT`]). The marker goes where `handle` projects. Every failure names the
/// file and, for the camera, the field.
pub fn read_view(
    dir: &Path,
    stem: &str,
    handle: &Vector3<f64>,
) -> Result<ViewFromFiles, ViewFileError> {
    let frame = read_frame(dir, stem)?;
    let ids_path = dir.join(format!("{stem}_ids.png"));
    let has_ids = ids_path.exists();
    let ids = if has_ids {
        Some(read_sixteen_bit(
            &ids_path,
            frame.camera.width,
            frame.camera.height,
        )?)
    } else {
        None
    };
    let path = dir.join(format!("{stem}_camera.json"));
    let view = frame_view(frame.camera, frame.rgb, frame.depth, ids, handle)
        .map_err(|reason| file_error(&path, reason))?;
    Ok(ViewFromFiles { view, has_ids })
}

/// A camera's frame as files hold it: what [`read_frame`] returns.
#[derive(Debug)]
pub struct FrameFiles {
    /// The camera (`<stem>_camera.json`).
    pub camera: Camera,
    /// Its marker pixel, when the camera file records one (`handle_pixel`).
    pub marked_pixel: Option<[f64; 2]>,
    /// RGB, row-major.
    pub rgb: Vec<[u8; 3]>,
    /// Camera-frame depth (m), +∞ where the file has 0.
    pub depth: Vec<f32>,
}

/// Opens an image of a `w` × `h` camera, naming the file when it cannot or the size differs.
fn open_sized(p: &Path, w: u32, h: u32) -> Result<image::DynamicImage, ViewFileError> {
    let img = image::open(p).map_err(|e| caused(p, "cannot read the image", e))?;
    check_size(img, w, h, p)
}

/// A 16-bit greyscale PNG of a `w` × `h` camera (instance ids).
fn read_sixteen_bit(p: &Path, w: u32, h: u32) -> Result<Vec<u16>, ViewFileError> {
    match open_sized(p, w, h)? {
        image::DynamicImage::ImageLuma16(b) => Ok(b.into_raw()),
        other => Err(file_error(
            p,
            format!("{:?} pixels, expected 16-bit greyscale", other.color()),
        )),
    }
}

/// Reads a camera's frame without ids: `<stem>_camera.json`, `<stem>_rgb.png` (8-bit RGB) and
/// `<stem>_depth.png` (16-bit millimetres), each checked as [`read_view`] checks it.
pub fn read_frame(dir: &Path, stem: &str) -> Result<FrameFiles, ViewFileError> {
    let (camera, marked_pixel) = read_camera_file(&dir.join(format!("{stem}_camera.json")))?;
    let (w, h) = (camera.width, camera.height);
    let rgb_path = dir.join(format!("{stem}_rgb.png"));
    let rgb = rgb_of(open_sized(&rgb_path, w, h)?, &rgb_path)?;
    let depth = read_depth_png(&dir.join(format!("{stem}_depth.png")), w, h)?;
    Ok(FrameFiles {
        camera,
        marked_pixel,
        rgb,
        depth,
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
    let img = &mut view.image;
    let mut marked = 0;
    for v in 0..img.height {
        for u in 0..img.width {
            let i = (v * img.width + u) as usize;
            let d = f64::from(img.depth[i]);
            if !d.is_finite() {
                continue;
            }
            let p = cam.pixel_point(u, v, d);
            if boxes.iter().any(|b| b.signed_distance(&p) <= margin) {
                img.ids[i] = id;
                marked += 1;
            }
        }
    }
    marked
}
