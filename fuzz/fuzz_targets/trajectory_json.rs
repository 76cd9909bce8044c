//! `trajectory.json` as `tamp report` reads it: parse, then build the report's input for the
//! built-in robot.
#![no_main]

use std::sync::OnceLock;

static ROBOT: OnceLock<robots::Robot> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(file) = serde_json::from_str::<planner::report::TrajectoryFile>(text) {
        let robot = ROBOT.get_or_init(robots::Robot::agilus);
        let options = planner::report::ReportOptions::default();
        let _ = planner::report::from_trajectory_json(&file, robot, &options);
    }
});
