//! End-to-end tests of `tamp fk`.

mod kin_support;

use kin_support::{nums, tamp};

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = tamp(args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn mastering_pose_in_json() {
    let v = json(&["fk", "--joints", "0,-90,90,0,0,0", "--deg", "--json"]);
    let p = nums(&v["position"]);
    assert!(
        (p[0] - 0.525).abs() < 1e-12 && p[1].abs() < 1e-12 && (p[2] - 0.890).abs() < 1e-12,
        "{p:?}"
    );
    let k = nums(&v["kuka_xyzabc"]);
    assert!(
        (k[0] - 525.0).abs() < 1e-9 && (k[2] - 890.0).abs() < 1e-9 && (k[4] - 90.0).abs() < 1e-9,
        "{k:?}"
    );
    let q = nums(&v["quaternion_xyzw"]);
    assert!(
        (q[1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12
            && (q[3] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12
    );
    assert_eq!(v["status"], 6, "A5 = 0 counts as A5 <= 0");
    assert_eq!(v["turn"], 2);
}

#[test]
fn radians_by_default_and_the_tool_offset() {
    let v = json(&[
        "fk",
        "--joints",
        "0,-1.5707963267948966,1.5707963267948966,0,0,0",
        "--json",
        "--tool",
        "0,0,100",
    ]);
    let p = nums(&v["position"]);
    assert!((p[0] - 0.625).abs() < 1e-12, "{p:?}");
    let g = json(&[
        "fk",
        "--joints",
        "0,-90,90,0,0,0",
        "--deg",
        "--json",
        "--tool",
        "gripper",
    ]);
    assert!((nums(&g["position"])[0] - 0.635).abs() < 1e-12);
    let (code, out, _) = tamp(&["fk", "--joints", "0,-90,90,0,0,0", "--deg"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("X 525.000") && out.contains("S 'B110'"),
        "{out}"
    );
}

#[test]
fn bad_joints_exit_2_naming_the_problem() {
    for (args, needle) in [
        (vec!["fk", "--joints", "0,-90,190,0,0,0", "--deg"], "A3"),
        (vec!["fk", "--joints", "0,nan,0,0,0,0"], "nan"),
        (vec!["fk", "--joints", "0,inf,0,0,0,0"], "inf"),
        (vec!["fk", "--joints", "0,0,0,0,0"], "6"),
        (vec!["fk", "--joints", "0,x,0,0,0,0"], "`x`"),
        (
            vec!["fk", "--joints", "0,0,0,0,0,0", "--tool", "1,2"],
            "--tool",
        ),
    ] {
        let (code, _, err) = tamp(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.starts_with("error:") && err.contains(needle),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_robot_from_files_with_the_sidecar_beside_it_or_given() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::write(&urdf, robots::AGILUS_URDF).unwrap();
    // Without a sidecar: a clear error.
    let (code, _, err) = tamp(&[
        "fk",
        "--joints",
        "0,0,0,0,0,0",
        "--robot",
        urdf.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("arm.toml"), "{err}");
    std::fs::write(dir.path().join("arm.toml"), robots::AGILUS_SIDECAR).unwrap();
    let v = json(&[
        "fk",
        "--joints",
        "0,0,0,0,0,0",
        "--json",
        "--robot",
        urdf.to_str().unwrap(),
    ]);
    assert!((nums(&v["position"])[0] - 0.98).abs() < 1e-12);
    // An explicit sidecar that names an unknown tip link.
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        "base_link = \"base_link\"\ntip_link = \"gripper\"\n",
    )
    .unwrap();
    let (code, _, err) = tamp(&[
        "fk",
        "--joints",
        "0,0,0,0,0,0",
        "--robot",
        urdf.to_str().unwrap(),
        "--sidecar",
        other.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown link `gripper`"), "{err}");
    // A malformed URDF.
    let bad = dir.path().join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=").unwrap();
    std::fs::write(dir.path().join("bad.toml"), robots::AGILUS_SIDECAR).unwrap();
    let (code, _, err) = tamp(&[
        "fk",
        "--joints",
        "0,0,0,0,0,0",
        "--robot",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("malformed URDF") && err.contains("bad.urdf"),
        "{err}"
    );
}
