"""Flyable missions from a plan: every UAV's route expanded into take-off, transits, sweeps and return.

Stage 3 of ``polygon -> cells -> sweeps -> route -> items``, local metres and altitudes above home. The
items (``mission/items.py``) are exactly what the exporters write and the simulator flies (README, "Mission
files"): NAV_TAKEOFF at home to ``H_i``; DO_CHANGE_SPEED ``Vmax_i``; per region a NAV_WAYPOINT to its entry
(``"transit"``), DO_CHANGE_SPEED ``V_ij``, the sweep waypoints (``"sweep"`` ends a line, ``"turn"`` ends a
cross-leg), DO_CHANGE_SPEED back to ``Vmax_i``; finally NAV_RETURN_TO_LAUNCH. A UAV with a ``turnaround``
distance ``d`` flies every line from ``d`` before its start to ``d`` past its end: the transit then ends at
the first run-in point and extra ``"turn"`` waypoints mark the run-ins and run-outs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from mission.items import Command, MissionItem
from mission.scenario import UAV, Region, Scenario
from mission.sweeps import CoverageTime, Sweeps, best_sweeps, flying_order, region_sweeps, sweep_direction
from planner import Plan

#: DO_CHANGE_SPEED speed type 1 = ground speed; throttle -1 = unchanged (as Mission Planner writes it)
SPEED_TYPE_GROUND = 1.0


@dataclass(frozen=True)
class RegionPass:
    """One region as flown by one UAV (local m).

    Attributes
    ----------
    region
        region id.
    angle_deg
        sweep direction, degrees counter-clockwise from east.
    entry, exit
        first and last sweep point, local m.
    sweep_length_m
        total length of the sweep lines, m (cross-legs excluded).
    turns
        number of turns between sweep lines (lines - 1).
    lines
        ``[k, 2, 2]`` sweep lines in flying order, (start, end) each, local m.
    scan_speed
        ``V_ij``, m/s.
    """

    region: str
    angle_deg: float
    entry: tuple[float, float]
    exit: tuple[float, float]
    sweep_length_m: float
    turns: int
    lines: np.ndarray
    scan_speed: float


@dataclass(frozen=True)
class UAVMission:
    """One UAV's mission.

    Attributes
    ----------
    uav
        the scenario's UAV.
    home
        take-off point (the scenario base), local m.
    items
        the mission items, exactly what is exported (empty for a UAV with nothing to fly).
    passes
        the regions in flying order.
    flight_distance_m
        horizontal length of the whole path, take-off to landing back at home, m.
    scan_distance_m
        horizontal distance flown at scan speed inside regions (sweep lines and the turns between them), m.
    """

    uav: UAV
    home: tuple[float, float]
    items: tuple[MissionItem, ...]
    passes: tuple[RegionPass, ...]
    flight_distance_m: float
    scan_distance_m: float


def build_missions(scenario: Scenario, plan: Plan, *,
                   sweep_angle: float | Mapping[str, float] | None = None) -> tuple[UAVMission, ...]:
    """One :class:`UAVMission` per UAV, in scenario order, flying ``plan``'s routes.

    ``sweep_angle`` (degrees counter-clockwise from east) fixes every region's sweep direction, or, as a
    mapping of region id to degrees, those of the regions it names (how ``export`` replays a saved plan);
    otherwise a
    region's own ``sweep_angle`` is used if the scenario gives one, else the direction that covers it fastest
    for its UAV (:class:`mission.sweeps.CoverageTime` at ``V_ij``).
    """
    if len(plan.routes) != len(scenario.uavs):
        raise ValueError(f"plan has {len(plan.routes)} routes for {len(scenario.uavs)} UAVs")
    return tuple(uav_mission(scenario, uav, route, sweep_angle=sweep_angle)
                 for uav, route in zip(scenario.uavs, plan.routes))


def region_pass_sweeps(region: Region, uav: UAV, *, sweep_angle: float | None = None) -> Sweeps:
    """The sweeps of ``region`` for ``uav``: fixed direction if given (argument, then the region's own),
    else the fastest one. A fixed direction is rounded to 0.001 degrees like a searched one
    (:func:`mission.sweeps.sweep_direction`), so the direction plan.json records replays the same lines."""
    angle = sweep_angle if sweep_angle is not None else region.sweep_angle
    if angle is not None:
        return region_sweeps(region.polygon, uav.scan_width, sweep_direction(angle))
    return best_sweeps(region.polygon, uav.scan_width, CoverageTime(region.scan_speed[uav.id]))


def uav_mission(scenario: Scenario, uav: UAV, route, *,
                sweep_angle: float | Mapping[str, float] | None = None) -> UAVMission:
    """The mission of ``uav`` flying the regions ``route`` (0-based indices into ``scenario.regions``)."""
    home = (float(scenario.base[0]), float(scenario.base[1]))
    if len(route) == 0:
        return UAVMission(uav=uav, home=home, items=(), passes=(), flight_distance_m=0.0, scan_distance_m=0.0)
    z = uav.altitude
    trigger = uav.trigger_spacing
    items = [MissionItem(Command.NAV_TAKEOFF, *home, z, kind="takeoff"), _speed(uav.max_speed, home, z)]
    passes, here = [], home
    for s, j in enumerate(route):
        region = scenario.regions[j]
        speed = region.scan_speed[uav.id]
        following = scenario.regions[route[s + 1]].center if s + 1 < len(route) else home
        sweeps = region_pass_sweeps(region, uav, sweep_angle=_angle_for(sweep_angle, region.id))
        lines = flying_order(sweeps, here, following)
        entry, exit_ = _point(lines[0, 0]), _point(lines[-1, 1])
        ahead = uav.turnaround * _directions(lines)  # [k, 2] run-in / run-out vector of every line, m
        approach = _point(lines[0, 0] - ahead[0])
        items.append(MissionItem(Command.NAV_WAYPOINT, *approach, z, kind="transit", region=region.id))
        items.append(_speed(speed, approach, z, region.id))
        if trigger:
            items.append(_trigger(trigger, approach, z, region.id))
        for k, (start, end) in enumerate(lines):
            legs = [lines[k - 1, 1] + ahead[k - 1], start - ahead[k]] if k and uav.turnaround else []
            if k or uav.turnaround:
                legs.append(start)
            for point in legs:
                items.append(MissionItem(Command.NAV_WAYPOINT, *_point(point), z, kind="turn", region=region.id))
            items.append(MissionItem(Command.NAV_WAYPOINT, *_point(end), z, kind="sweep", region=region.id))
        leave = exit_
        if uav.turnaround:
            leave = _point(lines[-1, 1] + ahead[-1])
            items.append(MissionItem(Command.NAV_WAYPOINT, *leave, z, kind="turn", region=region.id))
        if trigger:
            items.append(_trigger(0.0, leave, z, region.id))
        items.append(_speed(uav.max_speed, leave, z, region.id))
        passes.append(RegionPass(region=region.id, angle_deg=float(sweeps.angle_deg), entry=entry,
                                 exit=exit_, sweep_length_m=float(np.linalg.norm(lines[:, 1] - lines[:, 0],
                                                                                 axis=1).sum()),
                                 turns=len(lines) - 1, lines=lines, scan_speed=float(speed)))
        here = leave
    items.append(MissionItem(Command.NAV_RETURN_TO_LAUNCH, *home, 0.0, kind="return"))
    flight, scan = path_distances(items, home)
    return UAVMission(uav=uav, home=home, items=tuple(items), passes=tuple(passes), flight_distance_m=flight,
                      scan_distance_m=scan)


def path_distances(items, home: tuple[float, float]) -> tuple[float, float]:
    """(whole horizontal path length, length of the ``"sweep"``/``"turn"`` legs), m, starting at ``home``
    and ending back there (NAV_RETURN_TO_LAUNCH flies home)."""
    here, flight, scan = np.asarray(home, float), 0.0, 0.0
    for item in items:
        if not item.is_nav:
            continue
        there = np.asarray(home if item.command == Command.NAV_RETURN_TO_LAUNCH else (item.x, item.y), float)
        leg = float(np.linalg.norm(there - here))
        flight += leg
        if item.kind in ("sweep", "turn"):
            scan += leg
        here = there
    return flight, scan


def _directions(lines: np.ndarray) -> np.ndarray:
    """``[k, 2]`` unit vector along each line (zero for a line of zero length)."""
    d = lines[:, 1] - lines[:, 0]
    length = np.linalg.norm(d, axis=1, keepdims=True)
    return np.divide(d, length, out=np.zeros_like(d), where=length > 0)


def _angle_for(sweep_angle, region: str) -> float | None:
    if isinstance(sweep_angle, Mapping):
        return sweep_angle.get(region)
    return sweep_angle


def _point(p) -> tuple[float, float]:
    return float(p[0]), float(p[1])


def _speed(speed: float, at, z: float, region: str | None = None) -> MissionItem:
    return MissionItem(Command.DO_CHANGE_SPEED, at[0], at[1], z, params=(SPEED_TYPE_GROUND, float(speed), -1.0, 0.0),
                       region=region)


def _trigger(spacing: float, at, z: float, region: str | None) -> MissionItem:
    """DO_SET_CAM_TRIGG_DIST: param1 distance m (0 stops), param2 shutter (0 = default), param3 1 = trigger
    once at once."""
    return MissionItem(Command.DO_SET_CAM_TRIGG_DIST, at[0], at[1], z,
                       params=(float(spacing), 0.0, 1.0 if spacing > 0 else 0.0, 0.0), region=region)
