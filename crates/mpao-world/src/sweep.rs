//! The moving part's sweep over its whole range against the static scene (walls, counters,
//! carcasses, appliances, fixtures). A part that passes through any of them cannot be articulated
//! as modelled, so a world that holds one is refused when it loads ([`check_sweeps`]).
//! [`first_clash_among`] takes any obstacles, e.g. the other objects closed
//! ([`Scene::for_target`]).
//!
//! Both the part (a box or a convex prism) and the obstacles (upright boxes) are convex, so the
//! separating-axis test over their face normals and the cross products of their edges gives the
//! exact penetration depth when they overlap and a lower bound on their gap when they do not.
//! The range is walked by conservative advancement: a gap `s` lets the part move `s` further
//! before it can touch, and no point of it moves farther than `reach · Δ` for an articulation
//! step `Δ`. Every obstacle is therefore looked at again only when it could have been reached,
//! and an overlap deeper than [`SWEEP_TOLERANCE`] + [`MIN_STEP`] anywhere in the range is found.

use std::path::PathBuf;

use nalgebra::{Point3, Vector3};

use crate::generate::{generate_world, Preset};
use crate::object::{ArticulatedObject, PartShape};
use crate::scene::{OrientedBox, Scene, StaticElement, World};
use crate::WorldError;

/// Overlap a part may have with an obstacle without counting as meeting it (m): flush parts
/// modelled from CAD or MJCF files touch their carcass to within floating-point noise.
pub const SWEEP_TOLERANCE: f64 = 0.001;
/// Smallest step of the walk along the range, as the largest distance any point of the part
/// moves (m).
pub const MIN_STEP: f64 = 0.001;
/// An element the closed part stands against within this gap or overlap (m) is what it is
/// mounted on (its carcass, frame or wall, or a scan's voxels of them): a model of solid boxes
/// fills a carcass that is hollow behind its doors, so the part may enter it. A closed part that
/// stands deeper in an element is refused.
pub const MOUNT_GAP: f64 = 0.005;

/// Where a part's sweep first meets an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepClash {
    /// The obstacle's element name (`closed_<id>` for another object's closed part).
    pub obstacle: String,
    /// The articulation value where the overlap was found (rad or m).
    pub value: f64,
    /// The largest value checked free before it (rad or m): a range that ends there is clear.
    pub clear_until: f64,
    /// How deep the part stands in the obstacle there (m).
    pub depth: f64,
}

/// A convex solid for the separating-axis test: its corners, face normals and edge directions.
struct Convex {
    corners: Vec<Vector3<f64>>,
    normals: Vec<Vector3<f64>>,
    edges: Vec<Vector3<f64>>,
}

impl Convex {
    /// An upright box.
    fn of_box(b: &OrientedBox) -> Self {
        let r = b.rotation();
        let axes = [r * Vector3::x(), r * Vector3::y(), Vector3::z()];
        let corners = (0..8)
            .map(|i| {
                let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                b.center
                    + axes[0] * (s(1) * b.half_extents.x)
                    + axes[1] * (s(2) * b.half_extents.y)
                    + axes[2] * (s(4) * b.half_extents.z)
            })
            .collect();
        Self {
            corners,
            normals: axes.to_vec(),
            edges: axes.to_vec(),
        }
    }

    /// Extent along `axis`: (min, max) of the corners' projections.
    fn project(&self, axis: &Vector3<f64>) -> (f64, f64) {
        self.corners
            .iter()
            .map(|c| c.dot(axis))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// The signed separation of two convex solids: positive, a lower bound on their gap (m);
/// negative, minus their exact penetration depth.
fn separation(a: &Convex, b: &Convex) -> f64 {
    let mut best_gap = f64::NEG_INFINITY;
    let mut least_overlap = f64::INFINITY;
    let mut test = |axis: Vector3<f64>| {
        let Some(axis) = axis.try_normalize(1e-9) else {
            return;
        };
        let (a_lo, a_hi) = a.project(&axis);
        let (b_lo, b_hi) = b.project(&axis);
        let overlap = (a_hi - b_lo).min(b_hi - a_lo);
        best_gap = best_gap.max(-overlap);
        least_overlap = least_overlap.min(overlap);
    };
    for n in a.normals.iter().chain(&b.normals) {
        test(*n);
    }
    for ea in &a.edges {
        for eb in &b.edges {
            test(ea.cross(eb));
        }
    }
    if best_gap > 0.0 {
        best_gap
    } else {
        -least_overlap
    }
}

/// The object's part in its face frame: corners, face normals and edge directions.
fn part_in_face_frame(o: &ArticulatedObject) -> Convex {
    let depth = o.part.depth();
    let outline: Vec<[f64; 2]> = match &o.part {
        PartShape::Box { .. } => {
            let (w, h) = (o.face.width / 2.0, o.face.height / 2.0);
            vec![[-w, -h], [w, -h], [w, h], [-w, h]]
        }
        PartShape::Prism { outline, .. } => outline.clone(),
    };
    let n = outline.len();
    let mut corners = Vec::with_capacity(2 * n);
    let (mut normals, mut edges) = (vec![Vector3::z()], vec![Vector3::z()]);
    for k in 0..n {
        let (p, q) = (outline[k], outline[(k + 1) % n]);
        corners.push(Vector3::new(p[0], p[1], 0.0));
        corners.push(Vector3::new(p[0], p[1], -depth));
        edges.push(Vector3::new(q[0] - p[0], q[1] - p[1], 0.0));
        normals.push(Vector3::new(q[1] - p[1], p[0] - q[0], 0.0));
    }
    Convex {
        corners,
        normals,
        edges,
    }
}

/// The part of object `index` placed at articulation `value` in the scene frame.
fn part_at(o: &ArticulatedObject, local: &Convex, value: f64) -> Convex {
    let pose = o.motion().pose_at(value) * o.scene_from_face();
    Convex {
        corners: local
            .corners
            .iter()
            .map(|c| pose.transform_point(&Point3::from(*c)).coords)
            .collect(),
        normals: local.normals.iter().map(|n| pose.rotation * n).collect(),
        edges: local.edges.iter().map(|e| pose.rotation * e).collect(),
    }
}

/// A sphere holding the part wherever it moves no point farther than `travel` (m) from closed.
fn swept_sphere(closed: &Convex, travel: f64) -> (Vector3<f64>, f64) {
    let centre = closed.corners.iter().sum::<Vector3<f64>>() / closed.corners.len() as f64;
    let half = closed
        .corners
        .iter()
        .map(|c| (c - centre).norm())
        .fold(0.0, f64::max);
    (centre, half + travel + SWEEP_TOLERANCE)
}

/// Distance from `p` to the box (0 inside).
fn box_distance(b: &OrientedBox, p: &Vector3<f64>) -> f64 {
    let local = b.rotation().inverse() * (p - b.center);
    Vector3::from_fn(|k, _| (local[k].abs() - b.half_extents[k]).max(0.0)).norm()
}

/// How far the part's farthest point moves per unit of articulation (m per rad or per m), from
/// the part placed closed.
fn reach_rate(o: &ArticulatedObject, closed: &Convex) -> f64 {
    match o.motion() {
        crate::Motion::Translation { .. } => 1.0,
        crate::Motion::Rotation { point, direction } => closed
            .corners
            .iter()
            .map(|c| {
                let d = c - point;
                (d - direction.into_inner() * d.dot(&direction)).norm()
            })
            .fold(MIN_STEP, f64::max),
    }
}

/// Where the sweep of object `index` of `scene` over `[0, range]` first meets a static element
/// deeper than [`SWEEP_TOLERANCE`], or `None` when it stays clear.
pub fn first_clash(scene: &Scene, index: usize) -> Option<SweepClash> {
    first_clash_among(&scene.objects[index], &scene.static_elements)
}

/// Whether `element` houses the closed part of `o`: its box holds the part's centre, as a
/// carcass modelled solid holds its drawer or door (the part moves out of its housing, which
/// is therefore no obstacle to it).
pub fn houses(element: &StaticElement, o: &ArticulatedObject) -> bool {
    let centre = o.face.center - o.face.normal * (o.part.depth() / 2.0);
    let b = &element.shape;
    let local = b.rotation().inverse() * (centre - b.center);
    (0..3).all(|k| local[k].abs() <= b.half_extents[k])
}

/// Where the sweep of `o` over `[0, range]` first meets one of `elements` deeper than
/// [`SWEEP_TOLERANCE`], or `None` when it stays clear. Elements that house the part
/// ([`houses`]) or that it is mounted on ([`MOUNT_GAP`]) are no obstacles; one the closed part
/// stands deeper in is met at 0.
pub fn first_clash_among(o: &ArticulatedObject, elements: &[StaticElement]) -> Option<SweepClash> {
    first_clash_deeper_than(o, elements, SWEEP_TOLERANCE)
}

/// [`first_clash_among`] with another tolerance (m).
pub fn first_clash_deeper_than(
    o: &ArticulatedObject,
    elements: &[StaticElement],
    tolerance: f64,
) -> Option<SweepClash> {
    let local = part_in_face_frame(o);
    let closed = part_at(o, &local, 0.0);
    let rate = reach_rate(o, &closed);
    let (centre, radius) = swept_sphere(&closed, rate * o.range);
    let obstacles: Vec<(&str, Convex)> = elements
        .iter()
        .filter(|e| box_distance(&e.shape, &centre) < radius && !houses(e, o))
        .map(|e| (e.name.as_str(), Convex::of_box(&e.shape)))
        .filter(|(_, b)| {
            let at_rest = separation(&closed, b);
            !(-MOUNT_GAP..=MOUNT_GAP).contains(&at_rest)
        })
        .collect();
    // Per obstacle: the articulation value from which it must be looked at again.
    let mut next = vec![0.0_f64; obstacles.len()];
    let (mut value, mut clear_until) = (0.0_f64, 0.0_f64);
    loop {
        let part = part_at(o, &local, value);
        let mut step = f64::INFINITY;
        for ((name, obstacle), due) in obstacles.iter().zip(&mut next) {
            if *due > value {
                step = step.min(*due - value);
                continue;
            }
            let s = separation(&part, obstacle);
            // Beyond floating-point noise: an advance of exactly `s + tolerance` lands on it.
            if s < -(tolerance + 1e-9) {
                return Some(SweepClash {
                    obstacle: name.to_string(),
                    value,
                    clear_until,
                    depth: -s,
                });
            }
            let advance = (s + tolerance).max(MIN_STEP) / rate;
            *due = value + advance;
            step = step.min(advance);
        }
        if value >= o.range {
            return None;
        }
        clear_until = value;
        value = (value + step).min(o.range);
    }
}

/// Refuses a world holding a part whose sweep meets its scene ([`first_clash`]), naming the
/// scene file (`paths[k]` for scene `k`), the object, the obstacle, the articulation value and
/// the range that would stay clear. What mpao's generator makes for the world's preset and seed
/// is not checked (an object as generated, in a scene whose static elements are as generated):
/// the generator's scenes keep the parts docs/world.md counts, so that the `paper` preset stays
/// the benchmark it is. What differs from it (a hand-edited object or scene) is checked.
pub fn check_world(world: &World, paths: &[PathBuf]) -> Result<(), WorldError> {
    let generated = Preset::parse(&world.preset).map(|p| generate_world(p, world.seed));
    for (k, scene) in world.scenes.iter().enumerate() {
        let original = generated
            .as_ref()
            .and_then(|g| g.scenes.get(k))
            .filter(|g| g.id == scene.id && g.static_elements == scene.static_elements);
        for (i, o) in scene.objects.iter().enumerate() {
            let as_generated = original.is_some_and(|g| g.objects.get(i) == Some(o));
            if as_generated {
                continue;
            }
            if let Some(clash) = first_clash(scene, i) {
                return Err(WorldError::invalid(
                    &paths[k],
                    format!("objects[{i}]"),
                    clash_message(o, &clash),
                ));
            }
        }
    }
    Ok(())
}

/// A range cut back where the part met its scene.
#[derive(Clone, Debug, PartialEq)]
pub struct CappedRange {
    /// The object's id.
    pub object: String,
    /// Its range before (rad or m).
    pub from: f64,
    /// Its range now: the last value the sweep found clear.
    pub to: f64,
    /// What it met just beyond.
    pub obstacle: String,
}

/// Cuts the range of every object of `scene` whose sweep meets the static scene back to the
/// last value found clear, and says which; an object whose closed part already stands in an
/// obstacle cannot be cut and is refused as [`check_world`] refuses it (`path` names the file).
pub fn cap_ranges(
    scene: &mut Scene,
    path: &std::path::Path,
) -> Result<Vec<CappedRange>, WorldError> {
    let mut capped = Vec::new();
    for i in 0..scene.objects.len() {
        let Some(clash) = first_clash(scene, i) else {
            continue;
        };
        let o = &mut scene.objects[i];
        if clash.clear_until <= 0.0 {
            return Err(WorldError::invalid(
                path,
                format!("objects[{i}]"),
                clash_message(o, &clash),
            ));
        }
        capped.push(CappedRange {
            object: o.id.clone(),
            from: o.range,
            to: clash.clear_until,
            obstacle: clash.obstacle,
        });
        o.range = clash.clear_until;
    }
    Ok(capped)
}

/// What a clash means for the object, and what would be accepted.
fn clash_message(o: &ArticulatedObject, c: &SweepClash) -> String {
    let value = |v: f64| match o.motion() {
        crate::Motion::Rotation { .. } => format!("{v:.3} rad ({:.1}°)", v.to_degrees()),
        crate::Motion::Translation { .. } => format!("{v:.3} m"),
    };
    let fix = if c.value > 0.0 {
        format!(
            "it is clear up to {}: set \"range\" to at most that, or move the obstacle clear",
            value(c.clear_until)
        )
    } else {
        "the closed part already stands in it: move one of them clear".to_string()
    };
    format!(
        "{} ({}): its part meets static element {:?} {:.1} mm deep at {} of its {} range \
         (the sweep allows {:.0} mm of overlap; parts may enter what they are mounted on); {fix}",
        o.id,
        o.category.as_str(),
        c.obstacle,
        c.depth * 1e3,
        value(c.value),
        value(o.range),
        SWEEP_TOLERANCE * 1e3
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::object::{Face, Handle};
    use crate::scene::{ElementKind, Split, StaticElement};
    use crate::{ArticulationType, Category, HingeSide};
    use std::f64::consts::FRAC_PI_2;

    /// A door 0.5 m wide and 2 cm thick facing −x, hinged on its left edge, opening 90°.
    fn door() -> ArticulatedObject {
        let face = Face {
            center: Vector3::new(1.0, 0.0, 1.0),
            width: 0.5,
            height: 0.7,
            normal: -Vector3::x(),
            up: Vector3::z(),
        };
        ArticulatedObject {
            id: "t_o0".into(),
            category: Category::BaseCabinetDoor,
            articulation: ArticulationType::VerticalHinge,
            hinge_side: Some(HingeSide::Left),
            hinge_offset: None,
            direction: None,
            handle: Handle {
                position: face.point(0.2, 0.0) + face.normal * 0.03,
                direction: Vector3::z(),
            },
            face,
            axis: None,
            range: FRAC_PI_2,
            part: PartShape::Box { depth: 0.02 },
        }
    }

    fn scene_with(object: ArticulatedObject, obstacle: OrientedBox) -> Scene {
        Scene {
            id: "t".into(),
            split: Split::Train,
            rooms: Vec::new(),
            static_elements: vec![StaticElement {
                name: "post".into(),
                kind: ElementKind::Clutter,
                material: "wood".into(),
                shape: obstacle,
            }],
            objects: vec![object],
        }
    }

    fn cube(center: Vector3<f64>, half: f64) -> OrientedBox {
        OrientedBox {
            center,
            half_extents: Vector3::repeat(half),
            yaw: 0.0,
        }
    }

    /// Closed forms: two unit cubes 1.5 m apart along x have a 0.5 m gap; 0.8 m apart they
    /// overlap 0.2 m; turned 45° about z, a cube's corner reaches √2/2 m out.
    #[test]
    fn separation_of_boxes_matches_closed_forms() {
        let a = Convex::of_box(&cube(Vector3::zeros(), 0.5));
        let far = Convex::of_box(&cube(Vector3::new(1.5, 0.0, 0.0), 0.5));
        let near = Convex::of_box(&cube(Vector3::new(0.8, 0.0, 0.0), 0.5));
        assert!((separation(&a, &far) - 0.5).abs() < 1e-12);
        assert!((separation(&a, &near) + 0.2).abs() < 1e-12);
        let turned = Convex::of_box(&OrientedBox {
            yaw: std::f64::consts::FRAC_PI_4,
            ..cube(Vector3::new(1.5, 0.0, 0.0), 0.5)
        });
        let gap = 1.5 - 0.5 - std::f64::consts::FRAC_1_SQRT_2;
        assert!((separation(&a, &turned) - gap).abs() < 1e-12);
    }

    /// A drawer pulled 0.4 m toward a post standing 0.25 m in front of its face meets it at
    /// 0.25 m (within the tolerance and one step); with the range cut to 0.2 m it is clear.
    #[test]
    fn a_drawer_meets_a_post_in_front_where_it_stands() {
        let mut drawer = door();
        drawer.articulation = ArticulationType::Prismatic;
        drawer.hinge_side = None;
        drawer.range = 0.4;
        drawer.part = PartShape::Box { depth: 0.3 };
        // The face is the plane x = 1; the post's near side at x = 0.75.
        let post = cube(Vector3::new(0.65, 0.0, 1.0), 0.1);
        let clash = first_clash(&scene_with(drawer.clone(), post), 0).expect("meets the post");
        assert_eq!(clash.obstacle, "post");
        let at = 0.25 + SWEEP_TOLERANCE;
        assert!(
            clash.value > at && clash.value <= at + MIN_STEP + 1e-9,
            "{clash:?}"
        );
        assert!(clash.clear_until < clash.value && clash.clear_until <= at + 1e-9);
        assert!(clash.depth > SWEEP_TOLERANCE && clash.depth <= SWEEP_TOLERANCE + MIN_STEP + 1e-9);
        drawer.range = 0.2;
        assert_eq!(first_clash(&scene_with(drawer, post), 0), None);
    }

    /// A door swinging about its left edge (y = 0.25) meets a thin post 0.3 m in front of the
    /// face and about 0.1 m across from the hinge once its front face has turned by about
    /// atan(0.3 / 0.1); a post beside the hinge, behind the face plane, is never met.
    #[test]
    fn a_door_meets_a_post_in_its_swing() {
        let post = OrientedBox {
            center: Vector3::new(0.65, 0.15, 1.0),
            half_extents: Vector3::new(0.05, 0.005, 0.5),
            yaw: 0.0,
        };
        let clash = first_clash(&scene_with(door(), post), 0).expect("meets the post");
        // The post's nearest corner is 0.3 m out and 0.105 m across from the hinge edge: the
        // door's face reaches it when it has turned atan2(0.3, 0.105) = 70.7°.
        let expected = (0.3f64).atan2(0.105);
        assert!(
            clash.value > expected && clash.value < expected + 0.01,
            "{:.4} vs {expected:.4}",
            clash.value
        );
        let behind = cube(Vector3::new(1.2, 0.4, 1.0), 0.05);
        assert_eq!(first_clash(&scene_with(door(), behind), 0), None);
    }

    /// The real furniture swings and slides clear of its scenes.
    #[test]
    fn real_furniture_sweeps_clear() {
        let world = crate::furniture::real_furniture();
        for scene in &world.scenes {
            for (i, o) in scene.objects.iter().enumerate() {
                assert_eq!(first_clash(scene, i), None, "{}", o.id);
            }
        }
    }
}
