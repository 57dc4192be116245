//! Semantic validation of scenes: finite numbers, sane sizes, unit vectors, handles on their face,
//! hinge axes near their part and as vertical or horizontal as their type, pull and slide
//! directions, ranges within what the articulation type allows, and handles that move.

use std::path::Path;

use nalgebra::Vector3;

use crate::articulation::{ArticulationType, Axis, HingeOffset};
use crate::id::check_id;
use crate::object::{ArticulatedObject, PartShape};
use crate::scene::Scene;
use crate::WorldError;

/// Validates every element and object of `scene` (read from `path`, for the messages).
pub fn validate_scene(scene: &Scene, path: &Path) -> Result<(), WorldError> {
    let bad = |field: String, reason: String| WorldError::invalid(path, field, reason);
    check_id(&scene.id).map_err(|r| bad("id".into(), r))?;
    let mut names = std::collections::HashSet::new();
    for (i, e) in scene.static_elements.iter().enumerate() {
        let field = format!("static[{i}]");
        if !names.insert(e.name.as_str()) {
            return Err(bad(
                format!("{field}.name"),
                format!("{:?} is used twice", e.name),
            ));
        }
        finite_vec(&e.shape.center, || format!("{field}.box.center"), path)?;
        finite_vec(
            &e.shape.half_extents,
            || format!("{field}.box.half_extents"),
            path,
        )?;
        if !e.shape.yaw.is_finite() {
            return Err(bad(
                format!("{field}.box.yaw"),
                "not a finite number".into(),
            ));
        }
        if e.shape.half_extents.iter().any(|h| *h <= 0.0) {
            return Err(bad(
                format!("{field}.box.half_extents"),
                format!("{:?} must all be positive", e.shape.half_extents.as_slice()),
            ));
        }
        if e.shape.center.norm() > 1000.0 || e.shape.half_extents.max() > 100.0 {
            return Err(bad(
                format!("{field}.box"),
                "is kilometres away or across: lengths are metres".into(),
            ));
        }
    }
    for (i, o) in scene.objects.iter().enumerate() {
        validate_object(o, &format!("objects[{i}]"), path)?;
    }
    Ok(())
}

fn finite_vec(v: &Vector3<f64>, field: impl Fn() -> String, path: &Path) -> Result<(), WorldError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(WorldError::invalid(
            path,
            field(),
            format!("{:?} has a NaN or infinite entry", v.as_slice()),
        ))
    }
}

fn unit(v: &Vector3<f64>, field: &str, path: &Path) -> Result<(), WorldError> {
    finite_vec(v, || field.to_string(), path)?;
    if (v.norm() - 1.0).abs() > 1e-6 {
        return Err(WorldError::invalid(
            path,
            field,
            format!(
                "{:?} is not a unit vector (norm {:.6})",
                v.as_slice(),
                v.norm()
            ),
        ));
    }
    Ok(())
}

/// Shortest handle travel over the full range accepted (m): a part whose handle does not move
/// cannot be articulated by pulling it.
pub const MIN_HANDLE_TRAVEL: f64 = 0.02;
/// Farthest an explicit hinge axis may pass from the part's closed box (m): real pivots sit at
/// the door's back edge or inside the carcass, a few centimetres from the face.
pub const MAX_AXIS_DISTANCE: f64 = 0.10;
/// Largest angle between a vertical hinge's axis and the vertical, or between a horizontal
/// hinge's axis and the horizontal (degrees).
pub const MAX_AXIS_TILT_DEG: f64 = 20.0;
/// Largest angle between a prismatic pull and the face normal (degrees).
pub const MAX_PULL_ANGLE_DEG: f64 = 45.0;
/// Largest angle between a sliding panel's direction and its face plane (degrees).
pub const MAX_SLIDE_TILT_DEG: f64 = 10.0;
/// Bounds of `hinge_offset.behind` and `hinge_offset.beyond_edge` (m).
pub const HINGE_OFFSET_RANGE: std::ops::RangeInclusive<f64> = -0.05..=0.10;

fn refuse_field(
    present: bool,
    name: &str,
    why: &str,
    field: &str,
    path: &Path,
) -> Result<(), WorldError> {
    if present {
        Err(WorldError::invalid(
            path,
            format!("{field}.{name}"),
            why.to_string(),
        ))
    } else {
        Ok(())
    }
}

/// A hinge: its axis (explicit, or the face edge moved by `hinge_offset`) must lie along the
/// part, within [`MAX_AXIS_DISTANCE`] of its closed box, and be vertical or horizontal as the
/// type says.
fn validate_hinge(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    refuse_field(
        o.direction.is_some(),
        "direction",
        "is for prismatic and sliding parts; a hinge turns about its axis",
        field,
        path,
    )?;
    if o.range > std::f64::consts::PI {
        return Err(bad(
            "range",
            format!(
                "{} rad is more than half a turn: ranges are radians for hinges",
                o.range
            ),
        ));
    }
    if o.articulation == ArticulationType::VerticalHinge
        && o.hinge_side.is_none()
        && o.axis.is_none()
    {
        return Err(bad(
            "hinge_side",
            "a vertical hinge needs hinge_side (left/right) or an explicit axis".into(),
        ));
    }
    if let Some(offset) = &o.hinge_offset {
        validate_hinge_offset(o, offset, field, path)?;
    }
    if let Some(axis) = &o.axis {
        finite_vec(&axis.point, || format!("{field}.axis.point"), path)?;
        unit(&axis.direction, &format!("{field}.axis.direction"), path)?;
    }
    let Some(axis) = o.hinge_axis() else {
        return Ok(());
    };
    validate_hinge_axis(o, &axis, field, path)
}

/// A hinge offset: only for axes derived from the face edge, each value within
/// [`HINGE_OFFSET_RANGE`].
fn validate_hinge_offset(
    o: &ArticulatedObject,
    offset: &HingeOffset,
    field: &str,
    path: &Path,
) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    if o.axis.is_some() {
        return Err(bad(
            "hinge_offset",
            "is for axes derived from a face edge; an explicit axis already places the pivot"
                .into(),
        ));
    }
    for (name, v) in [
        ("behind", offset.behind),
        ("beyond_edge", offset.beyond_edge),
    ] {
        if !(v.is_finite() && HINGE_OFFSET_RANGE.contains(&v)) {
            return Err(bad(
                &format!("hinge_offset.{name}"),
                format!(
                    "{v} m is outside {}…{} m",
                    HINGE_OFFSET_RANGE.start(),
                    HINGE_OFFSET_RANGE.end()
                ),
            ));
        }
    }
    Ok(())
}

/// A hinge's axis: within [`MAX_AXIS_DISTANCE`] of the part's closed box, opening at positive
/// angles, and within [`MAX_AXIS_TILT_DEG`] of vertical or horizontal as the type says.
fn validate_hinge_axis(
    o: &ArticulatedObject,
    axis: &Axis,
    field: &str,
    path: &Path,
) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    let distance = axis_distance_to_part(o, axis);
    if distance > MAX_AXIS_DISTANCE {
        return Err(bad(
            "axis",
            format!(
                "passes {distance:.3} m from the part's closed box (at most {MAX_AXIS_DISTANCE} m): \
                 a hinge's pivot lies on or near the part"
            ),
        ));
    }
    // Positive angles open: the handle starts out toward the face normal, not into the part.
    let lever = o.handle.position - axis.point;
    if axis.direction.cross(&lever).dot(&o.face.normal) <= 0.0 {
        return Err(bad(
            "axis.direction",
            format!(
                "{:?} turns the handle into the part: positive angles must open it (reverse the direction)",
                axis.direction.as_slice()
            ),
        ));
    }
    let vertical = axis.direction.z.abs();
    let tilt = if o.articulation == ArticulationType::VerticalHinge {
        vertical.clamp(0.0, 1.0).acos().to_degrees()
    } else {
        vertical.clamp(0.0, 1.0).asin().to_degrees()
    };
    if tilt > MAX_AXIS_TILT_DEG {
        let want = if o.articulation == ArticulationType::VerticalHinge {
            "vertical"
        } else {
            "horizontal"
        };
        return Err(bad(
            "axis.direction",
            format!(
                "is {tilt:.1}° from {want} (at most {MAX_AXIS_TILT_DEG}° for a {})",
                o.articulation.as_str()
            ),
        ));
    }
    Ok(())
}

/// The shortest distance between the axis line and the part's closed box (the face rectangle
/// extruded `depth` behind it), sampled along the line every millimetre-scale step.
fn axis_distance_to_part(o: &ArticulatedObject, axis: &crate::Axis) -> f64 {
    let f = &o.face;
    let half = Vector3::new(f.width / 2.0, f.height / 2.0, o.part.depth() / 2.0);
    let centre = f.center - f.normal * half.z;
    let to_box = |p: Vector3<f64>| {
        let d = p - centre;
        let local = Vector3::new(d.dot(&f.right()), d.dot(&f.up), d.dot(&f.normal));
        let outside = local.abs() - half;
        outside.sup(&Vector3::zeros()).norm()
    };
    let direction = axis.direction.normalize();
    // The closest point of the line to the box's centre, then a walk either side of it.
    let t0 = (centre - axis.point).dot(&direction);
    let reach = half.norm() + MAX_AXIS_DISTANCE;
    (-400..=400)
        .map(|k| to_box(axis.point + direction * (t0 + reach * f64::from(k) / 400.0)))
        .fold(f64::INFINITY, f64::min)
}

/// A prismatic pull or a sliding panel: a unit direction, within [`MAX_PULL_ANGLE_DEG`] of the
/// normal (pull) or within [`MAX_SLIDE_TILT_DEG`] of the face plane (slide).
fn validate_translation(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    let kind = o.articulation.as_str();
    let advice = format!(
        "is for hinges; a {kind} part moves along `direction` (default for prismatic: the face \
         normal; for a panel sliding in its own plane use articulation \"sliding\")"
    );
    refuse_field(o.axis.is_some(), "axis", &advice, field, path)?;
    refuse_field(o.hinge_side.is_some(), "hinge_side", &advice, field, path)?;
    refuse_field(
        o.hinge_offset.is_some(),
        "hinge_offset",
        &advice,
        field,
        path,
    )?;
    if o.range > 1.5 {
        return Err(bad(
            "range",
            format!(
                "{} m is implausible: ranges are metres for {kind} parts (at most 1.5)",
                o.range
            ),
        ));
    }
    let direction = match (o.articulation, &o.direction) {
        (_, Some(d)) => {
            unit(d, &format!("{field}.direction"), path)?;
            *d
        }
        (ArticulationType::Sliding, None) => {
            return Err(bad(
                "direction",
                "a sliding panel needs the unit direction it slides in (in the face plane)".into(),
            ))
        }
        (_, None) => return Ok(()),
    };
    let along_normal = direction.dot(&o.face.normal);
    if o.articulation == ArticulationType::Sliding {
        let tilt = along_normal.clamp(-1.0, 1.0).asin().abs().to_degrees();
        if tilt > MAX_SLIDE_TILT_DEG {
            return Err(bad(
                "direction",
                format!(
                    "leaves the face plane by {tilt:.1}° (at most {MAX_SLIDE_TILT_DEG}° for a sliding panel; \
                     a part pulled out of its face is prismatic)"
                ),
            ));
        }
    } else {
        let angle = along_normal.clamp(-1.0, 1.0).acos().to_degrees();
        if angle > MAX_PULL_ANGLE_DEG {
            return Err(bad(
                "direction",
                format!(
                    "is {angle:.1}° from the face normal (at most {MAX_PULL_ANGLE_DEG}° for a pull; \
                     a panel sliding in its own plane is articulation \"sliding\")"
                ),
            ));
        }
    }
    Ok(())
}

/// The smallest face side accepted (m): slim and jewellery drawers have fronts of 2–4 cm.
pub const MIN_FACE_SIZE: f64 = 0.02;
/// The largest face side accepted (m).
pub const MAX_FACE_SIZE: f64 = 4.0;

/// Validates one object; `field` is its position in the manifest (`objects[3]`).
pub fn validate_object(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    check_id(&o.id).map_err(|r| bad("id", r))?;
    validate_face(o, field, path)?;
    validate_handle(o, field, path)?;
    if !o.category.allows(o.articulation) {
        return Err(bad(
            "articulation",
            format!(
                "{} cannot be {}",
                o.category.as_str(),
                o.articulation.as_str()
            ),
        ));
    }
    if !o.range.is_finite() || o.range <= 0.0 {
        return Err(bad("range", format!("{} must be positive", o.range)));
    }
    if o.articulation.is_hinge() {
        validate_hinge(o, field, path)?;
    } else {
        validate_translation(o, field, path)?;
    }
    let moved = o.motion().displacement(&o.handle.position, o.range);
    if moved < MIN_HANDLE_TRAVEL {
        return Err(bad(
            "range",
            format!(
                "the handle moves only {moved:.4} m over the full range (at least \
                 {MIN_HANDLE_TRAVEL} m): the axis runs through the handle or the range is tiny"
            ),
        ));
    }
    validate_part(o, field, path)
}

/// The face: a finite centre, unit normal and up perpendicular to each other, and sides of a
/// plausible size.
fn validate_face(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    let f = &o.face;
    finite_vec(&f.center, || format!("{field}.face.center"), path)?;
    unit(&f.normal, &format!("{field}.face.normal"), path)?;
    unit(&f.up, &format!("{field}.face.up"), path)?;
    if f.normal.dot(&f.up).abs() > 1e-6 {
        return Err(bad("face.up", "is not perpendicular to face.normal".into()));
    }
    for (name, v) in [("width", f.width), ("height", f.height)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(bad(
                &format!("face.{name}"),
                format!("{v} must be a positive length (a degenerate or inverted rectangle)"),
            ));
        }
        if !(MIN_FACE_SIZE..=MAX_FACE_SIZE).contains(&v) {
            return Err(bad(
                &format!("face.{name}"),
                format!(
                    "{v} m is not a plausible face size ({MIN_FACE_SIZE}–{MAX_FACE_SIZE} m): lengths are metres"
                ),
            ));
        }
    }
    Ok(())
}

/// The handle: a finite position on the face (or just in front of it) and a unit direction.
fn validate_handle(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    let f = &o.face;
    finite_vec(
        &o.handle.position,
        || format!("{field}.handle.position"),
        path,
    )?;
    unit(
        &o.handle.direction,
        &format!("{field}.handle.direction"),
        path,
    )?;
    let rel = o.handle.position - f.center;
    let off_plane = rel.dot(&f.normal);
    let (x, y) = (rel.dot(&f.right()), rel.dot(&f.up));
    if !(-0.02..=0.2).contains(&off_plane)
        || x.abs() > f.width / 2.0 + 0.05
        || y.abs() > f.height / 2.0 + 0.05
    {
        return Err(bad("handle.position", format!(
            "is not on the face (in-plane offset ({x:.3}, {y:.3}) m for a {:.3} × {:.3} m face, {off_plane:.3} m off it)", f.width, f.height
        )));
    }
    Ok(())
}

/// The closed part: a positive depth of at most 2 m, and for a prism a convex,
/// counter-clockwise outline of at least 3 finite vertices.
fn validate_part(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    let depth = o.part.depth();
    if !depth.is_finite() || depth <= 0.0 || depth > 2.0 {
        return Err(bad(
            "part.depth",
            format!("{depth} must be a positive length in metres"),
        ));
    }
    if let PartShape::Prism { outline, .. } = &o.part {
        if outline.len() < 3 || outline.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad(
                "part.outline",
                "needs at least 3 finite vertices".into(),
            ));
        }
        let n = outline.len();
        for k in 0..n {
            let (a, b, c) = (outline[k], outline[(k + 1) % n], outline[(k + 2) % n]);
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            if cross < -1e-12 {
                return Err(bad(
                    "part.outline",
                    format!(
                        "is not convex and counter-clockwise at vertex {}",
                        (k + 1) % n
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::articulation::ArticulationType;
    use crate::category::Category;

    /// A slim drawer (a 4.1 cm front, as real slim drawers have) is accepted; a 1.5 cm one is
    /// refused, naming the field and the accepted range.
    #[test]
    fn slim_faces_down_to_two_centimetres_are_accepted() {
        let mut drawer = crate::furniture::pieces().remove(0);
        drawer.category = Category::Drawer;
        drawer.articulation = ArticulationType::Prismatic;
        drawer.hinge_side = None;
        drawer.hinge_offset = None;
        drawer.range = 0.2;
        drawer.face.height = 0.041;
        drawer.handle.position = drawer.face.point(0.0, 0.0) + drawer.face.normal * 0.03;
        drawer.handle.direction = drawer.face.right();
        let path = Path::new("slim.json");
        validate_object(&drawer, "objects[0]", path).unwrap();
        drawer.face.height = 0.015;
        let err = validate_object(&drawer, "objects[0]", path)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("face.height") && err.contains("0.02–4 m"),
            "{err}"
        );
    }
}
