//! The validation stage: every sample against the joint limits, the speed zones and the
//! collision model.

use kinematics::Joints;
use motion::zone::SpeedZone;
use robots::Robot;

use super::world::collision_world;
use super::{LimitQuantity, PlanError};
use crate::cell::Cell;
use crate::export::{Event, EventKind, LimitMargin, Sample, ZoneSpeed};

/// Checks every sample against the position, velocity, acceleration and jerk limits; the jerk
/// twice: as reported by the timing, and as the finite difference of the accelerations between
/// consecutive samples (what a controller replaying the samples sees). Returns the worst margin.
pub(crate) fn validate_limits(robot: &Robot, points: &[Sample]) -> Result<LimitMargin, PlanError> {
    let l = &robot.limits;
    let names = robot.chain.joint_names();
    let mut worst = LimitMargin {
        quantity: "velocity".into(),
        joint: names[0].clone(),
        margin: 1.0,
        time: 0.0,
    };
    let tol = 1e-6;
    for (k, p) in points.iter().enumerate() {
        let next = points.get(k + 1).filter(|n| n.time > p.time);
        for (i, name) in names.iter().enumerate().take(6) {
            let q = p.positions[i];
            let range = l.upper[i] - l.lower[i];
            let fd = next.map_or(0.0, |n| {
                (n.accelerations[i] - p.accelerations[i]) / (n.time - p.time)
            });
            let rate = |quantity: LimitQuantity, value: f64, limit: f64| {
                (quantity, 1.0 - value.abs() / limit, value, limit)
            };
            let checks = [
                (
                    LimitQuantity::Position,
                    (q - l.lower[i]).min(l.upper[i] - q) / range,
                    q,
                    if q < l.lower[i] {
                        l.lower[i]
                    } else {
                        l.upper[i]
                    },
                ),
                rate(LimitQuantity::Velocity, p.velocities[i], l.max_velocity[i]),
                rate(
                    LimitQuantity::Acceleration,
                    p.accelerations[i],
                    l.max_acceleration[i],
                ),
                rate(LimitQuantity::Jerk, p.jerks[i], l.max_jerk[i]),
                rate(LimitQuantity::JerkBetweenSamples, fd, l.max_jerk[i]),
            ];
            for (quantity, margin, value, limit) in checks {
                if margin < -tol {
                    return Err(PlanError::LimitExceeded {
                        quantity,
                        joint: name.clone(),
                        time: p.time,
                        value,
                        limit,
                    });
                }
                if margin < worst.margin {
                    worst = LimitMargin {
                        quantity: quantity.to_string(),
                        joint: name.clone(),
                        margin,
                        time: p.time,
                    };
                }
            }
        }
    }
    Ok(worst)
}

/// Checks every sample whose TCP lies in a reduced-speed zone against the zone's speed (the
/// TCP's speed from the Jacobian and the sample's joint velocities), and returns per zone the
/// highest speed inside and the time spent inside.
pub(crate) fn validate_zones(
    robot: &Robot,
    zones: &[SpeedZone],
    points: &[Sample],
    period: f64,
) -> Result<Vec<ZoneSpeed>, PlanError> {
    let mut out: Vec<ZoneSpeed> = zones
        .iter()
        .map(|z| ZoneSpeed {
            zone: z.name.clone(),
            max_speed: z.max_speed,
            peak_speed: 0.0,
            time_inside: 0.0,
        })
        .collect();
    if zones.is_empty() {
        return Ok(out);
    }
    let mut jac = nalgebra::Matrix6xX::zeros(robot.chain.dof());
    for p in points {
        let (tcp, v) = motion::zone::tcp_motion(robot, &p.positions, &p.velocities, &mut jac);
        let speed = v.norm();
        for (zone, report) in zones.iter().zip(&mut out) {
            if !zone.contains(&tcp) {
                continue;
            }
            if speed > zone.max_speed * (1.0 + 1e-6) {
                return Err(PlanError::ZoneSpeedExceeded {
                    zone: zone.name.clone(),
                    time: p.time,
                    speed,
                    limit: zone.max_speed,
                });
            }
            report.peak_speed = report.peak_speed.max(speed);
            report.time_inside += period;
        }
    }
    Ok(out)
}

/// The final check: the straight joint-space motion between every pair of consecutive samples,
/// with the carried disc attached between its pick and its place; and the least distance
/// between the robot (links, gripper) and anything else, every 25th sample.
///
/// Soundness: pair by pair, along each stretch of samples the world stays the same on
/// (`CollisionWorld::certify_path`), every state between samples is proven free, either by a
/// margin measured at an earlier sample (no point of a body moves more than the displacement
/// bound of the joints' total variation since that sample; for a self pair only the joints
/// between its bodies) or, near contacts where margins are too small for that (the disc on the
/// bar, pick and place), by a swept proof: the hull of each part's poses over the next samples,
/// grown by the bound on how far the motion between samples strays from straight chords, is
/// separated from the other body. Both are stronger than any finite-resolution check. Where
/// neither proves a pair, the sample pair is checked by `check_motion` at `check_resolution`,
/// which never lets a point move more than the resolution between checked states.
pub(crate) fn validate_collisions(
    cell: &Cell,
    robot: &Robot,
    points: &[Sample],
    events: &[Event],
) -> Result<(crate::export::LeastClearance, usize), PlanError> {
    let mut world = collision_world(cell, robot)?;
    let resolution = cell.motion.check_resolution;
    let mut least = crate::export::LeastClearance {
        distance: f64::INFINITY,
        body_a: String::new(),
        body_b: String::new(),
        time: 0.0,
    };
    let mut checks = 0;
    let mut next_event = 0;
    let mut certificates = motion::world::PairCertificates::default();
    let positions: Vec<Joints> = points.iter().map(|p| p.positions).collect();
    // The current stretch of samples the world stays the same along: `start..=end`.
    let (mut start, mut end) = (0, 0);
    for (k, p) in points.iter().enumerate() {
        let mut changed = k == 0;
        while next_event < events.len() && events[next_event].time <= p.time + 1e-9 {
            let e = &events[next_event];
            match e.kind {
                EventKind::Pick => world.attach_obstacle(&cell.part_name(e.disc), &p.positions)?,
                EventKind::Place => {
                    world.detach_to_world(&p.positions)?;
                }
            }
            next_event += 1;
            changed = true;
        }
        if changed {
            certificates.clear();
            start = k;
            end = match events.get(next_event) {
                Some(e) => (k + 1..points.len())
                    .find(|&j| e.time <= points[j].time + 1e-9)
                    .unwrap_or(points.len() - 1),
                None => points.len() - 1,
            };
        }
        // check_motion checks both ends: the state alone only for the last sample
        if k + 1 == points.len() {
            if let Some(c) = world.in_collision(&p.positions) {
                return Err(PlanError::Collision {
                    a: c.a,
                    b: c.b,
                    time: p.time,
                });
            }
        } else {
            // Each certificate attempt counts as a check, as each state of `check_motion` does.
            checks += 1;
            if !world.certify_path(&mut certificates, &positions[start..=end], k - start)? {
                // Near a contact: the 1 mm check of the segment.
                let c = world.check_motion(&p.positions, &points[k + 1].positions, resolution)?;
                checks += c.states_checked;
                if let Some(c) = c.collision {
                    return Err(PlanError::Collision {
                        a: c.contact.a,
                        b: c.contact.b,
                        time: p.time + c.fraction * (points[k + 1].time - p.time),
                    });
                }
            }
        }
        // the least distance on a 100 ms grid (the motion checks above cover every sample)
        if k % 25 != 0 {
            continue;
        }
        // the robot's clearance: the carried disc is set down onto its support, so its pairs
        // are checked (above) but not counted here
        // (the first of `closest_pairs` that does not name the carried disc)
        let closest =
            world.closest_excluding(&p.positions, least.distance.min(0.1), world.attached())?;
        if let Some(d) = closest {
            if d.distance < least.distance {
                least = crate::export::LeastClearance {
                    distance: d.distance,
                    body_a: d.body_a,
                    body_b: d.body_b,
                    time: p.time,
                };
            }
        }
    }
    Ok((least, checks))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::*;

    #[test]
    fn validation_finds_a_small_box_put_on_the_planned_path() {
        let cell = Cell::default();
        let robot = robot_for(&cell).unwrap();
        let out = plan(&cell, &PlanOptions::default()).unwrap().output;
        // The planned trajectory itself validates, with the summary's least clearance.
        let (least, _) = validate_collisions(&cell, &robot, &out.points, &out.events).unwrap();
        assert_eq!(Some(least), out.summary.least_clearance);
        // A 6 mm cube at the TCP halfway through the first carry (the disc in the gripper),
        // and one 5 mm beside the path of a link far from any near contact.
        let t = 0.5 * (out.events[0].time + out.events[1].time);
        let k = out.points.iter().position(|p| p.time >= t).unwrap();
        let tcp = robot.tcp_pose(&out.points[k].positions).translation.vector;
        let mut frames = Vec::new();
        robot.chain.frames(&out.points[k].positions, &mut frames);
        let elbow = frames[3].translation.vector;
        for (name, at) in [("on the tcp", tcp), ("at the elbow", elbow)] {
            let mut blocked = cell.clone();
            blocked.obstacles.push(crate::cell::Fixture {
                name: "intruder".into(),
                center: [at.x, at.y, at.z],
                size: [0.006; 3],
            });
            match validate_collisions(&blocked, &robot, &out.points, &out.events) {
                Err(PlanError::Collision { a, b, time }) => {
                    assert!(a == "intruder" || b == "intruder", "{name}: {a}, {b}");
                    assert!(time <= out.points[k].time + 1e-9, "{name}: at {time} s");
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn validation_finds_the_tcp_too_fast_in_a_speed_zone_and_every_timing_keeps_it() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let period = cell.motion.sample_period;
        let with = |cell: &Cell, timing| {
            let options = PlanOptions {
                timing,
                ..PlanOptions::default()
            };
            plan(cell, &options).unwrap().output
        };
        // A box around the TCP halfway through the blended first carry 1 -> 2, where it moves
        // fast (and where the optimised timing's raised carry passes too).
        let out = with(&cell, TimingMode::Blended);
        let t = 0.5 * (out.events[0].time + out.events[1].time);
        let k = out.points.iter().position(|p| p.time >= t).unwrap();
        let tcp = robot.tcp_pose(&out.points[k].positions).translation.vector;
        let mut zoned = cell.clone();
        zoned.speed_zones.push(crate::cell::SpeedZoneSpec {
            name: "window".into(),
            center: [tcp.x, tcp.y, tcp.z],
            size: [0.1; 3],
            max_speed: 0.2,
        });
        let zones: Vec<SpeedZone> = zoned.speed_zones.iter().map(|z| z.to_zone()).collect();
        match validate_zones(&robot, &zones, &out.points, period) {
            Err(PlanError::ZoneSpeedExceeded {
                zone, speed, limit, ..
            }) => {
                assert_eq!(zone, "window");
                assert!(speed > limit && limit == 0.2, "{speed} {limit}");
            }
            other => panic!("{other:?}"),
        }
        // Planned with the zone, in every timing: slower, and within the zone's speed; the
        // optimised timing's raised pieces slowed down too, faster than blended still.
        let mut zoned_cycles = Vec::new();
        for timing in [
            TimingMode::Blended,
            TimingMode::Stops,
            TimingMode::Optimised,
        ] {
            let fast = with(&cell, timing).summary;
            let slow = with(&zoned, timing);
            zoned_cycles.push(slow.summary.cycle_time);
            let raised = slow
                .summary
                .pieces
                .iter()
                .filter(|p| p.timing == "blended, lines raised")
                .count();
            eprintln!(
                "{timing:?}: {:.3} s, {raised} pieces raised",
                slow.summary.cycle_time
            );
            assert_eq!(raised > 0, timing == TimingMode::Optimised, "{timing:?}");
            let z = &slow.summary.speed_zones[0];
            assert!(
                z.time_inside > 0.2 && z.peak_speed <= 0.2,
                "{timing:?}: {z:?}"
            );
            assert!(
                slow.summary.cycle_time > fast.cycle_time + 0.5,
                "{timing:?}"
            );
            let again = validate_zones(&robot, &zones, &slow.points, period).unwrap();
            assert_eq!(&again[0], z);
        }
        assert!(
            zoned_cycles[2] < zoned_cycles[0] - 0.1,
            "optimised {} s, blended {} s",
            zoned_cycles[2],
            zoned_cycles[0]
        );
    }
}
