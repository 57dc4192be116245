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
    /// The whole-body chain of this robot (a planar base ahead of its chain's root) when
    /// `motion` moves the base.
    pub fn load_whole_body(
        &self,
        motion: mpao_decode::whole_body::BaseMotion,
        arm: &SerialChain,
    ) -> Result<Option<SerialChain>> {
        use mpao_decode::whole_body::{panda_chain, whole_body_chain, BaseMotion};
        match (&self.robot, motion) {
            (_, BaseMotion::Fixed) => Ok(None),
            (None, _) if self.link == panda::TCP_LINK => Ok(panda_chain(motion)?),
            (None, _) => Ok(Some(whole_body_chain(
                panda::URDF,
                "panda_link0",
                &self.link,
            )?)),
            (Some(path), _) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("--robot {}", path.display()))?;
                let root = &arm.frames()[0].name;
                Ok(Some(
                    whole_body_chain(&text, root, &self.link).with_context(|| {
                        format!("--robot {}: adding a planar base", path.display())
                    })?,
                ))
            }
        }
    }

    /// Loads the chain these arguments name.
    pub fn load(&self) -> Result<SerialChain> {
        match &self.robot {
            None => panda::chain(&self.link).context("building the built-in Panda"),
            Some(path) => SerialChain::from_urdf_file(path, None, &self.link)
                .context("loading the robot of --robot"),
        }
    }
}
