//! The `--robot FILE.urdf` / `--link NAME` pair shared by the commands that need a robot.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mpao_robot::{panda, SerialChain};

/// Which robot chain to use: the built-in Panda or a URDF file.
#[derive(Args, Debug, Clone)]
pub struct RobotArgs {
    /// URDF file of the robot, or a robot directory from `mpao robot import` (default: the
    /// built-in Franka Panda). The chain runs from the URDF's root link (a directory's root) to
    /// `--link` (a directory's grasp frame unless `--link` is given).
    #[arg(long, value_name = "FILE.urdf|ROBOT_DIR")]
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
            (Some(dir), _) if dir.is_dir() => {
                let robot = self.directory(dir)?;
                let tip = self.tip_in(&robot);
                Ok(Some(
                    whole_body_chain(&robot.urdf, &robot.file.root, tip).with_context(|| {
                        format!("--robot {}: adding a planar base", dir.display())
                    })?,
                ))
            }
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

    fn directory(&self, dir: &std::path::Path) -> Result<mpao_check::Robot> {
        mpao_check::Robot::load(dir).with_context(|| format!("--robot {}", dir.display()))
    }

    /// The tip of a robot directory's chain: `--link` when given, else its grasp frame.
    fn tip_in<'a>(&'a self, robot: &'a mpao_check::Robot) -> &'a str {
        if self.link == panda::TCP_LINK {
            &robot.file.tip
        } else {
            &self.link
        }
    }

    /// Loads the chain these arguments name.
    pub fn load(&self) -> Result<SerialChain> {
        match &self.robot {
            None => panda::chain(&self.link).context("building the built-in Panda"),
            Some(dir) if dir.is_dir() => {
                let robot = self.directory(dir)?;
                let tip = self.tip_in(&robot);
                robot
                    .chain
                    .with_tip(tip)
                    .with_context(|| format!("--robot {}: --link {tip}", dir.display()))
            }
            Some(path) => SerialChain::from_urdf_file(path, None, &self.link)
                .context("loading the robot of --robot"),
        }
    }
}

/// `--robot ROBOT_DIR` of the commands that check collisions: a robot directory written by
/// `mpao robot import` (default: the built-in Franka Panda).
#[derive(Args, Debug, Clone, Default)]
pub struct RobotDirArg {
    /// Robot directory (`mpao robot import` writes one; default: the built-in Franka Panda).
    #[arg(long = "robot", value_name = "ROBOT_DIR")]
    pub robot: Option<PathBuf>,
}

impl RobotDirArg {
    /// The robot these arguments name (`mpao_rank::run_setup::planning_robot`).
    pub fn load(&self) -> Result<mpao_check::Robot> {
        mpao_rank::run_setup::planning_robot(self.robot.as_deref()).context("--robot")
    }
}
