//! The collision world, motion checks, Cartesian lines and the planner in a Hanoi cell around
//! the Agilus.

#[path = "../benches/cell.rs"]
mod cell;

use cell::*;
use motion::planner::{plan_path, PlanOptions, PlanStatus};
use motion::world::{Obstacle, WorldError};
use nalgebra::{Isometry3, Point3, Vector3};

#[test]
fn fixture_states_are_free_and_pick_is_threaded_on_the_bar() {
    let (_robot, world, carry) = transfer_world();
    assert_eq!(world.in_collision(&carry), None);
    let (robot, world) = stacked_world(3);
    // Grasping the top disc (disc 1 at level 2): the gripper is around bar 1 and the disc.
    let pick = ik(&robot, &tcp_at(1, grasp_z(2)), &HOME);
    let mut w = world.clone();
    w.attach_obstacle("disc 1", &pick).unwrap();
    // The picked disc rests on the next one until lifted.
    w.allow("disc 1", "disc 2").unwrap();
    assert_eq!(
        w.in_collision(&pick),
        None,
        "{:?}",
        w.closest_pairs(&pick, 0.006)
    );
    // The hole is around the bar: the carried disc clears bar 1 by hole − bar radius.
    let d = w
        .closest_pairs(&pick, 1.0)
        .unwrap()
        .into_iter()
        .find(|r| r.body_a == "disc 1" && r.body_b == "bar 1")
        .unwrap();
    let expected = DISC_HOLE * (std::f64::consts::PI / 16.0).cos() - BAR_RADIUS;
    assert!(
        (d.distance - expected).abs() < 1e-6,
        "{} vs {expected}",
        d.distance
    );
}

#[test]
fn carried_disc_lifted_too_little_hits_its_bar() {
    let (robot, world) = stacked_world(1);
    let pick = ik(&robot, &tcp_at(1, grasp_z(0)), &HOME);
    let mut w = world.clone();
    w.attach_obstacle("disc 1", &pick).unwrap();
    // Lifted by less than the bar's height: moving sideways drags the disc through the bar.
    let low = ik(&robot, &tcp_at(1, grasp_z(0) + 0.05), &pick);
    let low_goal = ik(&robot, &tcp_at(2, grasp_z(0) + 0.05 + 0.06), &low);
    let check = w.check_motion(&low, &low_goal, 0.002).unwrap();
    let c = check.collision.expect("collides");
    assert_eq!(
        (c.contact.a.as_str(), c.contact.b.as_str()),
        ("disc 1", "bar 1")
    );
    assert!(c.fraction > 0.0 && c.fraction < 0.5, "{}", c.fraction);
    // Lifted clear of the bar top (plus clearance), the same sideways move is free.
    let high = ik(&robot, &tcp_at(1, BAR_HEIGHT + 0.03), &pick);
    let high_goal = ik(&robot, &tcp_at(2, BAR_HEIGHT + 0.09), &high);
    let check = w.check_motion(&high, &high_goal, 0.002).unwrap();
    assert!(check.is_free(), "{:?}", check.collision);
}

#[test]
fn narrow_passage_a_coarse_check_misses() {
    let (robot, mut world) = base_world();
    let q0 = ik(&robot, &tcp_at(1, 0.25), &HOME);
    let q1 = ik(&robot, &tcp_at(3, 0.25), &q0);
    let mid: [f64; 6] = std::array::from_fn(|j| 0.5 * (q0[j] + q1[j]));
    // A 3 mm cube where the tip of one finger passes half way, and nowhere near else.
    let tool0 = robot.tool0_pose(&mid);
    let finger = robot.tool.gripper.shapes(0.1)[1];
    let tip = tool0 * finger.pose * Point3::new(0.0, 0.0, 0.0);
    world
        .add_obstacle(Obstacle::cuboid(
            "splinter",
            Isometry3::translation(tip.x, tip.y, tip.z),
            Vector3::repeat(0.0015),
        ))
        .unwrap();
    // A coarse check (8 states) finds nothing …
    for k in 0..8 {
        let t = (k as f64 + 0.5) / 8.0 * 0.999;
        let q: [f64; 6] = std::array::from_fn(|j| q0[j] + t * (q1[j] - q0[j]));
        assert!(world.is_free(&q), "coarse state {k}");
    }
    // … but the motion is not free.
    let check = world.check_motion(&q0, &q1, 0.002).unwrap();
    let c = check.collision.expect("the splinter is hit");
    assert_eq!(c.contact.b, "splinter");
    assert!(check.states_checked > 8);
}

#[test]
fn detour_transfer_is_planned_and_every_segment_is_free() {
    let (_robot, world, start, goal) = detour_world();
    assert!(!world.check_motion(&start, &goal, 0.002).unwrap().is_free());
    for seed in 0..5 {
        let planned = plan_path(
            &world,
            &start,
            &goal,
            &PlanOptions {
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            planned.status,
            PlanStatus::Solved,
            "seed {seed}: {:?}",
            planned.stats
        );
        assert_eq!(planned.path.first(), Some(&start));
        assert_eq!(planned.path.last(), Some(&goal));
        for w in planned.path.windows(2) {
            assert!(world.check_motion(&w[0], &w[1], 0.002).unwrap().is_free());
        }
        assert!(planned.stats.collision_checks > 0 && planned.stats.nodes > 2);
    }
}

#[test]
fn same_seed_same_path() {
    let (_robot, world, start, goal) = detour_world();
    let o = PlanOptions {
        seed: 7,
        ..Default::default()
    };
    let a = plan_path(&world, &start, &goal, &o).unwrap();
    let b = plan_path(&world, &start, &goal, &o).unwrap();
    assert_eq!(a.path, b.path);
    assert_eq!(a.stats.collision_checks, b.stats.collision_checks);
    let c = plan_path(&world, &start, &goal, &PlanOptions { seed: 8, ..o }).unwrap();
    assert_ne!(a.path, c.path);
}

#[test]
fn direct_connection_first() {
    let (robot, world) = base_world();
    let q0 = ik(&robot, &tcp_at(1, 0.3), &HOME);
    let q1 = ik(&robot, &tcp_at(3, 0.3), &q0);
    let planned = plan_path(&world, &q0, &q1, &PlanOptions::default()).unwrap();
    assert_eq!(planned.status, PlanStatus::Direct);
    assert_eq!(planned.path, vec![q0, q1]);
}

#[test]
fn start_or_goal_in_collision_names_the_bodies() {
    let (robot, world) = stacked_world(2);
    // The finger tips pushed into the table around the stack; the gripper body meets the bar.
    let bad = ik(&robot, &tcp_at(1, 0.005), &HOME);
    let good = ik(&robot, &tcp_at(2, 0.3), &HOME);
    match plan_path(&world, &bad, &good, &PlanOptions::default()) {
        Err(WorldError::StartInCollision {
            a,
            b,
            distance,
            clearance,
        }) => {
            assert!(a.starts_with("finger") || a == "gripper_body", "{a}");
            assert!(b == "table" || b == "bar 1", "{b}");
            assert!(distance < clearance);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        plan_path(&world, &good, &bad, &PlanOptions::default()),
        Err(WorldError::GoalInCollision { .. })
    ));
    let mut nan = good;
    nan[2] = f64::NAN;
    assert!(matches!(
        plan_path(&world, &nan, &good, &PlanOptions::default()),
        Err(WorldError::NonFiniteJoint { joint: 2, .. })
    ));
}

#[test]
fn bad_obstacles_are_named() {
    let (_robot, mut world) = base_world();
    let e = world
        .add_obstacle(Obstacle::cylinder(
            "bar 4",
            Isometry3::identity(),
            0.05,
            -0.01,
        ))
        .unwrap_err();
    assert_eq!(
        e,
        WorldError::InvalidSize {
            body: "bar 4".into(),
            what: "cylinder radius",
            value: -0.01
        }
    );
    let mut pose = Isometry3::translation(0.5, 0.0, 0.1);
    pose.translation.vector.y = f64::NAN;
    assert_eq!(
        world
            .add_obstacle(Obstacle::cuboid("crate", pose, Vector3::repeat(0.1)))
            .unwrap_err(),
        WorldError::NonFinitePose {
            body: "crate".into()
        }
    );
    assert!(matches!(
        Obstacle::ring("disc 9", Isometry3::identity(), 0.01, 0.05, 0.04),
        Err(WorldError::InvalidRing { .. })
    ));
    // A disc wider than the gap between two bars.
    let wide = Obstacle::ring(
        "disc 9",
        Isometry3::translation(BAR_X, BAR_Y[0], 0.01),
        0.01,
        DISC_HOLE,
        0.25,
    )
    .unwrap();
    match world.add_obstacle(wide) {
        Err(WorldError::ObstaclesOverlap { a, b, depth }) => {
            assert_eq!(a, "disc 9");
            assert!(b == "bar 2" || b == "table", "{b}");
            assert!(depth > 0.0);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn attach_and_detach_keep_the_pose() {
    let (robot, mut world) = stacked_world(1);
    let pick = ik(&robot, &tcp_at(1, grasp_z(0)), &HOME);
    let before = world.clone();
    world.attach_obstacle("disc 1", &pick).unwrap();
    assert_eq!(world.attached(), Some("disc 1"));
    assert!(world.is_allowed("disc 1", "finger_pos_x"));
    world.detach_to_world(&pick).unwrap();
    assert_eq!(world.attached(), None);
    let lift = ik(&robot, &tcp_at(1, 0.3), &pick);
    // The disc is back where it was: same distances as before.
    let a = world.closest_pairs(&lift, 0.5).unwrap();
    let b = before.closest_pairs(&lift, 0.5).unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.body_a, &x.body_b), (&y.body_a, &y.body_b));
        assert!((x.distance - y.distance).abs() < 1e-9);
    }
}
