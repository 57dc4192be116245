//! Built-in decode problems (a drawer pull and a door swing in front of a Panda) for the demo,
//! the tests and the benchmarks.

use mpao_robot::pose::Pose;
use nalgebra::{Rotation3, Translation3, Unit, Vector3};

use crate::task_path::TaskPath;

/// A decode problem: θ0, the task path and the number of waypoints sampled along it.
#[derive(Clone, Debug)]
pub struct DecodeProblem {
    /// Human-readable name.
    pub name: &'static str,
    /// Initial arm configuration for SeqIK.
    pub theta0: Vec<f64>,
    /// The end-effector path, in the robot's base frame.
    pub path: TaskPath,
    /// Number of waypoints (the paper uses 10).
    pub waypoints: usize,
}

/// A Panda arm configuration reaching forward with the hand horizontal (TCP z along +x).
pub const PANDA_REACH_FORWARD: [f64; 7] = [0.0, 0.0, 0.0, -1.9, 0.0, 3.4, 0.785];

/// Grasp orientation at a handle on a face with outward normal `normal`: the TCP approaches along
/// −normal (its z axis) with its x axis along the handle bar, so the fingers (y) close across it.
pub fn grasp_rotation(normal: &Vector3<f64>, handle_axis: &Vector3<f64>) -> Rotation3<f64> {
    let z = -normal.normalize();
    let x = (handle_axis - z * handle_axis.dot(&z)).normalize();
    let y = z.cross(&x);
    Rotation3::from_basis_unchecked(&[x, y, z])
}

/// A drawer facing the robot (normal −x), vertical handle at (0.75, 0, 0.6), pulled 0.3 m.
pub fn panda_drawer() -> DecodeProblem {
    let rotation = grasp_rotation(&-Vector3::x(), &Vector3::z());
    let start = Pose::from_parts(Translation3::new(0.75, 0.0, 0.6), rotation);
    DecodeProblem {
        name: "drawer",
        theta0: PANDA_REACH_FORWARD.to_vec(),
        path: TaskPath::Line {
            start,
            direction: -Vector3::x_axis(),
            length: 0.3,
        },
        waypoints: 10,
    }
}

/// A cabinet door facing the robot, hinged on its left (vertical axis at x=0.55, y=0), handle
/// 0.4 m from the hinge at (0.55, −0.4, 0.6), swung 90° open toward the robot.
///
/// Doors are much harder than drawers for SeqIK (the paper: 63% vs 99% of objects solvable, after
/// a median 1118 vs 38 initializations); its θ0 is one that a search over random arm
/// configurations (seed 1, ~3% of them succeed here) found to decode into a passing plan.
pub fn panda_door() -> DecodeProblem {
    let rotation = grasp_rotation(&-Vector3::x(), &Vector3::z());
    let start = Pose::from_parts(Translation3::new(0.55, -0.4, 0.6), rotation);
    DecodeProblem {
        name: "door",
        theta0: vec![
            1.444_47, -1.406_08, 0.947_46, -1.792_11, -0.375_03, 2.434_12, 1.763_55,
        ],
        path: TaskPath::Arc {
            start,
            axis_point: Vector3::new(0.55, 0.0, 0.0),
            axis_direction: Unit::new_unchecked(-Vector3::z()),
            angle: std::f64::consts::FRAC_PI_2,
        },
        waypoints: 10,
    }
}
