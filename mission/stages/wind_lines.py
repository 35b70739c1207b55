"""Sweep lines in the wind: which wind the sweep direction search needs, and the commanded speed of every line so
that its ground speed stays within what the camera allows.

A camera with a shortest time between photos (``trigger_interval``) takes every photo at ``trigger_spacing`` m
only up to the ground speed ``trigger_spacing / trigger_interval`` (:func:`camera_ground_cap`). The scenario
reader already lowers ``V_ij`` to it, which is enough where ``V_ij`` is a ground speed (a multirotor's
DO_CHANGE_SPEED): the wind can only lower a multirotor's ground speed (:func:`sim.flight.ground_speed_cap`), never
raise it. A fixed wing commands its airspeed, and downwind its ground speed is the airspeed plus the tailwind:
:func:`line_speeds` lowers the commanded speed of exactly those lines, and :func:`describe_lowered` says so on
the console. Local metres, m/s, wind vectors (east, north) where the air moves.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.flight import ground_speed_cap

#: a ground speed may exceed its cap by this much, m/s (rounding), before a line counts as over it
SPEED_TOLERANCE = 1e-6


def sweep_wind(speed: float, max_speed: float, wind: Sequence[float] | None) -> tuple[float, float] | None:
    """The wind a multirotor's sweep direction search at scan speed ``speed`` m/s needs to know: ``wind``
    (east, north m/s) as a tuple, or None where it caps no leg's ground speed below ``speed`` (calm, or
    ``speed <= max_speed - |wind|``: then the search is the calm one, and shares the calm search's cache)."""
    if wind is None:
        return None
    east, north = (float(v) for v in wind)
    if math.hypot(east, north) == 0 or speed <= max_speed - math.hypot(east, north):
        return None
    return (east, north)


def camera_ground_cap(uav) -> float | None:
    """The highest ground speed m/s at which ``uav``'s camera takes a photo every ``trigger_spacing`` m: the
    trigger distance over the camera's ``trigger_interval``; None without a camera interval or a trigger
    distance (no cap)."""
    camera = getattr(uav, "camera", None)
    interval = getattr(camera, "trigger_interval", None)
    spacing = getattr(uav, "trigger_spacing", None)
    if not interval or not spacing:
        return None
    return float(spacing) / float(interval)


@dataclass(frozen=True)
class LineSpeeds:
    """The commanded speed of every line (:func:`line_speeds`).

    Attributes
    ----------
    speeds
        ``[k]`` commanded speed per line, m/s (an airspeed or a ground speed, as the vehicle commands it).
    ground
        ``[k]`` ground speed along each line at that command, m/s.
    lowered
        ``[k]`` True where the command is below the speed asked for.
    over
        ``[k]`` True where the ground speed still exceeds the cap (a fixed wing at its ``min_airspeed`` with a
        tailwind beyond the cap).
    speed
        the speed asked for, m/s.
    cap
        the ground speed cap, m/s.
    """

    speeds: np.ndarray
    ground: np.ndarray
    lowered: np.ndarray
    over: np.ndarray
    speed: float
    cap: float

    @property
    def any_lowered(self) -> bool:
        return bool(self.lowered.any())


def line_speeds(lines: np.ndarray, speed: float, wind: Sequence[float], *, cap_ground: float | None,
                airspeed: bool, min_airspeed: float = 0.0, max_speed: float = math.inf) -> LineSpeeds:
    """The commanded speed of each of ``lines`` so that its ground speed stays within ``cap_ground``.

    Parameters
    ----------
    lines
        ``[k, 2, 2]`` lines in flying order, (start, end) x (x, y), local m: each is flown from its start to
        its end.
    speed
        the speed asked for on every line (``V_ij``), m/s: an airspeed if ``airspeed`` else a ground speed.
    wind
        (east, north) m/s, where the air moves.
    cap_ground
        the highest ground speed allowed on a line, m/s (:func:`camera_ground_cap`); None: no cap, ``speed``
        everywhere.
    airspeed
        True for a vehicle that commands its airspeed (a fixed wing or VTOL: its DO_CHANGE_SPEED is an
        airspeed, the ground speed is the wind triangle's, ``along + sqrt(a^2 - across^2)``); False for one that
        commands its ground speed (a multirotor, whose ground speed is ``min(speed, ground_speed_cap(line,
        wind, max_speed))``).
    min_airspeed
        the lowest airspeed a fixed wing may be commanded, m/s (its stall margin): a line is never commanded
        below it (it is then reported ``over`` if its ground speed still exceeds the cap).
    max_speed
        a multirotor's top airspeed, m/s (what caps its ground speed into the wind).

    Returns
    -------
    LineSpeeds
        per line the command, the ground speed it gives, and which lines were lowered or are still over.

    A fixed wing's command on a line of direction ``u`` is ``min(speed, max(min_airspeed, sqrt((cap - u.w)^2 +
    |w x u|^2)))``, the airspeed whose ground speed is exactly the cap (where the tailwind alone exceeds the cap,
    ``min_airspeed``). A multirotor's command is ``min(speed, cap_ground)``: with ``speed <= cap_ground`` (the
    scenario reader's scan speed cap) nothing is lowered, whatever the wind. A zero-length line keeps
    ``speed``. The caller writes a DO_CHANGE_SPEED of ``speeds[i]`` before line ``i`` where it differs from the
    speed in force (and back to ``speed`` after it), and times the lines at those commands.
    """
    lines = np.asarray(lines, float).reshape(-1, 2, 2)
    wind = np.asarray(wind, float)
    cap = math.inf if cap_ground is None else float(cap_ground)
    delta = lines[:, 1] - lines[:, 0]
    length = np.linalg.norm(delta, axis=1)
    unit = delta / np.where(length > 0, length, 1.0)[:, None]
    along = unit @ wind
    across2 = np.maximum(float(wind @ wind) - along ** 2, 0.0)
    asked = np.full(len(lines), float(speed))
    if airspeed:
        need = np.where(cap > along, np.sqrt(np.maximum(cap - along, 0.0) ** 2 + across2), min_airspeed)
        speeds = np.where(length > 0, np.minimum(asked, np.maximum(min_airspeed, need)), asked)
        ground = along + np.sqrt(np.maximum(speeds ** 2 - across2, 0.0))
    else:
        speeds = np.where(length > 0, np.minimum(asked, cap), asked)
        ground = np.minimum(speeds, ground_speed_cap(delta, wind, max_speed))
        ground = np.where(length > 0, ground, speeds)
    lowered = speeds < asked - SPEED_TOLERANCE
    over = (length > 0) & (ground > cap + SPEED_TOLERANCE)
    return LineSpeeds(speeds=speeds, ground=ground, lowered=lowered, over=over, speed=float(speed), cap=cap)


def describe_lowered(uav: str, region: str, result: LineSpeeds, reason: str) -> str | None:
    """The console line for the lines of ``uav`` over ``region`` whose speed ``result`` lowered, None if none:
    ``"U1 over F2: 4 downwind lines at 14.0 m/s instead of 17.0 (the camera's 1.2 s interval)"`` (the slowest
    command; ``reason`` is the parenthesis' text), and how many stay over the cap at the lowest speed."""
    count = int(result.lowered.sum())
    over = int(result.over.sum())
    if not count and not over:
        return None
    parts = []
    if count:
        slowest = float(result.speeds[result.lowered].min())
        noun = "line" if count == 1 else "lines"
        parts.append(f"{uav} over {region}: {count} downwind {noun} at {slowest:.1f} m/s instead of "
                     f"{result.speed:.1f} ({reason})")
    else:
        parts.append(f"{uav} over {region}:")
    if over:
        parts.append(f"{over} still faster over the ground than {result.cap:.1f} m/s at the lowest speed")
    return (", " if count else " ").join(parts)


def wing_line_speeds(uav, lines: np.ndarray, speed: float, wind: Sequence[float]) -> LineSpeeds | None:
    """A fixed wing's or VTOL's commanded airspeed per line of ``lines`` (flying order) at scan speed ``speed``
    in ``wind`` so that no line's ground speed outruns its camera (:func:`camera_ground_cap`), never below its
    ``min_speed``; None where nothing is lowered (calm air, no camera cap, or every line within it)."""
    cap = camera_ground_cap(uav)
    if cap is None or not any(wind) or not len(lines):
        return None
    result = line_speeds(lines, speed, wind, cap_ground=cap, airspeed=True, min_airspeed=uav.wing.min_speed)
    return result if result.lowered.any() else None


def camera_reason(uav) -> str:
    """The parenthesis of :func:`describe_lowered` for ``uav``'s camera."""
    return f"the camera's {uav.camera.trigger_interval:g} s interval at {uav.trigger_spacing:g} m"
