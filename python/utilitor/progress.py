"""Progress of long work: a bar on a terminal, a few plain lines otherwise, nothing when quiet.

Every run, export, replay and sweep reports through :func:`progress_bar`, so they all look and
behave alike (``--quiet`` turns them off).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

#: Work shorter than this shows no progress (export, replay), s.
AFTER = 1.0


def progress_bar(label: str, enabled: bool, after: float | None = None) -> Callable[[float], None] | None:
    """A callback taking the fraction done, in [0, 1]; it draws nothing until ``after`` seconds
    (default :data:`AFTER`) have gone by, and is ``None`` when not ``enabled``."""
    if not enabled:
        return None
    after = AFTER if after is None else after
    start = time.perf_counter()
    draw: list[Callable[[float], None]] = []

    def update(fraction: float) -> None:
        if not draw:
            if time.perf_counter() - start < after:
                return
            draw.append(_terminal(label) if sys.stderr.isatty() else _lines(label))
        draw[0](min(1.0, fraction))

    return update


def _terminal(label: str) -> Callable[[float], None]:
    from tqdm import tqdm

    bar = tqdm(total=100, desc=label, unit="%", leave=False, file=sys.stderr)

    def update(fraction: float) -> None:
        bar.n = round(100 * fraction)
        bar.refresh()
        if fraction >= 1.0:
            bar.close()

    return update


def _lines(label: str) -> Callable[[float], None]:
    last = [-1]

    def update(fraction: float) -> None:
        step = int(fraction * 4)
        if step > last[0]:
            last[0] = step
            print(f"{label}: {round(100 * fraction)} %", file=sys.stderr)

    return update
