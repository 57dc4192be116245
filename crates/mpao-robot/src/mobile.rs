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
/// last link carries `arm_root` (the URDF's root link, or a link below it, whose own parent joint
/// is then detached); the chain from `names.root` then has the three base joints first.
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
    let arm = detach_root(arm_urdf, arm_root, &format!("{p}_detached"));
    Ok(format!("{}{base}{}", &arm[..end], &arm[end..]))
}

/// `urdf` with the joint that carries `arm_root` (when the arm's root is not the URDF's root,
/// e.g. a `world` link above it) given the new, empty child link `detached` instead, so that the
/// planar base can carry `arm_root`. The text before the first `<joint` is unchanged.
fn detach_root(urdf: &str, arm_root: &str, detached: &str) -> String {
    let carries_root = |block: &str| {
        block.split("<child").skip(1).any(|rest| {
            let tag = rest.split('>').next().unwrap_or("");
            tag.contains(&format!("\"{arm_root}\"")) || tag.contains(&format!("'{arm_root}'"))
        })
    };
    let mut out = String::with_capacity(urdf.len() + 64);
    let mut rest = urdf;
    while let Some(start) = rest.find("<joint") {
        let Some(len) = rest[start..].find("</joint>").map(|k| k + "</joint>".len()) else {
            break;
        };
        let block = &rest[start..start + len];
        out.push_str(&rest[..start]);
        if carries_root(block) {
            out.push_str(
                &block
                    .replace(&format!("\"{arm_root}\""), &format!("\"{detached}\""))
                    .replace(&format!("'{arm_root}'"), &format!("'{detached}'")),
            );
            out.push_str(&format!("\n  <link name=\"{detached}\"/>"));
        } else {
            out.push_str(block);
        }
        rest = &rest[start + len..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_continuous_joint_is_sampled_over_one_turn() {
        let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
  <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
</robot>"#;
        let chain = crate::SerialChain::from_urdf_str(urdf, None, "b").unwrap();
        let j = &chain.joints()[0];
        assert!(j.lower.is_infinite() && j.upper.is_infinite());
        assert_eq!(
            j.sampling_range(),
            -std::f64::consts::PI..=std::f64::consts::PI
        );
    }

    #[test]
    fn an_arm_whose_root_hangs_below_a_world_link_gets_the_base_in_between() {
        let urdf = r#"<robot name="r">
  <link name="world"/><link name="base_link"/><link name="l1"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
        let names = BaseNames {
            root: "mobile_world",
            prefix: "mobile",
        };
        let range = BaseRange {
            translation: 1.0,
            heading: 1.0,
            mount_height: 0.5,
        };
        let mobile = with_planar_base(urdf, "base_link", names, range).unwrap();
        let chain = crate::SerialChain::from_urdf_str(&mobile, Some("mobile_world"), "l1").unwrap();
        assert_eq!(chain.dof(), 4);
        let mut data = crate::KinematicsData::new(&chain);
        chain.forward_kinematics(&mut data, &[0.2, -0.3, 0.0, 0.0]);
        let tip = data.tip().translation.vector;
        assert!(
            (tip - nalgebra::Vector3::new(0.2, -0.3, 0.6)).norm() < 1e-12,
            "{tip}"
        );
    }
}
