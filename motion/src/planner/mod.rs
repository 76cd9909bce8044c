//! Collision-free joint paths: the direct connection first, else bidirectional RRT-Connect
//! (seeded) followed by shortcutting.
//!
//! Distances in joint space are measured as the displacement bound of the world
//! ([`CollisionWorld::displacement_bound`], metres): how far any point of the robot can move,
//! so that one step size means the same thing for the base axis and the wrist.

mod rrt;

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::world::{CollisionWorld, Joints, WorldError};

/// Options of [`plan_path`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// Seed of every random choice (same seed, same path).
    pub seed: u64,
    /// Budget: tree extensions before giving up.
    pub max_iterations: usize,
    /// Longest tree edge, as the displacement bound of any robot point \[m\].
    pub step: f64,
    /// Motion-check resolution \[m\] (see [`CollisionWorld::check_motion`]).
    pub resolution: f64,
    /// Random shortcut attempts after a path is found.
    pub shortcut_iterations: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            seed: 0,
            max_iterations: 5000,
            step: 0.3,
            resolution: 0.002,
            shortcut_iterations: 20,
        }
    }
}

/// How planning ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlanStatus {
    /// The straight joint-space motion is free.
    Direct,
    /// RRT-Connect found a path (then shortcut).
    Solved,
    /// No path within `max_iterations`.
    NoPathWithinBudget,
}

/// Figures of a planning run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanStats {
    /// States checked for collision.
    pub collision_checks: usize,
    /// Nodes in both trees.
    pub nodes: usize,
    /// Tree extensions made.
    pub iterations: usize,
    /// Waypoints before shortcutting.
    pub waypoints_before_shortcut: usize,
    /// Wall-clock time \[s\].
    pub time: f64,
    /// Path length as the sum of displacement bounds of its segments \[m\].
    pub length: f64,
}

/// The result of [`plan_path`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedPath {
    /// How planning ended.
    pub status: PlanStatus,
    /// Waypoints from start to goal (empty unless solved); consecutive waypoints are joined by
    /// straight joint-space motions checked with the options' resolution.
    pub path: Vec<Joints>,
    /// Figures.
    pub stats: PlanStats,
}

impl PlannedPath {
    /// Whether a path was found.
    pub fn is_solved(&self) -> bool {
        matches!(self.status, PlanStatus::Direct | PlanStatus::Solved)
    }
}

fn validate(options: &PlanOptions) -> Result<(), WorldError> {
    for (option, value) in [("step", options.step), ("resolution", options.resolution)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(WorldError::InvalidOption {
                option,
                value,
                expected: "finite and > 0 [m]",
            });
        }
    }
    Ok(())
}

fn in_collision_error(world: &CollisionWorld, q: &Joints, start: bool) -> Result<(), WorldError> {
    if world.is_free(q) {
        return Ok(());
    }
    let contact = world.in_collision(q).unwrap_or(crate::world::Contact {
        a: String::new(),
        b: String::new(),
    });
    let report = world
        .closest_pairs(q, f64::INFINITY)?
        .into_iter()
        .find(|r| r.body_a == contact.a && r.body_b == contact.b);
    let (distance, clearance) = report
        .map_or((f64::NAN, world.clearance(&contact.a, &contact.b)), |r| {
            (r.distance, r.clearance)
        });
    let (a, b) = (contact.a, contact.b);
    Err(if start {
        WorldError::StartInCollision {
            a,
            b,
            distance,
            clearance,
        }
    } else {
        WorldError::GoalInCollision {
            a,
            b,
            distance,
            clearance,
        }
    })
}

/// Plans a collision-free joint path from `start` to `goal`.
///
/// # Errors
/// Non-finite joints or joints outside the limits, bad options, and a start or goal in
/// collision ([`WorldError::StartInCollision`] / [`WorldError::GoalInCollision`] name the two
/// bodies, their distance and clearance). Running out of budget is not an error: the status
/// says so.
///
/// See the example of the [`world`](crate::world) module.
pub fn plan_path(
    world: &CollisionWorld,
    start: &Joints,
    goal: &Joints,
    options: &PlanOptions,
) -> Result<PlannedPath, WorldError> {
    let clock = Instant::now();
    validate(options)?;
    world.check_limits(start)?;
    world.check_limits(goal)?;
    in_collision_error(world, start, true)?;
    in_collision_error(world, goal, false)?;
    let mut stats = PlanStats {
        collision_checks: 2,
        ..PlanStats::default()
    };
    if world.motion_free(
        start,
        goal,
        options.resolution,
        false,
        &mut stats.collision_checks,
    ) {
        stats.time = clock.elapsed().as_secs_f64();
        stats.length = world.displacement_bound(start, goal);
        stats.waypoints_before_shortcut = 2;
        stats.nodes = 2;
        return Ok(PlannedPath {
            status: PlanStatus::Direct,
            path: vec![*start, *goal],
            stats,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let found = rrt::connect(world, start, goal, options, &mut rng, &mut stats);
    let status = match found {
        Some(mut path) => {
            stats.waypoints_before_shortcut = path.len();
            shortcut(
                world,
                &mut path,
                options,
                &mut rng,
                &mut stats.collision_checks,
            );
            stats.length = length(world, &path);
            stats.time = clock.elapsed().as_secs_f64();
            return Ok(PlannedPath {
                status: PlanStatus::Solved,
                path,
                stats,
            });
        }
        None => PlanStatus::NoPathWithinBudget,
    };
    stats.time = clock.elapsed().as_secs_f64();
    Ok(PlannedPath {
        status,
        path: Vec::new(),
        stats,
    })
}

/// Sum of the displacement bounds of the segments of a path \[m\].
pub fn length(world: &CollisionWorld, path: &[Joints]) -> f64 {
    path.windows(2)
        .map(|w| world.displacement_bound(&w[0], &w[1]))
        .sum()
}

fn lerp(a: &Joints, b: &Joints, t: f64) -> Joints {
    std::array::from_fn(|j| a[j] + t * (b[j] - a[j]))
}

/// Random shortcuts between points on two segments, then a greedy pass that drops every
/// waypoint whose neighbours see each other.
fn shortcut(
    world: &CollisionWorld,
    path: &mut Vec<Joints>,
    options: &PlanOptions,
    rng: &mut ChaCha8Rng,
    checks: &mut usize,
) {
    let res = options.resolution;
    for _ in 0..options.shortcut_iterations {
        if path.len() < 3 {
            break;
        }
        let n = path.len() - 1; // segments
        let i = rng.gen_range(0..n);
        let j = rng.gen_range(0..n);
        let (i, j) = (i.min(j), i.max(j));
        if i == j {
            continue;
        }
        let a = lerp(&path[i], &path[i + 1], rng.gen::<f64>());
        let b = lerp(&path[j], &path[j + 1], rng.gen::<f64>());
        // Only a shorter detour is worth its collision checks.
        let old = world.displacement_bound(&a, &path[i + 1])
            + length(world, &path[i + 1..=j])
            + world.displacement_bound(&path[j], &b);
        if world.displacement_bound(&a, &b) < old - 1e-9
            && world.motion_free(&a, &b, res, true, checks)
        {
            let mut next = path[..=i].to_vec();
            next.push(a);
            next.push(b);
            next.extend_from_slice(&path[j + 1..]);
            next.dedup();
            *path = next;
        }
    }
    let mut i = 0;
    while i + 2 < path.len() {
        if world.motion_free(&path[i], &path[i + 2], res, false, checks) {
            path.remove(i + 1);
        } else {
            i += 1;
        }
    }
}
