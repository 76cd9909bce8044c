"""tamp: task-and-motion planning for industrial joint-arm robots, from Python.

Learn a pick-and-place task (the Towers of Hanoi), plan it as collision-free, jerk-limited,
validated joint trajectories for a KUKA KR 6 R900 sixx (KR AGILUS) and export them (JSON, CSV,
KUKA KRL, a ROS 2 FollowJointTrajectory goal).

    import tamp
    plan = tamp.plan()                      # the built-in default cell
    plan.positions.shape                    # (samples, 6), rad
    plan.summary["cycle_time"]              # s
    plan.write("out")                       # what `tamp plan` writes
    plan.to_ros2("goal.yaml")               # for `ros2 action send_goal`
"""

from ._tamp import (
    Cell,
    CellError,
    ExportError,
    KinematicsError,
    Plan,
    PlanError,
    TRAJECTORY_FORMAT_VERSION,
    ReachError,
    TampError,
    TimingError,
    fk,
    ik,
    merge_sweep,
    plan,
    reach,
    retime,
    sweep,
    trajectory_format_version,
)

__all__ = [
    "Cell",
    "CellError",
    "ExportError",
    "KinematicsError",
    "Plan",
    "PlanError",
    "ReachError",
    "TRAJECTORY_FORMAT_VERSION",
    "TampError",
    "TimingError",
    "fk",
    "ik",
    "merge_sweep",
    "plan",
    "reach",
    "retime",
    "sweep",
    "trajectory_format_version",
]
