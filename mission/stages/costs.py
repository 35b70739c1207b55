"""Flight-time costs: the time each UAV takes to fly each region's sweeps and each transit, as the simulator flies.

The paper's model (Eq. 1-2) times a region as ``A / (V W)`` and a transit as centre-to-centre distance at
``Vmax``. The vehicles fly something else: a take-off climb, a stop-and-go or a rounded corner at every line
end, speed changes that take effect late, entries and exits at the corners of each field, a return and a
landing. This module times all of that with the simulator's own leg model (:mod:`sim.flight`, closed form),
so the planner optimises what the simulation, and the autopilot it is calibrated on, will fly.

A region can be flown by several *patterns* (its lines from each corner, forwards or backwards); which one
flies depends on where the UAV comes from and goes next. Costs therefore come in two grades:

- an **estimate** for every UAV and region, from the region's minimum rotated rectangle (line count, line
  length, corners), vectorised, so costs for hundreds of regions build in a second or two;
- the **exact** patterns of the sweeps the mission layer exports, computed for the (UAV, region) pairs a plan
  uses; along a route, the pattern of every region is chosen by dynamic programming and the route's time is
  then what the simulator flies, to rounding.

A problem's ``flight_time[i, j, k]`` is the time of UAV ``i`` from the end of region ``j``'s last line (node 0:
the take-off command) to the start of region ``k``'s first line, corner blends included, minus nothing else;
``scan_time[i, k]`` is the fastest pattern of ``k``; ``flight_time[i, k, 0]`` is the return and landing. Where
the planner pairs patterns that cannot both fly, :func:`refine` corrects the arcs it used to their exact value,
so re-planning on the corrected problem converges on a plan whose predicted times are its flown times.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from mission.model.scenario import UAV, Region, Scenario
from mission.stages import wing_costs
from mission.stages.missions import (
    crosshatch_sweeps,
    crosshatched,
    pass_items,
    region_pass_sweeps,
    wing_pass_patterns,
)
from mission.stages.patterns import Patterns, Vehicle
from mission.stages.sweeps import Sweeps, flying_order, serpentine
from mission.stages.wing_missions import mission_ends
from planner import Problem
from sim import profile
from sim.flight import chain_timing, ground_speed_cap, junction_blend
from sim.items import Command, MissionItem
from sim.run import airframe_for

#: patterns tried per region: four corners, forwards and backwards
MAX_PATTERNS = 8
#: regions per block when the estimate compares every pattern end with every pattern start
_BLOCK = 64
#: up to this many (UAV, region) pairs that can scan, every pair is timed exactly from the start (the sweep
#: direction search takes a fraction of a second per pair); beyond, pairs are estimated until a plan uses them
EXACT_PAIRS = 40


@dataclass
class RouteTiming:
    """A route flown with the best pattern per region: the chosen pattern indices, the arcs' exact costs
    ``{(j, k): s}`` (nodes, 0 = base; ``(k, 0)`` is the return), and the finish (scanned) and landed times, s."""

    patterns: list[int]
    arcs: dict[tuple[int, int], float]
    scanned: float
    landed: float


class FlightCosts:
    """Flight-time costs of a scenario for every UAV and region, refined to exact on the pairs plans use.

    ``sweep_angle`` fixes sweep directions as in :func:`mission.stages.missions.build_missions`. Up to
    ``exact_pairs`` scanning (UAV, region) pairs are all timed exactly at once; more are estimated first.
    """

    def __init__(self, scenario: Scenario, *, sweep_angle: float | Mapping[str, float] | None = None,
                 exact_pairs: int = EXACT_PAIRS):
        self.scenario = scenario
        self.sweep_angle = sweep_angle
        self.n, self.m = len(scenario.uavs), len(scenario.regions)
        self.vehicles = tuple(_vehicle(scenario, uav) for uav in scenario.uavs)
        self.scan_speed = np.array([[r.scan_speed.get(u.id, 0.0) for r in scenario.regions] for u in scenario.uavs])
        estimates = _rectangle_estimates(scenario, self.vehicles)
        self.patterns: list[list[Patterns]] = [[estimates[i][k] for k in range(self.m)] for i in range(self.n)]
        self._matrices: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._routes: dict[tuple[int, tuple[int, ...], str], RouteTiming] = {}
        self._base = scenario.problem()  # its positions, areas and speeds; the times are replaced
        pairs = np.argwhere(self.scan_speed > 0)
        if len(pairs) <= exact_pairs:
            for i, k in pairs:
                self.make_exact(int(i), int(k))

    # -- exact patterns ---------------------------------------------------------------------------------
    def make_exact(self, uav: int, region: int) -> Patterns:
        """The exact patterns of ``region`` for ``uav`` (computed once: the sweep direction search is slow)."""
        current = self.patterns[uav][region]
        if not current.exact:
            r, vehicle = self.scenario.regions[region], self.vehicles[uav]
            angle = self.sweep_angle.get(r.id) if isinstance(self.sweep_angle, Mapping) else self.sweep_angle
            if vehicle.ends is not None:
                current = wing_costs.exact_patterns(r, vehicle.uav, *wing_pass_patterns(r, vehicle.uav,
                                                                                          sweep_angle=angle))
            else:
                sweeps = region_pass_sweeps(r, vehicle.uav, sweep_angle=angle)
                current = time_patterns(r, vehicle, sweeps)
            self.patterns[uav][region] = current
            self._matrices.pop(uav, None)
        return current

    def from_point(self, uav: int, region: int, point) -> float:
        """The time, s, ``uav`` takes from ``point`` (local m, already at its altitude) to the end of ``region``'s
        fastest exact pattern: the transit at ``Vmax_i`` and the pattern (how a re-plan in flight starts)."""
        patterns = self.make_exact(uav, region)
        if self.vehicles[uav].ends is not None:
            entries, _ = patterns.poses()
            return float((wing_costs.from_point(self.vehicles[uav].uav, point[:2], entries) + patterns.time).min())
        arcs = _arcs(self.vehicles[uav], np.asarray([point], float), np.full((1, 2), np.nan), math.nan, patterns)
        return float(arcs.min())

    # -- the planner's problem --------------------------------------------------------------------------
    def problem(self, objective: str = "scanned",
                overrides: Mapping[tuple[int, int, int], float] | None = None) -> Problem:
        """The planner's problem on these costs; ``overrides`` maps ``(uav, j, k)`` nodes to exact arc costs
        (pattern of ``k`` included) that replace the estimates."""
        scan = np.full((self.n, self.m), np.inf)
        flight = np.zeros((self.n, self.m + 1, self.m + 1))
        for i in range(self.n):
            arcs, fastest = self._matrix(i)
            can = self.scan_speed[i] > 0
            scan[i, can] = fastest[can]
            flight[i] = arcs
            flight[i, :, 1:] -= fastest[None, :]
        for (i, j, k), value in (overrides or {}).items():
            flight[i, j, k] = value - scan[i, k - 1] if k else value
        flight = np.maximum(flight, 0.0)  # a transit's two corner blends never exceed it; guards rounding
        nodes = np.arange(self.m + 1)
        flight[:, nodes, nodes] = 0.0
        return self._base.replace(scan_time=scan, flight_time=flight, objective=objective)

    def _matrix(self, uav: int) -> tuple[np.ndarray, np.ndarray]:
        """``([m + 1, m + 1] arc costs with the pattern of the target included, [m] fastest pattern)`` of one UAV
        over the nearest pattern ends (an optimistic estimate where two arcs would need different patterns)."""
        if uav not in self._matrices:
            build = wing_costs.arc_matrix if self.vehicles[uav].ends is not None else _arc_matrix
            self._matrices[uav] = build(self.vehicles[uav], self.patterns[uav], self.scan_speed[uav])
        return self._matrices[uav]

    # -- exact routes -----------------------------------------------------------------------------------
    def route(self, uav: int, route: Sequence[int], objective: str = "scanned") -> RouteTiming:
        """The exact timing of ``route`` (region indices) with the pattern of every region chosen (dynamic
        programming over the patterns) for the shortest finish in the sense of ``objective``; computed once
        per route."""
        key = (uav, tuple(route), objective)
        if key not in self._routes:
            self._routes[key] = self._time_route(uav, route, objective)
        return self._routes[key]

    def _time_route(self, uav: int, route: Sequence[int], objective: str) -> RouteTiming:
        vehicle = self.vehicles[uav]
        if len(route) == 0:
            return RouteTiming([], {}, 0.0, 0.0)
        patterns = [self.make_exact(uav, k) for k in route]
        if vehicle.ends is not None:
            steps, returns = wing_costs.route_steps(vehicle, patterns, [float(self.scan_speed[uav, k]) for k in route])
        else:
            steps, returns = route_steps(vehicle, patterns, [float(self.scan_speed[uav, k]) for k in route])
        return _route_timing(steps, returns, route, objective)

    def chosen_patterns(self, routes: Sequence[Sequence[int]],
                        objective: str) -> dict[str, tuple[float, np.ndarray, int]]:
        """Per region id, ``(sweep angle deg, lines [k, 2, 2] in flying order, pattern index)`` of the pattern
        each route flies (the index into :func:`pattern_lines` of the sweeps at that angle)."""
        out = {}
        for i, route in enumerate(routes):
            for k, w in zip(route, self.route(i, route, objective).patterns):
                p = self.patterns[i][k]
                out[self.scenario.regions[k].id] = (p.angle_deg, p.lines[w], w)
        return out


def route_steps(vehicle: Vehicle, patterns: Sequence[Patterns], speeds: Sequence[float]):
    """A multirotor route's ``steps[s][v, w]`` (pattern ``v`` of the region before, the base for ``s = 0``, to
    the end of pattern ``w``) and the returns ``[P]`` from the last region's patterns."""
    # steps[s][v, w]: from pattern v of the region before (the base for s = 0) to the end of pattern w
    steps = [vehicle.takeoff + _arcs(vehicle, vehicle.home[None, :], np.full((1, 2), np.nan), math.nan,
                                     patterns[0])]
    steps += [_arcs(vehicle, a.leave, a.last, speed, b) for a, b, speed in zip(patterns[:-1], patterns[1:], speeds)]
    return steps, _return_times(vehicle, patterns[-1].leave)


def _route_timing(steps, returns, route: Sequence[int], objective: str) -> RouteTiming:
    """The best pattern per region of a route by dynamic programming over ``steps`` (see :func:`route_steps`)."""
    cost, back = steps[0][0], []
    for step in steps[1:]:
        total = cost[:, None] + step
        back.append(total.argmin(axis=0))
        cost = total.min(axis=0)
    chosen = [int(np.argmin(cost + returns if objective == "landed" else cost))]
    for pointers in reversed(back):
        chosen.append(int(pointers[chosen[-1]]))
    chosen.reverse()
    nodes = [0, *(k + 1 for k in route)]
    arcs = {(nodes[s], nodes[s + 1]): float(step[chosen[s - 1] if s else 0, chosen[s]])
            for s, step in enumerate(steps)}
    scanned = sum(arcs.values())
    arcs[(nodes[-1], 0)] = float(returns[chosen[-1]])
    return RouteTiming(chosen, arcs, scanned, scanned + arcs[(nodes[-1], 0)])


def refine(costs: FlightCosts, routes: Sequence[Sequence[int]], objective: str,
           overrides: dict[tuple[int, int, int], float]) -> np.ndarray:
    """Exact finish times ``[n]`` (in the sense of ``objective``) of ``routes``; records in ``overrides`` the
    exact cost of every arc they use (returns included)."""
    finish = np.zeros(costs.n)
    for i, route in enumerate(routes):
        timing = costs.route(i, route, objective)
        finish[i] = timing.landed if objective == "landed" else timing.scanned
        for (j, k), value in timing.arcs.items():
            overrides[(i, j, k)] = value
    return finish


# -- timing primitives ---------------------------------------------------------------------------------------

def _vehicle(scenario: Scenario, uav: UAV) -> Vehicle:
    airframe = airframe_for(scenario, uav)
    home = np.asarray(scenario.base, float)
    if uav.fixed_wing:
        ends = mission_ends(scenario, uav)
        return Vehicle(uav=uav, airframe=airframe, takeoff=ends.takeoff_s, landing=ends.landing_s, home=home, ends=ends)
    up = [MissionItem(Command.NAV_TAKEOFF, *home, uav.altitude, kind="takeoff")]
    timing, _ = chain_timing(up, airframe, max_speed=uav.max_speed, home=tuple(home))
    takeoff = float(timing.end[-1])
    down = [*up, MissionItem(Command.NAV_RETURN_TO_LAUNCH, *home, 0.0, kind="return")]
    timing, _ = chain_timing(down, airframe, max_speed=uav.max_speed, home=tuple(home))
    return Vehicle(uav=uav, airframe=airframe, takeoff=takeoff, landing=float(timing.end[-1]) - takeoff, home=home)


def _legs(vehicle: Vehicle, start: np.ndarray, end: np.ndarray, speed, first_speed, *, rtl: bool = False):
    """Duration and lost time ``[K]`` of horizontal legs ``start -> end`` (``[K, 2]``) at ``speed`` (m/s,
    before the wind cap), planned with ``first_speed`` in force (NaN: none), as :mod:`sim.flight` flies them."""
    a = vehicle.airframe
    delta = end - start
    length = np.linalg.norm(delta, axis=-1)
    cap = ground_speed_cap(delta, a.wind, vehicle.uav.max_speed)
    speed = np.broadcast_to(np.asarray(speed, float), length.shape)
    first = np.broadcast_to(np.asarray(first_speed, float), length.shape)
    first = np.where(np.isfinite(first) & (first != speed) & ~rtl, np.minimum(first, cap), np.nan)
    limit = np.minimum(speed, cap)
    duration = profile.leg_durations(length, limit, a.accel, a.jerk_times()[0], first_speed=first,
                                     switch=a.speed_change_lag)
    lost = duration - length / np.fmax(limit, first)
    moving = length >= 1e-6
    return np.where(moving, duration, 0.0), np.where(moving, lost, 0.0)


def _arcs(vehicle: Vehicle, leave: np.ndarray, last: np.ndarray, scan_speed: float, target: Patterns) -> np.ndarray:
    """``[A, P]`` cost from ``A`` pattern ends (points ``leave [A, 2]`` whose last legs are ``last [A, 2]``,
    NaN rows for the base) to the end of each of ``target``'s ``P`` patterns: transit, both corner blends and
    the pattern."""
    cb = vehicle.airframe.corner_blend
    shape = (len(leave), len(target.approach), 2)
    d, lost = _legs(vehicle, np.broadcast_to(leave[:, None, :], shape),
                    np.broadcast_to(target.approach[None, :, :], shape), vehicle.uav.max_speed, scan_speed)
    from_pattern = np.isfinite(last[:, 0])[:, None]
    exit_blend = np.where(from_pattern, junction_blend(cb, last[:, None, 0], last[:, None, 1], d, lost), 0.0)
    entry_blend = junction_blend(cb, d, lost, target.first[None, :, 0], target.first[None, :, 1])
    return d - np.nan_to_num(exit_blend) - entry_blend + target.time[None, :]


def _return_times(vehicle: Vehicle, leave: np.ndarray) -> np.ndarray:
    """``[K]`` times from pattern ends ``leave [K, 2]`` (full stops) to disarmed at home: RTL climb, flight
    home, loiter, landing, s."""
    d, _ = _legs(vehicle, leave, np.broadcast_to(vehicle.home, leave.shape),
                 min(vehicle.airframe.rtl_speed, vehicle.uav.max_speed), math.nan, rtl=True)
    return vehicle.landing + d


def time_patterns(region: Region, vehicle: Vehicle, sweeps: Sweeps) -> Patterns:
    """Exact :class:`Patterns` of ``sweeps``: each flying order timed by the simulator's leg model."""
    orders = pattern_lines(sweeps, crosshatch_sweeps(region, vehicle.uav, sweeps))
    uav, z = vehicle.uav, vehicle.uav.altitude
    approach, leave, time, first, last = [], [], [], [], []
    for lines in orders:
        items, out = pass_items(region, uav, lines, vehicle.airframe)
        entry = np.array([items[0].x, items[0].y])
        pre = entry + np.array([30.0, 0.0])
        mission = [MissionItem(Command.NAV_TAKEOFF, *pre, z, kind="takeoff"), *items]
        timing, reached = chain_timing(mission, vehicle.airframe, max_speed=uav.max_speed, home=tuple(pre))
        transit = int(reached[1])
        final = int(reached.max())
        approach.append(entry)
        leave.append(np.asarray(out, float))
        if final <= transit:  # the pass does not move beyond its entry
            time.append(0.0), first.append((0.0, 0.0)), last.append((0.0, 0.0))
            continue
        lo, hi = transit + 1, final
        time.append(float(timing.end[hi] - timing.start[lo]))
        first.append((float(timing.duration[lo]), float(timing.lost[lo])))
        last.append((float(timing.duration[hi]), float(timing.lost[hi])))
    return Patterns(approach=np.array(approach), leave=np.array(leave), time=np.array(time), first=np.array(first),
                    last=np.array(last), lines=tuple(orders), angle_deg=float(sweeps.angle_deg), exact=True)


def pattern_lines(sweeps: Sweeps, second: Sweeps | None = None) -> tuple[np.ndarray, ...]:
    """The flying orders a region's pass may take, deterministic for given sweeps: a one-cell region's four
    serpentines; for several cells the best chain from each corner of the lines' bounding box and each
    chain backwards (duplicates dropped). With a ``second`` pass (a crosshatch region), each order goes on
    with the second pass's lines flown from where it ends (:func:`mission.stages.missions.crosshatched`)."""
    if second is not None:
        return tuple(crosshatched(lines, second) for lines in pattern_lines(sweeps))
    cells = [c for c in sweeps.cells if len(c)]
    if len(cells) == 1:
        return tuple(serpentine(cells[0], reverse=r, flip=f) for r in (False, True) for f in (False, True))
    points = sweeps.lines.reshape(-1, 2)
    (x0, y0), (x1, y1) = points.min(axis=0), points.max(axis=0)
    orders, seen = [], set()
    for corner in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        chain = flying_order(sweeps, corner)
        for lines in (chain, chain[::-1, ::-1]):
            key = lines.round(6).tobytes()
            if key not in seen:
                seen.add(key)
                orders.append(np.ascontiguousarray(lines))
    return tuple(orders[:MAX_PATTERNS])


def _rectangle_estimates(scenario: Scenario, vehicles: Sequence[Vehicle]) -> list[list[Patterns]]:
    """Per UAV and region, four patterns estimated on the region's minimum rotated rectangle: lines along its
    long side, spaced as the sweeps are (at most ``W`` apart, the outer ones ``W / 2`` inside), of the mean
    chord ``A / h``, flown from each corner. Vectorised over the regions."""
    rects = shapely.minimum_rotated_rectangle(np.array([r.polygon for r in scenario.regions], dtype=object))
    corners = np.array([np.asarray(r.exterior.coords)[:4] for r in rects])            # [m, 4, 2]
    area = np.array([r.area for r in scenario.regions])
    side_a, side_b = corners[:, 1] - corners[:, 0], corners[:, 3] - corners[:, 0]
    swap = np.linalg.norm(side_a, axis=1) < np.linalg.norm(side_b, axis=1)
    side_a, side_b = np.where(swap[:, None], side_b, side_a), np.where(swap[:, None], side_a, side_b)
    long_len, short_len = np.linalg.norm(side_a, axis=1), np.linalg.norm(side_b, axis=1)
    u = side_a / np.maximum(long_len, 1e-9)[:, None]
    v = side_b / np.maximum(short_len, 1e-9)[:, None]
    chord = np.minimum(area / np.maximum(short_len, 1e-9), long_len)
    zero = np.zeros_like(u)
    out = []
    for vehicle in vehicles:
        if vehicle.ends is not None:
            out.append(wing_costs.estimates(scenario, vehicle, corners, u, v, long_len, short_len, chord))
            continue
        uav, a = vehicle.uav, vehicle.airframe
        width, turn = uav.scan_width, uav.turnaround
        lines = np.where(short_len <= width, 1, np.ceil((short_len - width) / width - 1e-9) + 1)
        spacing = np.where(lines > 1, (short_len - width) / np.maximum(lines - 1, 1), 0.0)
        run = chord + 2 * turn
        offset = (long_len - chord) / 2 - turn
        speed = np.array([r.scan_speed.get(uav.id, uav.max_speed) for r in scenario.regions])
        near = np.where(lines > 1, width / 2, short_len / 2)
        far = np.where(lines > 1, short_len - width / 2, short_len / 2)
        odd = lines % 2 == 1
        approach, leave = [], []
        for end_side in (0, 1):
            for stack_side in (0, 1):
                across_in, across_out = (near, far) if stack_side == 0 else (far, near)
                out_end = np.where(odd, 1 - end_side, end_side)
                approach.append(corners[:, 0] + u * (offset + end_side * run)[:, None] + v * across_in[:, None])
                leave.append(corners[:, 0] + u * (offset + out_end * run)[:, None] + v * across_out[:, None])
        approach, leave = np.stack(approach, axis=1), np.stack(leave, axis=1)          # [m, 4, 2]
        along = u * run[:, None]
        d_fwd, l_fwd = _legs(vehicle, zero, along, speed, math.nan)
        d_back, l_back = _legs(vehicle, along, zero, speed, math.nan)
        d_line, lost_line = (d_fwd + d_back) / 2, (l_fwd + l_back) / 2
        d_first, lost_first = _legs(vehicle, zero, along, speed, uav.max_speed)
        d_cross, lost_cross = _legs(vehicle, zero, v * spacing[:, None], speed, math.nan)
        blend = junction_blend(a.corner_blend, d_line, lost_line, d_cross, lost_cross)
        time = d_first + (lines - 1) * (d_cross + d_line - 2 * blend)
        many = lines > 1
        first = np.stack([d_first, lost_first], axis=1)
        last = np.stack([np.where(many, d_line, d_first), np.where(many, lost_line, lost_first)], axis=1)
        # a crosshatch region flies a second pass across the first: about as long again (its exact pattern,
        # computed once a plan uses the pair, replaces the estimate)
        time = time * np.array([2.0 if getattr(r, "crosshatch", False) else 1.0 for r in scenario.regions])
        out.append([Patterns(approach=approach[k], leave=leave[k], time=np.full(4, time[k]),
                             first=np.tile(first[k], (4, 1)), last=np.tile(last[k], (4, 1)))
                    for k in range(len(scenario.regions))])
    return out


def _arc_matrix(vehicle: Vehicle, patterns: Sequence[Patterns], scan_speed: np.ndarray):
    """One UAV's ``[m + 1, m + 1]`` costs (node 0 the base; column 0 the return) over the nearest pattern
    ends, and its ``[m]`` fastest pattern times."""
    m = len(patterns)
    size = max(len(p.time) for p in patterns)
    approach = np.full((m, size, 2), np.nan)
    leave = np.full((m, size, 2), np.nan)
    time = np.full((m, size), np.inf)
    first = np.full((m, size, 2), np.nan)
    last = np.full((m, size, 2), np.nan)
    for k, p in enumerate(patterns):
        c = len(p.time)
        approach[k, :c], leave[k, :c], time[k, :c], first[k, :c], last[k, :c] = (p.approach, p.leave, p.time,
                                                                                 p.first, p.last)
    fastest = np.min(time, axis=1)
    cb = vehicle.airframe.corner_blend
    arcs = np.zeros((m + 1, m + 1))
    # from the base: the nearest pattern start of each region
    gap = np.linalg.norm(approach - vehicle.home, axis=2)
    gap = np.where(np.isfinite(gap), gap, np.inf)
    w = gap.argmin(axis=1)
    rows = np.arange(m)
    d, lost = _legs(vehicle, np.broadcast_to(vehicle.home, (m, 2)), approach[rows, w], vehicle.uav.max_speed, math.nan)
    arcs[0, 1:] = vehicle.takeoff + d - junction_blend(cb, d, lost, first[rows, w, 0], first[rows, w, 1]) \
        + time[rows, w]
    # returns: from the nearest pattern end
    gap = np.linalg.norm(leave - vehicle.home, axis=2)
    v = np.where(np.isfinite(gap), gap, np.inf).argmin(axis=1)
    arcs[1:, 0] = _return_times(vehicle, leave[rows, v])
    # between regions, block by block: the closest (end of j, start of k) pair
    for lo in range(0, m, _BLOCK):
        hi = min(lo + _BLOCK, m)
        gap = np.hypot(leave[lo:hi, :, None, None, 0] - approach[None, None, :, :, 0],
                       leave[lo:hi, :, None, None, 1] - approach[None, None, :, :, 1])            # [b, P, m, P]
        gap = np.where(np.isfinite(gap), gap, np.inf).transpose(0, 2, 1, 3).reshape(hi - lo, m, size * size)
        pick = gap.argmin(axis=2)
        pv, pw = np.divmod(pick, size)
        j = np.arange(lo, hi)[:, None]
        k = np.arange(m)[None, :]
        start, end = leave[j, pv], approach[k, pw]
        speed_j = np.where(scan_speed[lo:hi] > 0, scan_speed[lo:hi], np.nan)[:, None]
        d, lost = _legs(vehicle, start, end, vehicle.uav.max_speed, np.broadcast_to(speed_j, start.shape[:2]))
        cost = (d - junction_blend(cb, last[j, pv, 0], last[j, pv, 1], d, lost)
                - junction_blend(cb, d, lost, first[k, pw, 0], first[k, pw, 1]) + time[k, pw])
        arcs[lo + 1:hi + 1, 1:] = cost
    return arcs, fastest
