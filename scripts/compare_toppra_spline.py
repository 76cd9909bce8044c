#!/usr/bin/env python3
"""Compare the time-optimal retiming through the waypoints with TOPP-RA on the same natural
cubic spline (densely sampled by the Rust example, re-interpolated here) and limits without a
jerk limit, and with copp's jerk-limited TOPP3 (TOPP3-SOCP, sequential linearisation from its
TOPP2-RA profile until the time improves by less than 1e-5) on the same spline's exact
derivatives at 1,500 stations with jerk limits.

    python3 -m venv target/toppra-venv
    target/toppra-venv/bin/pip install 'toppra==0.6.*' 'copp-py==0.2.3'
    cargo run --release -p tamp-motion --example compare_toppra_spline > target/spline.json
    target/toppra-venv/bin/python scripts/compare_toppra_spline.py target/spline.json
"""
import json
import sys

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

try:
    import copp_py as copp
except ImportError:
    copp = None

ta.setup_logging("WARNING")


def copp_topp3(case, vmax, amax, jmax):
    """copp's jerk-limited time-optimal duration on the case's stations, and its solve time."""
    import time

    s = np.array(case["copp_s"])
    n = len(s)
    clock = time.perf_counter()
    robot = copp.Robot(6, capacity=n)
    robot.append_s(s)
    robot.set_q(np.array(case["copp_q"]), np.array(case["copp_dq"]), np.array(case["copp_ddq"]),
                0, dddq=np.array(case["copp_dddq"]))
    robot.add_velocity_limits(vmax, -vmax, start_idx_s=0, length=n)
    robot.add_acceleration_limits(amax, -amax, start_idx_s=0, length=n)
    robot.add_jerk_limits(jmax, -jmax, start_idx_s=0, length=n)
    ra = copp.solver.topp2_ra.solve(copp.solver.topp2_ra.Problem(robot.constraints, (0, n - 1), (0.0, 0.0)))
    robot.constraints.amax_substitute(ra, 0)
    ref, best = ra, None
    for _ in range(30):
        problem = copp.solver.topp3_socp.Problem(robot.constraints, ref)
        profile = copp.solver.topp3_socp.solve(problem)
        t_final, _ = copp.interpolation.s_to_t_topp3(s, profile)
        done = best is not None and best - t_final < 1e-5 * t_final
        best = t_final if best is None else min(best, t_final)
        ref = profile.a
        if done:
            break
    return best, time.perf_counter() - clock
data = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "target/spline.json"))
vmax = np.array(data["max_velocity"])
amax = np.array(data["max_acceleration"])
jmax = np.array(data["max_jerk"])
grid_n = int(sys.argv[2]) if len(sys.argv) > 2 else 6001
ratios, checked, misses, ms, convex, jerk_ratios = [], [], [], [], [], []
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
    convex.append(abs(case["duration_convex"] - case["duration_program"]) / ref)
    jerk = case["duration_jerk"]
    jtxt = f"{jerk:.4f} s ({jerk / ref:.4f}x)" if jerk is not None else case["jerk_error"]
    if copp is not None and jerk is not None:
        cref, csec = copp_topp3(case, vmax, amax, jmax)
        jerk_ratios.append(jerk / cref)
        jtxt += f", copp TOPP3 {cref:.4f} s ({jerk / cref:.4f}x, copp {csec:.1f} s)"
    print(f"seed {case['seed']}: {case['waypoints']} waypoints, length {case['path_length']:.3f} rad, "
          f"TOPP-RA {ref:.4f} s, ours {case['duration_program']:.4f} s ({r:.4f}x), "
          f"as checked {case['duration_no_jerk']:.4f} s ({c:.4f}x), with jerk {jtxt}, "
          f"miss {case['waypoint_miss']:.1e} rad, sections {case['sections']}")
print(f"{len(ratios)} paths: program/TOPP-RA worst {max(ratios):.4f}x, mean {np.mean(ratios):.4f}x; "
      f"as checked worst {max(checked):.4f}x; waypoint miss worst {max(misses):.1e} rad; "
      f"no-jerk solve mean {np.mean(ms):.1f} ms; convex program vs default method worst "
      f"{max(convex):.1e} of TOPP-RA's time")
if jerk_ratios:
    print(f"with jerk: ours/copp TOPP3 worst {max(jerk_ratios):.4f}x, mean {np.mean(jerk_ratios):.4f}x "
          f"over {len(jerk_ratios)} paths")
