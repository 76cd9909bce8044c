//! The robot description checked against itself: every bad sidecar value named, with its joint
//! or field, and the OPW model checked against the URDF chain.

use robots::{Robot, RobotError, AGILUS_SIDECAR, AGILUS_URDF};

/// The built-in sidecar with one substring replaced.
fn sidecar_with(from: &str, to: &str) -> String {
    assert!(AGILUS_SIDECAR.contains(from), "{from}");
    AGILUS_SIDECAR.replacen(from, to, 1)
}

fn load(sidecar: &str) -> Result<Robot, RobotError> {
    Robot::from_strs(AGILUS_URDF, "a.urdf", sidecar, "a.toml")
}

#[test]
fn opw_parameters_that_disagree_with_the_urdf_are_refused() {
    let e = load(&sidecar_with("c2 = 0.455", "c2 = 0.6")).unwrap_err();
    assert!(
        matches!(e, RobotError::OpwMismatch { by_m, .. } if by_m > 0.1),
        "{e}"
    );
    assert!(
        e.to_string().contains("disagree with the URDF chain"),
        "{e}"
    );
    let e = load(&sidecar_with(
        "sign_corrections = [-1, 1, 1, -1, 1, -1]",
        "sign_corrections = [1, 1, 1, -1, 1, -1]",
    ))
    .unwrap_err();
    assert!(matches!(e, RobotError::OpwMismatch { .. }), "{e}");
    // Within 1e-9 m they agree: the built-in one loads.
    assert!(load(AGILUS_SIDECAR).is_ok());
}

#[test]
fn bad_sidecar_values_name_the_field_and_the_joint() {
    let limits = "[limits]\n";
    let cases = [
        (
            sidecar_with(limits, "[limits]\nmax_velocity = [1, 1, nan, 1, 1, 1]\n"),
            "joint A3 (`a3`): max_velocity = NaN is invalid",
        ),
        (
            sidecar_with(limits, "[limits]\nmax_velocity = [1, 1, 1, 1e-9, 1, 1]\n"),
            "joint A4 (`a4`): max_velocity = 1e-9 is invalid: expected 1e-2 … 50 rad/s",
        ),
        (
            sidecar_with(limits, "[limits]\nmax_jerk = [1, 1, 1, 1, 1, 1e300]\n"),
            "joint A6 (`a6`): max_jerk = 1e300",
        ),
        (
            sidecar_with(limits, "[limits]\nupper = [1, 1, 1, 1, 1, 1e308]\n"),
            "joint A6 (`a6`): upper = 1e308",
        ),
        (
            sidecar_with(
                "acceleration_per_velocity = 2.0",
                "acceleration_per_velocity = 1e-12",
            ),
            "limits.acceleration_per_velocity` = 1e-12",
        ),
        (
            sidecar_with("type = \"cuboid\"", "type = \"mesh\""),
            "links[0].shapes[0].type` = \"mesh\" is invalid",
        ),
        (
            sidecar_with(
                "half_extents = [0.168, 0.109, 0.089]",
                "half_extents = [0.168, 1e-9, 0.089]",
            ),
            "links[0].shapes[0].half_extents` = 1e-9",
        ),
        (
            sidecar_with(
                "xyz = [-0.058, 0.0, 0.0841]",
                "xyz = [-0.058, 1e308, 0.0841]",
            ),
            "links[0].shapes[0].xyz[1]` = 1e308",
        ),
        (
            sidecar_with("xyz = [0.0, 0.0, 0.11]", "xyz = [0.0, 0.0, 1e9]"),
            "tool.xyz[2]` = 1e9",
        ),
        (
            sidecar_with("finger_length = 0.105", "finger_length = 1e-9"),
            "tool.gripper.finger_length` = 1e-9",
        ),
        (
            sidecar_with("half_extents = [0.168, 0.109, 0.089]\n", "\n"),
            "links[0].shapes[0].half_extents` is missing",
        ),
    ];
    for (sidecar, needle) in cases {
        let e = load(&sidecar).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}\n(wanted {needle})");
        assert!(
            !e.contains("NaN is invalid") || needle.contains("NaN"),
            "{e}"
        );
    }
}

#[test]
fn the_urdf_limits_are_named_by_joint() {
    let urdf = AGILUS_URDF.replacen("velocity=\"6.283185307179586\"", "velocity=\"NaN\"", 1);
    let e = load_urdf(&urdf).unwrap_err().to_string();
    assert!(e.contains("joint `a1`: limit velocity is NaN"), "{e}");
}

fn load_urdf(urdf: &str) -> Result<Robot, RobotError> {
    Robot::from_strs(urdf, "a.urdf", AGILUS_SIDECAR, "a.toml")
}
