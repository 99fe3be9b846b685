"""Runs the reference workload (workload.py) for every simulator at every N, side by side, and
records robot-steps per second of the stepping loop (median of 3) and peak RSS.

    python benchmarks/run.py                 # N = 1, 10, 100, 1000, 10000; 1000 steps
    python benchmarks/run.py --quick         # N = 10, 100 steps: keeps the harness working (CI)
    python benchmarks/run.py --ns 1000 --simulators utilitor-full enki   # some rows again

Writes benchmarks/results/<date>-<host>.json, the table in benchmarks/RESULTS.md and
benchmarks/results/<date>-<host>.png (log-log robot-steps/s against N).
Each measurement runs in a fresh process, so peak RSS is its own.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

# OpenBLAS's idle threads spin and take cores from the simulators on a 2-core machine; no
# simulator here does BLAS work, so every measurement runs with one OpenBLAS thread.
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}

SIMULATORS = {
    "utilitor-bsa": "utilitor: the rule as BSA patterns, RK4 voltage model at dt = T/2, 8 one-ray sonars",
    "utilitor-bsa-3ray": "utilitor: as utilitor-bsa with Enki's sensor layout, 8 sonars of 3 rays over ±15°",
    "utilitor-full": "utilitor: IVWAN-like, RK4 voltage model at dt = 1 ms, 8 sonars of 5-ray 15° cones",
    "numpy": "NumPy + SciPy k-d tree, unicycle kinematics, 8 one-ray sensors (the write-it-yourself baseline)",
    "enki": "Enki (Debian libenki-dev) through its C++ API: 8 IR sensors of 3 rays over ±15°, its own physics",
    "irsim": "IR-SIM (ir-sim on PyPI), headless, a 2D LiDAR of 9 beams every 45°; at most 20 000 robot-steps a run",
}


#: Each utilitor row's sensors and RK4 step: (rays per sonar, field of view rad, dt s).
UTILITOR_LAYOUTS = {
    "utilitor-bsa": (1, 0.01, 0.025),
    "utilitor-bsa-3ray": (3, 0.5236, 0.025),
    "utilitor-full": (5, 0.2618, 0.001),
}


def enki_binary() -> Path:
    """Compiles the Enki harness once (into benchmarks/results/.build, not committed)."""
    build = HERE / "results" / ".build"
    build.mkdir(parents=True, exist_ok=True)
    exe = build / "enki_harness"
    src = HERE / "enki_harness.cpp"
    if not exe.exists() or exe.stat().st_mtime < src.stat().st_mtime:
        subprocess.run(["g++", "-O2", "-std=c++17", str(src), "-lenki", "-o", str(exe)], check=True)
    return exe


def measure(sim: str, n: int, steps: int) -> dict:
    """One measurement in this process: seconds of the stepping loop only."""
    if sim == "enki":
        import numpy_baseline as nb
        from workload import obstacles

        circles, boxes = obstacles()
        pos, yaw, _, _ = nb.setup(n)
        lines = [f"circle {x} {y} {r}" for x, y, r in circles] + [f"box {x} {y} {a}" for x, y, a in boxes]
        lines += [f"robot {p[0]} {p[1]} {a}" for p, a in zip(pos, yaw, strict=True)]
        out = subprocess.run(
            [str(enki_binary()), str(steps)], input="\n".join(lines), capture_output=True, text=True, check=True
        )
        wall = json.loads(out.stdout)["wall_s"]
        rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        return {"wall_s": wall, "robot_steps_per_s": n * steps / wall, "peak_rss_mb": rss_mb}
    if sim == "irsim":
        import irsim_harness

        steps = max(2, min(steps, 20_000 // n))  # IR-SIM steps ~1000 robots/s: keep a run under a minute
        wall = irsim_harness.measure(n, steps)
        rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        return {"wall_s": wall, "robot_steps_per_s": n * steps / wall, "peak_rss_mb": rss_mb}
    if sim == "numpy":
        import numpy_baseline as nb

        pos, yaw, centres, radii = nb.setup(n)
        start = time.perf_counter()
        for _ in range(steps):
            pos, yaw = nb.step(pos, yaw, centres, radii)
        wall = time.perf_counter() - start
    else:
        import utilitor
        from workload import PERIOD, scenario_yaml

        rays, field_of_view, dt = UTILITOR_LAYOUTS[sim]
        with tempfile.TemporaryDirectory() as d:
            f = Path(d) / "bench.yaml"
            f.write_text(scenario_yaml(n, rays, field_of_view, dt))
            sc = utilitor.Scenario.load(f)
        sim = utilitor.Simulation.from_scenario(sc, duration=steps * PERIOD)  # placement happens here
        start = time.perf_counter()
        sim.step(steps)
        wall = time.perf_counter() - start
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"wall_s": wall, "robot_steps_per_s": n * steps / wall, "peak_rss_mb": rss_mb}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="N = 10, 100 steps, one repeat")
    parser.add_argument("--ns", type=int, nargs="+", default=[1, 10, 100, 1000, 10000])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument(
        "--simulators", nargs="+", choices=list(SIMULATORS), default=list(SIMULATORS), help="a subset (default: all)"
    )
    parser.add_argument("--one", nargs=3, metavar=("SIM", "N", "STEPS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(measure(args.one[0], int(args.one[1]), int(args.one[2]))))
        return
    ns, steps, repeats = ([10], 100, 1) if args.quick else (args.ns, args.steps, 3)
    rows = []
    for n in ns:
        for sim in args.simulators:
            if n > 1000 and not sim.startswith("utilitor"):
                continue  # the peers' arenas are the fixed 20 × 20 m (and Enki's, IR-SIM's cost grows as N²)
            runs = []
            for _ in range(repeats):
                out = subprocess.run(
                    [sys.executable, __file__, "--one", sim, str(n), str(steps)],
                    capture_output=True,
                    text=True,
                    check=True,
                    env=ENV,
                )
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            best = statistics.median(r["robot_steps_per_s"] for r in runs)
            rows.append(
                {
                    "simulator": sim,
                    "n": n,
                    "steps": steps,
                    "robot_steps_per_s": best,
                    "peak_rss_mb": max(r["peak_rss_mb"] for r in runs),
                    "repeats": repeats,
                }
            )
            print(f"{sim:>14}  N = {n:>6}  {best:>12.0f} robot-steps/s  {rows[-1]['peak_rss_mb']:.0f} MB", flush=True)
    if args.quick:
        return
    import utilitor

    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor(),
    )
    meta = {
        "date": datetime.date.today().isoformat(),
        "host": platform.node(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "threads": os.cpu_count(),
        "python": platform.python_version(),
        "utilitor": utilitor.__version__,
        "command": " ".join(["python", "benchmarks/run.py", *sys.argv[1:]]),
        "steps": steps,
    }
    stem = f"{meta['date']}-{meta['host']}"
    # A run of some N adds to (or replaces) the rows of earlier runs of the day on this host.
    earlier = HERE / "results" / f"{stem}.json"
    if earlier.exists():
        previous = json.loads(earlier.read_text())
        fresh = {(r["simulator"], r["n"]) for r in rows}
        rows = [r for r in previous["rows"] if (r["simulator"], r["n"]) not in fresh] + rows
        meta["command"] = "; ".join(dict.fromkeys([previous["meta"]["command"], meta["command"]]))
    (HERE / "results" / f"{stem}.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    write_table(meta, rows, stem)
    plot(rows, HERE / "results" / f"{stem}.png")


def write_table(meta: dict, rows: list[dict], stem: str) -> None:
    ns = sorted({r["n"] for r in rows})
    lines = [f"| simulator | {' | '.join(f'N = {n}' for n in ns)} |", "|---|" + "---|" * len(ns)]
    for sim in SIMULATORS:
        cells = []
        for n in ns:
            r = next((x for x in rows if x["simulator"] == sim and x["n"] == n), None)
            cells.append(f"{r['robot_steps_per_s']:,.0f} ({r['peak_rss_mb']:.0f} MB)" if r else "—")
        lines.append(f"| {sim} | {' | '.join(cells)} |")
    table = "\n".join(lines)
    text = (HERE / "RESULTS.md").read_text() if (HERE / "RESULTS.md").exists() else ""
    marker = "<!-- table -->"
    block = (
        f"{marker}\nMeasured {meta['date']} on {meta['host']}: {meta['cpu']}, {meta['cores']} cores, "
        f"{meta['threads']} threads, Python {meta['python']}, utilitor {meta['utilitor']}; `{meta['command']}`. "
        f"Robot-steps per second of the stepping loop (median of 3), peak RSS of the process in brackets. "
        f"Plot: `results/{stem}.png`.\n\n{table}\n{marker}"
    )
    if marker in text:
        head, _, rest = text.partition(marker)
        _, _, tail = rest.partition(marker)
        text = head + block + tail
    else:
        text += "\n" + block + "\n"
    (HERE / "RESULTS.md").write_text(text)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    for sim in SIMULATORS:
        pts = sorted((r["n"], r["robot_steps_per_s"]) for r in rows if r["simulator"] == sim)
        if pts:
            ax.loglog(*zip(*pts, strict=True), "o-", label=sim)
    ax.set_xlabel("robots N")
    ax.set_ylabel("robot-steps per second")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("The reference workload, side by side")
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
