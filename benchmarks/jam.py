"""How the reference workload jams: every 10 simulated seconds, the share of robots standing
(|u| < 1 mm/s), standing still (|u| and |ω| < 10⁻³) and hardly moved (< 1 cm in those 10 s).

    python benchmarks/jam.py [--n 1000] [ROW]          # ROW: utilitor-full (default), utilitor-bsa, …
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import utilitor
from run import UTILITOR_LAYOUTS
from workload import PERIOD, scenario_yaml

STEPS = 1000  # the benchmark's


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("row", nargs="?", default="utilitor-full", choices=list(UTILITOR_LAYOUTS))
    parser.add_argument("--n", type=int, default=1000)
    args = parser.parse_args()
    rays, field_of_view, dt = UTILITOR_LAYOUTS[args.row]
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "bench.yaml"
        f.write_text(scenario_yaml(args.n, rays, field_of_view, dt))
        scenario = utilitor.Scenario.load(f)
    sim = utilitor.Simulation.from_scenario(scenario, duration=STEPS * PERIOD)
    every = round(10.0 / PERIOD)
    for _ in range(STEPS // every):
        before = np.array(sim.poses())
        sim.step(every)
        u, omega = np.asarray(sim.velocities()).T
        moved = np.hypot(*(np.asarray(sim.poses())[:, :2] - before[:, :2]).T)
        standing = np.abs(u) < 1e-3
        still = standing & (np.abs(omega) < 1e-3)
        print(
            f"t = {sim.time:4.0f} s  standing {standing.mean():4.0%}  still {still.mean():4.0%}"
            f"  moved < 1 cm in 10 s {(moved < 0.01).mean():4.0%}"
        )


if __name__ == "__main__":
    main()
