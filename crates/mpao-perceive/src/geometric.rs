//! The geometric detector: no model, depth alone.
//!
//! 1. **The face's plane**: a robust plane fit (RANSAC, then least squares) to the depth points
//!    in a ring around the target pixel — the pixel itself sits on the handle, which stands
//!    off the face.
//! 2. **Its rectangle**: from the plane point under the pixel, nine parallel lines march along
//!    each in-plane direction (right, left, up, down) until the depth falls behind the plane — the
//!    gap around a front, the carcass behind it, the room beyond an edge — and each edge is the
//!    median of its lines' stops, so a gap the renderer or the sensor missed on a few rows does
//!    not open the face onto its neighbour. Vertical faces take world up as their in-plane up;
//!    a horizontal face (a toilet lid) takes the major axis of its planar segment.
//! 3. **The handle**: the points 1–8 cm in front of the plane near the pixel; their in-plane
//!    principal axis is the bar's direction (none for a flush handle or a lid's tip).
//! 4. **The articulation type** from the bar and the face's size and height: a horizontal face
//!    lifts (toilet lid); a vertical bar swings a side-hinged door, hinged on the edge farther
//!    from the handle; a horizontal bar near the top of a tall face low in the room lowers an
//!    oven or dishwasher door, near the bottom of a face high up lifts a flip-up cabinet door;
//!    otherwise the face pulls out as a drawer. The category (for its default range and handle
//!    standoff) follows from size and height. Sliding panels are never predicted: their faces
//!    look like doors' and drawers'.
//!
//! What it cannot do is the learned detector's reason to exist: it knows no appearance, so a
//! front whose gaps do not show in depth merges with its neighbour.

use mpao_render::lift::{fit_plane, lift, ray_plane, Annotation, Plane};
use mpao_world::{ArticulationType, Category, HingeSide};
use nalgebra::Vector3;

use crate::detection::{DetectError, Detection};
use crate::frame::Frame;

/// The ring around the target pixel whose depth gives the face's plane (pixels of a 320-wide
/// image; scaled with the width).
const RING: (f64, f64) = (6.0, 20.0);
/// Fewest depth points in the ring.
const MIN_RING_POINTS: usize = 30;
/// Smallest share of the ring's points on the fitted plane.
const MIN_PLANE_SHARE: f64 = 0.35;
/// Distance from the plane within which a point is on it (m).
pub(crate) const ON_PLANE: f64 = 0.006;
/// Step of the edge marches (m).
const MARCH_STEP: f64 = 0.004;
/// Longest edge march (m).
const MARCH_LIMIT: f64 = 2.5;
/// Offsets of the parallel march lines across their direction (m).
const LINE_OFFSETS: [f64; 9] = [-0.06, -0.045, -0.03, -0.015, 0.0, 0.015, 0.03, 0.045, 0.06];
/// Longest run without depth a march crosses (m).
const MAX_HOLE: f64 = 0.02;
/// Longest run in front of the plane a march crosses (a handle bar) before it counts as an
/// occluder (m).
const MAX_IN_FRONT: f64 = 0.15;
/// Face sides a detection may have (m).
const FACE_SIDES: (f64, f64) = (0.08, 2.5);
/// Where the handle's points lie in front of the plane (m).
const HANDLE_BAND: (f64, f64) = (0.01, 0.08);
/// Radius around the pixel searched for the handle (pixels of a 320-wide image).
const HANDLE_RADIUS: f64 = 12.0;
/// An on-plane pixel darker than this share of the face's median luminance is a gap line
/// (the shadowed gap between two flush fronts, which depth does not resolve at a slant).
const DARK_SHARE: f64 = 0.55;

/// The geometric detector's answer for the part under `pixel` of `frame`, lifted with id `id`.
pub fn detect(frame: &Frame, pixel: [f64; 2], id: &str) -> Result<Detection, DetectError> {
    let (w, _) = frame.size();
    let [u, v] = pixel;
    frame.check_pixel(pixel)?;
    let nothing = |reason: String| DetectError::NothingFound { u, v, reason };
    let scale = w as f64 / 320.0;
    let (plane, share, face_luminance) = face_plane(frame, pixel, scale).map_err(nothing)?;
    let anchor = ray_plane(&frame.camera, pixel, &plane)
        .ok_or_else(|| nothing("the pixel's ray runs along the surface".into()))?;
    let basis = in_plane_basis(frame, &plane, anchor, scale);
    // Gap lines are a vertical front's cue; a lid's surroundings (seat, bowl) are darker anyway.
    let dark = if plane.normal.z.abs() < HORIZONTAL {
        DARK_SHARE * face_luminance
    } else {
        0.0
    };
    let edges = Edges::march(frame, &plane, anchor, &basis, dark);
    let (width, height) = (edges.right + edges.left, edges.up + edges.down);
    if !(FACE_SIDES.0..=FACE_SIDES.1).contains(&width)
        || !(FACE_SIDES.0..=FACE_SIDES.1).contains(&height)
    {
        return Err(nothing(format!(
            "the planar surface there is {width:.2} m × {height:.2} m, not a part's face ({}–{} m a side)",
            FACE_SIDES.0, FACE_SIDES.1
        )));
    }
    let horizontal = plane.normal.z.abs() >= HORIZONTAL;
    let bar = handle_bar(frame, pixel, &plane, &basis, scale);
    if horizontal && (anchor.z < LOWEST_LID || width.max(height) > LARGEST_LID) {
        return Err(nothing(format!(
            "a horizontal surface {:.2} m above the floor, {width:.2} m × {height:.2} m: a floor or a counter, not a lid (lids are {LOWEST_LID}–… m up and at most {LARGEST_LID} m a side)",
            anchor.z
        )));
    }
    let Some(bar) = bar.or(horizontal.then_some(Bar::None)) else {
        return Err(nothing(
            "no handle stands out of the surface there (1–8 cm in front of it)".into(),
        ));
    };
    let kind = classify(&plane, anchor, &basis, &edges, bar);
    let edges = edges.within_door_width(&kind);
    lift_part(
        frame,
        pixel,
        &kind,
        (anchor, &basis, &edges),
        id,
        ("geometric", share * edges.found_share),
    )
}

/// The detection of a part found at `pixel`: its rectangle `(anchor, basis, edges)` projected
/// into the image as the annotation's face outline (with a toilet lid's hinge line on its far
/// edge), the annotation lifted with id `id`, `(detector, confidence)` recorded.
pub(crate) fn lift_part(
    frame: &Frame,
    pixel: [f64; 2],
    kind: &Kind,
    (anchor, basis, edges): (Vector3<f64>, &Basis, &Edges),
    id: &str,
    (detector, confidence): (&'static str, f64),
) -> Result<Detection, DetectError> {
    let [u, v] = pixel;
    let polygon: Vec<[f64; 2]> = edges
        .corners(anchor, basis)
        .iter()
        .map(|c| project_anywhere(frame, c))
        .collect::<Option<_>>()
        .ok_or_else(|| DetectError::NothingFound {
            u,
            v,
            reason: "a corner of the face lies behind the camera".into(),
        })?;
    let axis = (kind.category == Category::ToiletLid)
        .then(|| {
            let (a, b) = edges.far_edge_along_up(anchor, basis);
            Some([project_anywhere(frame, &a)?, project_anywhere(frame, &b)?])
        })
        .flatten();
    let annotation = Annotation {
        category: kind.category,
        articulation: kind.articulation,
        hinge_side: kind.hinge_side,
        face_polygon: polygon,
        handle: pixel,
        axis,
    };
    let object = lift(&annotation, &frame.depth_for_lift(), &frame.camera, id)
        .map_err(|source| DetectError::Lift { u, v, source })?;
    Ok(Detection {
        detector,
        pixel,
        annotation,
        range: object.range,
        range_source: crate::detection::RangeSource::CategoryDefault,
        object,
        confidence,
    })
}

/// The plane of the depth points in the ring around `pixel`, facing the camera, the share of the
/// ring's points on it and their median luminance; the reason when there is none.
fn face_plane(frame: &Frame, pixel: [f64; 2], scale: f64) -> Result<(Plane, f64, f64), String> {
    let (r0, r1) = (RING.0 * scale, RING.1 * scale);
    let mut points = Vec::new();
    let reach = r1.ceil() as i64;
    let (pu, pv) = (pixel[0] as i64, pixel[1] as i64);
    for dv in -reach..=reach {
        for du in -reach..=reach {
            let r = ((du * du + dv * dv) as f64).sqrt();
            if r < r0 || r > r1 || pu + du < 0 || pv + dv < 0 {
                continue;
            }
            let (x, y) = ((pu + du) as usize, (pv + dv) as usize);
            if let Some(p) = frame.point(x, y) {
                points.push((p, frame.luminance(x, y)));
            }
        }
    }
    if points.len() < MIN_RING_POINTS {
        return Err(format!(
            "{} pixels with depth around it (need {MIN_RING_POINTS})",
            points.len()
        ));
    }
    let xyz: Vec<Vector3<f64>> = points.iter().map(|p| p.0).collect();
    let plane = fit_plane(&xyz).facing(&frame.camera.scene_from_camera.translation.vector);
    let mut on: Vec<f64> = points
        .iter()
        .filter(|p| plane.height(&p.0).abs() < 2.0 * ON_PLANE)
        .map(|p| p.1)
        .collect();
    let share = on.len() as f64 / points.len() as f64;
    if share < MIN_PLANE_SHARE {
        return Err(format!(
            "no flat surface around it ({:.0} % of its depth points on the best plane)",
            100.0 * share
        ));
    }
    on.sort_by(f64::total_cmp);
    Ok((plane, share, on[on.len() / 2]))
}

/// The face's in-plane directions: `up` and `right = up × normal` (right as seen facing it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Basis {
    pub(crate) up: Vector3<f64>,
    pub(crate) right: Vector3<f64>,
}

/// A normal this close to vertical makes a horizontal face (a lid seen from above).
pub(crate) const HORIZONTAL: f64 = 0.8;
/// The lowest a lid's surface sits (m): a horizontal surface below it is the floor.
const LOWEST_LID: f64 = 0.25;
/// The longest side a lid has (m): a larger horizontal surface is a counter or a table.
const LARGEST_LID: f64 = 0.8;

/// The in-plane directions of a face on `plane` around `anchor`: world up projected onto a
/// vertical face, the major axis of the planar segment on a horizontal one.
fn in_plane_basis(frame: &Frame, plane: &Plane, anchor: Vector3<f64>, scale: f64) -> Basis {
    let n = plane.normal;
    let up = if n.z.abs() < HORIZONTAL {
        (Vector3::z() - n * n.z).normalize()
    } else {
        segment_major_axis(frame, plane, anchor, scale)
    };
    Basis {
        up,
        right: up.cross(&n),
    }
}

/// The in-plane major axis of the plane's points within 0.4 m of `anchor` that the image shows
/// within 60 pixels of it (scaled): the long side of a lid.
fn segment_major_axis(
    frame: &Frame,
    plane: &Plane,
    anchor: Vector3<f64>,
    scale: f64,
) -> Vector3<f64> {
    let mut points = Vec::new();
    if let Some([pu, pv]) = frame.pixel_of(&anchor) {
        let reach = (60.0 * scale) as i64;
        for dv in -reach..=reach {
            for du in -reach..=reach {
                let (x, y) = (pu as i64 + du, pv as i64 + dv);
                if x < 0 || y < 0 {
                    continue;
                }
                if let Some(p) = frame.point(x as usize, y as usize) {
                    if plane.height(&p).abs() < 2.0 * ON_PLANE && (p - anchor).norm() < 0.4 {
                        points.push(p);
                    }
                }
            }
        }
    }
    major_axis(plane, &points)
}

/// The principal axis of `points` within `plane` (an arbitrary in-plane direction for fewer
/// than three points).
pub(crate) fn major_axis(plane: &Plane, points: &[Vector3<f64>]) -> Vector3<f64> {
    let n = plane.normal;
    let a = n
        .cross(&Vector3::x())
        .try_normalize(1e-6)
        .unwrap_or_else(|| n.cross(&Vector3::y()).normalize());
    let b = n.cross(&a);
    if points.len() < 3 {
        return a;
    }
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let (mut saa, mut sab, mut sbb) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p - mean;
        let (x, y) = (d.dot(&a), d.dot(&b));
        saa += x * x;
        sab += x * y;
        sbb += y * y;
    }
    let angle = 0.5 * (2.0 * sab).atan2(saa - sbb);
    (a * angle.cos() + b * angle.sin()).normalize()
}

/// How far the face extends from the anchor in each in-plane direction (m), and the share of
/// march lines that ended at a gap (not at the image's border, a hole or an occluder).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edges {
    pub(crate) right: f64,
    pub(crate) left: f64,
    pub(crate) up: f64,
    pub(crate) down: f64,
    pub(crate) found_share: f64,
}

/// Why a march stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stop {
    Gap,
    Other,
}

impl Edges {
    pub(crate) fn march(
        frame: &Frame,
        plane: &Plane,
        anchor: Vector3<f64>,
        basis: &Basis,
        dark: f64,
    ) -> Self {
        let mut found = 0usize;
        let mut side = |along: Vector3<f64>, across: Vector3<f64>| -> f64 {
            let mut stops: Vec<f64> = LINE_OFFSETS
                .iter()
                .map(|o| {
                    let (s, stop) = march_line(frame, plane, anchor + across * *o, along, dark);
                    found += usize::from(stop == Stop::Gap);
                    s
                })
                .collect();
            stops.sort_by(f64::total_cmp);
            stops[stops.len() / 2]
        };
        let (up, right) = (basis.up, basis.right);
        let edges = [
            side(right, up),
            side(-right, up),
            side(up, right),
            side(-up, right),
        ];
        Self {
            right: edges[0],
            left: edges[1],
            up: edges[2],
            down: edges[3],
            found_share: found as f64 / (4 * LINE_OFFSETS.len()) as f64,
        }
    }

    /// A side-hinged door wider than any the world has ([`MAX_DOOR_WIDTH`]) merged with its
    /// neighbour: its hinge edge moves in to [`MERGED_DOOR_WIDTH`], the handle's side stays.
    fn within_door_width(mut self, kind: &Kind) -> Self {
        let most = match kind.category {
            Category::FridgeDoor => MAX_FRIDGE_WIDTH,
            _ => MAX_DOOR_WIDTH,
        };
        if kind.articulation != ArticulationType::VerticalHinge || self.right + self.left <= most {
            return self;
        }
        match kind.hinge_side {
            Some(HingeSide::Right) => self.right = (MERGED_DOOR_WIDTH - self.left).max(0.05),
            _ => self.left = (MERGED_DOOR_WIDTH - self.right).max(0.05),
        }
        self
    }

    /// The face's corners: bottom left, bottom right, top right, top left.
    pub(crate) fn corners(&self, anchor: Vector3<f64>, b: &Basis) -> [Vector3<f64>; 4] {
        let (r, l, u, d) = (
            b.right * self.right,
            b.right * self.left,
            b.up * self.up,
            b.up * self.down,
        );
        [
            anchor - l - d,
            anchor + r - d,
            anchor + r + u,
            anchor - l + u,
        ]
    }

    /// The two corners of the edge across `up` farther from the anchor (a lid's hinge: the tip
    /// the pixel marks is at the other end).
    pub(crate) fn far_edge_along_up(
        &self,
        anchor: Vector3<f64>,
        b: &Basis,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let along = if self.up >= self.down {
            b.up * self.up
        } else {
            -b.up * self.down
        };
        (
            anchor + along - b.right * self.left,
            anchor + along + b.right * self.right,
        )
    }
}

/// Marches from `start` along unit `along` until the depth falls behind the plane or an on-plane
/// pixel is darker than `dark` (a gap line); the distance and why it stopped.
fn march_line(
    frame: &Frame,
    plane: &Plane,
    start: Vector3<f64>,
    along: Vector3<f64>,
    dark: f64,
) -> (f64, Stop) {
    let (mut hole, mut in_front) = (0.0, 0.0);
    let mut s = 0.0;
    while s < MARCH_LIMIT {
        let p = start + along * s;
        let Some([pu, pv]) = frame.pixel_of(&p) else {
            return (s, Stop::Other);
        };
        match frame.point(pu as usize, pv as usize) {
            None => {
                hole += MARCH_STEP;
                if hole > MAX_HOLE {
                    return ((s - hole).max(0.0), Stop::Other);
                }
            }
            Some(q) => {
                let height = plane.height(&q);
                if height < -ON_PLANE {
                    return (s, Stop::Gap);
                }
                if height > ON_PLANE {
                    in_front += MARCH_STEP;
                    if in_front > MAX_IN_FRONT {
                        return ((s - in_front).max(0.0), Stop::Other);
                    }
                } else if frame.luminance(pu as usize, pv as usize) < dark && s > 0.01 {
                    return (s, Stop::Gap);
                } else {
                    (hole, in_front) = (0.0, 0.0);
                }
            }
        }
        s += MARCH_STEP;
    }
    (MARCH_LIMIT, Stop::Other)
}

/// The handle bar near the pixel: its in-plane direction when its points spread at least 3 cm.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bar {
    /// Along the face's up.
    Vertical,
    /// Across it.
    Horizontal,
    /// A knob, a flush handle or a lid's tip.
    None,
}

/// The bar near the pixel; `None` when nothing stands out of the plane there.
fn handle_bar(frame: &Frame, pixel: [f64; 2], plane: &Plane, b: &Basis, scale: f64) -> Option<Bar> {
    let radius = HANDLE_RADIUS * scale;
    let reach = radius.ceil() as i64;
    let (pu, pv) = (pixel[0] as i64, pixel[1] as i64);
    let mut coords = Vec::new();
    for dv in -reach..=reach {
        for du in -reach..=reach {
            let (x, y) = (pu + du, pv + dv);
            if x < 0 || y < 0 || ((du * du + dv * dv) as f64) > radius * radius {
                continue;
            }
            if let Some(p) = frame.point(x as usize, y as usize) {
                if (HANDLE_BAND.0..HANDLE_BAND.1).contains(&plane.height(&p)) {
                    coords.push((p.dot(&b.right), p.dot(&b.up)));
                }
            }
        }
    }
    if coords.len() < 3 {
        return None;
    }
    let spread = |f: &dyn Fn(&(f64, f64)) -> f64| {
        let lo = coords.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = coords.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    };
    let (across, along_up) = (spread(&|c| c.0), spread(&|c| c.1));
    Some(if across.max(along_up) < 0.03 {
        Bar::None
    } else if along_up > across {
        Bar::Vertical
    } else {
        Bar::Horizontal
    })
}

/// The widest side-hinged door (m): kitchen and bathroom doors are at most 0.6 m wide.
const MAX_DOOR_WIDTH: f64 = 0.62;
/// The widest fridge door (m).
const MAX_FRIDGE_WIDTH: f64 = 0.95;
/// The width given to a door merged with its neighbour (m; a typical cabinet door's).
const MERGED_DOOR_WIDTH: f64 = 0.45;
/// Where a lowering door's handle sits at least, from the face's centre, in face heights (drawer
/// handles sit at most 0.34 above it, oven and dishwasher handles 0.39–0.42).
const LOWERING_HANDLE: f64 = 0.345;

/// A predicted type, category and hinge side.
pub(crate) struct Kind {
    pub(crate) category: Category,
    pub(crate) articulation: ArticulationType,
    pub(crate) hinge_side: Option<HingeSide>,
}

/// The rules of the module's documentation.
fn classify(plane: &Plane, anchor: Vector3<f64>, b: &Basis, e: &Edges, bar: Bar) -> Kind {
    use ArticulationType::*;
    let kind = |category, articulation, hinge_side| Kind {
        category,
        articulation,
        hinge_side,
    };
    if plane.normal.z.abs() >= HORIZONTAL {
        return kind(Category::ToiletLid, UpHinge, None);
    }
    let (width, height) = (e.right + e.left, e.up + e.down);
    let bottom = anchor.z - e.down * b.up.z;
    if bar == Bar::Vertical {
        // The handle sits near the free edge: the hinge is on the side it is farther from.
        let side = if e.right > e.left {
            HingeSide::Right
        } else {
            HingeSide::Left
        };
        let category = if height >= 1.2 {
            if width >= 0.55 {
                Category::FridgeDoor
            } else {
                Category::PantryDoor
            }
        } else if bottom >= 1.2 {
            Category::WallCabinetDoor
        } else if (0.7..1.6).contains(&bottom) && height < 0.5 {
            Category::MicrowaveDoor
        } else {
            Category::BaseCabinetDoor
        };
        return kind(category, VerticalHinge, Some(side));
    }
    // Where the handle sits between the face's bottom (−½) and top (+½).
    let handle_height = (e.down - e.up) / (2.0 * height);
    if handle_height >= LOWERING_HANDLE && height >= 0.45 && bottom < 1.2 {
        let category = if height >= 0.65 && bottom < 0.15 {
            Category::DishwasherDoor
        } else {
            Category::OvenDoor
        };
        return kind(category, DownHinge, None);
    }
    if handle_height < -0.25 && bottom >= 1.2 {
        return kind(Category::WallCabinetDoor, UpHinge, None);
    }
    kind(Category::Drawer, Prismatic, None)
}

/// The pixel position a scene point projects to, inside the image or not (`None` behind the
/// camera): a face's corner may lie beyond the image's border.
pub(crate) fn project_anywhere(frame: &Frame, p: &Vector3<f64>) -> Option<[f64; 2]> {
    frame.camera.project(p).map(|(u, v, _)| [u, v])
}
