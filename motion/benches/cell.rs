//! A Hanoi-like cell around the Agilus for tests and benches: a table, three bars and discs
//! with holes threaded on them. Shared by `tests/` (via `#[path]`) and `benches/`.
#![allow(dead_code)]

use motion::world::{CollisionWorld, Joints, Obstacle, WorldOptions};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use robots::Robot;

/// Cell dimensions \[m\].
pub const BAR_X: f64 = 0.55;
/// y of bars 1..=3 \[m\].
pub const BAR_Y: [f64; 3] = [-0.2, 0.0, 0.2];
/// Bar radius and height above the table \[m\].
pub const BAR_RADIUS: f64 = 0.008;
/// Bar height \[m\].
pub const BAR_HEIGHT: f64 = 0.10;
/// Disc thickness \[m\].
pub const DISC_THICKNESS: f64 = 0.025;
/// Disc hole radius \[m\].
pub const DISC_HOLE: f64 = 0.016;
/// TCP below the top face of a grasped disc \[m\].
pub const GRASP_DEPTH: f64 = 0.004;

/// Outer radius of disc `k` (1 = smallest) \[m\].
pub fn disc_radius(k: usize) -> f64 {
    0.018 + 0.0035 * k as f64
}

/// Tool pointing down (tool0 z along −z of the base), the fingers closing along the base y
/// axis so that the wide gripper body stays clear of the forearm.
pub fn down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2)
}

/// TCP pose above bar `bar` (1..=3) at height `z` \[m\].
pub fn tcp_at(bar: usize, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(BAR_X, BAR_Y[bar - 1], z), down())
}

/// Height of the TCP when grasping a disc at `level` (0 = on the base) \[m\].
pub fn grasp_z(level: usize) -> f64 {
    (level + 1) as f64 * DISC_THICKNESS - GRASP_DEPTH
}

/// A comfortable reference configuration (elbow up, wrist down).
pub const HOME: Joints = [0.0, -1.9, 1.7, 0.0, 1.2, 0.0];

/// The IK solution closest to `near`.
pub fn ik(robot: &Robot, tcp: &Isometry3<f64>, near: &Joints) -> Joints {
    robot
        .inverse_near(tcp, near)
        .solutions
        .first()
        .map(|s| s.joints)
        .expect("pose reachable")
}

/// The disc obstacle `k` threaded on `bar` at `level`.
pub fn disc(k: usize, bar: usize, level: usize) -> Obstacle {
    let z = level as f64 * DISC_THICKNESS + DISC_THICKNESS / 2.0;
    Obstacle::ring(
        format!("disc {k}"),
        Isometry3::translation(BAR_X, BAR_Y[bar - 1], z),
        DISC_THICKNESS / 2.0,
        DISC_HOLE,
        disc_radius(k),
    )
    .expect("valid disc")
}

/// The Agilus with the default tool, and a world with the table and the three bars;
/// the gripper fully open (0.1 m, wider than the largest disc).
pub fn base_world() -> (Robot, CollisionWorld) {
    let robot = Robot::agilus();
    let mut world =
        CollisionWorld::new(&robot, 0.1, WorldOptions::default()).expect("agilus world");
    world
        .add_obstacle(Obstacle::cuboid(
            "table",
            Isometry3::translation(0.3, 0.0, -0.02),
            Vector3::new(0.6, 0.6, 0.02),
        ))
        .expect("table");
    world.allow("base_link", "table").expect("names");
    // The enclosing box of link_4 reaches past the A5 axis, so the gripper body at the flange
    // comes within 2–8 mm of it for any wrist bend of a top-down grasp: keep 1 mm there.
    world
        .set_clearance("link_4", "gripper_body", 0.001)
        .expect("names");
    for (i, y) in BAR_Y.iter().enumerate() {
        world
            .add_obstacle(Obstacle::cylinder(
                format!("bar {}", i + 1),
                Isometry3::translation(BAR_X, *y, BAR_HEIGHT / 2.0),
                BAR_HEIGHT / 2.0,
                BAR_RADIUS,
            ))
            .expect("bar");
    }
    (robot, world)
}

/// The cell with discs `1..=n` stacked on bar 1 (largest at the bottom).
pub fn stacked_world(n: usize) -> (Robot, CollisionWorld) {
    let (robot, mut world) = base_world();
    for k in (1..=n).rev() {
        world.add_obstacle(disc(k, 1, n - k)).expect("disc");
    }
    (robot, world)
}

/// The Hanoi state of the benches: discs 2..=8 split over the bars, disc 1 carried above
/// bar 2, lifted clear. Returns the configuration carrying it.
pub fn transfer_world() -> (Robot, CollisionWorld, Joints) {
    let (robot, mut world) = base_world();
    for (k, bar, level) in [
        (8, 1, 0),
        (7, 1, 1),
        (4, 1, 2),
        (6, 3, 0),
        (5, 3, 1),
        (3, 3, 2),
        (2, 3, 3),
    ] {
        world.add_obstacle(disc(k, bar, level)).expect("disc");
    }
    world.add_obstacle(disc(1, 2, 0)).expect("disc");
    let pick = ik(&robot, &tcp_at(2, grasp_z(0)), &HOME);
    world.attach_obstacle("disc 1", &pick).expect("attach");
    let carry = ik(&robot, &tcp_at(2, BAR_HEIGHT + 0.08), &pick);
    (robot, world, carry)
}

/// A transfer that needs a detour: disc 1 carried from just above bar 1 to just above bar 2
/// with a wall between the bars taller than both. Returns (world, start, goal).
pub fn detour_world() -> (Robot, CollisionWorld, Joints, Joints) {
    let (robot, mut world) = base_world();
    world.add_obstacle(disc(1, 1, 0)).expect("disc");
    let pick = ik(&robot, &tcp_at(1, grasp_z(0)), &HOME);
    world.attach_obstacle("disc 1", &pick).expect("attach");
    world
        .add_obstacle(Obstacle::cuboid(
            "wall",
            Isometry3::translation(BAR_X, -0.1, 0.11),
            Vector3::new(0.08, 0.01, 0.11),
        ))
        .expect("wall");
    let start = ik(&robot, &tcp_at(1, BAR_HEIGHT + 0.03), &pick);
    let goal = ik(&robot, &tcp_at(2, BAR_HEIGHT + 0.03), &start);
    (robot, world, start, goal)
}

/// A point as an array, for messages.
pub fn p(v: &Point3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}
