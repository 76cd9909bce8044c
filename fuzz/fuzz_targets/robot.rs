//! A robot description: URDF text, a NUL byte, sidecar TOML text. Loading checks it against
//! itself (OPW against the chain included); a loaded robot's forward kinematics and, with OPW
//! parameters, its analytic IK run once.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (urdf, sidecar) = text.split_once('\0').unwrap_or((text, ""));
    if let Ok(robot) = robots::Robot::from_strs(urdf, "fuzz.urdf", sidecar, "fuzz.toml") {
        let q = [0.1, -1.2, 1.1, 0.3, 0.5, -0.2];
        let pose = robot.tcp_pose(&q);
        if robot.opw.is_some() {
            let _ = robot.inverse(&pose);
        }
    }
});
