//! Retimes a joint path within the robot's limits, checked as sampled — what `tamp retime`
//! does with a list of waypoints.
//!
//! ```sh
//! cargo run -p tamp-planner --example 03_retime_path
//! ```

use motion::sample::Timed as _;
use motion::timing::{retime_checked, JointPath, OptimalOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = robots::Robot::agilus();
    let waypoints = vec![
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.5, -0.4, 0.6, 0.2, 0.3, -0.2],
        [1.0, -0.8, 1.2, 0.4, 0.6, -0.4],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ];
    let options = OptimalOptions {
        period: 0.004, // the KUKA RSI cycle
        ..OptimalOptions::default()
    };
    let timed = retime_checked(&JointPath::new(waypoints.clone()), &robot.limits, &options)?;
    let report = &timed.validation;
    println!(
        "{} waypoints: {:.3} s, {} samples, velocity margin {:.3}, acceleration margin {:.3}",
        waypoints.len(),
        timed.trajectory.duration(),
        timed.samples.len(),
        report.velocity.margin,
        report.acceleration.margin
    );
    // the samples keep every limit, also by finite differences (1 % of the limit)
    assert!(report.passes(0.01), "{report:?}");
    assert_eq!(report.samples, timed.samples.len());
    // the path ends at rest where it started, on the sampling grid
    let last = timed.samples.last().ok_or("no samples")?;
    assert!(last.positions.iter().all(|q| q.abs() < 1e-9), "{last:?}");
    assert!(last.velocities.iter().all(|v| v.abs() < 1e-9), "{last:?}");
    assert!((last.time / options.period - (last.time / options.period).round()).abs() < 1e-6);
    Ok(())
}
