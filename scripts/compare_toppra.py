#!/usr/bin/env python3
"""Compare our time parameterisation with TOPP-RA on the same geometric paths and limits.

Installs toppra in a virtual environment under target/ (never a dependency of the product):
    python3 -m venv target/toppra-venv && target/toppra-venv/bin/pip install toppra
    cargo run -p motion --example compare_toppra > target/compare.json
    target/toppra-venv/bin/python scripts/compare_toppra.py target/compare.json
"""
import json
import sys
import time

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")
data = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "target/compare.json"))
vmax = np.array(data["max_velocity"])
amax = np.array(data["max_acceleration"])
worst_plain, worst_jerk = -1e9, -1e9
for case in data["cases"]:
    s = np.array(case["s"])
    q = np.array(case["q"])
    path = ta.SplineInterpolator(s, q)
    pc_vel = constraint.JointVelocityConstraint(np.vstack([-vmax, vmax]).T)
    pc_acc = constraint.JointAccelerationConstraint(np.vstack([-amax, amax]).T)
    grid = np.linspace(0, s[-1], int(sys.argv[2]) if len(sys.argv) > 2 else 6001)
    inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    t0 = time.perf_counter()
    jnt = inst.compute_trajectory(0, 0)
    dt = time.perf_counter() - t0
    ref = jnt.duration
    plain = case["duration_no_jerk"] / ref - 1.0
    jerk = case["duration_jerk"] / ref - 1.0
    worst_plain, worst_jerk = max(worst_plain, plain), max(worst_jerk, jerk)
    print(f"seed {case['seed']}: length {case['path_length']:.3f} rad, TOPP-RA {ref:.4f} s ({dt*1e3:.0f} ms), "
          f"ours without jerk {case['duration_no_jerk']:.4f} s ({plain*100:+.2f} %), "
          f"with jerk {case['duration_jerk']:.4f} s ({jerk*100:+.2f} %)")
print(f"worst: without jerk {worst_plain*100:+.2f} % (bar 2 %), with jerk {worst_jerk*100:+.2f} % (bar 10 %)")
