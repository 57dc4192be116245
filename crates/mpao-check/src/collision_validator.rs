//! The per-state collision hook of a plan check: self-collision, the base column, the static
//! scene and the moving part, with per-link clearances that let unmoved links skip their tests.

use mpao_decode::{StateValidator, StateViolation};
use mpao_robot::pose::Pose;
use mpao_robot::KinematicsData;
use mpao_world::{ArticulatedObject, OrientedBox};
use nalgebra::{Matrix3, Vector3};

use crate::moving_part::PartCollider;
use crate::posed_spheres::{moved_at_most, Placement, PosedSpheres};
use crate::scene_collider::{PreparedBox, SceneCollider};
use crate::sphere_model::SphereModel;

/// The per-state collision hook: self, base, scene and moving part.
pub struct CollisionValidator<'a> {
    model: &'a SphereModel,
    scene: &'a SceneCollider,
    posed: PosedSpheres,
    part: PartCollider,
    scene_from_base: Pose,
    base_box: OrientedBox,
    /// Links mounted on or next to the base, exempt from the base check.
    base_adjacent: Vec<bool>,
    /// Whether the part's swept volume reaches the base column at all (decided per candidate).
    part_may_hit_base: bool,
    /// The base column with its heading's sine and cosine, computed once per candidate.
    base_prepared: PreparedBox,
    /// Whether the base column is a body (false: the arm floats, `BaseModel::Floating`).
    column: bool,
    /// Per link: the base-from-joint placement at which its spheres were last measured against
    /// everything fixed in the base frame (scene, base column, the part's swept bound), and that
    /// clearance (m); reset per candidate.
    static_reference: Vec<Option<StaticReference>>,
    /// Per link, this state: inside the part's swept bound (checked against the part).
    near_part: Vec<bool>,
    /// The same for the moving part, in its face frame (the part is fixed there, and a hand
    /// pulling a drawer barely moves in it).
    part_reference: Vec<Option<ClearanceReference>>,
}

/// A link's clearance from the static world, and whether it was inside the part's swept bound
/// then (the part, moving, is checked on its own at every state).
#[derive(Clone, Copy, Debug)]
struct StaticReference {
    reference: ClearanceReference,
    near_part: bool,
}

/// Where a link's spheres were last found clear of the scene (or the part), and by how much.
#[derive(Clone, Copy, Debug)]
struct ClearanceReference {
    /// The link's rotation and translation then (base frame, or the part's face frame).
    placement: Placement,
    clearance: f64,
}

impl ClearanceReference {
    /// Whether the link, now at `placement`, is still clear: no sphere centre (within `reach`
    /// of its joint origin) moved as far as the clearance.
    #[inline]
    fn still_clear(&self, placement: &Placement, reach: f64) -> bool {
        moved_at_most(&self.placement, placement, reach) < self.clearance
    }
}

impl<'a> CollisionValidator<'a> {
    /// A validator for `object` (placed per state at the hook's articulation value).
    pub fn new(
        model: &'a SphereModel,
        scene: &'a SceneCollider,
        object: &ArticulatedObject,
    ) -> Self {
        let base_adjacent = model.links.iter().map(|l| l.frame <= 1).collect();
        Self {
            model,
            scene,
            posed: PosedSpheres::new(model),
            part: PartCollider::new(object),
            scene_from_base: Pose::identity(),
            base_box: OrientedBox {
                center: Default::default(),
                half_extents: Default::default(),
                yaw: 0.0,
            },
            base_adjacent,
            column: true,
            part_may_hit_base: true,
            base_prepared: PreparedBox::new(&OrientedBox {
                center: Default::default(),
                half_extents: Default::default(),
                yaw: 0.0,
            }),
            static_reference: vec![None; model.links.len()],
            near_part: vec![false; model.links.len()],
            part_reference: vec![None; model.links.len()],
        }
    }

    /// Checks the base column as a body (the default) or not at all.
    pub fn set_column(&mut self, column: bool) {
        self.column = column;
    }

    /// Sets where the arm's base is and the base column's box.
    pub fn place(&mut self, scene_from_base: Pose, base_box: OrientedBox) {
        self.scene_from_base = scene_from_base;
        self.base_box = base_box;
        let (c, r) = self.part.swept_bound();
        self.part_may_hit_base = self.column && PreparedBox::new(&base_box).sphere_collides(&c, r);
        self.base_prepared = PreparedBox::new(&base_box);
        self.static_reference.fill(None);
        self.posed.forget_clearances();
        self.part_reference.fill(None);
    }

    /// Link `i`'s clearance at the current state from the scene, the base column (unless the
    /// link is mounted on it) and the part's swept bound (unless it is inside it: then `true`,
    /// and the part is checked on its own); the violation if it touches the scene or the base.
    fn static_clearance(&mut self, i: usize) -> Result<(f64, bool), StateViolation> {
        let model = self.model;
        let base = &self.base_prepared;
        let (bc, br) = self.posed.bound(i);
        let scene = self.scene;
        let mut clearance = match scene.grid_clearance(&bc, br) {
            Some(gap) => gap,
            None => {
                let (centers, radii) = self.posed.link(model, i);
                link_clearance(centers, radii, |c, r| scene.sphere_clearance(c, r))
                    .ok_or(StateViolation::SceneCollision)?
            }
        };
        if self.column && !self.base_adjacent[i] {
            let bound_gap = base.distance_sq(&bc).sqrt() - br;
            let gap = if bound_gap >= 0.0 {
                bound_gap
            } else {
                let (centers, radii) = self.posed.link(model, i);
                link_clearance(centers, radii, |c, r| {
                    let g = base.distance_sq(c).sqrt() - r;
                    (g >= 0.0).then_some(g)
                })
                .ok_or(StateViolation::SelfCollision)?
            };
            clearance = clearance.min(gap);
        }
        let inside_swept = !model.links[i].touches_part && {
            let (sc, sr) = self.part.swept_bound();
            let gap = (bc - sc).norm() - sr - br;
            if gap > 0.0 {
                clearance = clearance.min(gap);
            }
            gap <= 0.0
        };
        Ok((clearance, inside_swept))
    }

    /// The spheres as placed by the last checked state.
    pub fn posed(&mut self) -> &mut PosedSpheres {
        &mut self.posed
    }
}

impl StateValidator for CollisionValidator<'_> {
    #[inline]
    fn check_state(
        &mut self,
        _index: usize,
        _q: &[f64],
        kinematics: &KinematicsData,
        articulation: f64,
    ) -> Result<(), StateViolation> {
        let model = self.model;
        self.posed
            .place_bounds(model, kinematics, &self.scene_from_base);
        if self.posed.self_collision(model).is_some() {
            return Err(StateViolation::SelfCollision);
        }
        for i in 0..model.links.len() {
            // Skip the link while it has moved less than its clearance from everything fixed in
            // the base frame, measured at an earlier state (densified states are ~1 cm apart;
            // most links stay clear for many of them), else measure it again.
            let placement = self.posed.placement(i);
            let reach = self.posed.reach(i);
            if let Some(r) = self.static_reference[i] {
                if r.reference.still_clear(&placement, reach) {
                    self.near_part[i] = r.near_part;
                    continue;
                }
            }
            let (clearance, inside_swept) = self.static_clearance(i)?;
            self.near_part[i] = inside_swept;
            self.static_reference[i] = Some(StaticReference {
                reference: ClearanceReference {
                    placement,
                    clearance,
                },
                near_part: inside_swept,
            });
        }
        let mut part_placed = false;
        // Face-from-base rotation and translation at this state's articulation (once the part
        // is placed): links go into the part's face frame for their clearance references.
        let mut face_from_base = (Matrix3::identity(), Vector3::zeros());
        for i in 0..model.links.len() {
            if !self.near_part[i] {
                continue;
            }
            let (bc, br) = self.posed.bound(i);
            if !part_placed {
                self.part.set_articulation(articulation);
                part_placed = true;
                let (fr, ft) = self.part.face_from_scene();
                let base = &self.scene_from_base;
                face_from_base = (
                    fr * base.rotation.matrix(),
                    fr * base.translation.vector + ft,
                );
            }
            if !self.part.sphere_collides(&bc, br) {
                continue;
            }
            // The link in the part's face frame: skipped while it stays within the clearance
            // measured at an earlier state, as for the scene.
            let (r, t) = self.posed.placement(i);
            let placement = (
                face_from_base.0 * r,
                face_from_base.0 * t + face_from_base.1,
            );
            let reach = self.posed.reach(i);
            if self.part_reference[i].is_some_and(|r| r.still_clear(&placement, reach)) {
                continue;
            }
            let (centers, radii) = self.posed.link(model, i);
            let part = &self.part;
            let clearance = link_clearance(centers, radii, |c, r| part.sphere_clearance(c, r))
                .ok_or(StateViolation::MovingPartCollision)?;
            self.part_reference[i] = Some(ClearanceReference {
                placement,
                clearance,
            });
        }
        let base = &self.base_prepared;
        if self.part_may_hit_base {
            if !part_placed {
                self.part.set_articulation(articulation);
            }
            let (pc, pr) = self.part.bound;
            if base.sphere_collides(&pc, pr) && part_hits_base(&self.part, &self.base_box) {
                return Err(StateViolation::MovingPartCollision);
            }
        }
        Ok(())
    }
}

/// The smallest of `clearance` over a link's spheres, or `None` when one of them overlaps.
#[inline]
fn link_clearance(
    centers: &[Vector3<f64>],
    radii: &[f64],
    clearance: impl Fn(&Vector3<f64>, f64) -> Option<f64>,
) -> Option<f64> {
    centers
        .iter()
        .zip(radii)
        .try_fold(f64::INFINITY, |m, (c, r)| {
            clearance(c, *r).map(|g| m.min(g))
        })
}

/// Whether the part's bounding box overlaps the base column: the exact separating-axis test for
/// two oriented boxes (3 + 3 face axes and 9 edge cross products).
fn part_hits_base(part: &PartCollider, base: &OrientedBox) -> bool {
    let scene_from_part = part.scene_from_part();
    let (center, half_a) = part.local_box();
    let center_a = scene_from_part.transform_point(&center.into()).coords;
    let axes_a = *scene_from_part.rotation.matrix();
    let axes_b = *base.rotation().matrix();
    obb_overlap(
        &center_a,
        &axes_a,
        &half_a,
        &base.center,
        &axes_b,
        &base.half_extents,
    )
}

/// Separating-axis test of two oriented boxes (axes as matrix columns, half extents).
fn obb_overlap(
    ca: &nalgebra::Vector3<f64>,
    a: &nalgebra::Matrix3<f64>,
    ha: &nalgebra::Vector3<f64>,
    cb: &nalgebra::Vector3<f64>,
    b: &nalgebra::Matrix3<f64>,
    hb: &nalgebra::Vector3<f64>,
) -> bool {
    // R expresses b's axes in a's frame; t is the centre offset in a's frame.
    let r = a.transpose() * b;
    let t = a.transpose() * (cb - ca);
    let abs_r = r.map(|v| v.abs() + 1e-12);
    for i in 0..3 {
        if t[i].abs() > ha[i] + (0..3).map(|j| hb[j] * abs_r[(i, j)]).sum::<f64>() {
            return false;
        }
    }
    for j in 0..3 {
        let tj = t[0] * r[(0, j)] + t[1] * r[(1, j)] + t[2] * r[(2, j)];
        if tj.abs() > (0..3).map(|i| ha[i] * abs_r[(i, j)]).sum::<f64>() + hb[j] {
            return false;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ha[i1] * abs_r[(i2, j)] + ha[i2] * abs_r[(i1, j)];
            let rb = hb[j1] * abs_r[(i, j2)] + hb[j2] * abs_r[(i, j1)];
            if (t[i2] * r[(i1, j)] - t[i1] * r[(i2, j)]).abs() > ra + rb {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Vector3};

    #[test]
    fn obb_overlap_closed_form_cases() {
        let id = Matrix3::identity();
        let h = Vector3::new(0.5, 0.5, 0.5);
        assert!(obb_overlap(
            &Vector3::zeros(),
            &id,
            &h,
            &Vector3::new(0.9, 0.0, 0.0),
            &id,
            &h
        ));
        assert!(!obb_overlap(
            &Vector3::zeros(),
            &id,
            &h,
            &Vector3::new(1.1, 0.0, 0.0),
            &id,
            &h
        ));
        // Turned 45° about z, the second cube reaches 0.707 along x: 1.1 apart still separate,
        // 1.15 with a 45° turn about the diagonal edge case too.
        let r45 =
            *Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4).matrix();
        assert!(obb_overlap(
            &Vector3::zeros(),
            &id,
            &h,
            &Vector3::new(1.15, 0.0, 0.0),
            &r45,
            &h
        ));
        assert!(!obb_overlap(
            &Vector3::zeros(),
            &id,
            &h,
            &Vector3::new(1.25, 0.0, 0.0),
            &r45,
            &h
        ));
        // Edge-edge separation: two cubes turned 45° about different axes, offset diagonally.
        let rx =
            *Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_4).matrix();
        assert!(!obb_overlap(
            &Vector3::zeros(),
            &r45,
            &h,
            &Vector3::new(0.0, 0.0, 1.3),
            &rx,
            &h
        ));
    }
}
