#!/usr/bin/env python3
"""Writes a `tamp retime` input of N dense waypoints (1 mrad apart along a smooth curve, the
shape of the motion bench's `dense` path) to standard output.

    scripts/retime_waypoints.py 100000 > /tmp/w100k.json
    /usr/bin/time -v target/release/tamp retime /tmp/w100k.json --no-jerk-limit -o /tmp/out.json
"""
import json
import math
import sys


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    waypoints = []
    for i in range(n):
        x = i * 1e-3
        waypoints.append(
            [0.5 * math.sin(0.1 * x), -1.2 + 0.01 * x, 1.0, 0.3 * math.cos(x), 0.2, 0.0]
        )
    json.dump({"waypoints": waypoints}, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
