//! End-to-end tests of `tamp ik`.

mod kin_support;

use kin_support::{nums, tamp};

#[test]
fn every_solution_reproduces_the_pose() {
    let (code, out, err) = tamp(&["ik", "--pose", "500,-100,300,30,170,-10", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sols = v["solutions"].as_array().unwrap();
    assert!(sols.len() >= 2, "{out}");
    let robot = robots::Robot::agilus().with_tool(robots::Tool::flange());
    let target = kinematics::pose::from_kuka_xyzabc([500.0, -100.0, 300.0, 30.0, 170.0, -10.0]);
    let mut configs = std::collections::BTreeSet::new();
    for s in sols {
        let q = nums(&s["joints"]);
        let q = [q[0], q[1], q[2], q[3], q[4], q[5]];
        let p = robot.tcp_pose(&q);
        assert!((p.translation.vector - target.translation.vector).norm() < 1e-9);
        assert!(p.rotation.angle_to(&target.rotation) < 1e-9);
        assert!(s["error_m"].as_f64().unwrap() < 1e-9);
        configs.insert((s["status"].as_u64().unwrap(), s["turn"].as_u64().unwrap()));
    }
    assert_eq!(
        configs.len(),
        sols.len(),
        "Status and Turn tell the solutions apart"
    );
}

#[test]
fn near_sorts_and_m_rad_switches_units() {
    let (code, out, _) = tamp(&[
        "ik",
        "--pose",
        "0.5,0,0.3,0,3.141592653589793,0",
        "--m-rad",
        "--near",
        "0,-0.9,2.08,3.14,-0.39,3.14",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let first = nums(&v["solutions"][0]["joints"]);
    assert!(
        (first[3] - std::f64::consts::PI).abs() < 1e-6
            && (first[5] - std::f64::consts::PI).abs() < 1e-6,
        "{first:?}"
    );
    let (_, text, _) = tamp(&["ik", "--pose", "500,0,300,0,180,0"]);
    assert!(
        text.contains("solutions") && text.contains("S 'B010'"),
        "{text}"
    );
}

#[test]
fn unreachable_poses_print_an_empty_list_and_why() {
    let (code, out, _) = tamp(&["ik", "--pose", "1500,0,300,0,180,0", "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["solutions"].as_array().unwrap().is_empty());
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.contains("out of reach by") && reason.contains("mm"),
        "{reason}"
    );
    // Reachable by the arm, not within the limits: tool pointing up right under the base.
    let (code, out, _) = tamp(&["ik", "--pose", "-100,0,-50,0,0,0"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("no solution"), "{out}");
}

#[test]
fn bad_poses_exit_2() {
    for args in [
        vec!["ik", "--pose", "1,2,3"],
        vec!["ik", "--pose", "1,2,3,4,5,nan"],
        vec!["ik", "--pose", "1,2,3,4,5,6", "--near", "1,2"],
    ] {
        let (code, _, err) = tamp(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.starts_with("error:"), "{err}");
    }
}

#[test]
fn a_robot_without_opw_parameters_uses_numeric_ik() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::write(&urdf, robots::AGILUS_URDF).unwrap();
    std::fs::write(
        dir.path().join("arm.toml"),
        "base_link = \"base_link\"\ntip_link = \"tool0\"\n",
    )
    .unwrap();
    let (code, out, err) = tamp(&[
        "ik",
        "--pose",
        "500,-100,300,30,170,-10",
        "--json",
        "--robot",
        urdf.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 1);
    assert!(sols[0]["status"].is_null());
    assert!(sols[0]["error_m"].as_f64().unwrap() < 1e-9);
}
