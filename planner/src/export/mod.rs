//! The exporters: `trajectory.json`, `trajectory.csv` and the KRL program (`HANOI.src`,
//! `HANOI.dat` and its modules, [`krl`]) from one [`PlanOutput`].
//!
//! [`write_all`] builds every file in a temporary folder beside the target and renames it into
//! place ([`folder`]), so that nothing is written when anything fails. Same output, same bytes:
//! floats are rounded and printed in a fixed way, lists keep their order, and the wall-clock
//! figures of `summary` (`planning_time`, `stages`) are not written.

use std::path::Path;

use serde::Serialize;

use crate::cell::Cell;

pub mod csv;
pub mod file;
pub mod folder;
pub mod json;
pub mod krl;
pub mod ros2;

pub use kinematics::Joints;
/// The one sample type of a trajectory ([`PlanOutput::points`]); each format writes it through
/// its own view ([`json::JsonSample`], the CSV rows).
pub use motion::sample::Sample;

/// What the gripper does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// The gripper closes on a disc.
    Pick,
    /// The gripper opens and leaves a disc.
    Place,
}

/// A gripper event: at `time` the gripper starts to close (pick) or open (place), then the robot
/// dwells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Event {
    /// When \[s\].
    pub time: f64,
    /// Pick or place.
    pub kind: EventKind,
    /// The disc (1 = smallest).
    pub disc: usize,
    /// The bar (1 … 3).
    pub bar: u8,
}

/// A collision object's geometry, centred on its pose (cylinder axis along z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum Geometry {
    /// A box of full size x, y, z \[m\].
    Box {
        /// Full size \[m\].
        size: [f64; 3],
    },
    /// A cylinder, or a ring when `inner_radius` is given \[m\].
    Cylinder {
        /// Outer radius \[m\].
        radius: f64,
        /// Height \[m\].
        height: f64,
        /// Radius of the hole of a ring \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        inner_radius: Option<f64>,
    },
}

/// A pose as a 4 × 4 homogeneous matrix, row-major.
pub type Matrix4 = [[f64; 4]; 4];

/// A named collision object with a fixed pose.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SceneObject {
    /// Name (`table`, `bar_1`, `gripper_body`, …).
    pub name: String,
    /// Shape.
    #[serde(flatten)]
    pub geometry: Geometry,
    /// Pose in the robot base frame (static objects) or in tool0 (tool).
    pub pose: Matrix4,
}

/// Where a disc is during one interval of time.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct DiscPose {
    /// Start of the interval \[s\].
    pub from: f64,
    /// End of the interval \[s\].
    pub to: f64,
    /// `Some("tool0")` while carried; then `pose` is relative to tool0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attached_to: Option<String>,
    /// Pose in the base frame (resting) or in tool0 (carried).
    pub pose: Matrix4,
}

/// A disc with its shape and its poses over the whole trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SceneDisc {
    /// Name (`disc_1` …).
    pub name: String,
    /// The disc's number (1 = smallest).
    pub disc: usize,
    /// Shape.
    #[serde(flatten)]
    pub geometry: Geometry,
    /// Poses over time, in order, covering 0 … cycle time.
    pub poses: Vec<DiscPose>,
}

/// The collision scene, for any other tool to rebuild the cell.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Scene {
    /// The frame of every pose: the robot base.
    pub frame: String,
    /// The robot base in the world (from the cell's `robot.base_pose`).
    pub base_pose: Matrix4,
    /// Table, bars, fixtures.
    #[serde(rename = "static")]
    pub static_objects: Vec<SceneObject>,
    /// The discs and their poses over time.
    pub discs: Vec<SceneDisc>,
    /// The gripper's shapes relative to tool0 (fingers at the opening of the first pick).
    pub tool: Vec<SceneObject>,
}

/// Time spent in one pipeline stage.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct StageTime {
    /// Stage name.
    pub stage: String,
    /// Wall-clock time \[s\].
    pub seconds: f64,
}

/// The tightest joint limit along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct LimitMargin {
    /// `position`, `velocity`, `acceleration` or `jerk`.
    pub quantity: String,
    /// The joint's name.
    pub joint: String,
    /// Fraction of the limit left unused (0 = at the limit, negative = beyond).
    pub margin: f64,
    /// When \[s\].
    pub time: f64,
}

/// The least distance between two bodies along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct LeastClearance {
    /// Distance \[m\].
    pub distance: f64,
    /// One body.
    pub body_a: String,
    /// The other body.
    pub body_b: String,
    /// When \[s\].
    pub time: f64,
}

/// The figures of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Summary {
    /// Number of discs.
    pub discs: usize,
    /// Number of disc moves.
    pub moves: usize,
    /// Duration of the planned trajectory \[s\].
    pub cycle_time: f64,
    /// Duration of the same waypoints done point to point, stopping at every waypoint with
    /// synchronised jerk-limited S-curves at the same velocity, acceleration and jerk limits,
    /// plus the same dwells \[s\].
    pub point_to_point_cycle_time: f64,
    /// `cycle_time / point_to_point_cycle_time`.
    pub cycle_time_ratio: f64,
    /// The classic reference: the same waypoints point to point with a stop at each,
    /// synchronised trapezoidal profiles at the velocity and acceleration limits with the jerk
    /// unbounded, plus the same dwells \[s\]. No trajectory within the jerk limits can be as
    /// fast; it is given for comparison with planners that do not limit the jerk.
    pub trapezoid_cycle_time: f64,
    /// `cycle_time / trapezoid_cycle_time`.
    pub trapezoid_ratio: f64,
    /// Wall-clock planning time, all stages \[s\] (changes from run to run: not written to
    /// `trajectory.json`, so that its bytes do not).
    #[serde(skip)]
    pub planning_time: f64,
    /// Wall-clock time per stage \[s\] (changes from run to run: not written either).
    #[serde(skip)]
    pub stages: Vec<StageTime>,
    /// Number of samples.
    pub samples: usize,
    /// Sample period \[s\].
    pub sample_period: f64,
    /// Number of joint waypoints (KRL points).
    pub waypoints: usize,
    /// The tightest limit.
    pub worst_limit_margin: LimitMargin,
    /// The least clearance (`None` while no collision world checks the trajectory).
    pub least_clearance: Option<LeastClearance>,
    /// Collision checks of the final validation.
    pub collision_checks: usize,
    /// Tops of approach and retreat lines between two motions (where the line meets a
    /// transfer).
    pub line_tops: usize,
    /// Of those, the tops the robot passes without stopping.
    pub line_tops_passed: usize,
    /// True when the plan with passed tops failed its validation and was timed again stopping
    /// at every top (a fixture near a bar that only a passed corner hits).
    pub line_tops_fallback: bool,
    /// True when the plan as timed failed its validation even after the safer timings of its
    /// pieces and was timed again with a stop at every waypoint (written only then).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stops_fallback: bool,
    /// Per gripper-to-gripper piece, how it was timed and its motion time (written for the
    /// optimised timing and after a fallback to stops; empty otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pieces: Vec<PieceTime>,
    /// How fast the TCP went in each reduced-speed zone of the cell (none: no zones).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_zones: Vec<ZoneSpeed>,
    /// The KRL program's figures, once it is written and checked ([`krl::from_plan`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub krl: Option<krl::KrlSummary>,
}

/// How one gripper-to-gripper piece (retreat line, transfer, approach line) was timed.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PieceTime {
    /// `optimised` (one time-optimal path through its waypoints), `blended` (the timing
    /// layer, the line tops passed where the motions fit), `blended, lines raised` (a direct
    /// piece, its lines run on above their tops), `smooth detour` (a planned detour as one
    /// smooth path, certified collision-free), `detour, lines raised` (a planned detour's
    /// lines raised and the transfer joining them directly, certified collision-free),
    /// `blended, stopping at the line tops`, or `stops` (a stop at every waypoint).
    pub timing: String,
    /// Its motion time \[s\].
    pub duration: f64,
}

/// How fast the TCP went in a reduced-speed zone, over the written samples.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ZoneSpeed {
    /// The zone's name.
    pub zone: String,
    /// Its speed limit [m/s].
    pub max_speed: f64,
    /// The highest TCP speed at a sample inside [m/s] (0 when the TCP never entered).
    pub peak_speed: f64,
    /// Time the TCP spent inside: samples inside × sample period \[s\].
    pub time_inside: f64,
}

/// What the gripper does at a KRL step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripperAction {
    /// Close ($OUT TRUE).
    Close,
    /// Open ($OUT FALSE).
    Open,
}

/// One step of the KRL program.
#[derive(Debug, Clone, PartialEq)]
pub enum KrlStep {
    /// A PTP motion to `target`.
    Ptp {
        /// Target joints \[rad\].
        target: Joints,
        /// Approximate (C_PTP): the robot does not stop at this point.
        approximate: bool,
        /// $VEL_AXIS per axis [%], from the planned peak speed of this segment.
        vel_axis: [u32; 6],
        /// $ACC_AXIS per axis [%], from the planned peak acceleration of this segment.
        acc_axis: [u32; 6],
    },
    /// The gripper acts on a disc, then the robot waits `dwell`.
    Gripper {
        /// Close or open.
        action: GripperAction,
        /// The disc.
        disc: usize,
        /// The bar.
        bar: u8,
        /// Wait \[s\].
        dwell: f64,
    },
}

/// Everything the exporters write.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutput {
    /// Joint names (URDF), in order.
    pub joint_names: Vec<String>,
    /// The samples.
    pub points: Vec<Sample>,
    /// Gripper events, in time order.
    pub events: Vec<Event>,
    /// The resolved cell.
    pub cell: Cell,
    /// Figures.
    pub summary: Summary,
    /// Collision scene.
    pub scene: Scene,
    /// The KRL program's steps.
    pub krl: Vec<KrlStep>,
}

/// Why the files could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The output folder cannot be used or written.
    #[error(transparent)]
    Folder(#[from] folder::FolderError),
    /// A single output file cannot be written.
    #[error(transparent)]
    File(#[from] file::FileError),
    /// The KRL program could not be made.
    #[error("KRL program")]
    Krl(#[from] krl::KrlError),
}

/// The files [`write_all`] writes besides the KRL program's.
pub const FILES: [&str; 2] = ["trajectory.json", "trajectory.csv"];

/// Every file's name and bytes: the KRL program of `plan` (made and checked by
/// [`krl::from_plan`] when `krl` is `None`), its figures also in the summary of
/// `trajectory.json`.
pub fn render_all(
    plan: &PlanOutput,
    krl: Option<&krl::KrlProgram>,
) -> Result<Vec<(String, String)>, ExportError> {
    let made;
    let krl = match krl {
        Some(k) => k,
        None => {
            made = krl::from_plan(plan)?;
            &made
        }
    };
    let mut with = plan.clone();
    with.summary.krl = Some(krl.summary.clone());
    let mut files = vec![
        (FILES[0].to_string(), json::render(&with)),
        (FILES[1].to_string(), csv::render(plan)),
    ];
    files.extend(krl.files.iter().cloned());
    Ok(files)
}

/// Writes every file into `dir` (the KRL program `krl`, or made by [`krl::from_plan`]) through
/// [`folder::OutputFolder`]: whole or not at all, replacing only an empty folder or one tamp
/// wrote.
pub fn write_all(
    dir: &Path,
    plan: &PlanOutput,
    krl: Option<&krl::KrlProgram>,
) -> Result<(), ExportError> {
    let files = render_all(plan, krl)?;
    folder::OutputFolder::prepare(dir, &[], false)?.write(&files)?;
    Ok(())
}

/// Rounds to 1e-9 (nm, nrad, ns): keeps files short and their bytes stable.
pub fn round9(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A pose as a row-major 4 × 4 matrix, rounded with [`round9`].
pub fn matrix4(pose: &nalgebra::Isometry3<f64>) -> Matrix4 {
    let m = pose.to_homogeneous();
    let mut out = [[0.0; 4]; 4];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = round9(m[(r, c)]);
        }
    }
    out
}

#[cfg(test)]
mod round_trip_props;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A small but complete plan: two samples per segment, one pick and one place.
    pub(crate) fn sample_plan() -> PlanOutput {
        let q0 = [0.0, -1.5, 1.5, 0.0, 1.0, 0.0];
        let q1 = [0.3, -1.2, 1.4, 0.1, 0.9, -0.2];
        let points = (0..=10)
            .map(|i| {
                let f = i as f64 / 10.0;
                let mut p = [0.0; 6];
                for j in 0..6 {
                    p[j] = q0[j] + f * (q1[j] - q0[j]);
                }
                Sample {
                    time: 0.1 * i as f64,
                    positions: p,
                    velocities: [0.1; 6],
                    accelerations: [0.0; 6],
                    jerks: [0.0; 6],
                }
            })
            .collect();
        let shape = Geometry::Cylinder {
            radius: 0.02,
            height: 0.012,
            inner_radius: Some(0.011),
        };
        let eye = matrix4(&nalgebra::Isometry3::identity());
        PlanOutput {
            joint_names: (1..=6).map(|i| format!("a{i}")).collect(),
            points,
            events: vec![
                Event {
                    time: 0.2,
                    kind: EventKind::Pick,
                    disc: 1,
                    bar: 1,
                },
                Event {
                    time: 0.8,
                    kind: EventKind::Place,
                    disc: 1,
                    bar: 3,
                },
            ],
            cell: Cell::default().with_discs(1).resolved(),
            summary: Summary {
                discs: 1,
                moves: 1,
                cycle_time: 1.0,
                point_to_point_cycle_time: 2.0,
                cycle_time_ratio: 0.5,
                trapezoid_cycle_time: 1.5,
                trapezoid_ratio: 1.0 / 1.5,
                planning_time: 0.01,
                stages: vec![StageTime {
                    stage: "task".into(),
                    seconds: 0.01,
                }],
                samples: 11,
                sample_period: 0.1,
                waypoints: 2,
                worst_limit_margin: LimitMargin {
                    quantity: "velocity".into(),
                    joint: "a1".into(),
                    margin: 0.5,
                    time: 0.5,
                },
                least_clearance: Some(LeastClearance {
                    distance: 0.01,
                    body_a: "link_6".into(),
                    body_b: "bar_1".into(),
                    time: 0.2,
                }),
                collision_checks: 100,
                line_tops: 0,
                line_tops_passed: 0,
                line_tops_fallback: false,
                stops_fallback: false,
                pieces: Vec::new(),
                speed_zones: Vec::new(),
                krl: None,
            },
            scene: Scene {
                frame: "base_link".into(),
                base_pose: eye,
                static_objects: vec![SceneObject {
                    name: "table".into(),
                    geometry: Geometry::Box {
                        size: [0.5, 0.8, 0.04],
                    },
                    pose: eye,
                }],
                discs: vec![SceneDisc {
                    name: "disc_1".into(),
                    disc: 1,
                    geometry: shape,
                    poses: vec![
                        DiscPose {
                            from: 0.0,
                            to: 0.2,
                            attached_to: None,
                            pose: eye,
                        },
                        DiscPose {
                            from: 0.2,
                            to: 0.8,
                            attached_to: Some("tool0".into()),
                            pose: eye,
                        },
                        DiscPose {
                            from: 0.8,
                            to: 1.0,
                            attached_to: None,
                            pose: eye,
                        },
                    ],
                }],
                tool: vec![],
            },
            krl: vec![
                KrlStep::Ptp {
                    target: q0,
                    approximate: false,
                    vel_axis: [50; 6],
                    acc_axis: [40; 6],
                },
                KrlStep::Gripper {
                    action: GripperAction::Close,
                    disc: 1,
                    bar: 1,
                    dwell: 0.3,
                },
                KrlStep::Ptp {
                    target: q1,
                    approximate: true,
                    vel_axis: [100; 6],
                    acc_axis: [1; 6],
                },
                KrlStep::Gripper {
                    action: GripperAction::Open,
                    disc: 1,
                    bar: 3,
                    dwell: 0.3,
                },
            ],
        }
    }

    /// A stand-in KRL program (the write path does not look into it).
    fn sample_krl() -> krl::KrlProgram {
        krl::KrlProgram {
            files: vec![("HANOI.src".into(), "DEF HANOI( )\nEND\n".into())],
            summary: krl::KrlSummary {
                name: "HANOI".into(),
                modules: 1,
                motions: 2,
                corners_approximated: 3,
                corners_reduced: 0,
                least_clearance: 0.004,
                least_clearance_bodies: ["link_6".into(), "bar_1".into()],
                max_line_deviation: 0.0,
                lines_as_ptp: 0,
            },
        }
    }

    #[test]
    fn write_all_writes_every_file_and_refuses_a_folder_with_a_users_file() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let plan = sample_plan();
        write_all(&out, &plan, Some(&sample_krl())).unwrap();
        write_all(&out, &plan, Some(&sample_krl())).unwrap();
        for f in FILES {
            assert!(out.join(f).is_file(), "{f}");
        }
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        assert!(matches!(
            write_all(&out, &plan, Some(&sample_krl())),
            Err(ExportError::Folder(
                folder::FolderError::NotTampOutput { .. }
            ))
        ));
        assert!(out.join("notes.txt").is_file());
        let left: Vec<_> = std::fs::read_dir(root.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "temporary folder left behind");
    }

    #[test]
    fn same_plan_same_bytes() {
        let a = render_all(&sample_plan(), Some(&sample_krl())).unwrap();
        let b = render_all(&sample_plan(), Some(&sample_krl())).unwrap();
        assert_eq!(a, b);
    }
}
