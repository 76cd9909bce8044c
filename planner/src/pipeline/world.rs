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
    }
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
    // a part keeps `carried` from everything fixed and every other part while the robot
    // carries it (an entry applies only while one of its bodies moves)
    let parts: Vec<&String> = statics
        .iter()
        .copied()
        .filter(|n| !fixed.contains(n))
        .collect();
    // set at once, in this order (one rebuild of the pair lists)
    let mut pairs: Vec<(&str, &str, f64)> = Vec::new();
    for p in &parts {
        for s in statics.iter().filter(|s| *s != p) {
            pairs.push((p, s, c.carried));
        }
    }
    for r in &robot_bodies {
        for s in &statics {
            pairs.push((r, s, c.robot));
        }
        for r2 in &robot_bodies {
            if r < r2 && !world.is_allowed(r, r2) {
                pairs.push((r, r2, c.self_collision));
            }
        }
    }
    world.set_clearances(pairs)?;
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The planning world of the thin-wall cell: a carried disc keeps `clearances.carried`
    /// from the wall, the table, the bars and the other discs; the robot keeps `robot`.
    #[test]
    fn a_carried_part_keeps_the_carried_clearance_from_everything_fixed_and_the_other_parts() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/cells/detours_thin_wall.toml"
        );
        let mut cell = Cell::load(std::path::Path::new(path)).unwrap();
        cell.clearances.carried = 0.0025;
        cell.clearances.robot = 0.0041;
        let robot = crate::pipeline::robot_for(&cell).unwrap();
        let world = planning_world(&cell, &robot).unwrap();
        for other in ["wall", "table", "bar_1", "bar_3", "disc_2", "disc_3"] {
            assert_eq!(
                world.clearance("disc_1", other),
                0.0025,
                "disc_1 and {other}"
            );
        }
        assert_eq!(world.clearance("disc_1", "disc_1"), 0.0);
        assert_eq!(world.clearance("finger_pos_x", "wall"), 0.0041);
        assert_eq!(world.clearance("finger_pos_x", "disc_2"), 0.0041);
    }
}
