//! Closed objects as obstacles: while one object is articulated, every other object of its scene
//! stays closed, and its part and handle bar are solid (the robot may not pass through a closed
//! neighbouring door or its handle, which a camera sees and a real scan contains).

use nalgebra::Vector3;

use crate::object::ArticulatedObject;
use crate::scene::{ElementKind, OrientedBox, Scene, StaticElement};
use crate::Category;

/// Half length of a handle bar along its direction (m): bars are 12 cm long.
pub const HANDLE_BAR_HALF_LENGTH: f64 = 0.06;
/// Half thickness of a handle bar across it (m): bars are 1.5 cm thick.
pub const HANDLE_BAR_HALF_THICKNESS: f64 = 0.0075;

/// A handle bar of a closed part: a box from the face out to the handle's stand-off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandleBar {
    /// Centre (m, scene frame).
    pub center: Vector3<f64>,
    /// Half axes (m, scene frame): along the bar, across it in the face plane, along the normal.
    pub half_axes: [Vector3<f64>; 3],
}

impl HandleBar {
    /// The eight corners (m, scene frame).
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let mut out = [Vector3::zeros(); 8];
        for (i, c) in out.iter_mut().enumerate() {
            let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            *c = self.center
                + self.half_axes[0] * s(1)
                + self.half_axes[1] * s(2)
                + self.half_axes[2] * s(4);
        }
        out
    }
}

impl ArticulatedObject {
    /// The handle bar of the closed part (toilet lids have none: the gripper takes the lid's tip).
    pub fn handle_bar(&self) -> Option<HandleBar> {
        if self.category == Category::ToiletLid {
            return None;
        }
        let f = &self.face;
        let d = self.handle.direction;
        let standoff = (self.handle.position - f.center).dot(&f.normal);
        Some(HandleBar {
            center: self.handle.position - f.normal * (standoff / 2.0),
            half_axes: [
                d * HANDLE_BAR_HALF_LENGTH,
                d.cross(&f.normal) * HANDLE_BAR_HALF_THICKNESS,
                f.normal * (standoff / 2.0).max(0.005),
            ],
        })
    }

    /// The closed part as an upright box: for parts on vertical faces the face's rectangle times
    /// the depth, in the yaw of the normal; the axis-aligned bounds of the part otherwise.
    pub fn closed_part_box(&self) -> OrientedBox {
        let f = &self.face;
        let depth = self.part.depth();
        if f.normal.z.abs() < 0.5 {
            return OrientedBox {
                center: f.center - f.normal * depth / 2.0,
                half_extents: Vector3::new(depth / 2.0, f.width / 2.0, f.height / 2.0),
                yaw: f.normal.y.atan2(f.normal.x),
            };
        }
        let (mut min, mut max) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for c in f.corners().iter().flat_map(|c| [*c, c - f.normal * depth]) {
            min = min.inf(&c);
            max = max.sup(&c);
        }
        OrientedBox::from_min_max(min, max)
    }

    /// Every solid box of the closed object: its part and, if it has one, its handle bar (as the
    /// smallest upright box around it in the part's yaw, exact for bars along or across a
    /// vertical face).
    pub fn closed_boxes(&self) -> Vec<OrientedBox> {
        let part = self.closed_part_box();
        let mut boxes = vec![part];
        if let Some(bar) = self.handle_bar() {
            let r = part.rotation();
            let axes = [r * Vector3::x(), r * Vector3::y(), Vector3::z()];
            let half = |k: usize| bar.half_axes.iter().map(|a| a.dot(&axes[k]).abs()).sum();
            boxes.push(OrientedBox {
                center: bar.center,
                half_extents: Vector3::new(half(0), half(1), half(2)),
                yaw: part.yaw,
            });
        }
        boxes
    }
}

impl Scene {
    /// The scene as the plans for object `index` meet it: every other object closed, its part
    /// and handle bar added to the static geometry (`closed_<id>`, `closed_<id>_handle`, kind
    /// carcass). The objects stay as they are, so indices into them still hold.
    pub fn for_target(&self, index: usize) -> Scene {
        let mut scene = self.clone();
        for (j, o) in self.objects.iter().enumerate() {
            if j == index {
                continue;
            }
            for (k, shape) in o.closed_boxes().into_iter().enumerate() {
                let suffix = if k == 0 { "" } else { "_handle" };
                scene.static_elements.push(StaticElement {
                    name: format!("closed_{}{suffix}", o.id),
                    kind: ElementKind::Carcass,
                    material: if k == 0 { "wood" } else { "metal" }.into(),
                    shape,
                });
            }
        }
        scene
    }
}

#[cfg(test)]
mod tests {
    use crate::generate::{generate_world, Preset};

    /// The handle bar's box holds exactly the bar's corners on its faces (closed form: a bar
    /// along or across a vertical face is an upright box in the face's yaw).
    #[test]
    fn handle_bar_box_is_tight_around_the_bar() {
        let world = generate_world(Preset::Small, 3);
        let mut checked = 0;
        for o in world.scenes.iter().flat_map(|s| &s.objects) {
            let Some(bar) = o.handle_bar() else { continue };
            let boxes = o.closed_boxes();
            let b = boxes[1];
            let r = b.rotation().inverse();
            for c in bar.corners() {
                let local = r * (c - b.center);
                for k in 0..3 {
                    assert!(
                        (local[k].abs() - b.half_extents[k]).abs() < 1e-9,
                        "{}: corner off the box face along axis {k}",
                        o.id
                    );
                }
            }
            checked += 1;
        }
        assert!(checked > 10, "only {checked} handles");
    }

    /// `for_target` adds two boxes (part and bar) per other object with a handle, one per lid,
    /// and none for the target; the part box spans the face and the depth behind it.
    #[test]
    fn for_target_adds_every_other_closed_object() {
        let world = generate_world(Preset::Small, 3);
        let scene = &world.scenes[0];
        let target = scene.for_target(0);
        let expected: usize = scene.objects[1..]
            .iter()
            .map(|o| 1 + usize::from(o.handle_bar().is_some()))
            .sum();
        assert_eq!(
            target.static_elements.len(),
            scene.static_elements.len() + expected
        );
        assert!(!target
            .static_elements
            .iter()
            .any(|e| e.name.contains(&scene.objects[0].id)));
        for o in &scene.objects {
            if o.face.normal.z.abs() < 0.5 {
                let b = o.closed_part_box();
                let front = b.center + o.face.normal * b.half_extents.x;
                assert!((front - o.face.center).norm() < 1e-9, "{}", o.id);
                assert!((2.0 * b.half_extents.x - o.part.depth()).abs() < 1e-12);
            }
        }
    }
}
