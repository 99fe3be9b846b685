"""Pictures of runs. Everything that draws lives here; the core only computes.

- :func:`trajectory` — the XY path of G (the paper's Fig. 3a): equal axis scale, start and
  end marked, heading arrows, the path coloured by schedule segment, the robot's body drawn
  at the start and at the end.
- :func:`drive_signals` — voltages, speeds and currents against time (Fig. 3b).
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from utilitor.drive import Trajectory

_SEGMENT_COLOURS = plt.get_cmap("tab10").colors


def _segments(traj: Trajectory) -> list[tuple[int, int, str]]:
    """Row ranges [start, end] over which the applied voltages stay the same, with a label."""
    er, el = traj["e_right"], traj["e_left"]
    change = np.flatnonzero((np.diff(er) != 0) | (np.diff(el) != 0)) + 1
    starts = [0, *change.tolist()]
    ends = [*change.tolist(), len(traj) - 1]
    return [
        (s, e, f"{motion(er[s], el[s])}: E_r = {er[s]:.3g} V, E_l = {el[s]:.3g} V")
        for s, e in zip(starts, ends, strict=True)
    ]


def motion(e_right: float, e_left: float) -> str:
    """The motion of Fig. 2(b) that a pair of voltages makes."""
    if e_right == 0 and e_left == 0:
        return "0 V (motors brake)"
    if e_right == e_left:
        return "straight line" if e_right > 0 else "reverse"
    if e_left == 0:
        return "circle about the left wheel"
    if e_right == 0:
        return "circle about the right wheel"
    if e_right == -e_left:
        return "spin about B"
    return "curve"


def trajectory(traj: Trajectory, path: str | os.PathLike[str], title: str | None = None) -> Path:
    """Draws the path of G in the XY plane and writes it to ``path`` (PNG or SVG)."""
    x, y, phi = traj["x"], traj["y"], traj["phi"]
    radius = float(traj.robot.spec["body_radius"])
    fig, ax = plt.subplots(figsize=(7.5, 6.5), layout="constrained")
    colours = iter(_SEGMENT_COLOURS)
    braking_labelled = False
    for s, e, label in _segments(traj):
        if label.startswith("0 V"):
            ax.plot(
                x[s : e + 1],
                y[s : e + 1],
                lw=1.5,
                color="0.6",
                ls="--",
                label=None if braking_labelled else "0 V: the motors brake",
            )
            braking_labelled = True
        else:
            ax.plot(x[s : e + 1], y[s : e + 1], lw=2, color=next(colours, "k"), label=label)
    ax.plot(traj["axle_x"], traj["axle_y"], lw=0.8, ls=":", color="0.4", label="axle centre B")
    # Heading arrows every so many metres of path, so a spin in place does not bury the picture.
    step = np.hypot(np.diff(x), np.diff(y)).sum() / 20 or 1.0
    travelled = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    k = np.unique(np.searchsorted(travelled, np.arange(0.0, travelled[-1], step)))
    ax.quiver(
        x[k],
        y[k],
        np.cos(phi[k]),
        np.sin(phi[k]),
        angles="xy",
        scale_units="inches",
        scale=5.0,
        width=0.003,
        color="0.25",
        zorder=3,
    )
    for k, colour, name in ((0, "tab:green", "start"), (len(traj) - 1, "tab:red", "end")):
        ax.add_patch(Circle((x[k], y[k]), radius, fill=False, ec=colour, lw=1.5, ls="--"))
        ax.plot(x[k], y[k], "o" if name == "start" else "s", color=colour, ms=9, label=name, zorder=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"{traj.robot.name}: path of the centre of mass G")
    ax.legend(loc="best", fontsize=8)
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def drive_signals(traj: Trajectory, path: str | os.PathLike[str], title: str | None = None) -> Path:
    """Draws applied voltages, speeds and motor currents against time and writes them to ``path``."""
    t = traj["t"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True, layout="constrained")
    ax = axes[0]
    ax.step(t, traj["e_right"], where="post", label="E_r (right)", lw=1.8)
    ax.step(t, traj["e_left"], where="post", label="E_l (left)", lw=1.8, ls="--")
    ax.set_ylabel("voltage [V]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    ax.plot(t, traj["u"], label="u [m/s]", color="tab:blue")
    ax.set_ylabel("u [m/s]", color="tab:blue")
    twin = ax.twinx()
    twin.plot(t, traj["omega"], label="ω [rad/s]", color="tab:orange")
    twin.set_ylabel("ω [rad/s]", color="tab:orange")
    ax = axes[2]
    ax.plot(t, traj["i_right"], label="i_r (right)")
    ax.plot(t, traj["i_left"], label="i_l (left)", ls="--")
    ax.set_ylabel("current [A]")
    ax.set_xlabel("t [s]")
    ax.legend(loc="upper right", fontsize=8)
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[0].set_title(title or f"{traj.robot.name}: driving signals and response")
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["drive_signals", "trajectory"]
