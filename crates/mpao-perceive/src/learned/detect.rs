//! A trained detector on one frame: the network's mask of the part under the target pixel
//! (its connected region at the frame's resolution), the face's plane fitted to that region's
//! depth, its rectangle from the region's extent in the plane, the kind and hinge side the
//! region's cells vote for; then the same 2D annotation and lift as the geometric detector.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::Device;
use mpao_render::lift::{fit_plane, ray_plane};
use mpao_world::{ArticulationType, HingeSide};
use nalgebra::Vector3;

use super::input::{input_tensor, NetInput};
use super::net::{DetectNet, KINDS};
use super::output::OutputMap;
use super::store::{load_detector, DetectorInfo};
use super::LearnError;
use crate::detection::{DetectError, Detection};
use crate::frame::Frame;
use crate::geometric::{lift_part, major_axis, Basis, Edges, Kind, HORIZONTAL, ON_PLANE};

/// Fewest frame pixels of a part's region, and fewest of them with depth on its plane.
const MIN_REGION: usize = 30;
/// How far from the target pixel the region may start when the pixel itself is off the mask
/// (pixels of a 320-wide frame): a click beside a thin handle.
const NEAR_TARGET: f64 = 4.0;
/// Share of the region's in-plane extent trimmed at each end (stray mask pixels; nothing is
/// trimmed from regions of fewer than 100 points).
const TRIM: f64 = 0.005;
/// Most depth points of a region the plane fit reads (a huge frame's region is subsampled).
const MAX_POINTS: usize = 40_000;

/// A trained detection network loaded for inference on the CPU.
pub struct LearnedDetector {
    net: DetectNet,
    info: DetectorInfo,
    device: Device,
    dir: PathBuf,
}

impl std::fmt::Debug for LearnedDetector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedDetector")
            .field("dir", &self.dir)
            .field("config", &self.info.config)
            .finish()
    }
}

impl LearnedDetector {
    /// Loads the detector directory `dir` (`detector.json`, `detector.safetensors`).
    pub fn load(dir: &Path) -> Result<Self, LearnError> {
        let device = Device::flex();
        let (net, info) = load_detector(dir, &device)?;
        Ok(Self {
            net: net.valid(),
            info,
            device,
            dir: dir.to_path_buf(),
        })
    }

    /// What `detector.json` says.
    pub fn info(&self) -> &DetectorInfo {
        &self.info
    }

    /// The network's output map for `frame` with the target at `pixel`.
    pub fn output(&self, frame: &Frame, pixel: [f64; 2]) -> OutputMap {
        let input = NetInput::of_frame(frame, pixel, &self.info.config);
        let out = self
            .net
            .forward(input_tensor(&[(&input, false, 1.0)], &self.device));
        let flat: Vec<f32> = out.into_data().try_to_vec().unwrap_or_default();
        let (w, h) = self.info.config.output_size();
        OutputMap::split(&flat, w, h).pop().unwrap_or_else(|| {
            OutputMap::split(&vec![f32::NEG_INFINITY; super::net::OUTPUTS * w * h], w, h).remove(0)
        })
    }

    /// The part under `pixel` of `frame`, lifted with id `id`.
    pub fn detect(
        &self,
        frame: &Frame,
        pixel: [f64; 2],
        id: &str,
    ) -> Result<Detection, DetectError> {
        frame.check_pixel(pixel)?;
        detection_of_map(frame, &self.output(frame, pixel), pixel, id)
    }
}

/// The detection an output map gives for `pixel` of `frame` (see the module's documentation),
/// lifted with id `id`.
pub fn detection_of_map(
    frame: &Frame,
    map: &OutputMap,
    pixel: [f64; 2],
    id: &str,
) -> Result<Detection, DetectError> {
    frame.check_pixel(pixel)?;
    let [u, v] = pixel;
    let nothing = |reason: String| DetectError::NothingFound { u, v, reason };
    let region = Region::grow(frame, map, pixel)
        .ok_or_else(|| nothing("the detector sees no articulated part under it".into()))?;
    let (kind, kind_p) = map.kind(&region.cells);
    let (category, articulation) = KINDS[kind];
    if articulation == ArticulationType::Sliding {
        return Err(nothing(
                "it looks like a sliding panel, which a detection cannot be lifted as (annotations lift drawers, hinged doors and lids)".into(),
            ));
    }
    let face = Face::fit(frame, &region, pixel).map_err(nothing)?;
    let hinge_side = (articulation == ArticulationType::VerticalHinge).then(|| {
        match map.hinge(&region.cells).0 {
            0 => HingeSide::Left,
            _ => HingeSide::Right,
        }
    });
    lift_part(
        frame,
        pixel,
        &Kind {
            category,
            articulation,
            hinge_side,
        },
        (face.anchor, &face.basis, &face.edges),
        id,
        ("learned", kind_p * region.mean_probability),
    )
}

/// The frame pixels of the part under the target: the connected region of positive mask
/// logits (bilinear on the output map) that holds the target pixel or starts next to it.
struct Region {
    /// Frame pixels (column, row).
    pixels: Vec<(usize, usize)>,
    /// The output cells they lie in (each once).
    cells: Vec<(usize, usize)>,
    /// Mean mask probability over the cells.
    mean_probability: f64,
}

impl Region {
    fn grow(frame: &Frame, map: &OutputMap, pixel: [f64; 2]) -> Option<Self> {
        let (fw, fh) = frame.size();
        let (sx, sy) = (map.width as f64 / fw as f64, map.height as f64 / fh as f64);
        let on: Vec<bool> = (0..fh)
            .flat_map(|y| (0..fw).map(move |x| (x, y)))
            .map(|(x, y)| map.mask_logit_at((x as f64 + 0.5) * sx, (y as f64 + 0.5) * sy) > 0.0)
            .collect();
        let seed = nearest_on(&on, fw, fh, pixel, NEAR_TARGET * fw as f64 / 320.0)?;
        let mut seen = vec![false; fw * fh];
        let mut stack = vec![seed];
        seen[seed.1 * fw + seed.0] = true;
        let mut pixels = Vec::new();
        while let Some((x, y)) = stack.pop() {
            pixels.push((x, y));
            let neighbours = [
                (x.wrapping_sub(1), y),
                (x + 1, y),
                (x, y.wrapping_sub(1)),
                (x, y + 1),
            ];
            for (nx, ny) in neighbours {
                if nx < fw && ny < fh && on[ny * fw + nx] && !seen[ny * fw + nx] {
                    seen[ny * fw + nx] = true;
                    stack.push((nx, ny));
                }
            }
        }
        if pixels.len() < MIN_REGION {
            return None;
        }
        let mut cells: Vec<(usize, usize)> = pixels
            .iter()
            .map(|&(x, y)| {
                (
                    (((x as f64 + 0.5) * sx) as usize).min(map.width - 1),
                    (((y as f64 + 0.5) * sy) as usize).min(map.height - 1),
                )
            })
            .collect();
        cells.sort_unstable();
        cells.dedup();
        let mean_probability = cells
            .iter()
            .map(|&(x, y)| 1.0 / (1.0 + (-f64::from(map.mask_logit(x, y))).exp()))
            .sum::<f64>()
            / cells.len() as f64;
        Some(Self {
            pixels,
            cells,
            mean_probability,
        })
    }
}

/// The on-mask pixel nearest `pixel` within `radius`, if any.
fn nearest_on(
    on: &[bool],
    w: usize,
    h: usize,
    pixel: [f64; 2],
    radius: f64,
) -> Option<(usize, usize)> {
    let (pu, pv) = (pixel[0] as i64, pixel[1] as i64);
    let r = radius.ceil() as i64;
    let mut best: Option<((usize, usize), i64)> = None;
    for dv in -r..=r {
        for du in -r..=r {
            let (x, y) = (pu + du, pv + dv);
            let d = du * du + dv * dv;
            if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 || d as f64 > radius * radius {
                continue;
            }
            if on[y as usize * w + x as usize] && best.is_none_or(|(_, bd)| d < bd) {
                best = Some(((x as usize, y as usize), d));
            }
        }
    }
    best.map(|(p, _)| p)
}

/// The face a region shows: its plane, the target's point on it, the in-plane directions and
/// the extent from that point.
struct Face {
    anchor: Vector3<f64>,
    basis: Basis,
    edges: Edges,
}

impl Face {
    fn fit(frame: &Frame, region: &Region, pixel: [f64; 2]) -> Result<Self, String> {
        let stride = region.pixels.len().div_ceil(MAX_POINTS).max(1);
        let points: Vec<Vector3<f64>> = region
            .pixels
            .iter()
            .step_by(stride)
            .filter_map(|&(x, y)| frame.point(x, y))
            .collect();
        if points.len() < MIN_REGION {
            return Err(format!(
                "{} pixels of the part have depth (need {MIN_REGION})",
                points.len()
            ));
        }
        let plane = fit_plane(&points).facing(&frame.camera.scene_from_camera.translation.vector);
        let on: Vec<Vector3<f64>> = points
            .into_iter()
            .filter(|p| plane.height(p).abs() < 2.0 * ON_PLANE)
            .collect();
        if on.len() < MIN_REGION {
            return Err(format!(
                "only {} of the part's depth points lie on one plane (need {MIN_REGION})",
                on.len()
            ));
        }
        let anchor = ray_plane(&frame.camera, pixel, &plane)
            .ok_or_else(|| "the pixel's ray runs along the part's face".to_string())?;
        let n = plane.normal;
        let up = if n.z.abs() < HORIZONTAL {
            (Vector3::z() - n * n.z).normalize()
        } else {
            major_axis(&plane, &on)
        };
        let basis = Basis {
            up,
            right: up.cross(&n),
        };
        let extent = |dir: &Vector3<f64>| {
            let mut s: Vec<f64> = on.iter().map(|p| (p - anchor).dot(dir)).collect();
            s.sort_by(f64::total_cmp);
            let at = |q: f64| s[((q * (s.len() - 1) as f64).round() as usize).min(s.len() - 1)];
            (-at(TRIM), at(1.0 - TRIM))
        };
        let (left, right) = extent(&basis.right);
        let (down, up) = extent(&basis.up);
        // On a vertical face the depth gaps bound the mask too: a mask that bleeds across the
        // thin gap to a neighbouring front stops where the geometric detector's march does (the
        // march ends at most one step past the gap). A hinge lies on one of these edges, so a
        // margin here would move the axis by as much. A lid's seat and bowl are no gap.
        let (left, right, down, up) = if n.z.abs() < HORIZONTAL {
            let m = Edges::march(frame, &plane, anchor, &basis, 0.0);
            let bound = |mask: f64, gap: f64| mask.min(gap);
            (
                bound(left, m.left),
                bound(right, m.right),
                bound(down, m.down),
                bound(up, m.up),
            )
        } else {
            (left, right, down, up)
        };
        Ok(Self {
            anchor,
            basis,
            edges: Edges {
                right: right.max(0.0),
                left: left.max(0.0),
                up: up.max(0.0),
                down: down.max(0.0),
                found_share: 1.0,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learned::input::NetTarget;
    use crate::learned::net::{DetectNetConfig, HINGE0, KIND0, MASK, OUTPUTS};
    use mpao_render::rgbd::RenderScene;
    use mpao_render::views::{sample_views, ViewSettings};
    use mpao_world::generate::{generate_world, Preset};

    /// The output map a perfect network would give: the true mask, kind and hinge side.
    fn oracle_map(target: &NetTarget, (w, h): (usize, usize)) -> OutputMap {
        let mut flat = vec![-5.0f32; OUTPUTS * w * h];
        let plane = |c: usize| c * w * h;
        for (i, &m) in target.mask.iter().enumerate() {
            flat[plane(MASK) + i] = if m == 1 { 5.0 } else { -5.0 };
            flat[plane(KIND0 + target.kind) + i] = 5.0;
            flat[plane(HINGE0 + target.hinge.unwrap_or(0)) + i] = 5.0;
        }
        OutputMap::split(&flat, w, h).remove(0)
    }

    #[test]
    fn a_frame_without_depth_gives_no_part_rather_than_a_guess() {
        let world = generate_world(Preset::Small, 0);
        let config = DetectNetConfig::default();
        let scene = &world.scenes[0];
        let rs = RenderScene::new(scene);
        let view = sample_views(scene, &rs, 2, 1, 0, ViewSettings::default())
            .pop()
            .unwrap();
        let target = NetTarget::of_view(&view, 2, &scene.objects[2], &config).unwrap();
        let mut frame = Frame::of_view(&view);
        frame.depth.iter_mut().for_each(|z| *z = None);
        let map = oracle_map(&target, config.output_size());
        let e = detection_of_map(&frame, &map, view.handle_pixel, "d").unwrap_err();
        assert!(
            e.to_string().contains("0 pixels of the part have depth"),
            "{e}"
        );
    }

    #[test]
    fn a_perfect_mask_gives_the_true_part_within_centimetres() {
        let world = generate_world(Preset::Small, 0);
        let config = DetectNetConfig::default();
        let mut errors: Vec<(ArticulationType, f64)> = Vec::new();
        for scene in &world.scenes {
            let rs = RenderScene::new(scene);
            for (i, object) in scene.objects.iter().enumerate() {
                let Some(view) = sample_views(scene, &rs, i, 1, 0, ViewSettings::default()).pop()
                else {
                    continue;
                };
                let Some(target) = NetTarget::of_view(&view, i, object, &config) else {
                    continue;
                };
                if object.articulation == ArticulationType::Sliding {
                    continue;
                }
                let frame = Frame::of_view(&view);
                let map = oracle_map(&target, config.output_size());
                let found = detection_of_map(&frame, &map, view.handle_pixel, "d")
                    .unwrap_or_else(|e| panic!("{}: {e}", object.id));
                assert_eq!(
                    found.object.articulation, object.articulation,
                    "{}",
                    object.id
                );
                assert_eq!(found.object.hinge_side, object.hinge_side, "{}", object.id);
                let e = crate::eval::waypoint_error(&found.object, object).translation_m;
                errors.push((object.articulation, e));
            }
        }
        // The rest is what a closed part cannot show: its range is the category's default
        // (drawers pull 0.30–0.39 m, planned for 0.35 m), and an occluded face is cut short.
        for (t, bound) in [
            (ArticulationType::Prismatic, 0.025),
            (ArticulationType::VerticalHinge, 0.03),
            (ArticulationType::DownHinge, 0.03),
            (ArticulationType::UpHinge, 0.05),
        ] {
            let mut of: Vec<f64> = errors.iter().filter(|e| e.0 == t).map(|e| e.1).collect();
            of.sort_by(f64::total_cmp);
            assert!(of.len() >= 3, "{t:?}: {} objects", of.len());
            let median = of[of.len() / 2];
            assert!(median < bound, "{t:?}: median waypoint error {median:.4} m");
        }
    }
}
