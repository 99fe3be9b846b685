"""The reference workload in IR-SIM (`ir-sim` on PyPI), headless: the same obstacles and start
poses, diff-drive robots of radius 0.2 m with a 2D LiDAR of 9 beams over 360° (every 45°, the beam
at ±180° twice: the 8 sensors of the workload), range 3 m, the same rule, `collision_mode: stop`.
Used by benchmarks/run.py."""

from __future__ import annotations

import math
import os
import tempfile
import time

import numpy as np
import yaml
from numpy_baseline import setup
from workload import ARENA, PERIOD, RADIUS, RANGE, obstacles


def world_yaml(n: int) -> str:
    circles, boxes = obstacles()
    pos, yaw, _, _ = setup(n)
    spec = {
        "world": {
            "height": 2 * ARENA,
            "width": 2 * ARENA,
            "step_time": PERIOD,
            "offset": [-ARENA, -ARENA],
            "collision_mode": "stop",
        },
        "robot": [
            {
                "number": n,
                "distribution": {"name": "manual"},
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": RADIUS},
                "state": [[float(p[0]), float(p[1]), float(a)] for p, a in zip(pos, yaw, strict=True)],
                "goal": [[float(p[0]), float(p[1]), 0.0] for p in pos],
                "sensors": [
                    {"name": "lidar2d", "range_min": 0.01, "range_max": RANGE, "angle_range": 2 * math.pi, "number": 9}
                ],
            }
        ],
        "obstacle": [
            {
                "number": len(circles),
                "distribution": {"name": "manual"},
                "shape": {"name": "circle", "radius": 0.3},
                "state": [[x, y, 0.0] for x, y, _ in circles],
            },
            {
                "number": len(boxes),
                "distribution": {"name": "manual"},
                "shape": {"name": "rectangle", "length": 0.6, "width": 0.6},
                "state": [[x, y, a] for x, y, a in boxes],
            },
        ],
    }
    return yaml.safe_dump(spec)


def measure(n: int, steps: int) -> float:
    """Seconds of the stepping loop."""
    import irsim

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bench.yaml")
        with open(path, "w") as f:
            f.write(world_yaml(n))
        env = irsim.make(path, display=False, log_level="ERROR")
    robots = env.robot_list
    start = time.perf_counter()
    for _ in range(steps):
        actions = []
        for r in robots:
            scan = np.minimum(np.asarray(r.get_lidar_scan()["ranges"], dtype=float), RANGE)
            # beams at −180°, −135°, …, +180°: 4 is ahead, 3 and 5 at ∓45°, 6 left, 2 right
            front = min(scan[3], scan[4], scan[5])
            u = 0.8 * 1.3 * min(front / RANGE, 1.0)
            w = 4.8 * float(np.clip((scan[6] - scan[2]) / RANGE, -1, 1))
            actions.append(np.array([[u], [w]]))
        env.step(actions, action_id=0)
    return time.perf_counter() - start
