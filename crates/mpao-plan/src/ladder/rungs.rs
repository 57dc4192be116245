//! The ladder's rungs: the poses along the task path at which the planner samples IK solutions.

use mpao_robot::pose::{Pose, ScrewMotion};

/// The waypoints with `substeps − 1` poses on the screw motion between each consecutive pair,
/// in order: SeqIK's IK targets (`(T − 1) · substeps + 1` poses for `T` waypoints), so that a
/// SeqIK decode with the same substeps puts one state on every rung.
pub fn rung_poses(base_from_waypoints: &[Pose], substeps: usize) -> Vec<Pose> {
    let substeps = substeps.max(1);
    let mut rungs = Vec::with_capacity(base_from_waypoints.len().saturating_sub(1) * substeps + 1);
    let Some(first) = base_from_waypoints.first() else {
        return rungs;
    };
    rungs.push(*first);
    for pair in base_from_waypoints.windows(2) {
        let screw = ScrewMotion::between(&pair[0], &pair[1]);
        for step in 1..substeps {
            rungs.push(screw.at(step as f64 / substeps as f64));
        }
        rungs.push(pair[1]);
    }
    rungs
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn rungs_split_a_translation_evenly_and_keep_the_waypoints() {
        let waypoints: Vec<Pose> = (0..4)
            .map(|i| {
                Pose::from_parts(
                    Translation3::new(0.1 * i as f64, 0.0, 0.5),
                    UnitQuaternion::identity().to_rotation_matrix(),
                )
            })
            .collect();
        let rungs = rung_poses(&waypoints, 4);
        assert_eq!(rungs.len(), 3 * 4 + 1);
        for (k, r) in rungs.iter().enumerate() {
            let expected = Vector3::new(0.025 * k as f64, 0.0, 0.5);
            assert!((r.translation.vector - expected).norm() < 1e-12, "rung {k}");
        }
        assert_eq!(rungs[4], waypoints[1]);
        assert_eq!(rung_poses(&waypoints, 1), waypoints);
    }
}
