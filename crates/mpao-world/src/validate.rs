//! Semantic validation of scenes: finite numbers, sane sizes, unit vectors, handles on their face,
//! axes on a face edge, ranges within what the articulation type allows.

use std::path::Path;

use nalgebra::Vector3;

use crate::id::check_id;
use crate::object::{ArticulatedObject, ArticulationType, PartShape};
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

/// Validates one object; `field` is its position in the manifest (`objects[3]`).
pub fn validate_object(o: &ArticulatedObject, field: &str, path: &Path) -> Result<(), WorldError> {
    let bad =
        |sub: &str, reason: String| WorldError::invalid(path, format!("{field}.{sub}"), reason);
    check_id(&o.id).map_err(|r| bad("id", r))?;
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
        if !(0.05..=4.0).contains(&v) {
            return Err(bad(
                &format!("face.{name}"),
                format!("{v} m is not a plausible face size (0.05–4 m): lengths are metres"),
            ));
        }
    }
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
    match o.articulation {
        ArticulationType::Prismatic if o.range > 1.5 => {
            return Err(bad(
                "range",
                format!(
                    "{} m pull is implausible: ranges are metres for prismatic parts",
                    o.range
                ),
            ))
        }
        ArticulationType::Prismatic => {}
        _ if o.range > std::f64::consts::PI => {
            return Err(bad(
                "range",
                format!(
                    "{} rad is more than half a turn: ranges are radians for hinges",
                    o.range
                ),
            ))
        }
        ArticulationType::VerticalHinge if o.hinge_side.is_none() && o.axis.is_none() => {
            return Err(bad(
                "hinge_side",
                "a vertical hinge needs hinge_side (left/right) or an explicit axis".into(),
            ))
        }
        _ => {}
    }
    if let Some(axis) = &o.axis {
        finite_vec(&axis.point, || format!("{field}.axis.point"), path)?;
        unit(&axis.direction, &format!("{field}.axis.direction"), path)?;
        // The axis must run along the face: within 2 cm of its plane and of its rectangle.
        let p = axis.point - f.center;
        let along_normal =
            p.dot(&f.normal).abs() + axis.direction.dot(&f.normal).abs() * f.width.max(f.height);
        let (ax, ay) = (p.dot(&f.right()), p.dot(&f.up));
        if along_normal > 0.05
            || ax.abs() > f.width / 2.0 + 0.02
            || ay.abs() > f.height / 2.0 + 0.02
        {
            return Err(bad("axis", format!("is off the face (point at ({ax:.3}, {ay:.3}) m in the face, {along_normal:.3} m out of its plane)")));
        }
    }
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
