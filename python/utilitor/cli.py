"""The ``utilitor`` command line.

Every error a user can cause prints one ``error: …`` line per problem (file, place, key, fix) to
stderr and exits with status 2; a traceback is a bug.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from utilitor import __version__
from utilitor.drive import DEMO_DURATION, demo_schedule, drive
from utilitor.errors import UtilitorError
from utilitor.robot import Robot, presets


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _cmd_drive(args: argparse.Namespace) -> int:
    from utilitor import plot

    robot = Robot.from_yaml(args.robot) if args.robot else Robot.preset(args.preset)
    if args.demo:
        schedule: object = demo_schedule(robot)
        duration = args.duration or DEMO_DURATION
    else:
        schedule = args.schedule
        duration = args.duration
    traj = drive(robot, schedule, duration, dt=args.dt, control_period=args.control_period)  # type: ignore[arg-type]
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        if args.demo:
            with (out / "schedule.csv").open("w") as f:
                f.write("t,e_right,e_left\n")
                f.writelines(f"{t!r},{er!r},{el!r}\n" for t, er, el in traj.schedule)
        written = [
            traj.to_csv(out / "trajectory.csv"),
            plot.trajectory(traj, out / "trajectory.png"),
            plot.drive_signals(traj, out / "drive.png"),
        ]
    except OSError as e:
        raise UtilitorError(f"error: {out}: cannot write the results: {e.strerror or e}") from None
    if not args.quiet:
        x, y, phi = traj.x[-1], traj.y[-1], traj.phi[-1]
        print(
            f"{robot.name}: {len(traj)} rows over {traj.t[-1]:g} s, path {traj.distance():.2f} m, "
            f"final pose x = {x:.3f} m, y = {y:.3f} m, phi = {phi:.3f} rad"
        )
        for p in written:
            print(f"wrote {p}")
    return 0


def _cmd_presets(args: argparse.Namespace) -> int:
    if args.name:
        for p in presets():
            if p.name == args.name:
                print(p.source, end="")
                return 0
        Robot.preset(args.name)  # raises the error with its suggestion
    rows = [
        [
            "preset",
            "a1 V·s²",
            "a2 V·m²·s²",
            "a3 V·s²/m",
            "a4 V·s/rad",
            "top speed",
            "τ_u s",
            "τ_ω s",
        ]
    ]
    for p in presets():
        c = Robot.preset(p.name).constants
        speed = f"{c['top_speed']:.2f} m/s ({c['top_speed'] * 3.6:.1f} km/h)"
        rows.append(
            [
                p.name,
                *(f"{c[k]:.4g}" for k in ("a1", "a2", "a3", "a4")),
                speed,
                f"{c['tau_u']:.3f}",
                f"{c['tau_omega']:.3f}",
            ]
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(r, widths, strict=True))))
    print()
    for p in presets():
        print(f"{p.name}: {p.summary}")
    print("\n`utilitor presets NAME` prints a preset's robot file, with its sources, to copy and edit.")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="utilitor",
        description="Behaviour-based control of voltage-driven differential-drive robots (the IVWAN model).",
    )
    parser.add_argument("--version", action="version", version=f"utilitor {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    d = sub.add_parser(
        "drive",
        help="drive a robot under a schedule of motor voltages",
        description="Drive a robot from rest at the origin under piecewise-constant motor voltages; "
        "write trajectory.csv, trajectory.png (XY path, Fig. 3a) and drive.png (signals, Fig. 3b).",
    )
    which = d.add_mutually_exclusive_group(required=True)
    which.add_argument("--robot", metavar="FILE", help="robot file (YAML)")
    which.add_argument("--preset", metavar="NAME", help="built-in robot (see `utilitor presets`)")
    how = d.add_mutually_exclusive_group(required=True)
    how.add_argument("--schedule", metavar="CSV", help="voltages: header t,e_right,e_left, one row per change")
    how.add_argument(
        "--demo",
        action="store_true",
        help="the four motions of Fig. 2(b): straight, circle about a wheel, spin, reverse",
    )
    d.add_argument("--duration", type=_positive_float, metavar="S", help="seconds to simulate (demo: 31)")
    d.add_argument("--out", required=True, metavar="DIR", help="folder for the results")
    d.add_argument("--dt", type=_positive_float, default=0.001, metavar="S", help="largest RK4 step (0.001)")
    d.add_argument(
        "--control-period",
        type=_positive_float,
        default=0.05,
        metavar="S",
        help="zero-order hold of the voltages (0.05)",
    )
    d.add_argument("--quiet", action="store_true", help="print nothing on success")
    d.set_defaults(run=_cmd_drive, needs_duration=True)

    p = sub.add_parser("presets", help="list the built-in robots with their derived constants")
    p.add_argument("name", nargs="?", help="print this preset's robot file")
    p.set_defaults(run=_cmd_presets, needs_duration=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the CLI; returns the exit status (0, or 2 for any error of the user's)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "drive" and not args.demo and args.duration is None:
        parser.error("drive: --duration is required with --schedule")
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        return run(args)
    except UtilitorError as e:
        print(str(e), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
