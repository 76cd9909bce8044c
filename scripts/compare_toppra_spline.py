#!/usr/bin/env python3
"""Compare the convex time-optimal retiming through the waypoints with TOPP-RA on the same
natural cubic spline (densely sampled by the Rust example, re-interpolated here) and limits.

    python3 -m venv target/toppra-venv && target/toppra-venv/bin/pip install 'toppra==0.6.*'
    cargo run --release -p tamp-motion --example compare_toppra_spline > target/spline.json
    target/toppra-venv/bin/python scripts/compare_toppra_spline.py target/spline.json
"""
import json
import sys

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")
data = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "target/spline.json"))
vmax = np.array(data["max_velocity"])
amax = np.array(data["max_acceleration"])
grid_n = int(sys.argv[2]) if len(sys.argv) > 2 else 6001
ratios, checked, misses, ms = [], [], [], []
for case in data["cases"]:
    s = np.array(case["s"])
    q = np.array(case["q"])
    path = ta.SplineInterpolator(s, q)
    pc_vel = constraint.JointVelocityConstraint(np.vstack([-vmax, vmax]).T)
    pc_acc = constraint.JointAccelerationConstraint(np.vstack([-amax, amax]).T)
    grid = np.linspace(0, s[-1], grid_n)
    inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    ref = inst.compute_trajectory(0, 0).duration
    r = case["duration_program"] / ref
    c = case["duration_no_jerk"] / ref
    ratios.append(r)
    checked.append(c)
    misses.append(case["waypoint_miss"])
    ms.append(case["ms_no_jerk"])
    jerk = case["duration_jerk"]
    jtxt = f"{jerk:.4f} s ({jerk / ref:.4f}x)" if jerk is not None else case["jerk_error"]
    print(f"seed {case['seed']}: {case['waypoints']} waypoints, length {case['path_length']:.3f} rad, "
          f"TOPP-RA {ref:.4f} s, ours {case['duration_program']:.4f} s ({r:.4f}x), "
          f"as checked {case['duration_no_jerk']:.4f} s ({c:.4f}x), with jerk {jtxt}, "
          f"miss {case['waypoint_miss']:.1e} rad, sections {case['sections']}")
print(f"{len(ratios)} paths: program/TOPP-RA worst {max(ratios):.4f}x, mean {np.mean(ratios):.4f}x; "
      f"as checked worst {max(checked):.4f}x; waypoint miss worst {max(misses):.1e} rad; "
      f"no-jerk solve mean {np.mean(ms):.0f} ms")
