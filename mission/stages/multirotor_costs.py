"""Flight-time costs of a multirotor, with the simulator's own leg model (:mod:`sim.flight`, closed form):
the take-off climb, a stop-and-go or a rounded corner at every line end, speed changes that take effect late,
entries and exits at the corners of each field, the return and the landing.

The same interface as :mod:`mission.stages.wing_costs` (a fixed wing's): :func:`vehicle`,
:func:`exact_patterns`, :func:`estimates`, :func:`arc_matrix`, :func:`route_steps`, :func:`from_point`;
:class:`mission.stages.costs.FlightCosts` calls the one of each UAV's airframe.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mission.model.scenario import UAV, Region, Scenario
from mission.stages.detours import keep_out
from mission.stages.direction_search import FULL_SEARCH, DirectionSearch
from mission.stages.missions import crosshatch_sweeps, crosshatched, pass_items, region_pass_sweeps
from mission.stages.patterns import (
    Patterns,
    Rectangles,
    Vehicle,
    fill_arcs,
    in_full,
    matrix_rows,
    order_and_reverse,
)
from mission.stages.sweeps import CoverageTime, Sweeps, flying_order, region_sweeps, serpentine, sweep_direction
from mission.stages.terrain import return_height, target_height, transit_path
from sim import profile
from sim.flight import chain_timing, ground_speed_cap, junction_blend
from sim.items import Command, MissionItem
from sim.run import airframe_for

#: patterns tried per region: four corners, forwards and backwards
MAX_PATTERNS = 8
#: (region, region) pairs per block of a cost matrix: a block's arrays (256 KiB each) stay in the cache (a UAV's
#: matrix of a thousand fields builds in 0.30 s, against 0.55 s in blocks of 64 thousand pairs)
_BLOCK_PAIRS = 32_768


def vehicle(scenario: Scenario, uav: UAV) -> Vehicle:
    """A multirotor's :class:`Vehicle`: its airframe, and its take-off and its return and landing timed by the
    leg model."""
    airframe = airframe_for(scenario, uav)
    home = np.asarray(scenario.base, float)
    terrain = scenario.terrain if scenario.terrain is not None and scenario.terrain.follow else None
    up = [MissionItem(Command.NAV_TAKEOFF, *home, uav.altitude, kind="takeoff")]
    timing, _ = chain_timing(up, airframe, max_speed=uav.max_speed, home=tuple(home))
    takeoff = float(timing.end[-1])
    # over terrain the return flies to above home (lifted, at Vmax) and RTL only lands from there
    above = return_height(terrain, uav.altitude) if terrain is not None else uav.altitude
    down = [MissionItem(Command.NAV_TAKEOFF, *home, above, kind="takeoff"),
            MissionItem(Command.NAV_RETURN_TO_LAUNCH, *home, 0.0, kind="return")]
    timing, _ = chain_timing(down, airframe, max_speed=uav.max_speed, home=tuple(home))
    climbed, _ = chain_timing(down[:1], airframe, max_speed=uav.max_speed, home=tuple(home))
    return Vehicle(uav=uav, airframe=airframe, takeoff=takeoff, landing=float(timing.end[-1] - climbed.end[-1]),
                   home=home, obstacles=keep_out(scenario, uav), terrain=terrain)


def exact_patterns(region: Region, vehicle: Vehicle, sweep_angle: float | None, *,
                   search: DirectionSearch = FULL_SEARCH) -> Patterns:
    """The exact patterns of ``region`` for a multirotor: its sweeps (``sweep_angle`` degrees, None: the
    fastest that ``search`` finds) flown in every order :func:`pattern_lines` gives (or the fewer ``search.orders``
    asks for: :func:`time_patterns`), timed by the leg model. In a
    wind the direction the search finds for it and the calm-air one are both timed, and the faster kept (the
    search's objective is an estimate), except at the cheapest steps (``search.orders`` set), where the calm one
    would add half the field's time for a few hundredths of a per cent."""
    wind = vehicle.airframe.wind
    found = time_patterns(region, vehicle, region_pass_sweeps(region, vehicle.uav, sweep_angle=sweep_angle,
                                                              wind=wind, search=search), orders=search.orders)
    if sweep_angle is None and any(wind) and search.orders is None:
        calm = region_pass_sweeps(region, vehicle.uav, search=search)
        if calm.angle_deg != found.angle_deg:
            other = time_patterns(region, vehicle, calm, orders=search.orders)
            if other.time.min() < found.time.min() - 1e-9:
                return other
    return found


def from_point(vehicle: Vehicle, patterns: Patterns, point) -> float:
    """Seconds from ``point`` (local m, at altitude) to the end of the fastest of ``patterns``: the transit at
    ``Vmax_i`` and the pattern."""
    return float(_arcs(vehicle, np.asarray([point], float), np.full((1, 2), np.nan), math.nan, patterns,
                       exact=True).min())


def route_steps(vehicle: Vehicle, patterns: Sequence[Patterns], speeds: Sequence[float]):
    """A multirotor route's ``steps[s][v, w]`` (pattern ``v`` of the region before, the base for ``s = 0``, to
    the end of pattern ``w``) and the returns ``[P]`` from the last region's patterns."""
    # steps[s][v, w]: from pattern v of the region before (the base for s = 0) to the end of pattern w
    steps = [vehicle.takeoff + _arcs(vehicle, vehicle.home[None, :], np.full((1, 2), np.nan), math.nan,
                                     patterns[0], exact=True)]
    steps += [_arcs(vehicle, a.leave, a.last, speed, b, exact=True)
              for a, b, speed in zip(patterns[:-1], patterns[1:], speeds)]
    return steps, _return_times(vehicle, patterns[-1].leave, exact=True)


def estimates(scenario: Scenario, vehicle: Vehicle, rect: Rectangles) -> list[Patterns]:
    """Four patterns per region estimated on its minimum rotated rectangle ``rect``: lines along its long side,
    spaced as the sweeps are (at most ``W`` apart, the outer ones ``W / 2`` inside), of the mean chord ``A / h``,
    flown from each corner. Vectorised over the regions."""
    zero = np.zeros_like(rect.u)
    uav, a = vehicle.uav, vehicle.airframe
    width, turn = uav.scan_width, uav.turnaround
    lines, spacing = rect.line_layout(width)
    run = rect.chord + 2 * turn
    speed = np.array([r.scan_speed.get(uav.id, uav.max_speed) for r in scenario.regions])
    approach, leave, _, _ = rect.pattern_ends(width, lines, (rect.long_len - rect.chord) / 2 - turn, run)
    along = rect.u * run[:, None]
    d_fwd, l_fwd = _legs(vehicle, zero, along, speed, math.nan)
    d_back, l_back = _legs(vehicle, along, zero, speed, math.nan)
    d_line, lost_line = (d_fwd + d_back) / 2, (l_fwd + l_back) / 2
    d_first, lost_first = _legs(vehicle, zero, along, speed, uav.max_speed)
    d_cross, lost_cross = _legs(vehicle, zero, rect.v * spacing[:, None], speed, math.nan)
    blend = junction_blend(a.corner_blend, d_line, lost_line, d_cross, lost_cross)
    time = d_first + (lines - 1) * (d_cross + d_line - 2 * blend)
    many = lines > 1
    first = np.stack([d_first, lost_first], axis=1)
    last = np.stack([np.where(many, d_line, d_first), np.where(many, lost_line, lost_first)], axis=1)
    # a crosshatch region flies a second pass across the first: about as long again (its exact pattern,
    # computed once a plan uses the pair, replaces the estimate)
    time = time * np.array([2.0 if getattr(r, "crosshatch", False) else 1.0 for r in scenario.regions])
    # each region's rows of these (one per corner) are its pattern's arrays
    times = np.repeat(time[:, None], 4, axis=1)
    firsts, lasts = np.repeat(first[:, None], 4, axis=1), np.repeat(last[:, None], 4, axis=1)
    return [Patterns(approach=approach[k], leave=leave[k], time=times[k], first=firsts[k], last=lasts[k])
            for k in range(len(scenario.regions))]


def shape_factor(region: Region, uav: UAV, rect: Rectangles, k: int, sweep_angle: float | None = None) -> float:
    """How much longer ``region``'s own sweeps take than the estimate's rectangle of them (region ``k`` of ``rect``:
    its long side ``chord`` long, its short side across), both timed by :class:`~mission.stages.sweeps.CoverageTime`
    at ``uav``'s swath and scan speed. One layout along the rectangle's long side (along ``sweep_angle`` degrees, or
    the region's own direction, if either fixes one), so that its cells, the turns they add and lines of uneven
    length count; 1 where either time is not positive."""
    width, speed = float(uav.scan_width), float(region.scan_speed[uav.id])
    angle = rect.layout_angle(k, sweep_angle, region.sweep_angle)
    objective = CoverageTime(speed)
    own = objective(region_sweeps(region.polygon, width, sweep_direction(angle)))
    lines = rect.line_layout(width)[0][k]
    ideal = objective.calm_seconds(lines * rect.chord[k], max(rect.short_len[k] - width, 0.0), lines)
    return float(own / ideal) if own > 0 and ideal > 0 else 1.0


def arc_matrix(vehicle: Vehicle, patterns: Sequence[Patterns], scan_speed: np.ndarray, *,
               arcs: np.ndarray | None = None, changed: Sequence[int] | None = None,
               near: np.ndarray | None = None):
    """One UAV's ``[m + 1, m + 1]`` costs (node 0 the base; column 0 the return) over the nearest pattern
    ends, and its ``[m]`` fastest pattern times. With ``arcs`` (the matrix before) and ``changed`` (the regions
    whose patterns have changed since), only their rows and columns are recomputed, in ``arcs``: the values a full
    build gives.

    ``near`` (:func:`mission.stages.patterns.near_pairs`, ``[m, m]``; None: every pair) with a UAV over flat
    ground and clear of zones: the arcs between regions not near each other are estimated, the transit from the
    fastest pattern's end to the fastest pattern's start, a leg long enough to cruise in closed form
    (:func:`sim.profile.cruising_legs`, in a wind at the ground speed its heading allows; those too short are
    timed as the near ones). It errs mostly long, by at
    most the two fields' sizes (long) and the spread of the target's pattern times (short: the nearest pattern
    ends may belong to a slower pattern), on arcs a good plan seldom flies (each is timed exactly once a plan
    does); a thousand fields' matrix builds in a third of the time."""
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
    _, ks, arcs = matrix_rows(m, arcs, changed)
    # from the base: the nearest pattern start of each region
    gap = np.linalg.norm(approach[ks] - vehicle.home, axis=2)
    w = np.where(np.isfinite(gap), gap, np.inf).argmin(axis=1)
    d, lost = _legs(vehicle, np.broadcast_to(vehicle.home, (len(ks), 2)), approach[ks, w], vehicle.uav.max_speed,
                    math.nan)
    arcs[0, ks + 1] = vehicle.takeoff + d - junction_blend(cb, d, lost, first[ks, w, 0], first[ks, w, 1]) \
        + time[ks, w]
    # returns: from the nearest pattern end
    gap = np.linalg.norm(leave[ks] - vehicle.home, axis=2)
    v = np.where(np.isfinite(gap), gap, np.inf).argmin(axis=1)
    arcs[ks + 1, 0] = _return_times(vehicle, leave[ks, v])

    # per axis [P, m]; a missing pattern's ends at +inf, its starts at -inf: every pair with one is infinitely far
    far_ends = np.where(np.isnan(leave), np.inf, leave).transpose(2, 1, 0).copy()
    far_starts = np.where(np.isnan(approach), -np.inf, approach).transpose(2, 1, 0).copy()
    # per (region, pattern) row k * size + w: where it leaves and its last line's (duration, lost); where it
    # starts, its first line's and its time
    departures = np.concatenate([leave, last[..., :2]], axis=2).reshape(m * size, 4)
    arrivals = np.concatenate([approach, first[..., :2], time[..., None]], axis=2).reshape(m * size, 5)
    speed = np.where(scan_speed > 0, scan_speed, np.nan)  # the speed in force leaving each region

    def between(js: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Costs from regions ``js`` to ``targets`` (index arrays that broadcast together): the closest (end of j,
        start of k) pair."""
        ends, starts = far_ends[:, :, js], far_starts[:, :, targets]
        nearest = np.full(np.broadcast_shapes(js.shape, targets.shape), np.inf)
        pair = np.zeros(nearest.shape, np.intp)  # v * size + w of the closest (end v of j, start w of k)
        gap, dy = np.empty_like(nearest), np.empty_like(nearest)
        for v in range(size):  # the first closest pair in (v, w) order, as an argmin over them would find it
            ex, ey = ends[0, v], ends[1, v]
            for w in range(size):
                np.subtract(ex, starts[0, w], out=gap)
                np.subtract(ey, starts[1, w], out=dy)
                gap *= gap
                dy *= dy
                gap += dy  # the squared gaps
                closer = gap < nearest
                np.copyto(nearest, gap, where=closer)
                np.putmask(pair, closer, v * size + w)
        pv, pw = np.divmod(pair, size)
        # the closest pair's leaving and arriving records [..., 4] and [..., 5], one gather each
        leaving = np.take(departures, js * size + pv, axis=0)
        arriving = np.take(arrivals, targets * size + pw, axis=0)
        start, end = leaving[..., :2], arriving[..., :2]
        d, lost = _legs(vehicle, start, end, vehicle.uav.max_speed, np.broadcast_to(speed[js], nearest.shape))
        return (d - junction_blend(cb, leaving[..., 2], leaving[..., 3], d, lost)
                - junction_blend(cb, d, lost, arriving[..., 2], arriving[..., 3]) + arriving[..., 4])

    costs = between
    if near is not None and _flat_clear(vehicle):
        costs = _far_estimates(vehicle, between, near, approach, leave, time, first, last, speed)
    # between regions: the rows of ks, then (after a change) the columns of ks
    fill_arcs(arcs, ks, costs, _BLOCK_PAIRS, columns=changed is not None)
    return arcs, fastest


def _flat_clear(vehicle: Vehicle) -> bool:
    """Whether ``vehicle``'s transits are straight legs (no terrain or zones): what the far estimate of
    :func:`arc_matrix` assumes."""
    return vehicle.terrain is None and vehicle.obstacles is None


def _far_estimates(vehicle: Vehicle, between, near: np.ndarray, approach, leave, time, first, last, speed):
    """``costs(js, targets)`` for :func:`arc_matrix`: ``between`` (the nearest pattern ends) for the pairs ``near``
    and the far ones too short to cruise, the closed-form estimate from the fastest patterns for the others."""
    a, top = vehicle.airframe, vehicle.uav.max_speed
    at = np.arange(len(time))
    quickest = np.argmin(time, axis=1)  # the fastest pattern of each region (the first on ties)
    out_at, in_at = leave[at, quickest], approach[at, quickest]
    out_leg, in_leg, in_time = last[at, quickest], first[at, quickest], time[at, quickest]
    first_speed = np.where(np.isfinite(speed) & (speed != top), speed, np.nan)  # as _legs plans a transit
    jerk = a.jerk_times()[0]
    shortest, offset = profile.cruising_legs(np.full(len(time), top), a.accel, jerk,
                                             first_speed=first_speed, switch=a.speed_change_lag)
    lost_per_m = 1.0 / top - 1.0 / np.fmax(top, first_speed)
    cb = a.corner_blend
    windy = bool(np.any(a.wind))

    def costs(js: np.ndarray, targets: np.ndarray) -> np.ndarray:
        dx, dy = in_at[targets, 0] - out_at[js, 0], in_at[targets, 1] - out_at[js, 1]
        length = np.sqrt(dx * dx + dy * dy)
        if windy:  # each leg at the ground speed its heading allows, both limits capped as _legs caps them
            cap = ground_speed_cap(np.stack(np.broadcast_arrays(dx, dy), axis=-1), a.wind, top)
            limit = np.minimum(top, cap)
            first = np.where(np.isfinite(first_speed[js]), np.minimum(first_speed[js], cap), np.nan)
            least, extra = profile.cruising_legs(limit, a.accel, jerk, first_speed=first, switch=a.speed_change_lag)
            d = length / limit + extra
            lost = d - length / np.fmax(limit, first)
            timed = ~(length >= least) | ~(cap > 0)  # too short to cruise, or against a wind it cannot fly
        else:
            d = length / top + offset[js]
            lost = offset[js] + length * lost_per_m[js]
            timed = ~(length >= shortest[js])
        # junction_blend is the same either way round: each field's own leg first, its terms reduced per row or column
        out = (d - junction_blend(cb, out_leg[js, 0], out_leg[js, 1], d, lost)
               - junction_blend(cb, in_leg[targets, 0], in_leg[targets, 1], d, lost) + in_time[targets])
        return in_full(out, js, targets, near[js, targets] | timed, between)

    return costs


# -- timing primitives ---------------------------------------------------------------------------------------

def _legs(vehicle: Vehicle, start: np.ndarray, end: np.ndarray, speed, first_speed, *, rtl: bool = False,
          exact: bool = False):
    """Duration and lost time ``[K]`` of horizontal legs ``start -> end`` (``[K, 2]``) at ``speed`` (m/s,
    before the wind cap), planned with ``first_speed`` in force (NaN: none), as :mod:`sim.flight` flies them;
    around the vehicle's obstacles, the shortest way round as one leg of its length. ``exact`` over terrain:
    the transit lifted over the ground (:func:`_lifted_lengths`), else its horizontal length."""
    a = vehicle.airframe
    delta = end - start
    length = np.linalg.norm(delta, axis=-1)
    if exact and vehicle.terrain is not None:
        length = _lifted_lengths(vehicle, start, end, speed)
    elif vehicle.obstacles is not None:  # the shortest way round the zones, flown as one leg (corners blended)
        shape = np.broadcast_shapes(start.shape, end.shape)[:-1]
        flat_start = np.broadcast_to(start, (*shape, 2)).reshape(-1, 2)
        flat_end = np.broadcast_to(end, (*shape, 2)).reshape(-1, 2)
        finite = np.isfinite(flat_start).all(axis=1) & np.isfinite(flat_end).all(axis=1)
        routed = np.full(len(flat_start), np.nan)
        routed[finite] = vehicle.obstacles.pair_lengths(flat_start[finite], flat_end[finite])
        length = routed.reshape(shape)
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


def _lifted_lengths(vehicle: Vehicle, start: np.ndarray, end: np.ndarray, speed) -> np.ndarray:
    """The lengths ``[...]`` m of the lifted transits ``start -> end`` (``[..., 2]``, pattern ends at the UAV's
    altitude above the ground, home at its take-off altitude) as flown at ``speed``: each piece's 3-D length,
    stretched where the climb or descent rate slows it (:func:`mission.stages.terrain.transit_path`); round
    the zones through their corners."""
    terrain, uav, a = vehicle.terrain, vehicle.uav, vehicle.airframe
    shape = np.broadcast_shapes(start.shape, end.shape)[:-1]
    starts = np.broadcast_to(start, (*shape, 2)).reshape(-1, 2)
    ends = np.broadcast_to(end, (*shape, 2)).reshape(-1, 2)
    speeds = np.broadcast_to(np.asarray(speed, float), shape).reshape(-1)
    out = np.full(len(starts), np.nan)
    for k, (p, q) in enumerate(zip(starts, ends)):
        if not (np.isfinite(p).all() and np.isfinite(q).all()):
            continue
        home_p, home_q = np.allclose(p, vehicle.home), np.allclose(q, vehicle.home)
        zp = uav.altitude if home_p else float(target_height(terrain, uav.altitude, *p))
        zq = return_height(terrain, uav.altitude) if home_q else float(target_height(terrain, uav.altitude, *q))
        corners = vehicle.obstacles.route(p, q)[1:-1] if vehicle.obstacles is not None else ()
        path = transit_path(terrain, (*p, zp), corners, (*q, zq))
        step = np.diff(path, axis=0)
        piece = np.linalg.norm(step, axis=1)
        rise = step[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            cap = np.where(rise > 0, a.climb_rate * piece / rise, np.where(rise < 0, a.descent_rate * piece / -rise,
                                                                          np.inf))
        out[k] = float((piece * speeds[k] / np.minimum(speeds[k], cap)).sum())
    return out.reshape(shape)


def _arcs(vehicle: Vehicle, leave: np.ndarray, last: np.ndarray, scan_speed: float, target: Patterns, *,
          exact: bool = False) -> np.ndarray:
    """``[A, P]`` cost from ``A`` pattern ends (points ``leave [A, 2]`` whose last legs are ``last [A, 2]``,
    NaN rows for the base) to the end of each of ``target``'s ``P`` patterns: transit, both corner blends and
    the pattern."""
    cb = vehicle.airframe.corner_blend
    shape = (len(leave), len(target.approach), 2)
    d, lost = _legs(vehicle, np.broadcast_to(leave[:, None, :], shape),
                    np.broadcast_to(target.approach[None, :, :], shape), vehicle.uav.max_speed, scan_speed,
                    exact=exact)
    from_pattern = np.isfinite(last[:, 0])[:, None]
    exit_blend = np.where(from_pattern, junction_blend(cb, last[:, None, 0], last[:, None, 1], d, lost), 0.0)
    entry_blend = junction_blend(cb, d, lost, target.first[None, :, 0], target.first[None, :, 1])
    return d - np.nan_to_num(exit_blend) - entry_blend + target.time[None, :]


def _return_times(vehicle: Vehicle, leave: np.ndarray, *, exact: bool = False) -> np.ndarray:
    """``[K]`` times from pattern ends ``leave [K, 2]`` (full stops) to disarmed at home: RTL climb, flight
    home, loiter, landing, s; over terrain the lifted flight to above home at ``Vmax_i`` (``exact``), then the
    landing."""
    if vehicle.terrain is not None:
        d, _ = _legs(vehicle, leave, np.broadcast_to(vehicle.home, leave.shape), vehicle.uav.max_speed, math.nan,
                     rtl=True, exact=exact)
        return vehicle.landing + d
    d, _ = _legs(vehicle, leave, np.broadcast_to(vehicle.home, leave.shape),
                 min(vehicle.airframe.rtl_speed, vehicle.uav.max_speed), math.nan, rtl=True)
    return vehicle.landing + d


def time_patterns(region: Region, vehicle: Vehicle, sweeps: Sweeps, *, orders: int | None = None) -> Patterns:
    """Exact :class:`Patterns` of ``sweeps``: each flying order of :func:`pattern_lines` timed by the simulator's leg
    model; with ``orders`` (:data:`mission.stages.direction_search.COARSEST_ORDERS`) only the first and the one
    flying it backwards (:func:`mission.stages.patterns.order_and_reverse`; for several cells, whose chains are
    costly, the first two: a corner's chain and the same backwards)."""
    second = crosshatch_sweeps(region, vehicle.uav, sweeps)
    index = None
    if orders is None:
        orders = pattern_lines(sweeps, second)
    else:
        # one cell's four serpentines are cheap to lay out (two fly the same path both ways); several cells' chains
        # are not, and the first two are a corner's chain and the same backwards
        several = sum(1 for c in sweeps.cells if len(c)) > 1
        every = pattern_lines(sweeps, count=orders if several else None)
        index = order_and_reverse(every)
        orders = tuple(every[i] if second is None else crosshatched(every[i], second) for i in index)
    uav = vehicle.uav
    approach, leave, time, first, last = [], [], [], [], []
    for lines in orders:
        items, out = pass_items(region, uav, lines, vehicle.airframe, vehicle.obstacles, vehicle.terrain)
        entry = np.array([items[0].x, items[0].y])
        pre = entry + np.array([30.0, 0.0])
        mission = [MissionItem(Command.NAV_TAKEOFF, *pre, items[0].z, kind="takeoff"), *items]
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
                    last=np.array(last), lines=tuple(orders), angle_deg=float(sweeps.angle_deg), exact=True,
                    order_index=index)


def pattern_lines(sweeps: Sweeps, second: Sweeps | None = None, *, count: int | None = None) -> tuple[np.ndarray, ...]:
    """The flying orders a region's pass may take, deterministic for given sweeps: a one-cell region's four
    serpentines; for several cells the best chain from each corner of the lines' bounding box and each
    chain backwards (duplicates dropped). With a ``second`` pass (a crosshatch region), each order goes on
    with the second pass's lines flown from where it ends (:func:`mission.stages.missions.crosshatched`).
    ``count``: only the first that many (None: all), each the order it is in the whole list."""
    if second is not None:
        return tuple(crosshatched(lines, second) for lines in pattern_lines(sweeps, count=count))
    cells = [c for c in sweeps.cells if len(c)]
    if len(cells) == 1:
        return tuple(serpentine(cells[0], reverse=r, flip=f) for r in (False, True) for f in (False, True))[:count]
    points = sweeps.lines.reshape(-1, 2)
    (x0, y0), (x1, y1) = points.min(axis=0), points.max(axis=0)
    orders, seen = [], set()
    for corner in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        if count is not None and len(orders) >= count:
            break
        chain = flying_order(sweeps, corner)
        for lines in (chain, chain[::-1, ::-1]):
            key = lines.round(6).tobytes()
            if key not in seen:
                seen.add(key)
                orders.append(np.ascontiguousarray(lines))
    return tuple(orders[:MAX_PATTERNS if count is None else min(count, MAX_PATTERNS)])
