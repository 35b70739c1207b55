"""Separation between UAVs: the closest two simulated flights come to each other, on one clock.

Two UAVs are in conflict at an instant when they are closer than ``horizontal`` m across and ``vertical`` m in
height at once. Near the shared base (within ``horizontal`` m of it) the take-offs and landings are left to the
operator's pads and launch order, and are not counted. Where two conflict, :func:`start_delays` holds one of them
on the ground long enough that they no longer do.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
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


def closest_approach(flights: Sequence, base: tuple[float, float], horizontal: float, vertical: float,
                     delays: Mapping[str, float] | None = None) -> Approach | None:
    """The closest approach over every pair of ``flights`` (:class:`sim.flight.Flight`, each track from its own
    take-off command, that command ``delays[uav]`` s after the fleet's first, default 0; the approach's time is
    on the fleet's clock), or None with fewer than two airborne: the worst instant of a conflict if any pair
    breaks the separation, else the least horizontal distance among the instants closer than ``vertical`` in
    height (else the least horizontal distance of all)."""
    delays = delays or {}
    end = max((float(f.track.t[-1]) + delays.get(f.uav, 0.0) for f in flights if len(f.track.t)), default=0.0)
    clock = np.arange(0.0, end + STEP_S, STEP_S)
    where = {}
    for f in flights:
        t = f.track
        if len(t.t) < 2:
            continue
        shifted = t.t + delays.get(f.uav, 0.0)
        x, y, z = (np.interp(clock, shifted, v, left=np.nan, right=np.nan) for v in (t.x, t.y, t.z))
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


#: the longest a UAV is held on the ground to keep it apart from another, s, and the steps tried
MAX_DELAY_S = 900.0
DELAY_STEP_S = 5.0
#: a UAV held back keeps the pair apart even if it takes off this much sooner or later than planned, s (vehicles
#: are armed one after another, and an operator's launch is not to the second)
TAKEOFF_SLACK_S = 3.0


def _conflict(flights: Sequence, base, horizontal: float, vertical: float, delays: Mapping[str, float]) -> bool:
    found = closest_approach(flights, base, horizontal, vertical, delays)
    return found is not None and found.conflict


def start_delays(flights: Sequence, base: tuple[float, float], horizontal: float,
                 vertical: float) -> dict[str, float] | None:
    """Take-off delays (s after the fleet's first, per UAV; those not named take off at once) that keep every
    pair of ``flights`` apart, or None if holding UAVs back :data:`MAX_DELAY_S` at most does not.

    Greedy: while a pair conflicts, the one of the two whose flight ends sooner (its delay costs the makespan
    least) is held back by the least multiple of :data:`DELAY_STEP_S` (on top of its delay so far) after which
    that pair no longer conflicts, nor would with that take-off :data:`TAKEOFF_SLACK_S` sooner or later, and the
    whole fleet is checked again."""
    finish = {f.uav: float(f.track.t[-1]) if len(f.track.t) else 0.0 for f in flights}
    delays: dict[str, float] = {}
    for _ in range(4 * len(flights) + 1):
        found = closest_approach(flights, base, horizontal, vertical, delays)
        if found is None or not found.conflict:
            return delays
        a, b = found.uavs
        held = min((a, b), key=lambda u: (delays.get(u, 0.0) + finish[u], u))
        pair = [f for f in flights if f.uav in (a, b)]
        for extra in np.arange(DELAY_STEP_S, MAX_DELAY_S + DELAY_STEP_S / 2, DELAY_STEP_S):
            trial = {**delays, held: delays.get(held, 0.0) + float(extra)}
            if trial[held] > MAX_DELAY_S:
                return None
            if not any(_conflict(pair, base, horizontal, vertical, {**trial, held: trial[held] + slack})
                       for slack in (0.0, -TAKEOFF_SLACK_S, TAKEOFF_SLACK_S)):
                delays = trial
                break
        else:
            return None
    return None
