"""Altitudes over the ground: a region's pass flown at the UAV's altitude above the ground (terrain following),
transits lifted over the ground by the clearance, and the check that no leg comes closer to the ground than it may.

Stage ``items -> items`` of ``polygon -> cells -> sweeps -> route -> items``, local metres, ``z`` above home (the
ground under the base, :attr:`mission.model.terrain.Terrain.base_amsl`):

- :func:`follow_pass`: every sweep and turn leg of a pass is split where the ground bends, with as few waypoints as
  the tolerance allows: between two waypoints the straight leg stays between the UAV's altitude above the ground
  and that plus the tolerance (never lower: the footprint, and the ground resolution, are at least what the
  plan assumes);
- :func:`lift_transits`: every chain of transit waypoints between two points of fixed height (take-off, a pass's
  entry and exit, home) flies the taut line over the ground plus the clearance (the upper convex hull of the
  ground profile sampled at the model's spacing), climbing before a ridge, not into it; where an end is lower than
  the clearance it climbs (or descends) there vertically; the return flies home that way and RTL then only
  descends;
How close each leg comes to the ground is :mod:`mission.stages.heights`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from mission.errors import MissionError
from mission.model.terrain import LIFT_PAD_M
from sim.items import Command, MissionItem

#: the legs that survey (their height above ground is the UAV's altitude within the tolerance)
SCAN_KINDS = frozenset({"sweep", "turn"})
#: the legs lifted by the clearance
TRANSIT_KINDS = frozenset({"transit", "return"})
#: hull points closer than this to the straight line between their neighbours are dropped, m
_FLAT_M = 0.05
#: the shortest leg of a lifted transit, m: a multirotor slows at every waypoint (ArduCopter's S-curves, and the
#: simulator's corner blends), so the taut line's many short pieces are merged into legs at least this long, each
#: as high as the ground under it asks (the path only ever rises above the taut line)
MIN_TRANSIT_LEG_M = 150.0


def follow_pass(items: Sequence[MissionItem], terrain, altitude: float, *, gradient: tuple[float, float] | None = None,
                start: tuple[float, float] | None = None, uav: str = "") -> list[MissionItem]:
    """``items`` of one pass with every nav item of the region at ``altitude`` m above the ground and its sweep and
    turn legs split where the ground bends (``terrain.tolerance``); other items take the height of the nav item
    before them. A fixed wing's pass (``gradient``: its steepest climb and descent, rise over run) starts at
    ``start`` (its first run-in point, x, y) and is one profile from there (:func:`_follow_path`, ``uav`` named
    in its errors): no leg steeper than the gradient, higher where the ground is steeper."""
    if gradient is not None:
        return _follow_path(items, terrain, altitude, gradient, start, uav)
    out: list[MissionItem] = []
    here = start
    for item in items:
        if item.is_nav and item.region is not None:
            z = _target(terrain, altitude, item.x, item.y)
            if here is not None and item.kind in SCAN_KINDS:
                for x, y, zi in _split(terrain, altitude, here, (item.x, item.y)):
                    out.append(replace(item, x=x, y=y, z=zi))
            item = replace(item, z=z)
            here = (item.x, item.y)
        elif out:
            item = replace(item, z=_last_nav(out).z)
        out.append(item)
    return out


def _follow_path(items: Sequence[MissionItem], terrain, altitude: float, gradient: tuple[float, float], start,
                 uav: str) -> list[MissionItem]:
    """A fixed wing's pass over the ground: its whole path from ``start`` through every nav item (run-ins, lines,
    run-outs, turns) as one profile within ``[altitude, altitude + tolerance]`` above the ground, no piece steeper
    than ``gradient`` (climb, descent); the items at the profile's heights, its bends added as waypoints."""
    nav = [k for k, i in enumerate(items) if i.is_nav]
    corners = [tuple(start)] + [(items[k].x, items[k].y) for k in nav]
    s, ground, marks = _ground_along(terrain, corners, f"under {uav}'s pass")
    # the lowest profile it can fly: at least the altitude above the ground, raised ahead of rises it cannot climb
    # and behind falls it cannot sink (where the ground is steeper than the wing, it passes higher)
    low = _graded(s, ground - terrain.base_amsl + altitude, *gradient)
    vertices = _band_vertices(s, low, low + terrain.tolerance, gradient, free_end=True)
    profile = np.array([(s[0], low[0]), *((s[j], z) for j, z in vertices)])
    if profile[-1, 0] < s[-1] - 1e-9:
        profile = np.vstack([profile, (s[-1], low[-1])])
    bends = profile[1:-1]
    flown: dict[int, list[MissionItem]] = {}  # per nav item: the bends on the leg to it, then the item itself
    b = 0
    for n_leg, k in enumerate(nav):
        lo, hi = marks[n_leg], marks[n_leg + 1]
        leg = flown[k] = []
        while b < len(bends) and bends[b, 0] < hi - 1e-6:
            if bends[b, 0] > lo + 1e-6:
                x, y = _at(corners, marks, float(bends[b, 0]))
                leg.append(replace(items[k], x=x, y=y, z=float(bends[b, 1])))
            b += 1
        leg.append(replace(items[k], z=float(np.interp(hi, profile[:, 0], profile[:, 1]))))
    result: list[MissionItem] = []
    for k, item in enumerate(items):
        result += flown.get(k) or [replace(item, z=result[-1].z) if result else item]
    return result


def lift_transits(items: Sequence[MissionItem], home: tuple[float, float], terrain, altitude: float, *,
                  start: tuple[float, float, float] | None = None, gradient: float | None = None,
                  uav: str = "") -> list[MissionItem]:
    """``items`` (a whole mission: take-off, passes, return) with every chain of transit waypoints between two
    fixed heights lifted over the ground plus ``terrain.clearance`` (``start``: where items that begin in flight
    begin, x, y, z local m); the return flies to above home at the
    take-off ``altitude`` (or the clearance, if higher) before NAV_RETURN_TO_LAUNCH, which then only lands.

    A fixed wing's or VTOL's (``gradient``: its steepest climb, rise over run, at ``Vmax_i``) transits climb early
    enough for a ridge, never vertically (a transit it cannot climb in time is refused, naming ``uav``); its
    landing (from DO_LAND_START) is flown as planned: the transit before it ends at the approach's first point."""
    out: list[MissionItem] = []  # start: the last point of fixed height
    chain: list[MissionItem] = []                        # transit waypoints after it, heights free
    landing = False  # after DO_LAND_START: its first waypoint ends the last transit, the rest is kept
    for k, item in enumerate(items):
        if item.command == Command.DO_LAND_START:
            landing = True
        if landing and item.is_nav and item.command == Command.NAV_WAYPOINT and start is not None:
            out += _lifted(terrain, start, [i for i in chain if i.is_nav], item, gradient, uav)
            out += [i for i in chain if not i.is_nav]
            return _settle([*out, *items[k:]])
        if not item.is_nav:
            (chain if chain else out).append(item)
            continue
        if item.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF):
            out.append(item)
            start = (home[0], home[1], item.z)
            continue
        free = item.kind in TRANSIT_KINDS and item.region is None and item.command == Command.NAV_WAYPOINT
        if free:
            chain.append(item)
            continue
        if item.command == Command.NAV_RETURN_TO_LAUNCH:
            above = MissionItem(Command.NAV_WAYPOINT, home[0], home[1], return_height(terrain, altitude),
                                kind="return")
            out += _lifted(terrain, start, chain, above, gradient, uav)
            out += [above, item]
            start, chain = (home[0], home[1], above.z), []
            continue
        if start is not None and item.kind in TRANSIT_KINDS:
            out += _lifted(terrain, start, chain, item, gradient, uav)
        else:
            out += chain
        out.append(item)
        start, chain = (item.x, item.y, item.z), []
    return _settle(out + chain)


def return_height(terrain, altitude: float) -> float:
    """The height above home, m, a lifted return ends at over home before RTL lands: the take-off ``altitude``,
    or the clearance (and its pad) if higher."""
    return max(altitude, terrain.clearance + LIFT_PAD_M)


def transit_path(terrain, start, corners, end) -> np.ndarray:
    """``[k, 3]`` points (local m, z above home) of the lifted transit from ``start`` to ``end`` (x, y, z each)
    through the horizontal ``corners`` ``[(x, y), ...]`` (a detour round zones), ends included."""
    chain = [MissionItem(Command.NAV_WAYPOINT, float(x), float(y), 0.0, kind="transit") for x, y in corners]
    target = MissionItem(Command.NAV_WAYPOINT, float(end[0]), float(end[1]), float(end[2]), kind="transit")
    inner = _lifted(terrain, tuple(float(v) for v in start), chain, target)
    return np.array([tuple(start), *((i.x, i.y, i.z) for i in inner), tuple(end)], float)


def target_height(terrain, altitude: float, x, y) -> np.ndarray:
    """Heights above home, m, ``altitude`` above the ground at local ``x, y`` (arrays broadcast)."""
    return np.asarray(terrain.height(x, y), float) - terrain.base_amsl + altitude


def _settle(items: list[MissionItem]) -> list[MissionItem]:
    """Commands without motion at the height of the nav item before them."""
    out: list[MissionItem] = []
    for item in items:
        if not item.is_nav and out and item.command != Command.DO_LAND_START:
            nav = [i for i in out if i.is_nav]
            if nav:
                item = replace(item, z=nav[-1].z)
        out.append(item)
    return out


def _lifted(terrain, start, chain: Sequence[MissionItem], end: MissionItem, gradient: float | None = None,
            uav: str = "") -> list[MissionItem]:
    """The waypoints from ``start`` (x, y, z) through the horizontal corners of ``chain`` to ``end`` (excluded):
    the corners and the hull points between them at heights over the ground plus the clearance; vertical legs
    where an end is below it. With a climb ``gradient`` (a fixed wing): the floor raised ahead of every rise so
    that no piece climbs steeper, no vertical leg, and no merging of short pieces (a wing does not slow at a
    waypoint)."""
    held = [i for i in chain if not i.is_nav]  # commands without motion go after the lifted chain
    chain = [i for i in chain if i.is_nav]
    corners = [(start[0], start[1])] + [(i.x, i.y) for i in chain] + [(end.x, end.y)]
    s, ground, legs = _ground_along(terrain, corners, "under the transit")
    offset = legs[-1]
    floor = ground - terrain.base_amsl + terrain.clearance + LIFT_PAD_M
    if gradient is not None:
        floor = _climbable(s, floor, gradient)
        for at, z, where in ((0, start[2], "from"), (-1, end.z, "to")):
            if floor[at] > z + 0.5:
                x, y = corners[at]
                raise MissionError(f"{uav} cannot climb over the ground on its transit {where} ({x:.0f}, {y:.0f}) "
                                   f"in time: it would need {floor[at] - z:.0f} m more height there (at most "
                                   f"{gradient * 100:.0f} % climb); raise its altitude or lower terrain.clearance")
    z0, z1 = max(start[2], floor[0]), max(end.z, floor[-1])
    hull = _upper_hull(np.concatenate([[0.0], s, [offset]]), np.concatenate([[z0], floor, [z1]]))
    if gradient is None:
        hull = _coarsened(hull, MIN_TRANSIT_LEG_M)
    # the chain's corners stay (the zones' detours), at the hull's height there
    marks = sorted({*hull[:, 0].tolist(), *legs[1:-1]})
    heights = np.interp(marks, hull[:, 0], hull[:, 1])
    kind = chain[0].kind if chain else ("return" if end.kind == "return" else "transit")
    out: list[MissionItem] = []
    if z0 > start[2] + 1e-6:
        out.append(MissionItem(Command.NAV_WAYPOINT, start[0], start[1], float(z0), kind=kind))
    for mark, z in zip(marks, heights):
        if mark <= 1e-6 or mark >= offset - 1e-6:
            continue
        x, y = _at(corners, legs, mark)
        out.append(MissionItem(Command.NAV_WAYPOINT, x, y, float(z), kind=kind))
    if z1 > end.z + 1e-6:
        out.append(MissionItem(Command.NAV_WAYPOINT, end.x, end.y, float(z1), kind=kind))
    return out + held


def _ground_along(terrain, corners, where: str) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """The ground under the polyline ``corners`` ``[(x, y), ...]``: ``(s [k] m along it, heights [k] m AMSL,
    the cumulative length at each corner)``, sampled at half the model's spacing, each corner once. A point
    without a height is a :class:`MissionError` naming it and ``where`` it lies."""
    s_parts, g_parts, marks = [], [], [0.0]
    for a, b in zip(corners[:-1], corners[1:]):
        s, g = terrain.along(a, b, step=terrain.spacing_m / 2)
        s_parts.append((s + marks[-1])[1:] if s_parts else s + marks[-1])
        g_parts.append(g[1:] if g_parts else g)
        marks.append(marks[-1] + float(s[-1]))
    s, ground = np.concatenate(s_parts), np.concatenate(g_parts)
    if not np.isfinite(ground).all():
        x, y = _at(corners, marks, float(s[int(np.flatnonzero(~np.isfinite(ground))[0])]))
        raise MissionError(f"{dem_name(terrain)} has no height at ({x:.0f}, {y:.0f}) {where}")
    return s, ground, marks


def _graded(s: np.ndarray, floor: np.ndarray, up: float, down: float) -> np.ndarray:
    """The lowest profile over ``floor`` that climbs at most ``up`` and descends at most ``down`` (rise over run)."""
    out = floor.copy()
    for i in range(1, len(s)):
        out[i] = max(out[i], out[i - 1] - down * (s[i] - s[i - 1]))
    return _climbable(s, out, up)


def _climbable(s: np.ndarray, floor: np.ndarray, gradient: float) -> np.ndarray:
    """``floor`` raised ahead of every rise so that it never climbs steeper than ``gradient`` (rise over run)."""
    out = floor.copy()
    for i in range(len(s) - 2, -1, -1):
        out[i] = max(out[i], out[i + 1] - gradient * (s[i + 1] - s[i]))
    return out


def _upper_hull(s: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``[k, 2]`` vertices of the upper convex hull of the points ``(s, z)`` (``s`` non-decreasing), ends
    included: the taut line over them."""
    hull: list[tuple[float, float]] = []
    for p in zip(s.tolist(), z.tolist()):
        while len(hull) >= 2:
            (x1, y1), (x2, y2) = hull[-2], hull[-1]
            if (x2 - x1) * (p[1] - y1) - (y2 - y1) * (p[0] - x1) >= -_FLAT_M * max(p[0] - x1, 1e-9):
                hull.pop()
            else:
                break
        hull.append(p)
    return np.array(hull)


def _coarsened(hull: np.ndarray, min_leg: float) -> np.ndarray:
    """``[k, 2]`` vertices ``(s, z)`` of a path from the first to the last vertex of the concave polyline ``hull``
    that never goes below it, with legs at least ``min_leg`` long where the hull allows (the last may be
    shorter): each vertex as low as the legs before it keep above the hull."""
    s, z = hull[:, 0], hull[:, 1]
    out = [(float(s[0]), float(z[0]))]
    while True:
        ps, pz = out[-1]
        if _clears(s, z, ps, pz, float(s[-1]), float(z[-1])):
            out.append((float(s[-1]), float(z[-1])))
            return np.array(out)
        qs = ps + min_leg
        if s[-1] - qs < min_leg:  # near the end: the hull's last corner, then straight down its last leg
            qs = float(s[-2]) if s[-2] > ps + 1e-9 else float(s[-1])
        between = (s > ps + 1e-9) & (s < qs - 1e-9)
        need = pz + (z[between] - pz) * (qs - ps) / (s[between] - ps)
        qz = max(float(np.interp(qs, s, z)), float(need.max()) if len(need) else -math.inf)
        out.append((qs, qz))
        if qs >= s[-1] - 1e-9:
            return np.array(out)


def _clears(s, z, ps: float, pz: float, qs: float, qz: float) -> bool:
    """Whether the straight leg ``(ps, pz) -> (qs, qz)`` is nowhere below the polyline ``(s, z)``."""
    between = (s > ps) & (s < qs)
    line = pz + (qz - pz) * (s[between] - ps) / (qs - ps)
    return bool((line >= z[between] - 1e-6).all())


def _at(corners, legs, mark: float) -> tuple[float, float]:
    """The point ``mark`` m along the polyline ``corners`` whose cumulative lengths are ``legs``."""
    k = min(max(int(np.searchsorted(legs, mark, side="right")) - 1, 0), len(corners) - 2)
    (ax, ay), (bx, by) = corners[k], corners[k + 1]
    span = legs[k + 1] - legs[k]
    f = (mark - legs[k]) / span if span > 0 else 0.0
    return float(ax + f * (bx - ax)), float(ay + f * (by - ay))


def _target(terrain, altitude: float, x: float, y: float) -> float:
    """The height above home, m, that is ``altitude`` above the ground at (x, y)."""
    z = float(target_height(terrain, altitude, x, y))
    if not math.isfinite(z):
        raise MissionError(f"{dem_name(terrain)} has no height at ({x:.0f}, {y:.0f})")
    return z


def _split(terrain, altitude: float, a, b) -> list[tuple[float, float, float]]:
    """The inner waypoints of the scanning leg ``a -> b`` (local m) so that the straight legs between them stay
    within ``[altitude, altitude + tolerance]`` above the ground (sampled at half the model's spacing): greedy,
    each leg as long as a straight line within that band reaches; both ends at ``altitude``."""
    s, ground = terrain.along(a, b, step=terrain.spacing_m / 2)
    if len(s) <= 2:
        return []
    if not np.isfinite(ground).all():
        k = int(np.flatnonzero(~np.isfinite(ground))[0])
        raise MissionError(f"{dem_name(terrain)} has no height {s[k]:.0f} m along the line from "
                         f"({a[0]:.0f}, {a[1]:.0f}) to ({b[0]:.0f}, {b[1]:.0f})")
    low = ground - terrain.base_amsl + altitude
    high = low + terrain.tolerance
    u = (np.asarray(b, float) - np.asarray(a, float)) / s[-1]
    return [(float(a[0] + s[j] * u[0]), float(a[1] + s[j] * u[1]), z) for j, z in _band_vertices(s, low, high)]


def _band_vertices(s: np.ndarray, low: np.ndarray, high: np.ndarray, gradient=None, *,
                   free_end: bool = False) -> list[tuple[int, float]]:
    """Inner vertices ``(sample index, height)`` of a polyline from ``(s_0, low_0)`` to ``(s_n, low_n)`` that
    stays within ``[low, high]`` at every sample, greedy (each straight piece as long as the band allows);
    ``gradient`` (climb, descent: rise over run) bounds every piece's slope (the band always allows it where
    ``low`` itself keeps to it). ``free_end``: the end anywhere in the band, returned as the last vertex."""
    n, i, zi = len(s), 0, float(low[0])
    up, down = gradient if gradient is not None else (math.inf, math.inf)
    vertices = []
    while True:
        lo, hi, k = -down, up, i + 1
        best = None  # the last sample the band is still reachable at, and the slope there
        while k < n:
            ds = s[k] - s[i]
            lo, hi = max(lo, (low[k] - zi) / ds), min(hi, (high[k] - zi) / ds)
            if lo > hi + 1e-12:
                break
            if k == n - 1 and free_end:
                return [*vertices, (k, float(np.clip(zi + (lo + hi) / 2 * ds, low[k], high[k])))]
            if k == n - 1 and lo - 1e-12 <= (low[k] - zi) / ds <= hi + 1e-12:
                return vertices  # the last leg ends on the line's end, at the altitude
            best = (k, (lo + hi) / 2)
            k += 1
        if best is None or best[0] == n - 1:  # the end is not reachable on the band from here: step one sample
            j = min(i + 1, n - 1) if best is None else n - 2
            slope = (low[j] - zi) / (s[j] - s[i]) if best is None else best[1]
        else:
            j, slope = best
        if j >= n - 1 or j <= i:
            return vertices
        zj = float(np.clip(zi + slope * (s[j] - s[i]), low[j], high[j]))
        vertices.append((j, zj))
        i, zi = j, zj


def dem_name(terrain) -> str:
    """The elevation model's file name, to name it in a message."""
    return f"terrain.dem {terrain.source.name}" if terrain.source is not None else "the elevation model"


def _last_nav(items: Sequence[MissionItem]) -> MissionItem:
    return next(i for i in reversed(items) if i.is_nav)

