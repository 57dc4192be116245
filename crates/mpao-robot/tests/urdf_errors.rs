//! URDF import: non-Panda chains and malformed input.

use mpao_robot::{JointKind, KinematicsData, RobotError, SerialChain};

const TWO_LINK: &str = r#"<robot name="planar">
  <link name="base"/><link name="a"/><link name="b"/><link name="tool"/><link name="side"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="2 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="b"/><child link="tool"/><origin xyz="0 0 -0.1" rpy="0 0 0"/></joint>
  <joint name="branch" type="fixed"><parent link="a"/><child link="side"/><origin xyz="0 1 0" rpy="0 0 0"/></joint>
</robot>"#;

#[test]
fn revolute_prismatic_fixed_chain_has_closed_form_fk() {
    let chain = SerialChain::from_urdf_str(TWO_LINK, None, "tool").unwrap();
    assert_eq!(chain.base_link, "base");
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.joints()[1].kind, JointKind::Prismatic);
    let mut data = KinematicsData::new(&chain);
    let (theta, d) = (0.7f64, 0.3);
    chain.fk_and_jacobian(&mut data, &[theta, d]);
    let p = data.tip().translation.vector;
    let r = 1.0 + d;
    assert!((p.x - r * theta.cos()).abs() < 1e-15);
    assert!((p.y - r * theta.sin()).abs() < 1e-15);
    assert!((p.z - 0.4).abs() < 1e-15);
    // dp/dθ = (−r sin θ, r cos θ, 0), dp/dd = (cos θ, sin θ, 0); ω = (0,0,1) for the revolute joint only.
    let j = data.jacobian();
    assert!((j[(0, 0)] + r * theta.sin()).abs() < 1e-15);
    assert!((j[(1, 0)] - r * theta.cos()).abs() < 1e-15);
    assert!((j[(5, 0)] - 1.0).abs() < 1e-15);
    assert!((j[(0, 1)] - theta.cos()).abs() < 1e-15);
    assert!((j[(1, 1)] - theta.sin()).abs() < 1e-15);
    assert_eq!(j[(5, 1)], 0.0);
}

#[test]
fn missing_link_lists_the_available_ones() {
    let err = SerialChain::from_urdf_str(TWO_LINK, None, "nope").unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, RobotError::LinkNotFound { .. }), "{msg}");
    assert!(msg.contains("nope") && msg.contains("tool"), "{msg}");
}

#[test]
fn tip_on_another_branch_is_no_chain() {
    let err = SerialChain::from_urdf_str(TWO_LINK, Some("side"), "tool").unwrap_err();
    assert!(matches!(err, RobotError::NoChain { .. }), "{err}");
}

#[test]
fn truncated_xml_names_the_file() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao-urdf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.urdf");
    std::fs::write(&path, &TWO_LINK[..200]).unwrap();
    let err = SerialChain::from_urdf_file(&path, None, "tool").unwrap_err();
    assert!(err.to_string().contains("broken.urdf"), "{err}");
    let missing = SerialChain::from_urdf_file(&dir.join("absent.urdf"), None, "tool").unwrap_err();
    assert!(missing.to_string().contains("absent.urdf"), "{missing}");
}

#[test]
fn inverted_limits_and_zero_axis_are_rejected_with_the_field() {
    let inverted = TWO_LINK.replace(r#"lower="0" upper="0.5""#, r#"lower="0.5" upper="0""#);
    let err = SerialChain::from_urdf_str(&inverted, None, "tool").unwrap_err();
    assert!(
        err.to_string().contains("slide") && err.to_string().contains("limit"),
        "{err}"
    );
    let zero_axis = TWO_LINK.replace(r#"axis xyz="2 0 0""#, r#"axis xyz="0 0 0""#);
    let err = SerialChain::from_urdf_str(&zero_axis, None, "tool").unwrap_err();
    assert!(err.to_string().contains("axis"), "{err}");
    let nan = TWO_LINK.replace(r#"xyz="1 0 0""#, r#"xyz="NaN 0 0""#);
    let err = SerialChain::from_urdf_str(&nan, None, "tool").unwrap_err();
    assert!(err.to_string().contains("origin.xyz"), "{err}");
}

#[test]
fn validate_config_names_the_joint() {
    let chain = SerialChain::from_urdf_str(TWO_LINK, None, "tool").unwrap();
    assert!(chain
        .validate_config(&[0.0])
        .unwrap_err()
        .to_string()
        .contains("expected 2"));
    let err = chain.validate_config(&[0.0, f64::NAN]).unwrap_err();
    assert!(err.to_string().contains("slide"), "{err}");
}
