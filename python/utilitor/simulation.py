"""`Simulation`: a scenario stepped from Python — for external controllers, learning loops and
notebooks. Stepping releases the GIL and runs the robots on all cores (or ``threads``).

>>> import utilitor
>>> sim = utilitor.Simulation.from_scenario("wander", robots=8)
>>> sim.step(20)
20
>>> sim.poses().shape, round(sim.time, 2)
((8, 3), 1.0)
"""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from utilitor import _core
from utilitor.run import RobotRun, Run, Scenario, _robot


class Simulation:
    """A scenario in motion, one control period at a time.

    Arrays are (N, …) in robot order: :meth:`poses` (x, y, φ of G), :meth:`velocities` (u, ω),
    :meth:`readings` (each robot's sonars, REP 117). :meth:`set_voltages` takes the motors over
    with an (N, 2) array of (e_right, e_left) volts — the behaviours still run, their output is
    ignored — until :meth:`release`.
    """

    def __init__(self, core: _core.Simulation, scenario: Scenario) -> None:
        self._core = core
        self.scenario = scenario

    @classmethod
    def from_scenario(
        cls,
        scenario: Scenario | str | os.PathLike[str] | dict[str, Any],
        seed: int | None = None,
        duration: float | None = None,
        threads: int | None = None,
        robots: int | None = None,
        record: bool = False,
    ) -> Simulation:
        """A simulation of a scenario file, a built-in's name, a :class:`Scenario`, or a dict
        with the keys of a scenario file (relative paths then start at the current folder)."""
        if isinstance(scenario, dict):
            sc = Scenario(_core.Scenario.from_text("<dict>", json.dumps(scenario), os.getcwd()), "<dict>")
        elif isinstance(scenario, Scenario):
            sc = scenario
        else:
            sc = Scenario.load(scenario)
        if robots is not None:
            sc = Scenario(sc._core.with_copies(int(robots)), sc.source)
        return cls(_core.Simulation(sc._core, seed, duration, threads, record), sc)

    def step(self, n: int = 1) -> int:
        """Runs ``n`` control periods (fewer at the end); returns how many ran."""
        return self._core.step(int(n))

    @property
    def time(self) -> float:
        """Simulated time of the current state, s."""
        return self._core.time

    @property
    def done(self) -> bool:
        """Whether the run's duration is reached."""
        return self._core.done

    @property
    def threads(self) -> int:
        """Threads stepping the robots."""
        return self._core.threads

    def poses(self) -> np.ndarray:
        """(N, 3): x, y, φ of each robot's centre of mass G."""
        return self._core.poses()

    def velocities(self) -> np.ndarray:
        """(N, 2): u, ω."""
        return self._core.velocities()

    def readings(self) -> np.ndarray:
        """(N, S): each robot's latest sonar readings, m (inf: no echo; NaN pads shorter rows)."""
        return self._core.readings()

    def set_voltages(self, volts: Any) -> None:
        """Commands every robot's motors from now on: (N, 2) of (e_right, e_left), V."""
        self._core.set_voltages(np.ascontiguousarray(volts, dtype=np.float64).reshape(-1, 2))

    def release(self) -> None:
        """Hands the motors back to the behaviours."""
        self._core.release()

    def run(self) -> Run:
        """What was recorded so far (``record=True``), as :func:`utilitor.run` returns it."""
        robots, steps, seed, duration = self._core.record()
        return Run(self.scenario, [RobotRun(**_robot(r)) for r in robots], steps, seed, duration)
