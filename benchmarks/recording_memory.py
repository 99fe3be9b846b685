"""Peak RSS of recording a run, and of exporting one, at 1× and 10× a scenario's duration: a
recording that streams to disk stays flat as the run grows.

    python benchmarks/recording_memory.py                    # errand: 90 s and 900 s
    python benchmarks/recording_memory.py --scenario wander --durations 60 600

Each measurement runs in a fresh process, which prints its own peak RSS
(``resource.getrusage``): ``record csv`` and ``record mcap`` run the scenario as
``utilitor run SCENARIO --duration D --record FMT`` does (``utilitor.run(out=…, formats=(FMT,))``,
keeping at most 5 000 rows per robot for the pictures, which are not drawn);
``export mcap`` and ``export rosbag2`` run ``utilitor export DIR --mcap`` / ``--rosbag2 OUT`` on
the csv run's folder.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Rows per robot a run keeps in memory for its pictures (``utilitor run`` keeps as many).
KEEP_ROWS = 5000
CASES = ("record csv", "record mcap", "export mcap", "export rosbag2")


def measure(case: str, scenario: str, duration: float, folder: Path) -> None:
    """Runs one case in this process and prints ``{"rss_mb", "wall_s"}`` as JSON."""
    import utilitor
    from utilitor.cli import main

    start = time.perf_counter()
    kind, fmt = case.split()
    if kind == "record":
        utilitor.run(scenario, duration=duration, out=folder, formats=(fmt,), keep=KEEP_ROWS)
    else:
        out = ["--mcap", str(folder / "export.mcap")] if fmt == "mcap" else ["--rosbag2", str(folder / "bag")]
        assert main(["export", str(folder), *out, "--quiet"]) == 0
    wall = time.perf_counter() - start
    rss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    print(json.dumps({"rss_mb": rss_kb / 1024, "wall_s": wall}))


def _child(case: str, scenario: str, duration: float, folder: Path) -> dict[str, float]:
    args = [sys.executable, __file__, "--measure", case, "--scenario", scenario, "--folder", str(folder)]
    p = subprocess.run([*args, "--durations", str(duration)], capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="errand")
    parser.add_argument(
        "--durations", type=float, nargs="+", help="simulated seconds (default: 1× and 10× the scenario's)"
    )
    parser.add_argument("--measure", choices=CASES, help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        measure(args.measure, args.scenario, args.durations[0], args.folder)
        return
    import utilitor

    base = utilitor.Scenario.load(args.scenario).meta["duration"]
    durations = args.durations or [base, 10 * base]
    results: dict[str, list[dict[str, float]]] = {case: [] for case in CASES}
    with tempfile.TemporaryDirectory() as tmp:
        for d in durations:
            folder = Path(tmp) / f"{d:g}"
            for case in CASES:  # "record csv" first: the exports read its folder
                results[case].append(_child(case, args.scenario, d, folder))
    cpu = platform.processor() or platform.machine()
    print(f"{args.scenario}, Python {platform.python_version()}, utilitor {utilitor.__version__}, {cpu}")
    print("| case | " + " | ".join(f"{d:g} s" for d in durations) + " | growth |")
    print("|---|" + "---|" * (len(durations) + 1))
    for case, rows in results.items():
        cells = [f"{r['rss_mb']:.1f} MB ({r['wall_s']:.1f} s)" for r in rows]
        print(f"| {case} | " + " | ".join(cells) + f" | {rows[-1]['rss_mb'] - rows[0]['rss_mb']:+.1f} MB |")


if __name__ == "__main__":
    main()
