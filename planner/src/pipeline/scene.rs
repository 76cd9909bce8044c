//! The exported scene: the cell's bodies, the discs' poses over time, the tool.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use robots::{Primitive, Robot};

use crate::cell::{Cell, DiscShape};
use crate::export::{matrix4, DiscPose, Event, EventKind, Geometry, Scene, SceneDisc, SceneObject};

pub(crate) fn geometry_of(cell: &Cell, disc: usize) -> Geometry {
    let d = cell.disc_diameters()[disc - 1];
    let t = cell.discs.thickness;
    match cell.discs.shape {
        DiscShape::Ring => Geometry::Cylinder {
            radius: d / 2.0,
            height: t,
            inner_radius: Some(cell.hole_diameter() / 2.0),
        },
        DiscShape::Cube => Geometry::Box { size: [d, d, t] },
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

pub(crate) fn static_scene(cell: &Cell) -> Vec<SceneObject> {
    let t = &cell.table;
    let mut out = vec![SceneObject {
        name: "table".into(),
        geometry: Geometry::Box { size: t.size },
        pose: matrix4(&Isometry3::translation(
            t.center[0],
            t.center[1],
            t.top - t.size[2] / 2.0,
        )),
    }];
    out.extend(super::parts::place_scene(cell));
    let bars = if cell.is_stacking() {
        &[][..]
    } else {
        &cell.bars[..]
    };
    for (i, b) in bars.iter().enumerate() {
        out.push(SceneObject {
            name: format!("bar_{}", i + 1),
            geometry: Geometry::Cylinder {
                radius: b.radius,
                height: b.height,
                inner_radius: None,
            },
            pose: matrix4(&Isometry3::translation(
                b.position[0],
                b.position[1],
                b.position[2] + b.height / 2.0,
            )),
        });
    }
    for f in &cell.obstacles {
        out.push(SceneObject {
            name: f.name.clone(),
            geometry: Geometry::Box { size: f.size },
            pose: matrix4(&Isometry3::translation(
                f.center[0],
                f.center[1],
                f.center[2],
            )),
        });
    }
    out
}

pub(crate) fn build_scene(cell: &Cell, robot: &Robot, events: &[Event], cycle_time: f64) -> Scene {
    let discs = if cell.is_stacking() {
        super::parts::scene_parts(cell, robot, events, cycle_time)
    } else {
        scene_discs(cell, robot, events, cycle_time)
    };
    let opening = if cell.part_count() > 0 {
        cell.widest_open()
    } else {
        0.0
    };
    let tool = robot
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
        .collect();
    Scene {
        frame: "base_link".into(),
        base_pose: matrix4(&cell.robot.base_pose.to_isometry()),
        static_objects: static_scene(cell),
        discs,
        tool,
    }
}

/// A Hanoi cell's discs over time.
fn scene_discs(cell: &Cell, robot: &Robot, events: &[Event], cycle_time: f64) -> Vec<SceneDisc> {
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
    poses
        .into_iter()
        .enumerate()
        .map(|(i, poses)| SceneDisc {
            name: format!("disc_{}", i + 1),
            disc: i + 1,
            geometry: geometry_of(cell, i + 1),
            poses,
        })
        .collect()
}
