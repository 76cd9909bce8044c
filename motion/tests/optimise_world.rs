//! The optimiser against the real collision world: the gradient of [`WorldDistance`] against
//! finite differences, and a collision-aware transfer between two bars past a wall.

#[path = "../benches/cell.rs"]
mod cell;

use cell::*;
use motion::optimise::{
    optimise, DistanceGradient, OptimiseOptions, OptimiseStatus, SignedDistance, WorldDistance,
};
use motion::planner::{plan_path, PlanOptions, PlanStatus};
use motion::sample::{Timed, RSI_PERIOD};
use motion::timing::JointPath;
use motion::validate::validate;
use motion::world::CollisionWorld;
use motion::Joints;

/// The pairs the adapter reports at `q`, by name, with their distance beyond the clearance.
fn named(world: &CollisionWorld, q: &Joints, range: f64) -> Vec<(String, String, f64)> {
    world
        .closest_pairs(q, 1.0)
        .unwrap()
        .into_iter()
        .filter(|r| r.distance < r.clearance + range)
        .map(|r| (r.body_a, r.body_b, r.distance - r.clearance))
        .collect()
}

#[test]
fn gradient_agrees_with_finite_differences() {
    let (robot, world, start, goal) = detour_world();
    let range = 0.15;
    let adapter = WorldDistance::new(&world, range);
    let mut checked = 0;
    let mut robot_robot = 0;
    let mut kinks = 0;
    for s in [0.0, 0.3, 0.5, 0.8] {
        let q: Joints = std::array::from_fn(|j| start[j] + s * (goal[j] - start[j]));
        let mut out: Vec<DistanceGradient> = Vec::new();
        adapter.signed_distances(&q, &mut out);
        let names = named(&world, &q, range);
        assert_eq!(out.len(), names.len());
        assert!(!out.is_empty(), "nothing within {range} m at s = {s}");
        for (d, (a, b, dist)) in out.iter().zip(&names) {
            assert!((d.distance - dist).abs() < 1e-12);
            let h = 1e-6;
            for j in 0..6 {
                let at = |sign: f64| {
                    let mut p = q;
                    p[j] += sign * h;
                    world
                        .closest_pairs(&p, 1.0)
                        .unwrap()
                        .into_iter()
                        .find(|r| &r.body_a == a && &r.body_b == b)
                        .map(|r| r.distance)
                        .unwrap()
                };
                let (up, mid, down) = (at(1.0), *dist + world.clearance(a, b), at(-1.0));
                // Where another part pair takes over (e.g. around the polygonal hole of a
                // ring) the pair's distance has a kink: no derivative to compare with.
                if ((up - mid) - (mid - down)).abs() > 1e-3 * h {
                    kinks += 1;
                    continue;
                }
                // 5 mm/rad absolute: for flat-on-flat contacts (the flange face over the top
                // of a bar) the witness points lie anywhere on the common patch.
                let fd = (up - down) / (2.0 * h);
                assert!(
                    (fd - d.gradient[j]).abs() <= 5e-3 + 0.02 * fd.abs(),
                    "{a}–{b} at s = {s}, joint {}: analytic {} vs finite difference {fd}",
                    j + 1,
                    d.gradient[j]
                );
            }
            checked += 1;
            if robot.links.iter().any(|l| &l.link == b) || b.starts_with("gripper") {
                robot_robot += 1;
            }
        }
        // Not all zero: something moves the closest pair.
        assert!(out[0].gradient.iter().any(|g| g.abs() > 1e-3) || out.len() > 1);
    }
    assert!(checked >= 4, "{checked} pairs checked");
    assert!(kinks < 6 * checked, "{kinks} kinks in {checked} pairs");
    eprintln!("{checked} pairs checked, {robot_robot} between robot bodies, {kinks} kinks skipped");
}

#[test]
fn planned_transfer_past_a_wall_is_collision_free_and_within_limits() {
    let (robot, world, start, goal) = detour_world();
    let limits = robot.limits;
    // The straight move hits the wall; the planner's path goes round it.
    assert!(!world.check_motion(&start, &goal, 0.002).unwrap().is_free());
    let planned = plan_path(&world, &start, &goal, &PlanOptions::default()).unwrap();
    assert_eq!(planned.status, PlanStatus::Solved);
    let path = JointPath::new(planned.path.clone());
    // Corners cut by up to 0.05 rad, 5 mm kept beyond the world's clearances (the optimiser
    // checks 4 times per spline interval; the margin covers the motion between checks).
    let options = OptimiseOptions {
        via_tolerance: 0.05,
        clearance: 0.005,
        ..OptimiseOptions::default()
    };
    let free = |samples: &[motion::sample::Sample]| {
        samples.windows(2).all(|w| {
            world
                .check_motion(&w[0].positions, &w[1].positions, 0.002)
                .unwrap()
                .is_free()
        })
    };
    // Without the world the smooth trajectory cuts a corner into the wall.
    let blind = optimise(&path, &limits, None, &options).unwrap();
    assert!(!free(&blind.trajectory.sample(RSI_PERIOD)));
    let adapter = WorldDistance::new(&world, options.clearance + options.activation);
    let out = optimise(&path, &limits, Some(&adapter), &options).unwrap();
    eprintln!(
        "{} waypoints: status {:?}, {} solves, {} iterations, duration {:.3} s (seed {:.3} s), min distance {:?}, {:.1} ms",
        path.waypoints.len(),
        out.status,
        out.solves,
        out.iterations,
        out.trajectory.duration(),
        out.seed_duration,
        out.min_distance,
        out.solve_time * 1e3
    );
    assert_eq!(out.status, OptimiseStatus::Converged, "{out:?}");
    assert!(out.iterations >= 1);
    let samples = out.trajectory.sample(RSI_PERIOD);
    let report = validate(&samples, &limits, true, Some((&adapter, 0.0)));
    assert!(report.passes(0.01), "{report:#?}");
    assert!(report.clearance.unwrap().margin >= 0.0, "{report:#?}");
    for w in samples.windows(2) {
        let check = world
            .check_motion(&w[0].positions, &w[1].positions, 0.002)
            .unwrap();
        assert!(
            check.is_free(),
            "at {:.3} s: {:?}",
            w[0].time,
            check.collision
        );
    }
    let dev = |a: &Joints, b: &Joints| (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max);
    assert!(dev(&samples[0].positions, &start) < 1e-6);
    assert!(dev(&samples.last().unwrap().positions, &goal) < 1e-6);
}
