//! The exported scene: the cell's bodies, the discs' poses over time, the tool.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use robots::{Primitive, Robot};

use crate::cell::{BodyShape, Cell};
use crate::export::{matrix4, DiscPose, Event, EventKind, Geometry, Scene, SceneDisc, SceneObject};

/// A body's shape as the scene writes it.
fn geometry(shape: BodyShape) -> Geometry {
    match shape {
        BodyShape::Box { size } => Geometry::Box { size },
        BodyShape::Cylinder { radius, height } => Geometry::Cylinder {
            radius,
            height,
            inner_radius: None,
        },
        BodyShape::Ring {
            inner_radius,
            radius,
            height,
        } => Geometry::Cylinder {
            radius,
            height,
            inner_radius: Some(inner_radius),
        },
    }
}

pub(crate) fn primitive_geometry(p: &Primitive) -> Option<Geometry> {
    match *p {
        Primitive::Cuboid { half_extents } => Some(Geometry::Box {
            size: [
                2.0 * half_extents.x,
                2.0 * half_extents.y,
                2.0 * half_extents.z,
            ],
        }),
        Primitive::Cylinder {
            half_height,
            radius,
        } => Some(Geometry::Cylinder {
            radius,
            height: 2.0 * half_height,
            inner_radius: None,
        }),
        _ => None,
    }
}

/// The cell's fixed bodies ([`Cell::bodies`]) as scene objects.
pub(crate) fn static_scene(cell: &Cell) -> Vec<SceneObject> {
    cell.bodies()
        .into_iter()
        .map(|b| SceneObject {
            name: b.name,
            geometry: geometry(b.shape),
            pose: matrix4(&b.pose),
        })
        .collect()
}

pub(crate) fn build_scene(cell: &Cell, robot: &Robot, events: &[Event], cycle_time: f64) -> Scene {
    if cell.is_stacking() {
        return Scene {
            frame: "base_link".into(),
            base_pose: matrix4(&cell.robot.base_pose.to_isometry()),
            static_objects: static_scene(cell),
            discs: super::parts::scene_parts(cell, robot, events, cycle_time),
            tool: tool_scene(robot, cell.widest_open()),
        };
    }
    let n = cell.discs.count;
    // where each disc rests: (bar, level); all on bar 1, disc n at the bottom
    let mut rest: Vec<(usize, usize)> = (1..=n).map(|d| (1, n - d)).collect();
    let mut since = vec![0.0; n];
    let mut poses: Vec<Vec<DiscPose>> = vec![Vec::new(); n];
    let tcp_in_disc = cell.grasp_rotation().inverse();
    let carried =
        matrix4(&(robot.tool.tcp * Isometry3::from_parts(Translation3::identity(), tcp_in_disc)));
    let mut counts = [n, 0, 0];
    let resting = |cell: &Cell, bar: usize, level: usize| {
        let c = cell.disc_center(bar, level);
        matrix4(&Isometry3::from_parts(c.into(), UnitQuaternion::identity()))
    };
    for e in events {
        let d = e.disc - 1;
        let (bar, level) = rest[d];
        match e.kind {
            EventKind::Pick => {
                poses[d].push(DiscPose {
                    from: crate::export::round9(since[d]),
                    to: crate::export::round9(e.time),
                    attached_to: None,
                    pose: resting(cell, bar, level),
                });
                counts[bar - 1] -= 1;
            }
            EventKind::Place => {
                poses[d].push(DiscPose {
                    from: crate::export::round9(since[d]),
                    to: crate::export::round9(e.time),
                    attached_to: Some("tool0".into()),
                    pose: carried,
                });
                let b = usize::from(e.bar);
                rest[d] = (b, counts[b - 1]);
                counts[b - 1] += 1;
            }
        }
        since[d] = e.time;
    }
    for d in 0..n {
        let (bar, level) = rest[d];
        poses[d].push(DiscPose {
            from: crate::export::round9(since[d]),
            to: crate::export::round9(cycle_time),
            attached_to: None,
            pose: resting(cell, bar, level),
        });
    }
    let discs = poses
        .into_iter()
        .enumerate()
        .map(|(i, poses)| SceneDisc {
            name: format!("disc_{}", i + 1),
            disc: i + 1,
            geometry: geometry(cell.disc_shape(i + 1)),
            poses,
        })
        .collect();
    let opening = if n > 0 { cell.open_opening(n) } else { 0.0 };
    let tool = tool_scene(robot, opening);
    Scene {
        frame: "base_link".into(),
        base_pose: matrix4(&cell.robot.base_pose.to_isometry()),
        static_objects: static_scene(cell),
        discs,
        tool,
    }
}

/// The gripper's shapes in tool0, open `opening`.
fn tool_scene(robot: &Robot, opening: f64) -> Vec<SceneObject> {
    robot
        .tool
        .gripper
        .shapes(opening)
        .iter()
        .zip(robots::GRIPPER_PARTS)
        .filter_map(|(s, name)| {
            primitive_geometry(&s.primitive).map(|geometry| SceneObject {
                name: name.into(),
                geometry,
                pose: matrix4(&s.pose),
            })
        })
        .collect()
}
