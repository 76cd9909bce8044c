"""The binding's overhead on `plan/blended/3` (the default cell, blended timing, 3 discs).

    python python/benches/overhead.py [RUNS]

For each run: the wall-clock time of `tamp.plan()` as Python sees it, and the pipeline's own
`summary["planning_time"]` (measured inside Rust, from the first stage to the validated
output). Their difference is what the binding adds: the argument conversion, the GIL release,
building the result object. Reading the five numpy arrays is timed separately (a copy of
n × 6 values each, paid only when read). Prints medians.
"""

import statistics
import sys
import time

import tamp

runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10
tamp.plan()  # warm up
wall, inner, arrays = [], [], []
for _ in range(runs):
    t0 = time.perf_counter()
    plan = tamp.plan()
    t1 = time.perf_counter()
    for name in ("time", "positions", "velocities", "accelerations", "jerks"):
        getattr(plan, name)
    t2 = time.perf_counter()
    wall.append(t1 - t0)
    inner.append(plan.summary["planning_time"])
    arrays.append(t2 - t1)
w, i, a = (statistics.median(x) for x in (wall, inner, arrays))
print(f"runs {runs}: tamp.plan() {w * 1e3:.2f} ms, pipeline {i * 1e3:.2f} ms, "
      f"binding {(w - i) * 1e3:.3f} ms = {100 * (w - i) / i:.2f} %; "
      f"reading the 5 arrays ({len(plan)} samples) {a * 1e3:.3f} ms = {100 * a / i:.2f} %")
