"""Flight-time costs of a fixed wing or VTOL, from the model the simulator flies (:mod:`sim.fixed_wing`).

A pass over a region (its first run-in to its last run-out, :mod:`mission.stages.wing_missions`) is timed by
flying its items with the fixed-wing model. A transit is a Dubins path at ``Vmax_i`` between the poses the
aircraft leaves one place and enters the next in (heading matters: the cost of a region depends on the
heading at its entry), plus the time the aircraft loses speeding up to ``Vmax_i`` from the speed it had. The
take-off and the landing are the aircraft's own sequences (:func:`mission.stages.wing_missions.mission_ends`),
flown once.

In a wind (the vehicle's ``airframe.wind``, the scenario's at the UAV's altitude) the passes, the take-off and the
landing are flown in it and a transit takes the integral of ``ds / ground speed`` along its Dubins path
(:func:`sim.dubins.pair_times`): the aircraft holds the path over the ground, crabbing into the crosswind.

The same interface as :mod:`mission.stages.multirotor_costs`: :func:`vehicle`, :func:`exact_patterns`,
:func:`estimates`, :func:`arc_matrix`, :func:`route_steps`, :func:`from_point`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mission.model.scenario import UAV, Region, Scenario
from mission.stages.direction_search import FULL_SEARCH, DirectionSearch
from mission.stages.missions import wing_pass_patterns
from mission.stages.patterns import Patterns, Rectangles, Vehicle, fill_arcs, in_full, matrix_rows, order_and_reverse
from mission.stages.sweeps import region_sweeps, sweep_direction
from mission.stages.wing_missions import (
    Ends,
    WingCoverageTime,
    crabbed_heading,
    first_poses,
    mission_ends,
    pattern_pose_arrays,
    transition_times,
    wing_pass_items,
)
from sim.dubins import pair_lengths, pair_times
from sim.fixed_wing import fly_wing
from sim.run import airframe_for

#: (exit, entry) pattern pairs whose Dubins transits are computed at once in :func:`arc_matrix`
_PAIRS = 4096
#: region pairs per block of :func:`arc_matrix` with far estimates (one Dubins transit each, the near ones sixteen)
_FAR_PAIRS = 8192


def speed_lag(uav: UAV, from_speed) -> np.ndarray:
    """Seconds lost speeding up from ``from_speed`` m/s to ``Vmax_i`` (at the wing's ``speed_accel``) against
    flying the whole way at ``Vmax_i``."""
    wing = uav.wing
    top = wing.speed(uav.max_speed)
    gap = np.maximum(top - np.asarray(from_speed, float), 0.0)
    return gap ** 2 / (2 * wing.speed_accel * top)


def transit_times(uav: UAV, starts, ends, from_speed, wind=(0.0, 0.0)) -> np.ndarray:
    """``[...]`` seconds of Dubins transits from poses ``starts`` to ``ends`` (``[..., 3]``, broadcast) at
    ``Vmax_i``, starting at ``from_speed`` m/s, in the steady ``wind`` (east, north) m/s."""
    top = uav.wing.speed(uav.max_speed)
    radius = uav.wing.radius(uav.max_speed)
    if not any(wind):
        return pair_lengths(starts, ends, radius) / top + speed_lag(uav, from_speed)
    return pair_times(starts, ends, radius, top, wind) + speed_lag(uav, from_speed)


def pass_time(region: Region, uav: UAV, lines: np.ndarray, terrain=None, wind=(0.0, 0.0)) -> float:
    """Seconds from a pass's first run-in (reached at ``Vmax_i``, crabbed onto its line in a ``wind``) to its last
    run-out, as the model flies it (over a ``terrain`` it follows, at its heights above the ground; in the steady
    ``wind``, east and north m/s)."""
    items, entry, _ = wing_pass_items(region, uav, lines, terrain, wind)
    top = uav.wing.speed(uav.max_speed)
    heading = crabbed_heading(entry.heading, top, wind)
    flight = fly_wing(items, uav.wing, speed=uav.max_speed, home=(entry.x, entry.y), wind=wind,
                      start=(entry.x, entry.y, entry.z, heading, top))
    return float(np.nanmax(flight.item_times)) if len(items) else 0.0


def vehicle(scenario: Scenario, uav: UAV) -> Vehicle:
    """A fixed wing's or VTOL's :class:`Vehicle`: its take-off and landing sequences, flown once."""
    ends = mission_ends(scenario, uav)
    terrain = scenario.terrain if scenario.terrain is not None and scenario.terrain.follow else None
    return Vehicle(uav=uav, airframe=airframe_for(scenario, uav), takeoff=ends.takeoff_s, landing=ends.landing_s,
                   home=np.asarray(scenario.base, float), ends=ends, terrain=terrain)


def exact_patterns(region: Region, vehicle: Vehicle, sweep_angle: float | None, *,
                   search: DirectionSearch = FULL_SEARCH) -> Patterns:
    """The exact patterns of ``region`` for a fixed wing or VTOL: the flying orders of
    :func:`mission.stages.missions.wing_pass_patterns` (``sweep_angle`` degrees, None: the fastest that ``search``
    finds; with ``search.orders`` only the first and the one flying it backwards), with their entry and exit poses and
    each order's time as the model flies it."""
    uav = vehicle.uav
    angle, orders = wing_pass_patterns(region, uav, sweep_angle=sweep_angle, wind=_wind(vehicle), search=search)
    index = None
    if search.orders is not None:  # the cheapest search: an order and the same backwards
        index = order_and_reverse(orders)
        orders = tuple(orders[i] for i in index)
    speed = float(region.scan_speed[uav.id])
    entries, exits = pattern_pose_arrays(orders, uav.wing, speed, _wind(vehicle))
    none = np.zeros((len(orders), 2))
    return Patterns(approach=entries[:, :2], leave=exits[:, :2],
                    time=np.array([pass_time(region, uav, lines, vehicle.terrain, _wind(vehicle)) for lines in orders]),
                    first=none,
                    last=none,
                    lines=tuple(orders), angle_deg=angle, exact=True, entry_heading=entries[:, 2],
                    exit_heading=exits[:, 2], order_index=index)


def _wind(vehicle: Vehicle) -> tuple[float, float]:
    """The steady wind ``vehicle`` flies in, (east, north) m/s."""
    return tuple(float(v) for v in vehicle.airframe.wind)


def from_base(uav: UAV, ends: Ends, entries: np.ndarray, wind=(0.0, 0.0)) -> np.ndarray:
    """``[P]`` seconds from the take-off command to each entry pose ``[P, 3]``: the climb, a VTOL's transition,
    the first transit and the speed-up (in the steady ``wind``, east and north m/s)."""
    starts = first_poses(ends, uav, entries, wind)
    if uav.airframe == "vtol":
        wing = uav.wing
        return ends.takeoff_s + transition_times(uav, ends, entries, wind) + transit_times(uav, starts, entries,
                                                                                           wing.min_speed, wind)
    return ends.takeoff_s + transit_times(uav, starts, entries, ends.climbed_speed, wind)


def returns(uav: UAV, ends: Ends, exits: np.ndarray, from_speed: float, wind=(0.0, 0.0)) -> np.ndarray:
    """``[K]`` seconds from exit poses ``[K, 3]`` to disarmed at the base: the transit to the landing's
    approach and the landing (in the steady ``wind``, east and north m/s)."""
    return transit_times(uav, exits, ends.approach.plane, from_speed, wind) + ends.landing_s


def from_point(vehicle: Vehicle, patterns: Patterns, point) -> float:
    """Seconds from ``point`` (local m, at altitude, heading free: towards each entry) to the end of the fastest
    of ``patterns``: the transit at ``Vmax_i`` and the pattern."""
    uav = vehicle.uav
    entries, _ = patterns.poses()
    point = np.asarray(point, float)[:2]
    heading = np.arctan2(entries[:, 1] - point[1], entries[:, 0] - point[0])
    starts = np.column_stack([np.broadcast_to(point, (len(entries), 2)), heading])
    top = uav.wing.speed(uav.max_speed)
    return float((transit_times(uav, starts, entries, top, _wind(vehicle)) + patterns.time).min())


def estimate(uav: UAV, lines: float, chord: float, spacing: float, speed: float, wind=(0.0, 0.0),
             heading: float = 0.0) -> float:
    """Seconds of a pass estimated from its line count, mean line length and spacing (m) at ``speed`` m/s, as
    :class:`mission.stages.wing_missions.WingCoverageTime` times one cell (in the steady ``wind``, east and
    north m/s, the lines along ``heading``, radians counter-clockwise from east)."""
    wing = uav.wing
    objective = WingCoverageTime(speed, wing.radius(speed), wing.run_in(speed), wind=tuple(wind))
    if not any(wind):
        return objective.flown(lines, lines * chord, spacing) / speed
    return objective.seconds(lines, lines * chord, spacing, heading)


def shape_factor(region: Region, uav: UAV, rect: Rectangles, k: int, sweep_angle: float | None = None) -> float:
    """How much longer ``region``'s own sweeps take a fixed wing than the estimate's rectangle of them (region ``k`` of
    ``rect``), both by :class:`~mission.stages.wing_missions.WingCoverageTime` in calm air at ``uav``'s swath and
    scan speed: one layout along the rectangle's long side (along ``sweep_angle`` degrees, or the region's own
    direction, if either fixes one), and for each cell after the first a full circle and the way from the cell
    before (centre to centre), which the objective leaves out and a wing flies; 1 where either time is not positive."""
    wing = uav.wing
    width, speed = float(uav.scan_width), max(float(region.scan_speed[uav.id]), wing.min_speed)
    radius = wing.radius(speed)
    objective = WingCoverageTime(speed, radius, wing.run_in(speed))
    angle = rect.layout_angle(k, sweep_angle, region.sweep_angle)
    sweeps = region_sweeps(region.polygon, width, sweep_direction(angle))
    centres = [cell.reshape(-1, 2).mean(axis=0) for cell in sweeps.cells if len(cell)]
    between = sum(2 * math.pi * radius + float(np.linalg.norm(b - a)) for a, b in zip(centres[:-1], centres[1:]))
    own = objective(sweeps) + between / speed
    lines, spacing = rect.line_layout(width)
    ideal = estimate(uav, lines[k], rect.chord[k], spacing[k], speed)
    return float(own / ideal) if own > 0 and ideal > 0 else 1.0


def estimates(scenario: Scenario, vehicle: Vehicle, rect: Rectangles) -> list[Patterns]:
    """A fixed wing's or VTOL's four patterns per region on its minimum rotated rectangle ``rect`` (lines along
    the long side, from each corner, with their run-ins and run-outs), timed by :func:`estimate`."""
    uav, wind = vehicle.uav, _wind(vehicle)
    speed = np.array([max(r.scan_speed.get(uav.id, uav.max_speed), uav.wing.min_speed) for r in scenario.regions])
    run = np.array([uav.wing.run_in(s) for s in speed])
    lines, spacing = rect.line_layout(uav.scan_width)
    approach, leave, along_in, along_out = rect.pattern_ends(uav.scan_width, lines, (rect.long_len - rect.chord) / 2,
                                                             rect.chord, run)
    heading = np.arctan2(rect.u[:, 1], rect.u[:, 0])[:, None]
    entry_heading = np.where(along_in, heading, heading + math.pi)
    exit_heading = np.where(along_out, heading, heading + math.pi)
    none = np.zeros((4, 2))
    return [Patterns(approach=approach[k], leave=leave[k],
                     time=np.full(4, estimate(uav, lines[k], rect.chord[k], spacing[k], speed[k], wind,
                                              float(heading[k, 0])) * (2.0 if region.crosshatch else 1.0)),
                     first=none, last=none, entry_heading=entry_heading[k], exit_heading=exit_heading[k])
            for k, region in enumerate(scenario.regions)]


def route_steps(vehicle: Vehicle, patterns: Sequence[Patterns], speeds: Sequence[float]):
    """A fixed wing's or VTOL's route as :func:`mission.stages.multirotor_costs.route_steps` gives a
    multirotor's: Dubins
    transits between the patterns' poses."""
    uav, ends, wind = vehicle.uav, vehicle.ends, _wind(vehicle)
    entries, _ = patterns[0].poses()
    steps = [(from_base(uav, ends, entries, wind) + patterns[0].time)[None, :]]
    for a, b, speed in zip(patterns[:-1], patterns[1:], speeds):
        _, exits = a.poses()
        entries, _ = b.poses()
        steps.append(transit_times(uav, exits[:, None, :], entries[None, :, :], speed, wind) + b.time[None, :])
    _, exits = patterns[-1].poses()
    return steps, returns(uav, ends, exits, speeds[-1], wind)


def arc_matrix(vehicle: Vehicle, patterns: Sequence[Patterns], scan_speed: np.ndarray, *,
               arcs: np.ndarray | None = None, changed: Sequence[int] | None = None,
               near: np.ndarray | None = None):
    """A fixed wing's or VTOL's ``[m + 1, m + 1]`` arc costs (node 0 the base, column 0 the return; the pattern
    of the target included), each the fastest over every pair of patterns (Dubins transits between their
    poses), and its ``[m]`` fastest pattern times. With ``arcs`` (the matrix before) and ``changed`` (the regions
    whose patterns have changed since), only their rows and columns are recomputed, in ``arcs``.

    ``near`` (:func:`mission.stages.patterns.near_pairs`, ``[m, m]``; None: every pair): the arcs between regions
    not near each other are the Dubins transit (in the wind, if any) from the fastest pattern's exit to the fastest
    pattern's entry, and that pattern: one pair of poses instead of every pair, never shorter than the fastest
    over them, on arcs a good plan seldom flies (each is timed exactly once a plan does)."""
    m, uav, ends, wind = len(patterns), vehicle.uav, vehicle.ends, _wind(vehicle)
    size = max(len(p.time) for p in patterns)
    entry = np.full((m, size, 3), np.nan)
    exit_ = np.full((m, size, 3), np.nan)
    time = np.full((m, size), np.inf)
    for k, p in enumerate(patterns):
        c = len(p.time)
        entry[k, :c], exit_[k, :c] = p.poses()
        time[k, :c] = p.time
    fastest = time.min(axis=1)
    every, ks, arcs = matrix_rows(m, arcs, changed)
    valid = np.isfinite(entry[..., 0])
    safe_entry = np.where(valid[..., None], entry, 0.0)
    takeoff = from_base(uav, ends, safe_entry[ks].reshape(-1, 3), wind).reshape(len(ks), size)
    arcs[0, ks + 1] = np.where(valid[ks], takeoff + time[ks], np.inf).min(axis=1)
    speed = np.where(scan_speed > 0, scan_speed, uav.wing.min_speed)
    flat_exit = np.where(valid[..., None], exit_, 0.0)
    back = returns(uav, ends, flat_exit[ks].reshape(-1, 3), np.repeat(speed[ks], size), wind).reshape(len(ks), size)
    arcs[ks + 1, 0] = np.where(valid[ks], back, np.inf).min(axis=1)

    def between(js: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """``[J, K]`` fastest transit plus pattern from regions ``js`` to ``targets``."""
        transit = transit_times(uav, flat_exit[js, :, None, None, :], safe_entry[None, None, targets, :, :],
                                speed[js, None, None, None], wind)           # [J, P, K, P]
        total = transit + time[None, None, targets, :]
        total = np.where(valid[js, :, None, None] & valid[None, None, targets], total, np.inf)
        return total.min(axis=(1, 3))

    if near is not None:
        _with_far_estimates(uav, wind, near, arcs, ks, changed is not None, flat_exit, safe_entry, valid, time,
                            speed)
        return arcs, fastest
    block = max(1, _PAIRS // max(1, m * size * size))
    for lo in range(0, len(ks), block):
        js = ks[lo:lo + block]
        arcs[js + 1, 1:] = between(js, every)
    if changed is not None:
        rows = max(1, _PAIRS // max(1, len(ks) * size * size))
        for lo in range(0, m, rows):
            js = every[lo:lo + rows]
            arcs[js[:, None] + 1, ks[None, :] + 1] = between(js, ks)
    return arcs, fastest


def _with_far_estimates(uav: UAV, wind, near: np.ndarray, arcs: np.ndarray, ks: np.ndarray, update: bool,
                        flat_exit, safe_entry, valid, time, speed) -> None:
    """The region-to-region arcs of :func:`arc_matrix` with ``near``, in ``arcs``: the rows of ``ks``, and with
    ``update`` their columns too."""
    at = np.arange(len(time))
    # the fastest pattern of each region with poses (the first on ties); a region with none is infinitely far
    quickest = np.argmin(np.where(valid, time, np.inf), axis=1)
    exit_fast, entry_fast = flat_exit[at, quickest], safe_entry[at, quickest]
    time_fast = np.where(valid[at, quickest], time[at, quickest], np.inf)

    def pairs(js: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """``[Q]`` fastest transit plus pattern over every pair of patterns, for region pairs ``js``, ``targets``
        ``[Q]``."""
        transit = transit_times(uav, flat_exit[js, :, None, :], safe_entry[targets, None, :, :],
                                speed[js, None, None], wind)                 # [Q, P, P]
        total = np.where(valid[js, :, None] & valid[targets, None, :], transit + time[targets, None, :], np.inf)
        return total.min(axis=(1, 2))

    def costs(js: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Arcs from regions ``js`` ``[J, 1]`` to ``targets`` ``[1, K]``: estimated, the near pairs in full."""
        out = transit_times(uav, exit_fast[js], entry_fast[targets], speed[js], wind) + time_fast[targets] \
            + np.where(np.isfinite(time_fast[js]), 0.0, np.inf)
        return in_full(out, js, targets, near[js, targets], pairs)

    fill_arcs(arcs, ks, costs, _FAR_PAIRS, columns=update)
