"""`Robot`: a differential-drive robot described by a robot file or a built-in preset."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

from utilitor import _core


@dataclass(frozen=True)
class Preset:
    """A built-in robot: its name, a one-line summary, and its robot file (with sources)."""

    name: str
    summary: str
    source: str


def presets() -> list[Preset]:
    """Every built-in robot preset."""
    return [Preset(*p) for p in _core.presets()]


class Robot:
    """A type (2,0) differential-drive robot driven by the voltages on its two DC motors.

    Build one with :meth:`from_yaml` or :meth:`preset`. ``robot.constants`` gives the derived
    constants a1…a4 of the paper's eq. (6) (never configured directly), the time constants near
    rest τ_u = a1/(2·a4) and τ_ω = a2/(a4·d²), and the top speed r·E_max/a4.

    >>> robot = Robot.preset("ivwan")
    >>> round(robot.constants["a4"], 4)   # kb + Ra·De/ka = 0.8 + 0.3·0.1/0.8
    0.8375
    """

    def __init__(self, core: _core.Robot) -> None:
        self._core = core

    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str]) -> Robot:
        """Loads a robot file; raises :class:`utilitor.errors.LoadError` naming the bad line."""
        return cls(_core.Robot.from_yaml(os.fspath(path)))

    @classmethod
    def preset(cls, name: str) -> Robot:
        """A built-in robot (see :func:`presets`)."""
        return cls(_core.Robot.preset(name))

    @property
    def name(self) -> str:
        """The robot's name."""
        return self._core.name

    @property
    def model(self) -> str:
        """The dynamics model: ``"voltage"`` (eq. 6) or ``"identified"`` (θ1…θ6)."""
        return self._core.model

    @property
    def constants(self) -> dict[str, Any]:
        """a1…a4, tau_u, tau_omega, top_speed, wheel-referred motor constants, theta."""
        return self._core.constants()

    @property
    def spec(self) -> dict[str, Any]:
        """Every parameter of the robot file, defaults filled in."""
        return self._core.spec()

    @property
    def max_voltage(self) -> float:
        """E_max, the driver's saturation voltage, V."""
        return float(self.spec["driver"]["max_voltage"])

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, model={self.model!r})"
