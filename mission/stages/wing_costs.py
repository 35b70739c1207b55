"""Flight-time costs of a fixed wing or VTOL, from the model the simulator flies (:mod:`sim.fixed_wing`).

A pass over a region (its first run-in to its last run-out, :mod:`mission.stages.wing_missions`) is timed by
flying its items with the fixed-wing model. A transit is a Dubins path at ``Vmax_i`` between the poses the
aircraft leaves one place and enters the next in (heading matters: the cost of a region depends on the
heading at its entry), plus the time the aircraft loses speeding up to ``Vmax_i`` from the speed it had. The
take-off and the landing are the aircraft's own sequences (:func:`mission.stages.wing_missions.mission_ends`),
flown once.
"""

from __future__ import annotations

import numpy as np

from mission.model.scenario import UAV, Region
from mission.stages.wing_missions import Ends, first_pose, pattern_pose_arrays, wing_pass_items
from sim.dubins import pair_lengths
from sim.fixed_wing import fly_wing


def speed_lag(uav: UAV, from_speed) -> np.ndarray:
    """Seconds lost speeding up from ``from_speed`` m/s to ``Vmax_i`` (at the wing's ``speed_accel``) against
    flying the whole way at ``Vmax_i``."""
    wing = uav.wing
    top = wing.speed(uav.max_speed)
    gap = np.maximum(top - np.asarray(from_speed, float), 0.0)
    return gap ** 2 / (2 * wing.speed_accel * top)


def transit_times(uav: UAV, starts, ends, from_speed) -> np.ndarray:
    """``[...]`` seconds of Dubins transits from poses ``starts`` to ``ends`` (``[..., 3]``, broadcast) at
    ``Vmax_i``, starting at ``from_speed`` m/s."""
    top = uav.wing.speed(uav.max_speed)
    return pair_lengths(starts, ends, uav.wing.radius(uav.max_speed)) / top + speed_lag(uav, from_speed)


def pass_time(region: Region, uav: UAV, lines: np.ndarray) -> float:
    """Seconds from a pass's first run-in (reached at ``Vmax_i``) to its last run-out, as the model flies it."""
    items, entry, _ = wing_pass_items(region, uav, lines)
    flight = fly_wing(items, uav.wing, speed=uav.max_speed, home=(entry.x, entry.y),
                      start=(entry.x, entry.y, entry.z, entry.heading, uav.wing.speed(uav.max_speed)))
    return float(np.nanmax(flight.item_times)) if len(items) else 0.0


def pattern_arrays(region: Region, uav: UAV, orders) -> dict[str, np.ndarray]:
    """The arrays of :class:`mission.stages.costs.Patterns` for a fixed wing's exact orders ``orders``:
    entry and exit points and headings, and each order's simulated time."""
    speed = float(region.scan_speed[uav.id])
    entries, exits = pattern_pose_arrays(orders, uav.wing.run_in(speed))
    times = np.array([pass_time(region, uav, lines) for lines in orders])
    return {"approach": entries[:, :2], "leave": exits[:, :2], "time": times, "entry_heading": entries[:, 2],
            "exit_heading": exits[:, 2]}


def from_base(uav: UAV, ends: Ends, entries: np.ndarray) -> np.ndarray:
    """``[P]`` seconds from the take-off command to each entry pose ``[P, 3]``: the climb, the first transit
    (a VTOL's from its transition towards the entry) and the speed-up."""
    wing = uav.wing
    out = np.empty(len(entries))
    for p, entry in enumerate(entries):
        if uav.airframe == "vtol":
            target = type(ends.climbed)(float(entry[0]), float(entry[1]), ends.climbed.z, float(entry[2]))
            start = first_pose(ends, uav, target)
            out[p] = ends.takeoff_s + wing.min_speed / wing.transition_accel + float(
                transit_times(uav, start.plane, entry, wing.min_speed))
        else:
            out[p] = ends.takeoff_s + float(transit_times(uav, ends.climbed.plane, entry, ends.climbed_speed))
    return out


def returns(uav: UAV, ends: Ends, exits: np.ndarray, from_speed: float) -> np.ndarray:
    """``[K]`` seconds from exit poses ``[K, 3]`` to disarmed at the base: the transit to the landing's
    approach and the landing."""
    return transit_times(uav, exits, ends.approach.plane, from_speed) + ends.landing_s


def from_point(uav: UAV, point, entries: np.ndarray) -> np.ndarray:
    """``[P]`` seconds from ``point`` (local m, at altitude, heading free: towards each entry) to each entry
    pose ``[P, 3]``, at ``Vmax_i``."""
    point = np.asarray(point, float)
    heading = np.arctan2(entries[:, 1] - point[1], entries[:, 0] - point[0])
    starts = np.column_stack([np.broadcast_to(point, (len(entries), 2)), heading])
    return transit_times(uav, starts, entries, uav.wing.speed(uav.max_speed))


def estimate(uav: UAV, lines: float, chord: float, spacing: float, speed: float) -> float:
    """Seconds of a pass estimated from its line count, mean line length and spacing (m) at ``speed`` m/s:
    lines and their runs, and U-turns or bulb turns between them
    (:class:`mission.stages.wing_missions.WingCoverageTime`)."""
    from mission.stages.wing_missions import WingCoverageTime

    wing = uav.wing
    objective = WingCoverageTime(speed, wing.radius(speed), wing.run_in(speed))
    turn = objective.turn(spacing) if lines > 1 else 0.0
    return (lines * (chord + 2 * objective.run) + max(lines - 1, 0) * turn) / speed
