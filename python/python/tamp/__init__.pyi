"""Type stubs of the package `tamp` (the native module `tamp._tamp`)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]
_CellArg = Union["Cell", Dict[str, Any], _Path, None]
_F64 = npt.NDArray[np.float64]

class TampError(Exception):
    """Every error of tamp: `message` (the chain of causes), `kind`, `details`."""

    message: str
    kind: str
    details: Dict[str, Any]

class CellError(TampError):
    """An invalid cell: the field (path in the file), the value given, what was expected."""

    field: Optional[str]
    value: Any
    expected: Optional[str]

class PlanError(TampError):
    """No plan could be made; `details` holds the failure's fields (disc, bar, level, …)."""

class ReachError(TampError):
    """A reach check or a sweep could not start (a bad grid, a bad bar)."""

class TimingError(TampError):
    """A path could not be timed, or its samples failed their validation."""

class KinematicsError(TampError):
    """Joint values outside the limits, a malformed pose, or a pose out of reach."""

class ExportError(TampError):
    """Files could not be written."""

class Cell:
    """A cell layout: table, bars, discs, robot and tool, motion settings."""

    def __init__(self) -> None:
        """The built-in default cell."""
    @staticmethod
    def load(path: _Path) -> "Cell":
        """Reads and validates a TOML or JSON layout file."""
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> "Cell":
        """A validated layout from a dict shaped like the JSON layout file."""
    @staticmethod
    def from_json(text: str) -> "Cell":
        """A validated layout from JSON text."""
    @staticmethod
    def from_toml(text: str) -> "Cell":
        """A validated layout from TOML text."""
    def to_dict(self) -> Dict[str, Any]:
        """The layout as a dict shaped like the JSON layout file."""
    def to_json(self) -> str:
        """The layout as JSON text."""
    def with_discs(self, n: int) -> "Cell":
        """The same cell with n discs."""
    @property
    def discs(self) -> int:
        """Number of discs."""

class Event(TypedDict):
    time: float
    kind: Literal["pick", "place"]
    disc: int
    bar: int

class Plan:
    """A planned trajectory, validated against the robot's limits and the cell's collisions."""

    @property
    def time(self) -> _F64:
        """Sample times [s], shape (n,)."""
    @property
    def positions(self) -> _F64:
        """Joint positions [rad], shape (n, 6)."""
    @property
    def velocities(self) -> _F64:
        """Joint velocities [rad/s], shape (n, 6)."""
    @property
    def accelerations(self) -> _F64:
        """Joint accelerations [rad/s²], shape (n, 6)."""
    @property
    def jerks(self) -> _F64:
        """Joint jerks [rad/s³], shape (n, 6)."""
    @property
    def joint_names(self) -> List[str]:
        """The joint names, in column order."""
    @property
    def events(self) -> List[Event]:
        """The gripper events in time order."""
    @property
    def summary(self) -> Dict[str, Any]:
        """The summary, as trajectory.json holds it."""
    @property
    def in_the_loop(self) -> Optional[Dict[str, Any]]:
        """What motion in the loop did, if it ran."""
    @property
    def cell(self) -> Cell:
        """The resolved cell."""
    def write(self, dir: _Path, report: bool = False) -> None:
        """Writes what `tamp plan` writes into dir (replaced whole)."""
    @property
    def format_version(self) -> int:
        """The format_version of the trajectory.json it writes (TRAJECTORY_FORMAT_VERSION)."""
    def to_json(self) -> str:
        """The text of trajectory.json."""
    def to_ros2(
        self,
        path: Optional[_Path] = None,
        frame_id: Optional[str] = None,
        joint_names: Optional[Sequence[str]] = None,
    ) -> str:
        """The ROS 2 FollowJointTrajectory goal YAML (also written to path when given)."""
    def __len__(self) -> int: ...

def plan(
    cell: _CellArg = None,
    discs: Optional[int] = None,
    timing: Literal["optimised", "blended", "stops"] = "optimised",
    feasibility: Literal["rules", "motion"] = "rules",
    task_costs: Literal["moves", "time"] = "moves",
) -> Plan:
    """Plans the cell as `tamp plan` does (the GIL released while planning)."""

def reach(
    cell: _CellArg = None, cycle_time: Optional[Literal["moves", "time"]] = None
) -> Dict[str, Any]:
    """The reach check of a layout, as `tamp reach --json` reports it."""

def sweep(
    cell: _CellArg = None,
    *,
    x: Tuple[float, float, float],
    y: Tuple[float, float, float],
    bar: Optional[int] = None,
    cycle_time: Optional[Literal["moves", "time"]] = None,
    shard: Optional[Tuple[int, int]] = None,
) -> Dict[str, Any]:
    """A grid of layouts checked on the Rust thread pool; arrays of shape (ny, nx).

    With shard=(k, n): only the k-th of n interleaved parts, one value per layout of it, and
    its part file's text as "part_csv" (for merge_sweep or `tamp reach --merge`)."""

def merge_sweep(parts: Sequence[str]) -> Dict[str, Any]:
    """The whole sweep from the part_csv texts of its shards (any order), as sweep() returns it."""

TRAJECTORY_FORMAT_VERSION: int
"""The format_version of the trajectory.json this package writes."""

def trajectory_format_version(path: _Path) -> int:
    """The format_version of a trajectory.json file (ValueError when it has none)."""

def retime(
    waypoints: Sequence[Sequence[float]],
    limits: Optional[Dict[str, Union[float, Sequence[float]]]] = None,
    *,
    stops: Optional[Sequence[bool]] = None,
    period: float = 0.004,
    limit_jerk: bool = True,
    via_tolerance: float = 0.01,
) -> Dict[str, Any]:
    """Times joint waypoints within the limits, sampled and validated."""

def fk(q: Union[float, Sequence[float]], cell: _CellArg = None) -> Dict[str, Any]:
    """The TCP pose of joint values [rad]."""

def ik(
    pose: npt.ArrayLike,
    near: Optional[Sequence[float]] = None,
    cell: _CellArg = None,
) -> _F64:
    """Every joint solution of a TCP pose within the limits, shape (k, 6)."""
