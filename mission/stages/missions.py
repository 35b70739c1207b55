"""Flyable missions from a plan: every UAV's route expanded into take-off, transits, sweeps and return.

Stage 3 of ``polygon -> cells -> sweeps -> route -> items``, local metres and altitudes above home. A
``crosshatch`` region's pass flies its lines, then the lines at 90 degrees to them (:func:`crosshatched`), in
one pass with the camera on throughout. The
items (:mod:`mission.items`) are exactly what the exporters write and the simulator flies (README, "Mission
files"): NAV_TAKEOFF at home to ``H_i``; DO_CHANGE_SPEED ``Vmax_i``; per region a NAV_WAYPOINT to its entry
(``"transit"``), DO_CHANGE_SPEED ``V_ij``, the sweep waypoints (``"sweep"`` ends a line, ``"turn"`` ends a
cross-leg), DO_CHANGE_SPEED back to ``Vmax_i``; finally NAV_RETURN_TO_LAUNCH. A UAV with a ``turnaround``
distance ``d`` flies every line from ``d`` before its start to ``d`` past its end: the transit then ends at
the first run-in point and extra ``"turn"`` waypoints mark the run-ins and run-outs. Without one, a small
region's first line starts and its last line ends an automatic run-out further out (:func:`pass_items`), so
the transit's rounded corners do not cut its ends.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache, partial

import numpy as np
import shapely

from mission.model.scenario import UAV, Region, Scenario
from mission.stages.detours import detour, keep_out, routed_items
from mission.stages.direction_search import FULL_SEARCH, DirectionSearch
from mission.stages.sweeps import (
    CoverageTime,
    Sweeps,
    best_sweeps,
    clipped,
    flying_order,
    region_sweeps,
    sweep_direction,
)
from mission.stages.terrain import follow_pass, lift_transits
from mission.stages.wind_lines import sweep_wind
from mission.stages.wing_missions import (
    WingCoverageTime,
    landing_heading,
    mission_ends,
    wing_patterns,
    wing_route_items,
)
from mission.stages.workers import parallel_map
from planner import Plan
from sim import profile
from sim.airframe import Airframe
from sim.items import Command, MissionItem, speed_item, trigger_item
from sim.run import airframe_for

#: share of a region's area its entry and exit corners may leave unseen before its end lines are run out
END_LOSS_MAX = 0.005
#: from this many regions whose sweep direction is still to search, the UAVs' missions are built over the cores
#: (a region's full direction search takes about 27 ms: 1000 fields in 28 s on one core)
PARALLEL_SEARCHES = 64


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
    sorties
        in a scenario with endurances, the flights (:class:`mission.stages.sorties.Sortie`) the mission is cut into,
        whose items ``items`` holds one after another; empty otherwise (one flight, ``items``).
    """

    uav: UAV
    home: tuple[float, float]
    items: tuple[MissionItem, ...]
    passes: tuple[RegionPass, ...]
    flight_distance_m: float
    scan_distance_m: float
    sorties: tuple = ()
    heading: float = 0.0
    """the heading a fixed wing stands at before its take-off (it takes off along it), radians
    counter-clockwise from east."""


def build_missions(scenario: Scenario, plan: Plan, *, sweep_angle: float | Mapping[str, float] | None = None,
                   lines_for: Mapping[str, tuple[float, np.ndarray]] | None = None) -> tuple[UAVMission, ...]:
    """One :class:`UAVMission` per UAV, in scenario order, flying ``plan``'s routes (:func:`route_missions`)."""
    return route_missions(scenario, plan.routes, sweep_angle=sweep_angle, lines_for=lines_for)


def route_missions(scenario: Scenario, routes: Sequence[Sequence[int]], *,
                   sweep_angle: float | Mapping[str, float] | None = None,
                   lines_for: Mapping[str, tuple[float, np.ndarray]] | None = None) -> tuple[UAVMission, ...]:
    """One :class:`UAVMission` per UAV, in scenario order, flying ``routes`` (per UAV, region indices in
    visiting order).

    ``sweep_angle`` (degrees counter-clockwise from east) fixes every region's sweep direction, or, as a
    mapping of region id to degrees, those of the regions it names (how ``export`` replays a saved plan);
    otherwise a region's own ``sweep_angle`` is used if the scenario gives one, else the direction that covers
    it fastest for its UAV (:class:`mission.stages.sweeps.CoverageTime` at ``V_ij``). ``lines_for`` gives regions
    whose pattern was chosen with the route (see :func:`uav_mission`).
    """
    if len(routes) != len(scenario.uavs):
        raise ValueError(f"plan has {len(routes)} routes for {len(scenario.uavs)} UAVs")
    work = list(zip(scenario.uavs, routes))
    searches = sum(1 for _, route in work for j in route if _searched(scenario.regions[j], sweep_angle, lines_for))
    build = partial(_uav_mission_task, scenario, sweep_angle, lines_for)
    if searches >= PARALLEL_SEARCHES:  # the same missions as one by one
        return tuple(parallel_map(build, work, min_items=2, chunk=1))
    return tuple(build(task) for task in work)


def _searched(region: Region, sweep_angle: float | Mapping[str, float] | None,
              lines_for: Mapping[str, tuple[float, np.ndarray]] | None) -> bool:
    """Whether a mission flying ``region`` searches its sweep direction (no lines chosen, no direction fixed)."""
    chosen = lines_for is not None and region.id in lines_for
    return not chosen and angle_for(sweep_angle, region.id) is None and region.sweep_angle is None


def _uav_mission_task(scenario: Scenario, sweep_angle, lines_for, task: tuple[UAV, Sequence[int]]) -> UAVMission:
    """:func:`uav_mission` of ``task`` ``(uav, route)`` (a worker's task)."""
    uav, route = task
    return uav_mission(scenario, uav, route, sweep_angle=sweep_angle, lines_for=lines_for)


def region_pass_sweeps(region: Region, uav: UAV, *, sweep_angle: float | None = None,
                       wind: tuple[float, float] | None = None, search: DirectionSearch = FULL_SEARCH) -> Sweeps:
    """The sweeps of ``region`` for ``uav``: fixed direction if given (argument, then the region's own),
    else the fastest one. A fixed direction is rounded to 0.001 degrees like a searched one
    (:func:`mission.stages.sweeps.sweep_direction`), so the direction plan.json records replays the same lines.

    ``wind`` (east, north m/s: the UAV's, ``airframe_for(scenario, uav).wind``; None: calm) makes a multirotor's
    search time every candidate's legs at their ground speed in it (:class:`mission.stages.sweeps.CoverageTime`);
    a wind that caps no leg at ``V_ij`` gives the calm sweeps. A fixed wing's search times its lines at their
    ground speeds in it (:class:`mission.stages.wing_missions.WingCoverageTime`). ``search``: how much of the
    direction search runs (:class:`mission.stages.direction_search.DirectionSearch`)."""
    angle = sweep_angle if sweep_angle is not None else region.sweep_angle
    polygon = swept_polygon(region, uav)
    if angle is not None:
        return clipped(region_sweeps(polygon, uav.scan_width, sweep_direction(angle)), region.keep_out, polygon)
    speed = float(region.scan_speed[uav.id])
    search = search.directions  # the flying orders timed are not the sweeps' business
    effort = {} if search == FULL_SEARCH else {"search": search}  # the full search: the key it always had
    if uav.fixed_wing:
        windy = {"wind": (float(wind[0]), float(wind[1]))} if wind is not None and any(wind) else {}
        return _fastest_sweeps(polygon.wkb, float(uav.scan_width), speed, uav.wing.radius(speed),
                               uav.wing.run_in(speed), **windy, **effort)
    wind = sweep_wind(speed, uav.max_speed, wind)
    windy = {} if wind is None else {"wind": wind, "max_speed": float(uav.max_speed)}  # calm: the calm key
    return clipped(_fastest_sweeps(polygon.wkb, float(uav.scan_width), speed, **windy, **effort), region.keep_out,
                   polygon)


def swept_polygon(region: Region, uav: UAV) -> shapely.Polygon:
    """What ``uav``'s sweeps of ``region`` cover (local m): the region, grown by a fixed wing's or VTOL's
    ``edge_margin`` (mitred: a field's corners stay corners) since it cannot hold its line exactly."""
    margin = uav.wing.edge_margin if uav.fixed_wing else 0.0
    if margin <= 0:
        return region.polygon
    return region.polygon.buffer(margin, join_style="mitre", mitre_limit=2.0)


@lru_cache(maxsize=128)
def _fastest_sweeps(polygon_wkb: bytes, width: float, speed: float, radius: float | None = None,
                    run: float = 0.0, *, wind: tuple[float, float] | None = None,
                    max_speed: float = math.inf, search: DirectionSearch = FULL_SEARCH) -> Sweeps:
    """:func:`~mission.stages.sweeps.best_sweeps` of one polygon (WKB), swath and scan speed (and the ``wind``, a
    multirotor's ``max_speed``, part of the key), lines read-only.
    Kept for the next asks (at most 128, about 80 MB with the largest regions the limits allow): a plan costs
    every UAV on every region, then builds the missions of the pairs it chose, and a re-plan in flight, a
    ``refly`` or a benchmark's next planner asks for the same pairs again; the direction search is slow."""
    objective = (CoverageTime(speed, wind=wind, max_speed=max_speed) if radius is None
                 else WingCoverageTime(speed, radius, run, wind=wind or (0.0, 0.0)))
    sweeps = best_sweeps(shapely.from_wkb(polygon_wkb), width, objective, refine=search.refine,
                         candidates=search.candidates)
    for cell in sweeps.cells:
        cell.flags.writeable = False
    return sweeps


def forget_sweeps() -> None:
    """Empty the kept fastest sweeps (a benchmark that times a plan starts each from nothing)."""
    _fastest_sweeps.cache_clear()


def crosshatch_sweeps(region: Region, uav: UAV, sweeps: Sweeps) -> Sweeps | None:
    """The second pass of a ``crosshatch`` region: its sweeps at 90 degrees to ``sweeps`` (None for a region
    flown once)."""
    if not getattr(region, "crosshatch", False):
        return None
    polygon = swept_polygon(region, uav)
    return clipped(region_sweeps(polygon, uav.scan_width, sweep_direction(sweeps.angle_deg + 90.0)), region.keep_out,
                   polygon)


def crosshatched(lines: np.ndarray, second: Sweeps | None, end=None) -> np.ndarray:
    """``lines [k, 2, 2]`` (flying order) followed by the ``second`` pass's lines, flown from where ``lines``
    end (and on towards ``end``); ``lines`` unchanged without a second pass."""
    if second is None or not len(second.lines):
        return lines
    return np.concatenate([lines, flying_order(second, _point(lines[-1, 1]), end)])


def uav_mission(scenario: Scenario, uav: UAV, route, *, sweep_angle: float | Mapping[str, float] | None = None,
                lines_for: Mapping[str, tuple[float, np.ndarray]] | None = None) -> UAVMission:
    """The mission of ``uav`` flying the regions ``route`` (0-based indices into ``scenario.regions``).

    ``lines_for`` maps region ids to ``(sweep angle deg, lines [k, 2, 2] in flying order)`` chosen elsewhere
    (the flight-time costs choose each region's pattern with the route); other regions are flown in the
    order :func:`mission.stages.sweeps.flying_order` picks between the previous and the next region.
    """
    home = (float(scenario.base[0]), float(scenario.base[1]))
    if len(route) == 0:
        return UAVMission(uav=uav, home=home, items=(), passes=(), flight_distance_m=0.0, scan_distance_m=0.0)
    if uav.fixed_wing:
        return _wing_mission(scenario, uav, route, sweep_angle=sweep_angle, lines_for=lines_for)
    z, airframe = uav.altitude, airframe_for(scenario, uav)
    items = [MissionItem(Command.NAV_TAKEOFF, *home, z, kind="takeoff"), speed_item(uav.max_speed, home, z)]
    passes, here = [], home
    for s, j in enumerate(route):
        region = scenario.regions[j]
        if lines_for is not None and region.id in lines_for:
            angle, lines = lines_for[region.id]
        else:
            following = scenario.regions[route[s + 1]].center if s + 1 < len(route) else home
            sweeps = region_pass_sweeps(region, uav, sweep_angle=angle_for(sweep_angle, region.id),
                                        wind=airframe.wind)
            second = crosshatch_sweeps(region, uav, sweeps)
            angle = float(sweeps.angle_deg)
            if second is None:
                lines = flying_order(sweeps, here, following)
            else:
                lines = crosshatched(flying_order(sweeps, here), second, following)
        flown, here = pass_items(region, uav, lines, airframe, keep_out(scenario, uav), scenario.terrain)
        items += flown
        passes.append(_region_pass(region, uav, angle, lines))
    items.append(MissionItem(Command.NAV_RETURN_TO_LAUNCH, *home, 0.0, kind="return"))
    items = over_terrain(routed_items(items, home, keep_out(scenario, uav)), home, scenario.terrain, uav)
    flight, scan = path_distances(items, home)
    return UAVMission(uav=uav, home=home, items=tuple(items), passes=tuple(passes), flight_distance_m=flight,
                      scan_distance_m=scan)


def wing_pass_patterns(region: Region, uav: UAV, *, sweep_angle: float | None = None,
                       wind: tuple[float, float] | None = None,
                       search: DirectionSearch = FULL_SEARCH) -> tuple[float, tuple]:
    """``(sweep angle deg, flying orders [k, 2, 2])`` a fixed wing or VTOL may fly ``region``'s pass in
    (:func:`mission.stages.wing_missions.wing_patterns`; its direction searched in ``wind``); a crosshatch region's
    orders go on with the second pass's fastest order from where the first ends."""
    sweeps = region_pass_sweeps(region, uav, sweep_angle=sweep_angle, wind=wind, search=search)
    speed = float(region.scan_speed[uav.id])
    radius, run = uav.wing.radius(speed), uav.wing.run_in(speed)
    orders = wing_patterns(sweeps.cells, radius, run)
    second = crosshatch_sweeps(region, uav, sweeps)
    if second is not None and len(second.lines):
        follow = wing_patterns(second.cells, radius, run)
        orders = tuple(np.concatenate([o, min(follow, key=lambda f: float(np.linalg.norm(f[0, 0] - o[-1, 1])))])
                       for o in orders)
    return float(sweeps.angle_deg), orders


def _wing_mission(scenario: Scenario, uav: UAV, route, *, sweep_angle, lines_for) -> UAVMission:
    """A fixed wing's or VTOL's :class:`UAVMission` (:mod:`mission.stages.wing_missions`): each region's
    order from ``lines_for`` or, else, the one whose first run-in is nearest to where the aircraft comes from."""
    home = (float(scenario.base[0]), float(scenario.base[1]))
    passes = wing_passes([scenario.regions[j] for j in route], uav, mission_ends(scenario, uav).climbed.plane[:2],
                         sweep_angle=sweep_angle, lines_for=lines_for, wind=airframe_for(scenario, uav).wind)
    items = wing_route_items(scenario, uav, [(scenario.regions[j], p.lines) for j, p in zip(route, passes)])
    flight, scan = path_distances(items, home)
    return UAVMission(uav=uav, home=home, items=tuple(items), passes=tuple(passes), flight_distance_m=flight,
                      scan_distance_m=scan, heading=landing_heading(scenario, uav))


def wing_passes(regions: Sequence[Region], uav: UAV, here, *, sweep_angle=None, lines_for=None,
                wind=None) -> list[RegionPass]:
    """The passes of a fixed wing or VTOL flying ``regions`` in order from ``here`` (local m): each region's
    lines from ``lines_for`` (region id: (angle, lines)) or, else, the order of its best sweep direction (in
    ``wind``) whose first run-in is nearest to where the aircraft comes from."""
    passes, here = [], np.asarray(here, float)[:2]
    for region in regions:
        if lines_for is not None and region.id in lines_for:
            angle, lines = lines_for[region.id]
        else:
            angle, orders = wing_pass_patterns(region, uav, sweep_angle=angle_for(sweep_angle, region.id), wind=wind)
            lines = min(orders, key=lambda o: float(np.linalg.norm(o[0, 0] - here)))
        passes.append(_region_pass(region, uav, angle, lines))
        here = lines[-1, 1]
    return passes


def _region_pass(region: Region, uav: UAV, angle: float, lines: np.ndarray) -> RegionPass:
    """The :class:`RegionPass` of ``uav`` flying ``region``'s ``lines`` ``[k, 2, 2]`` (flying order) at sweep
    direction ``angle`` degrees."""
    return RegionPass(region=region.id, angle_deg=float(angle), entry=_point(lines[0, 0]), exit=_point(lines[-1, 1]),
                      sweep_length_m=float(np.linalg.norm(lines[:, 1] - lines[:, 0], axis=1).sum()),
                      turns=len(lines) - 1, lines=lines, scan_speed=float(region.scan_speed[uav.id]))


def pass_items(region: Region, uav: UAV, lines: np.ndarray, airframe: Airframe | None = None,
               obstacles=None, terrain=None) -> tuple[list[MissionItem], tuple[float, float]]:
    """The items of one region's pass flying ``lines`` ``[k, 2, 2]`` (flying order), and the point it leaves
    from (the last line's end, its run-out with a turnaround, or its automatic run-out), local m.

    A NAV_WAYPOINT to the entry (``"transit"``), DO_CHANGE_SPEED ``V_ij`` (and the camera trigger), the sweep
    and turn waypoints, then the trigger off and DO_CHANGE_SPEED back to ``Vmax_i``.

    Line ends, so that the pass covers its region (``airframe``: the UAV's simulator parameters, by default
    its own ``sim:`` values):

    - with a ``turnaround`` ``d > 0`` every line is flown from ``d`` before its start to ``d`` past its end
      (extra ``"turn"`` waypoints; the transit ends at the first run-in point): every rounded corner lies
      outside the field;
    - without one, the corners between neighbouring lines stay on the field's edge (their rounding cuts a few
      square metres), but the transit's corner into the first line and the corner out of the last one are
      rounded over :func:`end_run` metres. If that could leave more than :data:`END_LOSS_MAX` of the region
      unseen (``end_run * W_i`` against its area: small and narrow fields), the first line starts and the last
      one ends ``end_run`` metres further out (the entry and the last sweep waypoint move; no extra
      waypoint), so those blends happen outside the field. Large fields keep their lines as they are.

    ``obstacles`` (:class:`mission.stages.detours.Keepout`): a turn that would cross a no-fly zone (from one
    cell of a region the zone cut to the next) goes round it, corner waypoints of the turn inserted.

    ``terrain`` (:class:`mission.model.terrain.Terrain`) with ``follow``: the pass flies at the UAV's altitude above
    the ground (:func:`mission.stages.terrain.follow_pass`).
    """
    airframe = airframe if airframe is not None else Airframe(**dict(uav.sim))
    z, speed, trigger = uav.altitude, region.scan_speed[uav.id], uav.trigger_spacing
    ahead = uav.turnaround * _directions(lines)  # [k, 2] run-in / run-out vector of every line, m
    run = pass_end_run(region, uav, airframe)
    if run > 0:
        lines = np.array(lines, float)
        unit = _directions(lines)
        start, end = lines[0, 0] - run * unit[0], lines[-1, 1] + run * unit[-1]
        # not into a no-fly zone: a line cut short at a zone ends there
        if obstacles is None or not obstacles.blocked(lines[0, 0], start):
            lines[0, 0] = start
        if obstacles is None or not obstacles.blocked(lines[-1, 1], end):
            lines[-1, 1] = end
    approach = _point(lines[0, 0] - ahead[0])
    items = [MissionItem(Command.NAV_WAYPOINT, *approach, z, kind="transit", region=region.id),
             speed_item(speed, approach, z, region.id)]
    if trigger:
        items.append(trigger_item(trigger, approach, z, region.id))
    for k, (start, end) in enumerate(lines):
        legs = [lines[k - 1, 1] + ahead[k - 1], start - ahead[k]] if k and uav.turnaround else []
        if k or uav.turnaround:
            legs.append(start)
        for point in legs:
            if obstacles is not None:
                items += detour(obstacles, _last_point(items), _point(point), z, "turn", region.id)
            items.append(MissionItem(Command.NAV_WAYPOINT, *_point(point), z, kind="turn", region=region.id))
        items.append(MissionItem(Command.NAV_WAYPOINT, *_point(end), z, kind="sweep", region=region.id))
    leave = _point(lines[-1, 1])
    if uav.turnaround:
        leave = _point(lines[-1, 1] + ahead[-1])
        items.append(MissionItem(Command.NAV_WAYPOINT, *leave, z, kind="turn", region=region.id))
    if trigger:
        items.append(trigger_item(0.0, leave, z, region.id))
    items.append(speed_item(uav.max_speed, leave, z, region.id))
    if terrain is not None and terrain.follow:
        items = follow_pass(items, terrain, uav.altitude)
    return items, leave


def over_terrain(items: list[MissionItem], home: tuple[float, float], terrain, uav: UAV, start=None
                 ) -> list[MissionItem]:
    """A multirotor's whole mission ``items`` with its transits lifted over the ground by the clearance when
    ``terrain`` follows it (:func:`mission.stages.terrain.lift_transits`; ``start`` (x, y, z): where the items
    start in flight), else unchanged."""
    if terrain is None or not terrain.follow:
        return items
    return lift_transits(items, home, terrain, uav.altitude, start=start)


def _last_point(items: list[MissionItem]) -> tuple[float, float]:
    return next((i.x, i.y) for i in reversed(items) if i.command == Command.NAV_WAYPOINT)


def end_run(uav: UAV, airframe: Airframe) -> float:
    """How far before a line end the rounded corner into a transit (or out of it) can leave the line, m.

    The longest corner blend at a line end is ``b = min(corner_blend, Vmax_i / accel + accel / jerk)`` (a blend
    lasts at most the mean time the two legs lose to accelerating and braking, :func:`sim.flight.junction_blend`,
    and no leg loses more than one at ``Vmax_i``); the run is the distance the UAV covers from rest along the
    line in ``b`` seconds (jerk-limited, at most ``Vmax_i``: the line starts at the transit speed while the
    speed change takes effect). 0 for stop-and-turn (``corner_blend: 0``). Default airframe: 8.5 m.
    """
    return _end_run(float(uav.max_speed), airframe)


@lru_cache(maxsize=256)
def _end_run(max_speed: float, airframe: Airframe) -> float:
    """:func:`end_run` at a top speed of ``max_speed`` m/s (the same for every pass of a UAV: computed once)."""
    blend = min(airframe.corner_blend, max_speed / airframe.accel + airframe.jerk_times()[0])
    if not blend > 0:
        return 0.0
    leg = profile.leg_profiles([1e6], [max_speed], [airframe.accel], [airframe.jerk_times()[0]])
    return float(leg.state(np.array([0]), np.array([blend]))[0][0])


def pass_end_run(region: Region, uav: UAV, airframe: Airframe) -> float:
    """The automatic run-out m of ``region``'s first and last line for ``uav`` (see :func:`pass_items`): the
    :func:`end_run` where the two end corners could leave more than :data:`END_LOSS_MAX` of the region
    unseen (``end_run * W_i`` m^2, half a swath along each cut end), else 0; 0 with a ``turnaround``."""
    if uav.turnaround > 0:
        return 0.0
    run = end_run(uav, airframe)
    return run if run * uav.scan_width > END_LOSS_MAX * region.area else 0.0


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
        if item.kind in ("sweep", "turn", "wing_turn"):
            scan += leg
        here = there
    return flight, scan


def _directions(lines: np.ndarray) -> np.ndarray:
    """``[k, 2]`` unit vector along each line (zero for a line of zero length)."""
    d = lines[:, 1] - lines[:, 0]
    length = np.linalg.norm(d, axis=1, keepdims=True)
    return np.divide(d, length, out=np.zeros_like(d), where=length > 0)


def angle_for(sweep_angle: float | Mapping[str, float] | None, region: str) -> float | None:
    """The sweep direction, degrees, that ``sweep_angle`` (one for all, per region id, or None) fixes for
    ``region`` (None: none fixed)."""
    if isinstance(sweep_angle, Mapping):
        return sweep_angle.get(region)
    return sweep_angle


def _point(p) -> tuple[float, float]:
    return float(p[0]), float(p[1])
