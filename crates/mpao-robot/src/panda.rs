//! The built-in Franka Emika Panda.

use crate::{RobotError, SerialChain};

/// The Panda URDF shipped with mpao (kinematics and limits only; see the file's header).
pub const URDF: &str = include_str!("../assets/panda.urdf");

/// Default tip link: the tool centre point between the fingertips.
pub const TCP_LINK: &str = "panda_hand_tcp";

/// Number of arm joints.
pub const DOF: usize = 7;

/// Franka's "ready" configuration, a comfortable pose in the middle of the workspace.
pub const READY: [f64; DOF] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The Panda's chain from `panda_link0` to `tip_link` (e.g. `panda_link8`, `panda_hand`, `panda_hand_tcp`).
pub fn chain(tip_link: &str) -> Result<SerialChain, RobotError> {
    SerialChain::from_urdf_str(URDF, Some("panda_link0"), tip_link)
}
