"""Errors raised by utilitor, one class per kind of failure, under one base.

Every message is complete as it stands: it names the file, the place (line and column), the
key and the fix, e.g. ``error: robot.yaml:9:17: robot.motor.resistance: must be > 0, got -1``.
The CLI prints it and exits with status 2.
"""


class UtilitorError(Exception):
    """Base of every error utilitor raises on purpose."""


class LoadError(UtilitorError, ValueError):
    """An input file (robot, schedule, …) or an input value is wrong."""


class MissingFileError(UtilitorError, FileNotFoundError):
    """An input file does not exist."""


class RunError(UtilitorError):
    """A run could not start (a bad setting) or could not go on (the state became non-finite)."""


__all__ = ["LoadError", "MissingFileError", "RunError", "UtilitorError"]
