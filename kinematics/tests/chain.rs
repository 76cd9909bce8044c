//! Chain loading, forward kinematics and the Jacobian.

use kinematics::{Chain, KinematicsError, Opw};
use nalgebra::Vector3;

const AGILUS: &str = include_str!("../../robots/src/agilus/agilus.urdf");

fn agilus() -> Chain {
    Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap()
}

#[test]
fn frames_are_in_chain_order_and_match_the_tip() {
    let c = agilus();
    assert_eq!(c.dof(), 6);
    assert_eq!(c.frame_names().len(), 9);
    let q = [0.2, -1.0, 0.7, 0.3, -0.4, 2.0];
    let mut f = Vec::new();
    c.frames(&q, &mut f);
    assert_eq!(f.len(), 9);
    let tip = c.forward(&q);
    assert!((f[8].translation.vector - tip.translation.vector).norm() < 1e-14);
    assert!(f[8].rotation.angle_to(&tip.rotation) < 1e-14);
    // link_1 sits 0.4 m above the base whatever A1.
    assert!((f[1].translation.vector - Vector3::new(0.0, 0.0, 0.4)).norm() < 1e-15);
    // At zero: tool0 at (0.980, 0, 0.435), its z axis along base +x.
    let z = c.forward(&[0.0; 6]);
    assert!((z.translation.vector - Vector3::new(0.98, 0.0, 0.435)).norm() < 1e-15);
    assert!((z.rotation * Vector3::z() - Vector3::x()).norm() < 1e-15);
}

#[test]
fn chain_and_opw_forward_agree() {
    let c = agilus();
    let opw = Opw::kuka_kr6_r900_sixx();
    let mut s = 0.37f64;
    for _ in 0..200 {
        let mut q = [0.0; 6];
        for (i, v) in q.iter_mut().enumerate() {
            s = (s * 9301.0 + 49297.0) % 233280.0;
            let u = s / 233280.0;
            *v = opw.lower[i] + u * (opw.upper[i] - opw.lower[i]);
        }
        let a = c.forward(&q);
        let b = opw.forward(&q);
        assert!(
            (a.translation.vector - b.translation.vector).norm() < 1e-14,
            "{q:?}"
        );
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12, "{q:?}");
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let c = agilus();
    let q = [0.4, -1.3, 1.2, -0.6, 0.9, 0.2];
    let j = c.jacobian(&q);
    let p0 = c.forward(&q);
    let h = 1e-6;
    for k in 0..6 {
        let mut qp = q;
        qp[k] += h;
        let p1 = c.forward(&qp);
        let v = (p1.translation.vector - p0.translation.vector) / h;
        let w = (p1.rotation * p0.rotation.inverse()).scaled_axis() / h;
        for r in 0..3 {
            assert!((j[(r, k)] - v[r]).abs() < 1e-5, "linear {r} {k}");
            assert!((j[(r + 3, k)] - w[r]).abs() < 1e-5, "angular {r} {k}");
        }
    }
}

#[test]
fn prismatic_and_general_axes() {
    let urdf = r#"<robot name="r">
      <link name="a"/><link name="b"/><link name="c"/>
      <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/><axis xyz="1 1 0"/>
        <limit lower="-1" upper="1" velocity="1" effort="0"/></joint>
      <joint name="turn" type="continuous"><parent link="b"/><child link="c"/>
        <origin xyz="0.3 0 0"/><axis xyz="0 1 1"/></joint>
    </robot>"#;
    let c = Chain::from_urdf_str(urdf, "a", "c").unwrap();
    assert_eq!(c.dof(), 2);
    assert!(c.upper_limits()[1].is_infinite());
    let q = [0.3, 0.8];
    // The general axis turns as nalgebra's axis-angle rotation does.
    let c2 = Chain::from_urdf_str(urdf, "b", "c").unwrap();
    let axis = nalgebra::Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0));
    let expected = nalgebra::UnitQuaternion::from_axis_angle(&axis, 0.8);
    let got = c2.forward(&[0.8]);
    assert!(got.rotation.angle_to(&expected) < 1e-14);
    assert!((got.translation.vector - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
    let j = c.jacobian(&q);
    let p0 = c.forward(&q);
    for k in 0..2 {
        let mut qp = q;
        qp[k] += 1e-7;
        let p1 = c.forward(&qp);
        let v = (p1.translation.vector - p0.translation.vector) / 1e-7;
        for r in 0..3 {
            assert!((j[(r, k)] - v[r]).abs() < 1e-5);
        }
    }
}

#[test]
fn bad_urdfs_get_clear_errors() {
    assert!(matches!(
        Chain::from_urdf_str("<robot", "a", "b"),
        Err(KinematicsError::MalformedUrdf { .. })
    ));
    let e = Chain::from_urdf_str(AGILUS, "base_link", "link_9").unwrap_err();
    assert!(
        matches!(e, KinematicsError::UnknownLink { ref link, .. } if link == "link_9"),
        "{e}"
    );
    let e = Chain::from_urdf_str(AGILUS, "link_3", "link_1").unwrap_err();
    assert!(matches!(e, KinematicsError::NotSerial { .. }), "{e}");
    let mimic = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="0"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="0"/><mimic joint="j1"/></joint></robot>"#;
    let e = Chain::from_urdf_str(mimic, "a", "c").unwrap_err();
    assert!(
        matches!(e, KinematicsError::MimicJoint { ref joint, .. } if joint == "j2"),
        "{e}"
    );
    let looped = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="fixed"><parent link="a"/><child link="c"/></joint>
      <joint name="j3" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let e = Chain::from_urdf_str(looped, "a", "c").unwrap_err();
    assert!(
        matches!(e, KinematicsError::Loop { ref link, .. } if link == "c"),
        "{e}"
    );
    let c = agilus();
    assert!(matches!(
        c.try_forward(&[0.0; 5]),
        Err(KinematicsError::WrongDof {
            expected: 6,
            got: 5
        })
    ));
    assert!(matches!(
        c.try_forward(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]),
        Err(KinematicsError::NonFiniteJoint { index: 1, .. })
    ));
    assert!(matches!(
        c.check_joints(&[0.0, 0.0, 3.0, 0.0, 0.0, 0.0]),
        Err(KinematicsError::OutsideLimits { index: 2, .. })
    ));
}

/// The Agilus URDF with one substring replaced (the first occurrence).
fn agilus_with(from: &str, to: &str) -> String {
    assert!(AGILUS.contains(from), "{from}");
    AGILUS.replacen(from, to, 1)
}

#[test]
fn a_urdf_checked_against_itself_names_the_joint_and_the_fault() {
    let a1_limit = r#"<limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="6.283185307179586" effort="0"/>"#;
    let cases: Vec<(String, &str)> = vec![
        // NaN speed: named as NaN, not as an infinite limit.
        (
            agilus_with(
                a1_limit,
                r#"<limit lower="-2.9" upper="2.9" velocity="NaN" effort="0"/>"#,
            ),
            "joint `a1`: limit velocity is NaN",
        ),
        (agilus_with(a1_limit, ""), "joint `a1` has no `<limit>` tag"),
        (
            agilus_with(
                a1_limit,
                r#"<limit lower="-2.9" upper="2.9" velocity="0" effort="1"/>"#,
            ),
            "joint `a1`: limit velocity = 0 is out of range",
        ),
        (
            agilus_with(
                a1_limit,
                r#"<limit lower="-1e9" upper="2.9" velocity="1" effort="1"/>"#,
            ),
            "joint `a1`: limit lower = -1e9 is out of range",
        ),
        (
            agilus_with(
                a1_limit,
                r#"<limit lower="1" upper="1" velocity="1" effort="1"/>"#,
            ),
            "joint `a1`: lower limit 1 is not below upper limit 1",
        ),
        (
            agilus_with(r#"<origin xyz="0 0 0.400""#, r#"<origin xyz="0 0 1e308""#),
            "joint `a1`: origin xyz z = 1e308 is out of range",
        ),
        (
            agilus_with(r#"<origin xyz="0 0 0.400""#, r#"<origin xyz="0 0 inf""#),
            "joint `a1`: origin xyz z is inf",
        ),
        (
            agilus_with(r#"<joint name="a2""#, r#"<joint name="a1""#),
            "2 joints named `a1`",
        ),
        (
            agilus_with(
                r#"<link name="link_1"/>"#,
                r#"<link name="link_1"/><link name="link_1"/>"#,
            ),
            "2 links named `link_1`",
        ),
    ];
    for (urdf, needle) in cases {
        let e = Chain::from_urdf_str(&urdf, "base_link", "tool0").unwrap_err();
        assert!(e.to_string().contains(needle), "{e} (wanted {needle})");
    }
    // A cycle off the chain: two extra links that are each other's parent.
    let cycle = AGILUS.replacen(
        "</robot>",
        r#"<link name="x"/><link name="y"/>
        <joint name="jx" type="fixed"><parent link="y"/><child link="x"/></joint>
        <joint name="jy" type="fixed"><parent link="x"/><child link="y"/></joint></robot>"#,
        1,
    );
    let e = Chain::from_urdf_str(&cycle, "base_link", "tool0").unwrap_err();
    assert!(matches!(e, KinematicsError::Cycle { .. }), "{e}");
}
