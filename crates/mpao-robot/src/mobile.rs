//! A planar mobile base in front of an arm: prismatic x, prismatic y and a heading joint between
//! a new root link and the arm's root, written into the arm's URDF so the chain reader sees one
//! robot (the whole-body decoder's chain, and the IK-initialization baseline's).

use crate::error::RobotError;

/// Names of the links and joints the base adds (the root link first).
#[derive(Clone, Copy, Debug)]
pub struct BaseNames {
    /// The new root link: the frame the base moves in.
    pub root: &'static str,
    /// Prefix of the base's own links and joints (`{prefix}_x`, `{prefix}_joint_x`, …).
    pub prefix: &'static str,
}

/// The base's extent.
#[derive(Clone, Copy, Debug)]
pub struct BaseRange {
    /// Half-width of the x and y joints' range (m).
    pub translation: f64,
    /// Half-width of the heading joint's range (rad).
    pub heading: f64,
    /// Height of the arm's root above the base's root (m).
    pub mount_height: f64,
}

/// `arm_urdf` with a planar base (x, y, heading, then a fixed mount `mount_height` up) whose
/// last link carries `arm_root`, the URDF's root link; the chain from `names.root` then has the
/// three base joints first.
pub fn with_planar_base(
    arm_urdf: &str,
    arm_root: &str,
    names: BaseNames,
    range: BaseRange,
) -> Result<String, RobotError> {
    let malformed = |reason: &str| RobotError::MalformedTree {
        reason: format!("cannot add a mobile base: {reason}"),
    };
    let open = arm_urdf
        .find("<robot")
        .ok_or_else(|| malformed("no <robot> element"))?;
    let end = arm_urdf[open..]
        .find('>')
        .map(|k| open + k + 1)
        .ok_or_else(|| malformed("the <robot> tag is not closed"))?;
    let (root, p) = (names.root, names.prefix);
    let (t, h, z) = (range.translation, range.heading, range.mount_height);
    let base = format!(
        r#"
  <link name="{root}"/>
  <link name="{p}_x"/>
  <link name="{p}_y"/>
  <link name="{p}_heading"/>
  <joint name="{p}_joint_x" type="prismatic">
    <parent link="{root}"/><child link="{p}_x"/><axis xyz="1 0 0"/>
    <limit lower="{lo}" upper="{t}" effort="100" velocity="1"/>
  </joint>
  <joint name="{p}_joint_y" type="prismatic">
    <parent link="{p}_x"/><child link="{p}_y"/><axis xyz="0 1 0"/>
    <limit lower="{lo}" upper="{t}" effort="100" velocity="1"/>
  </joint>
  <joint name="{p}_joint_heading" type="revolute">
    <parent link="{p}_y"/><child link="{p}_heading"/><axis xyz="0 0 1"/>
    <limit lower="{hlo}" upper="{h}" effort="100" velocity="1"/>
  </joint>
  <joint name="{p}_mount" type="fixed">
    <parent link="{p}_heading"/><child link="{arm_root}"/><origin xyz="0 0 {z}" rpy="0 0 0"/>
  </joint>"#,
        lo = -t,
        hlo = -h,
    );
    Ok(format!("{}{base}{}", &arm_urdf[..end], &arm_urdf[end..]))
}
