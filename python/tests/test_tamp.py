"""Tests of the Python package `tamp` on the installed wheel (run by .ci/run with pytest)."""

import json
import math
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest
import yaml

import tamp

ROOT = pathlib.Path(__file__).resolve().parents[2]


def tamp_binary():
    given = os.environ.get("TAMP_BIN")
    path = pathlib.Path(given) if given else ROOT / "target" / "debug" / "tamp"
    if not path.exists():
        pytest.fail(f"the tamp binary {path} is missing: build it or set TAMP_BIN")
    return path


@pytest.fixture(scope="module")
def default_plan():
    return tamp.plan()


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def test_default_plan_has_the_samples_tamp_plan_writes_bit_for_bit(default_plan, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([str(tamp_binary()), "plan", "-q", "-o", str(out)], check=True)
    written = json.loads((out / "trajectory.json").read_text())
    points = written["points"]
    assert len(default_plan) == len(points) > 1000
    expected = {
        "time": np.array([p["time_from_start"] for p in points]),
        "positions": np.array([p["positions"] for p in points]),
        "velocities": np.array([p["velocities"] for p in points]),
        "accelerations": np.array([p["accelerations"] for p in points]),
        "jerks": np.array([p["jerks"] for p in points]),
    }
    for name, want in expected.items():
        got = getattr(default_plan, name)
        assert got.shape == want.shape, name
        assert np.array_equal(bits(got), bits(want)), name
    assert default_plan.joint_names == written["joint_names"]
    assert default_plan.events == written["events"]
    summary = dict(default_plan.summary)
    # wall-clock figures differ from run to run: in the Python summary, not in the file
    assert summary.pop("planning_time") > 0 and "planning_time" not in written["summary"]
    stages = summary.pop("stages")
    assert stages and all(s["seconds"] >= 0 for s in stages) and "stages" not in written["summary"]
    # the KRL program's own figures are known once it is written and checked (tamp plan does)
    written_summary = dict(written["summary"])
    krl = written_summary.pop("krl")
    assert krl["corners_approximated"] >= 0 and krl["least_clearance"] > 0
    assert summary == written_summary


def test_plan_write_writes_the_files_of_tamp_plan(default_plan, tmp_path):
    default_plan.write(tmp_path / "out")
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    # the files of tamp plan (the KRL main program and its module) and tamp's manifest of them
    assert names == [
        ".tamp-manifest",
        "HANOI.dat",
        "HANOI.src",
        "HANOI_M01.dat",
        "HANOI_M01.src",
        "trajectory.csv",
        "trajectory.json",
    ]
    written = json.loads((tmp_path / "out" / "trajectory.json").read_text())
    # the same file as to_json(), plus the written KRL program's own figures
    assert "krl" not in json.loads(default_plan.to_json())["summary"]
    assert written["summary"].pop("krl")["corners_approximated"] >= 0
    assert written == json.loads(default_plan.to_json())
    rows = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()
    assert len(rows) == len(default_plan) + 1


def test_events_and_summary(default_plan):
    events = default_plan.events
    assert len(events) == 2 * default_plan.summary["moves"] == 14
    assert [e["kind"] for e in events[:2]] == ["pick", "place"]
    assert all(a["time"] < b["time"] for a, b in zip(events, events[1:]))
    s = default_plan.summary
    assert s["discs"] == 3 and s["samples"] == len(default_plan)
    assert math.isclose(default_plan.time[-1], s["cycle_time"], abs_tol=1e-9)


# control_msgs/action/FollowJointTrajectory goal: the fields a goal may have (the trajectory is a
# trajectory_msgs/msg/JointTrajectory; points are trajectory_msgs/msg/JointTrajectoryPoint).
DURATION = {"sec": int, "nanosec": int}
HEADER = {"stamp": {"sec": int, "nanosec": int}, "frame_id": str}
POINT = {
    "positions": [float],
    "velocities": [float],
    "accelerations": [float],
    "effort": [float],
    "time_from_start": DURATION,
}
TRAJECTORY = {"header": HEADER, "joint_names": [str], "points": [POINT]}
GOAL = {
    "trajectory": TRAJECTORY,
    "multi_dof_trajectory": dict,
    "path_tolerance": list,
    "component_path_tolerance": list,
    "goal_tolerance": list,
    "component_goal_tolerance": list,
    "goal_time_tolerance": DURATION,
}


def conforms(value, spec, where):
    """Asserts that `value` has only fields of `spec`, each of its type."""
    if isinstance(spec, dict):
        assert isinstance(value, dict), where
        for key, v in value.items():
            assert key in spec, f"{where}.{key} is not a field of the message"
            conforms(v, spec[key], f"{where}.{key}")
    elif isinstance(spec, list):
        assert isinstance(value, list), where
        if spec:
            for i, v in enumerate(value):
                conforms(v, spec[0], f"{where}[{i}]")
    else:
        assert type(value) is spec, f"{where}: {value!r} is not {spec.__name__}"


def test_ros2_goal_matches_the_message_definitions(default_plan, tmp_path):
    path = tmp_path / "goal.yaml"
    text = default_plan.to_ros2(path, frame_id="base_link")
    assert path.read_text() == text
    goal = yaml.safe_load(text)  # the YAML 1.1 reader of `ros2 action send_goal`
    conforms(goal, GOAL, "goal")
    traj = goal["trajectory"]
    assert traj["joint_names"] == [f"joint_a{i}" for i in range(1, 7)]
    assert traj["header"]["frame_id"] == "base_link"
    points = traj["points"]
    assert len(points) == len(default_plan)
    stamps = []
    for p in points:
        for key in ("positions", "velocities", "accelerations"):
            assert len(p[key]) == 6
        d = p["time_from_start"]
        assert 0 <= d["nanosec"] < 1_000_000_000 and d["sec"] >= 0
        stamps.append(d["sec"] * 1_000_000_000 + d["nanosec"])
    assert all(a < b for a, b in zip(stamps, stamps[1:])), "times strictly increase"
    assert np.array_equal(np.array([p["positions"] for p in points]), default_plan.positions)
    assert np.array_equal(np.array(stamps) / 1e9, np.round(default_plan.time * 1e9) / 1e9)
    assert "header" not in yaml.safe_load(default_plan.to_ros2())["trajectory"]


def test_tamp_plan_ros2_writes_the_same_goal(default_plan, tmp_path):
    goal = tmp_path / "goal.yaml"
    subprocess.run(
        [str(tamp_binary()), "plan", "-q", "-o", str(tmp_path / "o"), "--ros2", str(goal)],
        check=True,
    )
    assert goal.read_text() == default_plan.to_ros2()


def test_cell_round_trips_and_loads(tmp_path):
    default = tamp.Cell()
    assert tamp.Cell.load(ROOT / "cells" / "default.toml") == default
    d = default.to_dict()
    assert d["discs"]["count"] == 3
    assert tamp.Cell.from_dict(d) == default
    d["discs"]["count"] = 2
    two = tamp.Cell.from_dict(d)
    assert two.discs == 2 and two == default.with_discs(2)
    path = tmp_path / "cell.json"
    path.write_text(two.to_json())
    assert tamp.Cell.load(path) == two
    assert tamp.plan(two).summary["moves"] == 3
    assert tamp.plan(cell=d).summary["moves"] == 3


def test_cell_errors_carry_field_value_and_expected():
    d = tamp.Cell().to_dict()
    d["motion"]["line_speed"] = -1.0
    with pytest.raises(tamp.CellError) as info:
        tamp.Cell.from_dict(d)
    e = info.value
    assert e.field == "motion.line_speed"
    assert e.value == -1.0
    assert "0.001" in e.expected and "m/s" in e.expected
    assert e.kind == "out_of_range"
    assert isinstance(e, tamp.TampError) and "motion.line_speed" in str(e)
    with pytest.raises(tamp.CellError) as info:
        tamp.Cell.from_dict({"no_such_table": 1})
    assert info.value.kind == "parse" and "no_such_table" in info.value.expected
    with pytest.raises(tamp.CellError):
        tamp.Cell.load("/no/such/cell.toml")
    with pytest.raises(ValueError):
        tamp.plan(timing="fast")


def test_plan_errors_carry_their_fields():
    d = tamp.Cell().to_dict()
    for bar in d["bars"]:
        bar["position"][0] += 0.6  # out of the arm's reach, still on a wider table
    d["table"]["size"][0] += 1.4
    cell = tamp.Cell.from_dict(d)
    with pytest.raises(tamp.PlanError) as info:
        tamp.plan(cell)
    e = info.value
    assert e.kind == "unreachable"
    assert e.bar in (1, 2, 3) and e.disc >= 1 and e.reason


def test_fk_and_ik_agree():
    q = [0.1, -1.4, 1.7, 0.2, 0.9, -0.3]
    pose = tamp.fk(q)
    assert pose["matrix"].shape == (4, 4)
    solutions = tamp.ik(pose["matrix"], near=q)
    assert solutions.shape[1] == 6 and len(solutions) >= 1
    assert np.allclose(solutions[0], q, atol=1e-9)
    seven = list(pose["position"]) + list(pose["quaternion_xyzw"])
    assert np.allclose(tamp.ik(seven, near=q)[0], q, atol=1e-9)
    with pytest.raises(tamp.KinematicsError) as info:
        tamp.ik([5.0, 0, 0, 0, 0, 0, 1])
    assert info.value.field == "pose"
    with pytest.raises(tamp.KinematicsError):
        tamp.fk([10.0, 0, 0, 0, 0, 0])


def test_retime_within_limits():
    waypoints = [[0, -1.57, 1.57, 0, 0.5, 0], [0.5, -1.2, 1.3, 0.2, 0.6, 0.3]]
    r = tamp.retime(waypoints, {"max_velocity": 1.0})
    assert r["positions"].shape == (len(r["time"]), 6)
    assert np.allclose(r["positions"][0], waypoints[0]) and np.allclose(r["positions"][-1], waypoints[1])
    assert np.abs(r["velocities"]).max() <= 1.0 + 1e-9
    assert r["validation"]["velocity"]["margin"] >= 0
    slower = tamp.retime(waypoints, {"max_velocity": 0.5})
    assert slower["duration"] > r["duration"]
    with pytest.raises(tamp.TimingError):
        tamp.retime([[0] * 6])
    with pytest.raises(tamp.TimingError):
        tamp.retime(waypoints, {"max_speed": 1.0})


def test_reach_and_sweep():
    report = tamp.reach()
    assert report["workable"] is True and len(report["bars"]) == 3
    s = tamp.sweep(x=(0.45, 0.65, 0.1), y=(-0.1, 0.1, 0.1))
    assert s["x"].shape == (3,) and s["y"].shape == (3,)
    assert s["workable"].shape == (3, 3) and s["workable"].dtype == bool
    assert s["worst_limit_margin"].shape == (3, 3)
    assert s["workable"][1, 1]  # the default layout's centre
    assert s["csv"].count("\n") == 10 and s["svg"].startswith("<svg") and s["threads"] >= 1
    with pytest.raises(tamp.ReachError) as info:
        tamp.sweep(x=(0.5, 0.4, 0.1), y=(0, 0, 0.1))
    assert info.value.kind == "empty_grid" and info.value.axis == "x"


def test_sweep_shards_merge_to_the_whole_sweep(tmp_path):
    grid = dict(x=(0.35, 1.15, 0.2), y=(-0.1, 0.1, 0.1))
    whole = tamp.sweep(**grid)
    assert whole["workable"].any() and not whole["workable"].all()
    parts = [tamp.sweep(**grid, shard=(k, 3)) for k in (3, 1, 2)]
    assert list(parts[1]["index"]) == [0, 3, 6, 9, 12]
    assert parts[1]["workable"].shape == (5,) and parts[1]["shard"] == (1, 3)
    merged = tamp.merge_sweep([p["part_csv"] for p in parts])
    assert merged["csv"] == whole["csv"] and merged["svg"] == whole["svg"]
    assert (merged["workable"] == whole["workable"]).all()
    # the CLI merges the same part files into the same bytes
    names = []
    for p in parts:
        k, n = p["shard"]
        names.append(f"part-{k}.csv")
        (tmp_path / names[-1]).write_text(p["part_csv"])
    subprocess.run([str(tamp_binary()), "reach", "--merge", *names], cwd=tmp_path, check=True,
                   capture_output=True)
    assert (tmp_path / "reach-sweep.csv").read_text() == whole["csv"]
    with pytest.raises(ValueError, match="part 2/3 is missing"):
        tamp.merge_sweep([parts[0]["part_csv"], parts[1]["part_csv"]])
    with pytest.raises(ValueError, match="shard"):
        tamp.sweep(**grid, shard=(4, 3))


def test_trajectory_json_carries_its_format_version(tmp_path):
    plan = tamp.plan(discs=1)
    assert tamp.TRAJECTORY_FORMAT_VERSION == 1 and plan.format_version == 1
    assert json.loads(plan.to_json())["format_version"] == 1
    plan.write(tmp_path / "out")
    assert tamp.trajectory_format_version(tmp_path / "out" / "trajectory.json") == 1
    (tmp_path / "old.json").write_text('{"joint_names": []}')
    with pytest.raises(ValueError, match="old.json has no format_version"):
        tamp.trajectory_format_version(tmp_path / "old.json")


def test_planning_releases_the_gil():
    done = threading.Event()
    result = {}

    def work():
        started = time.perf_counter()
        tamp.plan(discs=4)
        result["seconds"] = time.perf_counter() - started
        done.set()

    thread = threading.Thread(target=work)
    longest, last = 0.0, time.perf_counter()
    thread.start()
    while not done.is_set():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    thread.join()
    # with the GIL held, this loop would stand still for the whole plan
    assert longest < 0.5 * result["seconds"], (longest, result["seconds"])
