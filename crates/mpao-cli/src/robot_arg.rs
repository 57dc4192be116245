//! The `--robot FILE.urdf` / `--link NAME` pair shared by the commands that need a robot.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mpao_robot::{panda, SerialChain};

/// Which robot chain to use: the built-in Panda or a URDF file.
#[derive(Args, Debug, Clone)]
pub struct RobotArgs {
    /// URDF file of the robot (default: the built-in Franka Panda). The chain runs from the
    /// URDF's root link to `--link`.
    #[arg(long, value_name = "FILE.urdf")]
    pub robot: Option<PathBuf>,
    /// Tip link whose pose FK reports and IK solves for.
    #[arg(long, value_name = "NAME", default_value = panda::TCP_LINK)]
    pub link: String,
}

impl RobotArgs {
    /// Loads the chain these arguments name.
    pub fn load(&self) -> Result<SerialChain> {
        match &self.robot {
            None => panda::chain(&self.link).context("building the built-in Panda"),
            Some(path) => SerialChain::from_urdf_file(path, None, &self.link)
                .context("loading the robot of --robot"),
        }
    }
}
