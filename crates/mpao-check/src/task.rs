//! The task an object imposes on the end effector: its waypoints and continuous path.

use mpao_decode::TaskPath;
use mpao_world::{ArticulatedObject, Motion};

/// The grasp's path from closed to the full range, in the scene frame.
pub fn scene_task_path(object: &ArticulatedObject) -> TaskPath {
    let start = object.scene_from_grasp();
    match object.motion() {
        Motion::Translation { direction } => TaskPath::Line {
            start,
            direction,
            length: object.range,
        },
        Motion::Rotation { point, direction } => TaskPath::Arc {
            start,
            axis_point: point,
            axis_direction: direction,
            angle: object.range,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpao_world::generate::{generate_world, Preset};

    #[test]
    fn path_samples_match_the_objects_own_waypoints() {
        let world = generate_world(Preset::Small, 2);
        for o in world.scenes.iter().flat_map(|s| &s.objects) {
            let path = scene_task_path(o);
            for (a, b) in path.waypoints(10).iter().zip(o.waypoints(10)) {
                assert!(
                    (a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12,
                    "{}",
                    o.id
                );
            }
        }
    }
}
