//! The collision worlds of a cell: for validation (no clearances) and for planning.

use nalgebra::Vector3;
use robots::Robot;

use super::PlanError;
use crate::cell::{Body, BodyShape, Cell};

/// Gap left between stacked discs, and between a disc and what it stands on, in the collision
/// model only: resting contact is not a collision \[m\].
pub(crate) const CONTACT_GAP: f64 = 1e-4;

/// The collision world of the cell at the start: robot, gripper (open for the largest disc),
/// table, bars, and every disc on bar 1.
pub fn collision_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    let mut world = fixed_world(cell, robot)?;
    if cell.is_stacking() {
        for part in super::parts::initial_part_obstacles(cell)? {
            world.add_obstacle(part)?;
        }
        return Ok(world);
    }
    let n = cell.discs.count;
    for d in 1..=n {
        world.add_obstacle(disc_obstacle(cell, d, 1, n - d)?)?;
    }
    Ok(world)
}

/// The robot with its open gripper and the cell's fixed bodies ([`Cell::bodies`]: table, bars
/// and fixtures), no discs, no clearances. [`collision_world`] adds the discs; `reach`
/// measures clearance in it.
pub(crate) fn fixed_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    use motion::world::{CollisionWorld, WorldOptions};
    let mut world = CollisionWorld::new(
        robot,
        cell.widest_open(),
        WorldOptions {
            default_clearance: 0.0,
        },
    )?;
    for body in cell.bodies() {
        world.add_obstacle(obstacle(body, 0.0)?)?;
    }
    Ok(world)
}

/// Disc `disc` resting on `bar` at `level` as an obstacle, [`CONTACT_GAP`] thinner on each
/// face so that resting contact is not a collision.
pub(crate) fn disc_obstacle(
    cell: &Cell,
    disc: usize,
    bar: usize,
    level: usize,
) -> Result<motion::world::Obstacle, motion::world::WorldError> {
    obstacle(cell.disc_body(disc, bar, level), CONTACT_GAP)
}

/// A body as an obstacle, its height less `gap` top and bottom.
fn obstacle(body: Body, gap: f64) -> Result<motion::world::Obstacle, motion::world::WorldError> {
    use motion::world::Obstacle;
    let Body { name, shape, pose } = body;
    Ok(match shape {
        BodyShape::Box { size } => Obstacle::cuboid(
            name,
            pose,
            Vector3::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0 - gap),
        ),
        BodyShape::Cylinder { radius, height } => {
            Obstacle::cylinder(name, pose, height / 2.0 - gap, radius)
        }
        BodyShape::Ring {
            inner_radius,
            radius,
            height,
        } => Obstacle::ring(name, pose, height / 2.0 - gap, inner_radius, radius)?,
    })
}

/// The world the transfers are planned in: [`collision_world`] with the cell's clearances.
pub(crate) fn planning_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    let mut world = collision_world(cell, robot)?;
    let c = &cell.clearances;
    let names: Vec<String> = world.body_names().iter().map(|s| s.to_string()).collect();
    let fixed: Vec<String> = cell.bodies().into_iter().map(|b| b.name).collect();
    let statics: Vec<&String> = names
        .iter()
        .filter(|n| {
            fixed.contains(n) || n.starts_with("disc_") || cell.parts.iter().any(|p| &p.name == *n)
        })
        .collect();
    let robot_bodies: Vec<&String> = names.iter().filter(|n| !statics.contains(n)).collect();
    for r in &robot_bodies {
        for s in &statics {
            world.set_clearance(r, s, c.robot)?;
        }
        for r2 in &robot_bodies {
            if r < r2 && !world.is_allowed(r, r2) {
                world.set_clearance(r, r2, c.self_collision)?;
            }
        }
    }
    Ok(world)
}
