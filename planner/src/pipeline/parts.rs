//! The parts of a stacking cell where they rest, for the collision worlds and the exported
//! scene (its places are fixed bodies among [`Cell::bodies`]; a Hanoi cell's discs are in
//! `world.rs` and `scene.rs`).

use motion::world::{Obstacle, WorldError};
use nalgebra::{Isometry3, Translation3, Vector3};

use super::world::CONTACT_GAP;
use crate::cell::{Cell, PartShape};
use crate::export::{matrix4, round9, DiscPose, Event, EventKind, Geometry, SceneDisc};

/// The obstacle of a geometry.
fn obstacle(
    name: String,
    pose: Isometry3<f64>,
    geometry: &Geometry,
) -> Result<Obstacle, WorldError> {
    Ok(match *geometry {
        Geometry::Box { size } => Obstacle::cuboid(
            name,
            pose,
            Vector3::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
        ),
        Geometry::Cylinder {
            radius,
            height,
            inner_radius: None,
        } => Obstacle::cylinder(name, pose, height / 2.0, radius),
        Geometry::Cylinder {
            radius,
            height,
            inner_radius: Some(inner),
        } => Obstacle::ring(name, pose, height / 2.0, inner, radius)?,
    })
}

/// Part `part`'s shape (1-based), centred on its centre, as the scene and the world take it
/// (the collision world's part is [`CONTACT_GAP`] thinner, top and bottom).
pub(crate) fn part_geometry(cell: &Cell, part: usize) -> Geometry {
    let q = &cell.parts[part - 1];
    let [dx, dy, dz] = q.dimensions;
    match q.shape {
        PartShape::Ring => Geometry::Cylinder {
            radius: dx / 2.0,
            height: dz,
            inner_radius: Some(cell.ring_hole(part) / 2.0),
        },
        PartShape::Cylinder => Geometry::Cylinder {
            radius: dx / 2.0,
            height: dz,
            inner_radius: None,
        },
        PartShape::Cube | PartShape::Box => Geometry::Box { size: [dx, dy, dz] },
    }
}

/// The pose of part `part` resting on `place` on top of `below` (1-based).
pub(crate) fn part_pose(cell: &Cell, place: usize, below: &[usize], part: usize) -> Isometry3<f64> {
    Isometry3::from_parts(
        cell.part_center(place, below, part).coords.into(),
        cell.part_rotation(place),
    )
}

/// The collision body of part `part` resting on `place` on top of `below`, named after the
/// part.
pub(crate) fn part_obstacle(
    cell: &Cell,
    place: usize,
    below: &[usize],
    part: usize,
) -> Result<Obstacle, WorldError> {
    part_obstacle_at(cell, part_pose(cell, place, below, part), part)
}

/// The collision body of part `part` held at `grasp` (the TCP at its centre) over `place`: as
/// it rests there, the place's turn about the vertical.
pub(crate) fn carried_part_obstacle(
    cell: &Cell,
    place: usize,
    grasp: &Isometry3<f64>,
    part: usize,
) -> Result<Obstacle, WorldError> {
    let pose = Isometry3::from_parts(grasp.translation, cell.part_rotation(place));
    part_obstacle_at(cell, pose, part)
}

/// The collision body of part `part` at `pose`, [`CONTACT_GAP`] thinner top and bottom.
fn part_obstacle_at(
    cell: &Cell,
    pose: Isometry3<f64>,
    part: usize,
) -> Result<Obstacle, WorldError> {
    let geometry = match part_geometry(cell, part) {
        Geometry::Box { size } => Geometry::Box {
            size: [size[0], size[1], size[2] - 2.0 * CONTACT_GAP],
        },
        Geometry::Cylinder {
            radius,
            height,
            inner_radius,
        } => Geometry::Cylinder {
            radius,
            height: height - 2.0 * CONTACT_GAP,
            inner_radius,
        },
    };
    obstacle(cell.part_name(part), pose, &geometry)
}

/// Every part where it rests at the start, place by place, bottom first.
pub(crate) fn initial_part_obstacles(cell: &Cell) -> Result<Vec<Obstacle>, WorldError> {
    let mut out = Vec::new();
    for (i, stack) in cell.initial_stacks().iter().enumerate() {
        for (level, &part) in stack.iter().enumerate() {
            out.push(part_obstacle(cell, i + 1, &stack[..level], part)?);
        }
    }
    Ok(out)
}

/// A stacking cell's parts over time for the scene: resting where the events leave them (on
/// top of what was on the place then), carried by tool0 from each pick to its place.
pub(crate) fn scene_parts(
    cell: &Cell,
    robot: &robots::Robot,
    events: &[Event],
    cycle_time: f64,
) -> Vec<SceneDisc> {
    let n = cell.parts.len();
    let mut stacks = cell.initial_stacks();
    // per part: its resting pose, and since when
    let mut rest: Vec<Isometry3<f64>> = vec![Isometry3::identity(); n];
    for (i, stack) in stacks.iter().enumerate() {
        for (level, &part) in stack.iter().enumerate() {
            rest[part - 1] = part_pose(cell, i + 1, &stack[..level], part);
        }
    }
    let mut since = vec![0.0; n];
    let mut poses: Vec<Vec<DiscPose>> = vec![Vec::new(); n];
    // the part in the TCP frame is the same at every place: its rotation is the grasp's
    let in_tcp = cell.place_rotation(1).inverse() * cell.part_rotation(1);
    let carried =
        matrix4(&(robot.tool.tcp * Isometry3::from_parts(Translation3::identity(), in_tcp)));
    for e in events {
        let (k, place) = (e.disc - 1, usize::from(e.bar));
        let on = &mut stacks[place - 1];
        let resting = matches!(e.kind, EventKind::Pick);
        poses[k].push(DiscPose {
            from: round9(since[k]),
            to: round9(e.time),
            attached_to: (!resting).then(|| "tool0".into()),
            pose: if resting { matrix4(&rest[k]) } else { carried },
        });
        if resting {
            on.retain(|&p| p != e.disc);
        } else {
            rest[k] = part_pose(cell, place, on, e.disc);
            on.push(e.disc);
        }
        since[k] = e.time;
    }
    poses
        .into_iter()
        .enumerate()
        .map(|(k, mut p)| {
            p.push(DiscPose {
                from: round9(since[k]),
                to: round9(cycle_time),
                attached_to: None,
                pose: matrix4(&rest[k]),
            });
            SceneDisc {
                name: cell.part_name(k + 1),
                disc: k + 1,
                geometry: part_geometry(cell, k + 1),
                poses: p,
            }
        })
        .collect()
}
