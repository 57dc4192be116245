//! Robot model for mpao: serial kinematic chains read from URDF, forward kinematics of every
//! link and the 6×n geometric Jacobian.
//!
//! The model is split the way Pinocchio splits `Model` and `Data`: a [`SerialChain`] is immutable
//! and shared between threads, a [`KinematicsData`] is the per-thread workspace every query writes
//! into, so nothing allocates on the hot path.
//!
//! ```
//! use mpao_robot::{panda, KinematicsData};
//! let chain = panda::chain("panda_hand_tcp").unwrap();
//! let mut data = KinematicsData::new(&chain);
//! chain.forward_kinematics(&mut data, &[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]);
//! let base_from_tcp = data.tip();
//! assert!(base_from_tcp.translation.vector.norm() > 0.3);
//! ```

mod chain;
mod error;
mod fast_trig;
pub mod hash;
mod kinematics;
pub mod mobile;
pub mod panda;
pub mod pose;
pub mod reach;
mod urdf_import;

pub use chain::{ChainFrame, Joint, JointKind, SerialChain};
pub use error::RobotError;
pub use kinematics::KinematicsData;
pub use pose::Pose;
