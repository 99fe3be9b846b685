"""Scenario runs: `Scenario`, `run()` and what a run leaves behind (`Run`, `RobotRun`).

A run writes, when given an output folder: ``summary.json`` (scenario, seed, duration, and per
robot its distance, collisions, final pose, final battery, goals reached and events),
``timeline.csv`` (one row per control period and robot: pose, speeds, voltages, currents, every
stimulus, every pattern's response and utility, each degree of freedom's resultant, the script
and the packet), and pictures (see :mod:`utilitor.plot`).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from utilitor import _core
from utilitor.world import World


def scenarios() -> list[tuple[str, str]]:
    """The built-in scenarios: (name, summary)."""
    return [(n, s) for n, s, _ in _core.scenarios()]


def scenario_text(name: str) -> str:
    """The file of built-in scenario ``name``, self-contained: saved anywhere it runs unchanged."""
    for n, _, text in _core.scenarios():
        if n == name:
            return text
    from utilitor.errors import LoadError

    names = ", ".join(n for n, _, _ in _core.scenarios())
    raise LoadError(f"error: no built-in scenario '{name}'; built-ins: {names}")


class Scenario:
    """A scenario file or a built-in (``builtin:NAME``, or just ``NAME`` for a built-in)."""

    def __init__(self, core: _core.Scenario, source: str) -> None:
        self._core = core
        self.source = source

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scenario:
        """Loads a scenario; a bare name that is no file but a built-in loads the built-in."""
        text = os.fspath(path)
        if not os.path.isfile(text) and not text.startswith("builtin:") and text in {n for n, _ in scenarios()}:
            text = f"builtin:{text}"
        return cls(_core.Scenario.load(text), text)

    @property
    def meta(self) -> dict[str, Any]:
        """name, description, duration, seed, control_period, dt, robots."""
        return self._core.meta()

    @property
    def world(self) -> World:
        """The scenario's world."""
        return World(self._core.world())

    def goals(self) -> list[list[tuple[float, float]]]:
        """Each robot's goals."""
        return self._core.goals()

    def pattern_curves(self, robot: int = 0) -> list[dict[str, Any]]:
        """Each pattern's f_r and f_u sampled over its span (for Fig. 4-style pictures)."""
        return self._core.pattern_curves(robot)


@dataclass
class RobotRun:
    """One robot's run: timeline columns (numpy), events ``(t, type, name)``, and totals."""

    name: str
    columns: dict[str, np.ndarray]
    order: list[str]
    events: list[tuple[float, str, str]]
    scripts: list[str]
    packets: list[str]
    patterns: list[str]
    stimuli: list[str]
    distance: float
    collisions: int
    final_pose: tuple[float, float, float]
    battery_final: float | None
    goals_reached: int
    energy: float

    def __getitem__(self, column: str) -> np.ndarray:
        return self.columns[column]

    def script_at(self, k: int) -> str:
        """The running script at row ``k``."""
        return self.scripts[int(self.columns["script"][k])]

    def packet_at(self, k: int) -> str:
        """The active packet at row ``k`` ('' when none)."""
        p = int(self.columns["packet"][k])
        return self.packets[p] if p >= 0 else ""

    def summary(self) -> dict[str, Any]:
        """The robot's part of ``summary.json``."""
        return {
            "name": self.name,
            "distance": self.distance,
            "collisions": self.collisions,
            "final_pose": list(self.final_pose),
            "battery_final": self.battery_final,
            "goals_reached": self.goals_reached,
            "energy_j": self.energy,
            "events": [{"t": t, "type": kind, "name": name} for t, kind, name in self.events],
        }


class Run:
    """A finished run of a :class:`Scenario`."""

    def __init__(self, scenario: Scenario, robots: list[RobotRun], steps: int, seed: int, duration: float):
        self.scenario = scenario
        self.robots = robots
        self.steps = steps
        self.seed = seed
        self.duration = duration
        #: Speed of the run: robot_steps_per_s, wall_s, threads, steps, robots.
        self.performance: dict[str, Any] = {}

    def summary(self) -> dict[str, Any]:
        """What ``summary.json`` holds."""
        return {
            "scenario": self.scenario.meta["name"],
            "seed": self.seed,
            "duration": self.duration,
            "robots": [r.summary() for r in self.robots],
            "performance": self.performance,
        }

    def write_summary(self, path: str | os.PathLike[str]) -> Path:
        """Writes ``summary.json``."""
        path = Path(path)
        path.write_text(json.dumps(self.summary(), indent=2, allow_nan=False, default=_no_inf) + "\n")
        return path

    def write_timeline(self, path: str | os.PathLike[str]) -> Path:
        """Writes ``timeline.csv``: a ``robot`` column, then each robot's columns (the union, in
        first-seen order; empty where a robot lacks one), ``script`` and ``packet`` by name."""
        header: list[str] = ["robot"]
        for r in self.robots:
            header += [c for c in r.order if c not in header]
        path = Path(path)
        with path.open("w", newline="") as f:
            f.write(",".join(header) + "\n")
            for r in self.robots:
                cols = {c: r.columns[c].tolist() for c in r.order}
                n = len(r.columns["t"])
                for k in range(n):
                    cells = []
                    for c in header:
                        if c == "robot":
                            cells.append(r.name)
                        elif c == "script":
                            cells.append(r.script_at(k))
                        elif c == "packet":
                            cells.append(r.packet_at(k))
                        elif c in cols:
                            cells.append(_fmt(cols[c][k]))
                        else:
                            cells.append("")
                    f.write(",".join(cells) + "\n")
        return path


def _fmt(v: float) -> str:
    if math.isnan(v):
        return ""
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def _no_inf(o: Any) -> Any:
    raise TypeError(f"not JSON: {o!r}")


def _progress_bar(label: str, enabled: bool):
    """A progress callback: a bar on a terminal, a few plain lines otherwise, nothing when quiet."""
    if not enabled:
        return None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=100, desc=label, unit="%", leave=False, file=sys.stderr)

        def update(fraction: float) -> None:
            bar.n = round(100 * fraction)
            bar.refresh()
            if fraction >= 1.0:
                bar.close()

        return update
    last = [-1]

    def plain(fraction: float) -> None:
        step = int(fraction * 4)
        if step > last[0]:
            last[0] = step
            print(f"{label}: {round(100 * fraction)} %", file=sys.stderr)

    return plain


def run(
    scenario: Scenario | str | os.PathLike[str],
    seed: int | None = None,
    duration: float | None = None,
    stimuli: dict[str, Any] | None = None,
    patterns: dict[str, Any] | None = None,
    progress: bool = False,
    threads: int | None = None,
    robots: int | None = None,
    record: bool = True,
) -> Run:
    """Runs a scenario (a :class:`Scenario`, a file, or a built-in's name).

    ``stimuli`` and ``patterns`` give the Python callables of the scenario's external stimuli and
    patterns, by name: each is called with a dict of every stimulus so far (plus ``robot`` and
    ``t``) and returns a number (a stimulus) or ``(response, utility)`` (a pattern).

    >>> import utilitor
    >>> r = utilitor.run("errand", duration=2.0)
    >>> r.robots[0].events[0][1]
    'script_pushed'
    """
    sc = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
    if robots is not None:
        sc = Scenario(sc._core.with_copies(int(robots)), sc.source)
    callback = _progress_bar(f"run {sc.meta['name']}", progress)
    start = time.perf_counter()
    out, steps, used_seed, used_duration = _core.run(
        sc._core, duration, seed, stimuli, patterns, callback, threads, record
    )
    wall = time.perf_counter() - start
    result = Run(sc, [RobotRun(**_robot(r)) for r in out], steps, used_seed, used_duration)
    n = len(result.robots)
    result.performance = {
        "robot_steps_per_s": n * steps / wall if wall > 0 else None,
        "wall_s": wall,
        "threads": threads or os.cpu_count(),
        "steps": steps,
        "robots": n,
    }
    return result


def _robot(r: dict[str, Any]) -> dict[str, Any]:
    return {k: (dict(v) if k == "columns" else v) for k, v in r.items()}
