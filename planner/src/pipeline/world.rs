//! The collision worlds of a cell: for validation (no clearances) and for planning.

use nalgebra::{Isometry3, Vector3};
use robots::Robot;

use super::PlanError;
use crate::cell::{Cell, DiscShape};

/// Gap left between stacked discs, and between a disc and what it stands on, in the collision
/// model only: resting contact is not a collision \[m\].
pub(crate) const CONTACT_GAP: f64 = 1e-4;

/// The collision world of the cell at the start: robot, gripper (open for the largest disc),
/// table, bars, and every disc on bar 1.
pub fn collision_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    let n = cell.discs.count;
    let mut world = fixed_world(cell, robot)?;
    for d in 1..=n {
        world.add_obstacle(disc_obstacle(cell, d, 1, n - d)?)?;
    }
    Ok(world)
}

/// The robot with its open gripper and the cell's fixed bodies: table, bars and fixtures, no
/// discs, no clearances. [`collision_world`] adds the discs; `reach` measures clearance in it.
pub(crate) fn fixed_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    use motion::world::{CollisionWorld, Obstacle, WorldOptions};
    let mut world = CollisionWorld::new(
        robot,
        cell.open_opening(cell.discs.count.max(1)),
        WorldOptions {
            default_clearance: 0.0,
        },
    )?;
    let t = &cell.table;
    world.add_obstacle(Obstacle::cuboid(
        "table",
        Isometry3::translation(t.center[0], t.center[1], t.top - t.size[2] / 2.0),
        Vector3::new(t.size[0] / 2.0, t.size[1] / 2.0, t.size[2] / 2.0),
    ))?;
    for (i, b) in cell.bars.iter().enumerate() {
        world.add_obstacle(Obstacle::cylinder(
            format!("bar_{}", i + 1),
            Isometry3::translation(b.position[0], b.position[1], b.position[2] + b.height / 2.0),
            b.height / 2.0,
            b.radius,
        ))?;
    }
    for (index, f) in cell.obstacles.iter().enumerate() {
        if world.body_names().iter().any(|n| *n == f.name) {
            return Err(crate::cell::CellError::ObstacleName {
                index,
                name: f.name.clone(),
                why: format!(
                    "a body of the robot ({}) has that name: expected another",
                    robot.name
                ),
            }
            .into());
        }
        world.add_obstacle(Obstacle::cuboid(
            f.name.clone(),
            Isometry3::translation(f.center[0], f.center[1], f.center[2]),
            Vector3::new(f.size[0] / 2.0, f.size[1] / 2.0, f.size[2] / 2.0),
        ))?;
    }
    Ok(world)
}

pub(crate) fn disc_obstacle(
    cell: &Cell,
    disc: usize,
    bar: usize,
    level: usize,
) -> Result<motion::world::Obstacle, PlanError> {
    use motion::world::Obstacle;
    let c = cell.disc_center(bar, level);
    let pose = Isometry3::translation(c.x, c.y, c.z);
    let half = cell.discs.thickness / 2.0 - CONTACT_GAP;
    let r = cell.disc_diameters()[disc - 1] / 2.0;
    Ok(match cell.discs.shape {
        DiscShape::Ring => Obstacle::ring(
            format!("disc_{disc}"),
            pose,
            half,
            cell.hole_diameter() / 2.0,
            r,
        )?,
        DiscShape::Cube => Obstacle::cuboid(format!("disc_{disc}"), pose, Vector3::new(r, r, half)),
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
    let statics: Vec<&String> = names
        .iter()
        .filter(|n| {
            *n == "table"
                || n.starts_with("bar_")
                || n.starts_with("disc_")
                || cell.obstacles.iter().any(|f| &f.name == *n)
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
