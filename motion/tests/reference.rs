//! The collision world against brute-force references on random worlds: every part pair
//! without bounding volumes, and dense sampling of motions.

use motion::world::{CollisionWorld, Joints, Obstacle, WorldOptions};
use nalgebra::{Isometry3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robots::Robot;

fn random_world(robot: &Robot, rng: &mut ChaCha8Rng) -> CollisionWorld {
    let mut world =
        CollisionWorld::new(robot, rng.gen_range(0.0..0.1), WorldOptions::default()).unwrap();
    let mut added = 0;
    while added < 6 {
        let r = rng.gen_range(0.2..0.9);
        let a = rng.gen_range(-3.0..3.0f64);
        let pose = Isometry3::new(
            Vector3::new(r * a.cos(), r * a.sin(), rng.gen_range(-0.1..0.9)),
            Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ),
        );
        let name = format!("obstacle {added}");
        let s = |rng: &mut ChaCha8Rng| rng.gen_range(0.01..0.12);
        let obstacle = match rng.gen_range(0..4) {
            0 => Obstacle::cuboid(name, pose, Vector3::new(s(rng), s(rng), s(rng))),
            1 => Obstacle::cylinder(name, pose, s(rng), s(rng)),
            2 => {
                let outer = s(rng) + 0.02;
                Obstacle::ring(
                    name,
                    pose,
                    s(rng) / 2.0,
                    outer * rng.gen_range(0.2..0.8),
                    outer,
                )
                .unwrap()
            }
            _ => Obstacle::new(
                name,
                robots::Shape {
                    pose,
                    primitive: robots::Primitive::Capsule {
                        a: [0.0, 0.0, -0.05].into(),
                        b: [0.0, 0.0, 0.05].into(),
                        radius: s(rng),
                    },
                },
            ),
        };
        if world.add_obstacle(obstacle).is_ok() {
            added += 1;
        }
    }
    world
}

fn random_q(world: &CollisionWorld, rng: &mut ChaCha8Rng) -> Joints {
    let (lo, hi) = (world.lower_limits(), world.upper_limits());
    std::array::from_fn(|j| rng.gen_range(lo[j]..hi[j]))
}

#[test]
fn check_and_distance_match_brute_force_on_random_worlds() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut hits, mut total) = (0, 0);
    for _ in 0..12 {
        let world = random_world(&robot, &mut rng);
        for _ in 0..150 {
            let q = random_q(&world, &mut rng);
            let fast = world.in_collision(&q);
            let slow = world.in_collision_brute_force(&q);
            let (d, a, b) = world.distance_brute_force(&q).unwrap();
            let report = world.distance(&q).unwrap().unwrap();
            assert!(
                (report.distance - d).abs() < 1e-9,
                "{} vs {d} ({a}, {b})",
                report.distance
            );
            let c = world.clearance(&report.body_a, &report.body_b);
            if (d - c).abs() > 1e-7 {
                assert_eq!(
                    fast.is_some(),
                    slow.is_some(),
                    "{q:?}: {fast:?} vs {slow:?}"
                );
                // With one clearance for every pair: in collision iff the minimum distance is
                // below it.
                assert_eq!(
                    fast.is_some(),
                    d < c,
                    "{q:?}: {fast:?}, distance {d} ({a}, {b})"
                );
            }
            // Witness points are on the bodies and as far apart as the distance says.
            if report.distance > 0.0 {
                let gap = (report.point_b - report.point_a).norm();
                assert!(
                    (gap - report.distance).abs() < 1e-6,
                    "{gap} vs {}",
                    report.distance
                );
            }
            hits += usize::from(fast.is_some());
            total += 1;
        }
    }
    // Both outcomes were exercised.
    assert!(
        hits > total / 10 && hits < total * 9 / 10,
        "{hits} of {total}"
    );
}

#[test]
fn motion_check_is_never_less_strict_than_dense_sampling() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut colliding, mut segments) = (0, 0);
    while segments < 60 {
        let world = random_world(&robot, &mut rng);
        for _ in 0..10 {
            let q0 = random_q(&world, &mut rng);
            let dir = random_q(&world, &mut rng);
            let q1: Joints = std::array::from_fn(|j| q0[j] + 0.3 * (dir[j] - q0[j]));
            if !world.is_free(&q0) || !world.is_free(&q1) {
                continue;
            }
            segments += 1;
            let check = world.check_motion(&q0, &q1, 0.002).unwrap();
            // Dense reference: a state every 0.25 mm of displacement bound.
            let n = (world.displacement_bound(&q0, &q1) / 0.00025).ceil() as usize;
            let dense_hit = (0..=n).any(|k| {
                let t = k as f64 / n as f64;
                let q: Joints = std::array::from_fn(|j| q0[j] + t * (q1[j] - q0[j]));
                !world.is_free(&q)
            });
            if dense_hit {
                assert!(
                    !check.is_free(),
                    "dense sampling hits, check_motion says free"
                );
            }
            if let Some(c) = &check.collision {
                assert!(world.in_collision(&c.joints).is_some());
                colliding += 1;
            }
            assert!(
                check.states_checked < n / 2 + 2,
                "{} vs dense {n}",
                check.states_checked
            );
        }
    }
    assert!(colliding > 5 && colliding < 55, "{colliding} of {segments}");
}

#[test]
fn certified_paths_are_free_under_dense_sampling() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut certified, mut refused, mut swept) = (0, 0, 0);
    for _ in 0..6 {
        let world = random_world(&robot, &mut rng);
        for _ in 0..12 {
            // A smooth path sampled like a trajectory (curving, speeding up and slowing down),
            // certified segment by segment with shared certificates, then sampled densely.
            let q0 = random_q(&world, &mut rng);
            let amplitude: Joints = std::array::from_fn(|_| rng.gen_range(-0.4..0.4));
            let wobble: Joints = std::array::from_fn(|_| rng.gen_range(-0.05..0.05));
            let at = |s: f64| -> Joints {
                std::array::from_fn(|j| {
                    q0[j]
                        + amplitude[j] * (1.0 - (std::f64::consts::PI * s).cos()) / 2.0
                        + wobble[j] * (7.0 * s).sin()
                })
            };
            let path: Vec<Joints> = (0..=60).map(|i| at(i as f64 / 60.0)).collect();
            let mut certificates = motion::world::PairCertificates::default();
            for k in 0..60 {
                if world.certify_path(&mut certificates, &path, k).unwrap() {
                    certified += 1;
                    for i in 0..=40 {
                        let t = i as f64 / 40.0;
                        let s: Joints =
                            std::array::from_fn(|j| path[k][j] + t * (path[k + 1][j] - path[k][j]));
                        assert!(world.in_collision(&s).is_none(), "certified but {s:?} hits");
                    }
                } else {
                    refused += 1;
                }
            }
            swept += certificates.swept;
        }
    }
    assert!(
        certified > 1000 && refused > 20 && swept > 20,
        "{certified} certified, {refused} refused, {swept} swept proofs"
    );
}

#[test]
fn lines_certified_by_travel_are_free_under_dense_sampling() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let (mut certified, mut only_by_travel, mut refused) = (0, 0, 0);
    let (mut measured_travel, mut measured_variation) = (0, 0);
    for _ in 0..8 {
        let world = random_world(&robot, &mut rng);
        let (mut lines, mut tries) = (0, 0);
        while lines < 10 && tries < 2000 {
            tries += 1;
            // a Cartesian line of the tool (its orientation kept) through the IK at 8 points:
            // few long segments whose joints move together, as the KRL check's lines
            let q0 = random_q(&world, &mut rng);
            let start = robot.tool0_pose(&q0) * robot.tool.tcp;
            let length = rng.gen_range(0.1..0.4);
            let dir = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize() * length;
            let mut path = vec![q0];
            for i in 1..=8 {
                let mut pose = start;
                pose.translation.vector += dir * (i as f64 / 8.0);
                let last = path[path.len() - 1];
                match robot.inverse_near(&pose, &last).solutions.first() {
                    Some(s) if (0..6).all(|j| (s.joints[j] - last[j]).abs() < 0.3) => {
                        path.push(s.joints)
                    }
                    _ => break,
                }
            }
            if path.len() < 9 || world.in_collision(&q0).is_some() {
                continue;
            }
            lines += 1;
            let mut travel = motion::world::PairCertificates::by_travel();
            let mut variation = motion::world::PairCertificates::default();
            for k in 0..8 {
                let by_travel = world.certify_path(&mut travel, &path, k).unwrap();
                let by_variation = world.certify_path(&mut variation, &path, k).unwrap();
                only_by_travel += usize::from(by_travel && !by_variation);
                if !by_travel {
                    refused += 1;
                    continue;
                }
                certified += 1;
                for i in 0..=200 {
                    let t = i as f64 / 200.0;
                    let s: Joints =
                        std::array::from_fn(|j| path[k][j] + t * (path[k + 1][j] - path[k][j]));
                    assert!(world.in_collision(&s).is_none(), "certified but {s:?} hits");
                }
            }
            measured_travel += travel.measured;
            measured_variation += variation.measured;
        }
    }
    // (the swept proofs prove what a margin does not: the verdicts seldom differ, the
    // work does; seed 34: 291 certified, 189 refused, 7,468 margins against 9,735)
    assert!(
        certified > 200 && refused > 20,
        "{certified} certified ({only_by_travel} only by travel), {refused} refused"
    );
    assert!(
        10 * measured_travel < 9 * measured_variation,
        "margins measured: {measured_travel} by travel, {measured_variation} by variation"
    );
}

#[test]
fn displacement_bound_holds_for_the_tool_and_every_frame() {
    let robot = Robot::agilus();
    let world = CollisionWorld::new(&robot, 0.1, WorldOptions::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut frames0 = Vec::new();
    let mut frames = Vec::new();
    let tips = [
        robots::Shape::new(robots::Primitive::Sphere { radius: 0.0 }).pose
            * nalgebra::Point3::new(0.05, 0.01, robot.tool.gripper.length()),
    ];
    for _ in 0..200 {
        let q0 = random_q(&world, &mut rng);
        let q1 = random_q(&world, &mut rng);
        let bound = world.displacement_bound(&q0, &q1);
        robot.frames(&q0, &mut frames0);
        let tip0 = frames0[8] * tips[0];
        for k in 1..=20 {
            let t = k as f64 / 20.0;
            let q: Joints = std::array::from_fn(|j| q0[j] + t * (q1[j] - q0[j]));
            robot.frames(&q, &mut frames);
            for (a, b) in frames0.iter().zip(&frames) {
                assert!((b.translation.vector - a.translation.vector).norm() <= t * bound + 1e-12);
            }
            assert!((frames[8] * tips[0] - tip0).norm() <= t * bound + 1e-12);
        }
    }
}

#[test]
fn distance_gradient_from_point_jacobians_matches_finite_differences() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut compared = 0;
    while compared < 40 {
        let world = random_world(&robot, &mut rng);
        let q = random_q(&world, &mut rng);
        let Some(r) = world.distance(&q).unwrap() else {
            continue;
        };
        if r.distance < 0.01 {
            continue; // penetrating or nearly touching: the gradient is not smooth there
        }
        let n = (r.point_b - r.point_a).normalize();
        let ja = world.point_jacobian(&q, r.frame_a, &r.point_a);
        let jb = r
            .frame_b
            .map(|f| world.point_jacobian(&q, f, &r.point_b))
            .unwrap_or_else(nalgebra::Matrix3x6::zeros);
        let gradient = n.transpose() * (jb - ja);
        for j in 0..6 {
            let h = 1e-6;
            let mut qp = q;
            qp[j] += h;
            let mut qm = q;
            qm[j] -= h;
            // The same pair's distance on both sides (the closest pair may switch).
            let pair = |q: &Joints| {
                world
                    .closest_pairs(q, 10.0)
                    .unwrap()
                    .into_iter()
                    .find(|x| x.body_a == r.body_a && x.body_b == r.body_b)
                    .unwrap()
                    .distance
            };
            let fd = (pair(&qp) - pair(&qm)) / (2.0 * h);
            assert!(
                (fd - gradient[j]).abs() < 1e-3 * (1.0 + fd.abs()),
                "joint {j}: {fd} vs {}",
                gradient[j]
            );
        }
        compared += 1;
    }
}

#[test]
fn certified_segments_are_free_under_dense_sampling() {
    let robot = Robot::agilus();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut certified, mut refused) = (0, 0);
    for _ in 0..6 {
        let world = random_world(&robot, &mut rng);
        for _ in 0..40 {
            // A polyline of small random steps, certified segment by segment with shared
            // certificates, then sampled densely.
            let mut q = random_q(&world, &mut rng);
            let mut total = [0.0; 6];
            let mut certificates = motion::world::PairCertificates::default();
            for _ in 0..20 {
                let step: Joints = std::array::from_fn(|_| rng.gen_range(-0.02..0.02));
                let next: Joints = std::array::from_fn(|j| q[j] + step[j]);
                let after: Joints = std::array::from_fn(|j| total[j] + step[j].abs());
                let look: Joints = std::array::from_fn(|j| total[j] + 8.0 * step[j].abs());
                let ok = world
                    .certify_segment(&mut certificates, &q, &total, &after, &look)
                    .unwrap();
                if ok {
                    certified += 1;
                    for i in 0..=50 {
                        let t = i as f64 / 50.0;
                        let s: Joints = std::array::from_fn(|j| q[j] + t * step[j]);
                        assert!(world.in_collision(&s).is_none(), "certified but {s:?} hits");
                    }
                } else {
                    refused += 1;
                }
                q = next;
                total = after;
            }
        }
    }
    assert!(
        certified > 100 && refused > 10,
        "{certified} certified, {refused} refused"
    );
}
