"""Separation between UAVs: the closest two simulated flights come to each other, on one clock.

Two UAVs are in conflict at an instant when they are closer than ``horizontal`` m across and ``vertical`` m in
height at once. Near the shared base (within ``horizontal`` m of it) the take-offs and landings are left to the
operator's pads and launch order, and are not counted.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: the common clock's step, s
STEP_S = 0.5


@dataclass(frozen=True)
class Approach:
    """The closest approach of two UAVs: who, when (s from the take-off commands), how far apart across and in
    height (m), and whether that breaks the separation."""

    uavs: tuple[str, str]
    t_s: float
    horizontal_m: float
    vertical_m: float
    conflict: bool


def closest_approach(flights: Sequence, base: tuple[float, float], horizontal: float,
                     vertical: float) -> Approach | None:
    """The closest approach over every pair of ``flights`` (:class:`sim.flight.Flight`, their tracks on one clock
    from the take-off commands), or None with fewer than two airborne: the first conflict's worst instant if any
    pair breaks the separation, else the least horizontal distance among the instants closer than ``vertical``
    in height (else the least horizontal distance of all)."""
    end = max((float(f.track.t[-1]) for f in flights if len(f.track.t)), default=0.0)
    clock = np.arange(0.0, end + STEP_S, STEP_S)
    where = {}
    for f in flights:
        t = f.track
        if len(t.t) < 2:
            continue
        x, y, z = (np.interp(clock, t.t, v, left=np.nan, right=np.nan) for v in (t.x, t.y, t.z))
        away = np.hypot(x - base[0], y - base[1]) >= horizontal
        where[f.uav] = (x, y, z, away & (z > 1.0))
    ids = sorted(where)
    best: Approach | None = None
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            xa, ya, za, fa = where[a]
            xb, yb, zb, fb = where[b]
            both = fa & fb
            if not both.any():
                continue
            h = np.where(both, np.hypot(xa - xb, ya - yb), np.inf)
            v = np.where(both, np.abs(za - zb), np.inf)
            close = both & (h < horizontal) & (v < vertical)
            if close.any():
                k = int(np.argmin(np.where(close, h / horizontal + v / vertical, np.inf)))
            else:
                level = both & (v < vertical)
                k = int(np.argmin(np.where(level, h, np.inf) if level.any() else h))
            found = Approach((a, b), float(clock[k]), float(h[k]), float(v[k]), bool(close.any()))
            if best is None or (found.conflict, -found.horizontal_m) > (best.conflict, -best.horizontal_m):
                best = found
    return best
