//! Whether a robot's hand can close around an object's handle, decided before any search.
//!
//! The grasp frame sits on the handle bar (its z axis into the face), so the fingertips reach
//! past the bar towards the face by as much as the grasp links' spheres extend beyond the grasp
//! frame along z. A bar that stands off the face by less than that cannot be grasped: the
//! fingertips would have to enter the face. Grasps of an edge or a lid's tip (categories whose
//! handle lies in the face, stand-off 0) close on the part itself and are not bars.

use mpao_robot::{KinematicsData, Pose, SerialChain};
use mpao_world::ArticulatedObject;
use nalgebra::Point3;

use crate::{Robot, SphereModel};

/// Below this stand-off (m) a handle is an edge or recess grasp, not a bar the fingers close around.
const BAR_MIN_STANDOFF: f64 = 1e-3;

/// How far the grasp links' spheres reach beyond the grasp frame along its z axis (m), at the
/// middle of every joint's range (the fingers ride on the last link, so the pose does not matter
/// for the Panda or any hand fixed to its flange).
pub fn fingertip_reach(chain: &SerialChain, spheres: &SphereModel) -> f64 {
    let q: Vec<f64> = chain
        .lower_limits()
        .zip(chain.upper_limits())
        .map(|(lo, hi)| 0.5 * (lo + hi))
        .collect();
    let mut data = KinematicsData::new(chain);
    chain.forward_kinematics(&mut data, &q);
    let tip_inverse = data.tip().inverse();
    let mut reach = 0.0f64;
    for link in spheres.links.iter().filter(|l| l.touches_part) {
        let carrier = link
            .joint
            .map_or_else(Pose::identity, |j| *data.joint_pose(j));
        for (c, r) in link.centers_in_joint.iter().zip(&link.radii) {
            let in_tip = tip_inverse * (carrier * Point3::from(*c));
            reach = reach.max(in_tip.z + r);
        }
    }
    reach
}

/// A handle the robot's fingers cannot close around.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{object}: the handle stands {standoff_mm:.1} mm off the face; {hand} fingers need ≥ {need_mm:.1} mm \
     (their tips reach that far past the grasp point, towards the face), so no candidate can grasp it"
)]
pub struct HandMisfit {
    /// The object's id.
    pub object: String,
    /// The handle's stand-off from the face (mm).
    pub standoff_mm: f64,
    /// What the fingers need (mm): [`fingertip_reach`].
    pub need_mm: f64,
    /// Whose hand, in words ("the Panda's", "robot ur5's", "the hand's").
    pub hand: String,
}

/// A hand's need, measured once and checked against any number of handles.
#[derive(Clone, Debug, PartialEq)]
pub struct HandFit {
    /// [`fingertip_reach`] (m).
    pub need_m: f64,
    /// Whose hand, in words, for messages.
    pub hand: String,
}

impl HandFit {
    /// The need of the hand of `chain` and `spheres`, named `hand` in messages.
    pub fn new(chain: &SerialChain, spheres: &SphereModel, hand: impl Into<String>) -> Self {
        Self {
            need_m: fingertip_reach(chain, spheres),
            hand: hand.into(),
        }
    }

    /// The need of `robot`'s hand.
    pub fn of(robot: &Robot) -> Self {
        let hand = if robot.is_builtin_panda() {
            "the Panda's".to_string()
        } else {
            format!("robot {}'s", robot.file.name)
        };
        Self::new(&robot.chain, &robot.spheres, hand)
    }

    /// `Err` when `object`'s handle is a bar that stands off the face by less than the
    /// fingertips reach past the grasp point.
    pub fn check(&self, object: &ArticulatedObject) -> Result<(), HandMisfit> {
        if object.category.defaults().handle_standoff <= 0.0 {
            return Ok(());
        }
        let standoff = (object.handle.position - object.face.center).dot(&object.face.normal);
        if standoff >= self.need_m || standoff < BAR_MIN_STANDOFF {
            return Ok(());
        }
        Err(HandMisfit {
            object: object.id.clone(),
            standoff_mm: standoff * 1e3,
            need_mm: self.need_m * 1e3,
            hand: self.hand.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_world::generate::{generate_world, Preset};
    use mpao_world::Category;

    /// The first object of `category` in the `small` preset.
    fn first_of(category: Category) -> ArticulatedObject {
        generate_world(Preset::Small, 0)
            .scenes
            .into_iter()
            .flat_map(|s| s.objects)
            .find(|o| o.category == category)
            .expect("the small preset has one")
    }

    /// `object` with its handle moved to `standoff` (m) off the face, in the same place on it.
    fn with_standoff(mut object: ArticulatedObject, standoff: f64) -> ArticulatedObject {
        let f = &object.face;
        let now = (object.handle.position - f.center).dot(&f.normal);
        object.handle.position += f.normal * (standoff - now);
        object
    }

    #[test]
    fn the_pandas_fingertips_reach_past_the_tcp_as_its_sphere_file_says() {
        // The farthest finger sphere (panda_rightfinger, z = 0.10846 m, r = 0.005 m in
        // panda_hand) against the TCP at 0.1034 m along panda_hand's z (panda.urdf).
        let robot = Robot::panda().unwrap();
        let reach = fingertip_reach(&robot.chain, &robot.spheres);
        assert!((reach - (0.10846 + 0.005 - 0.1034)).abs() < 1e-9, "{reach}");
    }

    #[test]
    fn a_pull_the_fingers_cannot_get_behind_is_refused_with_both_measurements() {
        let fit = HandFit::of(&Robot::panda().unwrap());
        let drawer = first_of(Category::Drawer);
        assert_eq!(
            fit.check(&drawer),
            Ok(()),
            "the generator's 35 mm pulls fit"
        );
        let slim = with_standoff(drawer, 0.008);
        let misfit = fit.check(&slim).unwrap_err();
        assert!((misfit.standoff_mm - 8.0).abs() < 1e-9);
        let text = misfit.to_string();
        assert!(
            text.contains("stands 8.0 mm off the face; the Panda's fingers need ≥ 10.1 mm"),
            "{text}"
        );
        // Exactly the need fits; a flush pull (stand-off 0) is an edge grasp, not a bar.
        assert_eq!(fit.check(&with_standoff(slim.clone(), fit.need_m)), Ok(()));
        assert_eq!(fit.check(&with_standoff(slim, 0.0)), Ok(()));
    }

    #[test]
    fn a_lid_grasped_at_its_tip_is_not_a_bar() {
        let fit = HandFit::of(&Robot::panda().unwrap());
        assert_eq!(fit.check(&first_of(Category::ToiletLid)), Ok(()));
    }
}
