"""Recovery: the work of a vehicle that drops out, planned again onto the others (README, "Recovery").

Before take-off, :func:`hand_out_before_takeoff` plans the whole survey again on the vehicles that passed their
checks. In flight, :func:`recover` works through a queue of vehicles gone out: for each, what it left undone
(the rest of its current region, its unflown regions), the vehicles that can take more and where each is free,
one plan of that work and their own unflown regions, then each taker's amended mission uploaded in flight. The
vehicles fly on while the planner runs: one that meanwhile went past the items it keeps puts the vehicle back
at the head of the queue, planned again from their state then (:data:`ATTEMPTS` times in all).
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from mission.fly import link as ml
from mission.fly.vehicle import Phase, Vehicle, item_regions, simulated_end
from mission.model.scenario import Region, Scenario
from mission.stages.detours import keep_out, routed_items
from mission.stages.missions import (
    crosshatch_sweeps,
    crosshatched,
    over_terrain,
    pass_items,
    region_pass_sweeps,
    wing_passes,
)
from mission.stages.sweeps import flying_order, sweep_direction
from mission.stages.wing_missions import Pose, wing_route_items
from sim.coverage import CAMERA_STATES, footprints, unseen_parts
from sim.flight import Track
from sim.items import Command, MissionItem
from sim.run import airframe_for, fly_mission

#: a region's piece left unseen below this share of its area is not re-flown by recovery
REST_MIN_SHARE = 0.003
#: a vehicle on its way home takes more work while it is this share of its altitude up (not descending yet)
RETURN_CRUISE_SHARE = 0.8
#: how many times one vehicle's work is planned, when takers fly on past the items they keep meanwhile
ATTEMPTS = 3
#: wall seconds an amendment waits, once uploaded, for the vehicle to say which item it flies
CURRENT_WAIT_S = 1.0
#: the items whose position is a point of the path flown (a course runs between two of them)
_POSITIONED_NAV = frozenset({Command.NAV_WAYPOINT, Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF})


@dataclass
class Takeovers:
    """What recovery did in a flight: ``recovered`` (flight.json's entries ``{"from", "to", "regions",
    "at_s"}``), ``pieces``, the rest regions it made (``F1~1``, ...) by id, and ``waiting``, the work left to
    nobody in the air (:class:`Left`), for a vehicle landed to be re-launched with (:mod:`mission.fly.relaunch`),
    and ``declined``, the ids of the vehicles not to be re-launched (the operator's no, unheard, no battery left, or
    a re-launch that could not be planned)."""

    recovered: list = field(default_factory=list)
    pieces: dict = field(default_factory=dict)
    waiting: list = field(default_factory=list)
    declined: set = field(default_factory=set)


@dataclass(frozen=True)
class Left:
    """A region (or a piece of one) that vehicle ``from_id``, out at ``at_s`` s of its clock, left to nobody."""

    from_id: str
    at_s: float | None
    region: Region


@dataclass(frozen=True)
class Handover:
    """Where a taker is free: the items it keeps (up to the end of its current region), the point they end at
    (local m), in about ``after_s`` s, and its own regions after them."""

    keep: tuple[MissionItem, ...]
    at: tuple[float, float]
    after_s: float
    own: tuple[str, ...]


def _kept_height(free: Handover, uav) -> float:
    """The height above home, m, where the taker's kept items end (its altitude if it keeps none)."""
    return next((i.z for i in reversed(free.keep) if i.is_nav), uav.altitude)


# -- before take-off ------------------------------------------------------------------------------------------

def hand_out_before_takeoff(scenario: Scenario, missions, endpoints: Mapping,
                            vehicles: Sequence[Vehicle], options, origin, takeovers: Takeovers, out) -> None:
    """The regions of UAVs without a link and of vehicles out before take-off: the whole survey planned again
    on the others (``options.recover``), or reported unflown."""
    unassigned = [p.region for m in missions if m.uav.id not in endpoints for p in m.passes]
    orphans = unassigned + [p.region for v in vehicles if v.status is Phase.OUT for p in v.mission.passes]
    ready = [v for v in vehicles if v.status is not Phase.OUT]
    if orphans and ready and options.recover:
        gone = [(v.id, [p.region for p in v.mission.passes]) for v in vehicles if v.status is Phase.OUT]
        gone += [(m.uav.id, [p.region for p in m.passes]) for m in missions if m.uav.id not in endpoints and m.passes]
        _replan_before_takeoff(scenario, ready, gone, orphans, options, origin, takeovers, out)
    elif orphans:
        print(f"not flown: {', '.join(orphans)} (no vehicle to take them{'' if options.recover else ', --no-recover'})",
              file=out)


def plan_again(scenario: Scenario, options, objective: str | None = None):
    """``scenario`` planned by the library pipeline with ``options.planner`` and ``options.seed`` (a
    :class:`mission.pipeline.MissionResult`), a large survey under the default time limit ``plan`` gives it
    (:func:`mission.pipeline.default_time_limit`): the fleet waits while it is planned."""
    from mission.pipeline import default_time_limit, plan_mission

    return plan_mission(scenario, planner=options.planner, seed=options.seed, objective=objective,
                        time_limit=default_time_limit(scenario, options.planner))


def _replan_before_takeoff(scenario, ready, gone, orphans, options, origin, takeovers, out) -> None:
    """Plan the whole survey again on the vehicles that passed their checks (the project pipeline)."""
    sub = sub_scenario(scenario, [v.id for v in ready], scenario.regions)
    lost = [r.id for r in scenario.regions if r.id not in {s.id for s in sub.regions}]
    result = plan_again(sub, options, options.objective)
    by_id = {m.uav.id: m for m in result.missions}
    flights = {f.uav: f for f in result.simulation.flights}
    predicted = {u.id: u.finish_s for u in result.plan_file.uavs}
    for v in ready:
        v.mission = by_id[v.id]
        v.load_mission(origin)
        v.sim_flight = flights[v.id]
        v.predicted_s, v.simulated_s = predicted[v.id], simulated_end(flights[v.id], options.objective)
        taken = [p.region for p in v.mission.passes if p.region in orphans]
        for uav_id, theirs in gone:
            mine = [r for r in taken if r in theirs]
            if mine:
                takeovers.recovered.append({"from": uav_id, "to": v.id, "regions": mine, "at_s": 0.0})
    print(f"re-planned before take-off on {', '.join(v.id for v in ready)}: {', '.join(orphans)} taken over"
          + (f"; nobody left can scan {', '.join(lost)}" if lost else ""), file=out)


def sub_scenario(scenario: Scenario, uav_ids: Sequence[str], regions: Sequence[Region]) -> Scenario:
    """``scenario`` with only the UAVs ``uav_ids`` and those of ``regions`` one of them can scan."""
    keep = set(uav_ids)
    regions = [dataclasses.replace(r, scan_speed={u: s for u, s in r.scan_speed.items() if u in keep})
               for r in regions]
    return dataclasses.replace(scenario, uavs=tuple(u for u in scenario.uavs if u.id in keep),
                               regions=tuple(r for r in regions if r.scan_speed))


# -- in flight ------------------------------------------------------------------------------------------------

def recover(scenario: Scenario, gone: Sequence[Vehicle], vehicles: Sequence[Vehicle], options, origin,
            takeovers: Takeovers, out) -> None:
    """Give what each vehicle of ``gone`` left undone to the vehicles still flying, re-planning their unflown
    regions too from where each will be when its current region is done; upload the amended missions and
    continue (``options``: the planner, seed and objective of :class:`mission.fly.executor.Options`)."""
    work = deque((v, ATTEMPTS) for v in gone)
    while work:
        lost, attempts = work.popleft()
        # a vehicle on batteries keeps its planned sorties: more work could break its reserve
        takers = [v for v in vehicles if can_take_more(v) and v.uav.endurance is None]
        known = {r.id: r for r in scenario.regions} | takeovers.pieces  # the pieces vehicles fly are regions too
        lost.regions_done, todo = _unfinished_work(scenario, lost, known, takeovers.pieces)
        if not todo:
            continue
        if not takers:
            _nobody_left(lost, todo, vehicles, out, later=options.relaunch)
            _wait(takeovers, lost, todo, known)
            continue
        handovers = {v.id: _handover(v) for v in takers}
        sub, routes, dropped = _plan_takeover(scenario, takers, todo, handovers, known, options)
        for v in takers:
            try:
                ml.drain(v.link.conn)
            except ml.LinkLost as exc:  # out in turn: the monitor hands its work on
                ml.lose_link(v, exc, out)
        moved = _moved_on(takers, handovers)
        if moved and attempts > 1:
            work.appendleft((lost, attempts - 1))
            continue
        for u, route in zip(sub.uavs, routes):
            taker = next(v for v in takers if v.id == u.id)
            if taker.id in moved:
                print(f"RECOVERY: {taker.id} moved on while its amendment was planned: it keeps its own mission",
                      file=out)
                continue
            _amend(taker, lost, u, route, sub, handovers[taker.id], todo, known, options, origin, takeovers, out)
        if dropped:
            print(f"RECOVERY: nobody left can scan {', '.join(dropped)}", file=out)
            _wait(takeovers, lost, [r for r in todo if r.id in dropped], known)


def can_take_more(v: Vehicle) -> bool:
    """Whether ``v`` is flying its mission and can take more: not yet on its way home, or on it but still up at
    its altitude (:data:`RETURN_CRUISE_SHARE`; the work goes before its return). A vehicle on its way home once
    could not, and the rest of a region lost late in the survey was left unflown (85-98 % covered)."""
    link = v.link
    if v.status is not Phase.FLYING or link.conn is None or not link.armed:
        return False
    if v.uav.fixed_wing and link.seq > _landing_start(v):
        return False  # in its landing sequence: an amendment now would break the approach it flies
    if returning(v):
        return link.local is not None and link.local[2] >= RETURN_CRUISE_SHARE * v.uav.altitude
    return link.seq < len(v.rows) - 1


def _landing_start(v: Vehicle) -> int:
    """The row of ``v``'s ``DO_LAND_START`` (past the end: none)."""
    return next((k + 1 for k, i in enumerate(v.items) if i.command == Command.DO_LAND_START), len(v.items) + 1)


def returning(v: Vehicle) -> bool:
    """Whether ``v`` flies its mission's return to launch."""
    return 1 <= v.link.seq <= len(v.items) and v.items[v.link.seq - 1].kind == "return"


def _unfinished_work(scenario: Scenario, lost: Vehicle, known: Mapping[str, Region], pieces: Mapping[str, Region]
                     ) -> tuple[list[str], list[Region]]:
    """The regions ``lost`` completed over its sorties, and what it left: the rest of each region it began
    (:func:`rest_regions`), its other regions whole."""
    done = set(lost.done_over_sorties())
    held = [*(r for f in lost.flown for r in f.regions), *item_regions(lost.items),
            *(r for m in lost.queue for r in item_regions(m.items))]
    current = lost.region_of(lost.link.seq) if lost.takeoff_ms is not None else None
    track = lost.track()
    started = set(track.region[np.isin(track.state, CAMERA_STATES)]) | {current}
    todo: list[Region] = []
    for rid in dict.fromkeys(held):
        if rid in done:
            continue
        if rid in started and len(track.t):
            todo += rest_regions(scenario, lost, rid, pieces)
        elif rid in known:
            todo.append(known[rid])
    return [r for r in dict.fromkeys(held) if r in done], todo


def rest_regions(scenario: Scenario, v: Vehicle, region_id: str, pieces: Mapping[str, Region] | None = None
                 ) -> list[Region]:
    """What ``v`` left unseen of ``region_id`` (a region of ``scenario`` or a piece of ``pieces``: the region
    minus the footprint of its flown track), as regions ``<id>~1, ...`` (pieces under :data:`REST_MIN_SHARE` of
    the region dropped); the region itself when nearly all of it is left. A ``crosshatch`` region's rest is
    flown crosshatched too (:func:`crosshatch_rest`)."""
    region = (pieces or {}).get(region_id) or next(r for r in scenario.regions if r.id == region_id)
    track, width = v.track(), v.uav.scan_width
    if region.crosshatch:
        return crosshatch_rest(region, track, width)
    parts = _unseen(region, footprints(track, width), width)
    if len(parts) == 1 and parts[0].area > 0.97 * region.area:
        return [region]
    return [dataclasses.replace(region, id=f"{region.id}~{k + 1}", polygon=p) for k, p in enumerate(parts)]


def _unseen(region: Region, swaths, width: float) -> list:
    return [p for p in unseen_parts(region.polygon, swaths, width) if p.area >= REST_MIN_SHARE * region.area]


def crosshatch_rest(region: Region, track: Track, width: float) -> list[Region]:
    """The rest of ``crosshatch`` region ``region`` after ``track`` (swath ``width`` m): what its first pass left
    unseen, flown in the first pass's direction, and what its second pass left unseen (all of the region when
    the second pass had not begun), flown at 90 degrees to it: pieces ``<id>~1, ...`` of one pass each, at a
    fixed ``sweep_angle``, so that every point ends seen in both directions. The region itself (crosshatched)
    when no line of it was flown."""
    first, second, angle = pass_tracks(track, region.id)
    if angle is None:
        return [region]
    rest = [(p, angle) for p in _unseen(region, footprints(first, width), width)]
    rest += [(p, angle + 90.0) for p in _unseen(region, footprints(second, width), width)]
    return [dataclasses.replace(region, id=f"{region.id}~{k + 1}", polygon=p, crosshatch=False,
                                sweep_angle=sweep_direction(a)) for k, (p, a) in enumerate(rest)]


def pass_tracks(track: Track, region_id: str) -> tuple[Track, Track, float | None]:
    """``track`` cut where the second pass over crosshatch region ``region_id`` begins (its first line across
    the first pass's lines): (the track before, the track from there, the first pass's direction, degrees
    counter-clockwise from east in [0, 180)); (track, an empty track, None) when no line of it was flown.

    A line is a run of samples on a sweep leg of the region; its direction the mean of its steps' directions
    taken as axes (the rounded corners at its ends weigh little: they are flown slowly), weighted by length."""
    on = np.flatnonzero((track.state == "scanning") & (track.region == region_id))
    lines = np.split(on, np.flatnonzero(np.diff(on) > 1) + 1) if len(on) else []
    axes = []  # per line: (its first sample, its direction as a doubled-angle vector)
    for line in lines:
        dx, dy = np.diff(track.x[line]), np.diff(track.y[line])
        length = np.hypot(dx, dy)
        if length.sum() > 1.0:
            doubled = 2 * np.arctan2(dy, dx)
            axes.append((int(line[0]), np.array([np.sum(length * np.cos(doubled)), np.sum(length * np.sin(doubled))])))
    if not axes:
        return track, _part(track, np.zeros(len(track.t), bool)), None
    first = axes[0][1] / np.linalg.norm(axes[0][1])
    # doubled angles: a line across the first (90 degrees) points the opposite way (180)
    across = [start for start, axis in axes if axis @ first < -0.5 * np.linalg.norm(axis)]
    split = across[0] if across else len(track.t)
    mean = sum(axis for start, axis in axes if start < split)
    before = np.arange(len(track.t)) < split
    return _part(track, before), _part(track, ~before), float(np.degrees(np.arctan2(mean[1], mean[0])) / 2 % 180.0)


def _part(track: Track, keep: np.ndarray) -> Track:
    """``track`` with the camera off (state ``transit``) outside ``keep``."""
    return dataclasses.replace(track, state=np.where(keep, track.state, "transit"))


def _wait(takeovers: Takeovers, lost: Vehicle, todo: Sequence[Region], known: Mapping[str, Region]) -> None:
    """Keep ``todo``, which ``lost`` left to nobody in the air, for a re-launch."""
    takeovers.pieces.update((r.id, r) for r in todo if r.id not in known)
    takeovers.waiting += [Left(lost.id, lost.t(lost.state.at_ms), r) for r in todo]


def _nobody_left(lost: Vehicle, todo: Sequence[Region], vehicles: Sequence[Vehicle], out, later: bool) -> None:
    why = " (vehicles on batteries keep their planned sorties)" if any(can_take_more(v) for v in vehicles) else ""
    then = "; kept for a vehicle landed to be re-launched with" if later else ""
    print(f"{lost.id}: nobody left to take {', '.join(r.id for r in todo)}{why}{then}", file=out)


def _handover(v: Vehicle) -> Handover:
    """Where and when taker ``v`` is free: after its current region (taking off: after the take-off and the
    speed change; on its way home: where it is now, all its items but the return kept)."""
    here = v.region_of(v.link.seq)
    if returning(v):
        keep = tuple(v.items[:v.link.seq - 1])
        return Handover(keep=keep, at=tuple(v.link.local[:2]), after_s=0.0, own=())
    if here is None:
        end = next((k for k, i in enumerate(v.items) if i.region), len(v.items) - 1)
    else:
        end = max(k for k, i in enumerate(v.items) if i.region == here) + 1
    keep = tuple(v.items[:end])
    at = next(((i.x, i.y) for i in reversed(keep) if i.is_nav), v.mission.home)
    own = item_regions(v.items[end:])
    return Handover(keep=keep, at=at, after_s=_remaining_s(v, end), own=own)


def _remaining_s(v: Vehicle, end: int) -> float:
    """A rough time, s, for ``v`` to fly from where it is to the end of item ``end - 1`` (legs at their
    commanded speed)."""
    here = np.asarray(v.link.local[:2] if v.link.local else v.mission.home, float)
    speed, total = v.uav.max_speed, 0.0
    for k, item in enumerate(v.items[:end]):
        if item.command == Command.DO_CHANGE_SPEED:
            speed = item.params[1] if k >= v.link.seq - 1 else speed
            continue
        if k + 1 < v.link.seq or not item.is_nav:
            continue
        there = np.array([item.x, item.y])
        total += float(np.linalg.norm(there - here)) / max(speed, 0.5) + 2.0
        here = there
    return total


def _plan_takeover(scenario: Scenario, takers: Sequence[Vehicle], todo: Sequence[Region],
                   handovers: Mapping[str, Handover], known: Mapping[str, Region], options):
    """One plan of ``todo`` and the takers' own regions on the flight-time costs, each taker starting where and
    when its handover frees it: (the sub-scenario planned, its routes, the regions nobody left can scan)."""
    from mission.stages.costs import FlightCosts
    from planner import solve

    regions = list(todo) + [known[rid] for v in takers for rid in handovers[v.id].own if rid in known]
    sub = sub_scenario(scenario, [v.id for v in takers], regions)
    dropped = [r.id for r in regions if r.id not in {s.id for s in sub.regions}]
    model = FlightCosts(sub)
    overrides = {}
    for i, u in enumerate(sub.uavs):
        free = handovers[u.id]
        for k in range(len(sub.regions)):
            if sub.regions[k].scan_speed.get(u.id, 0) > 0:
                overrides[(i, 0, k + 1)] = free.after_s + model.from_point(i, k, free.at)
    plan = solve(model.problem(options.objective, overrides), options.planner, seed=options.seed)
    return sub, plan.routes, dropped


def _moved_on(takers: Sequence[Vehicle], handovers: Mapping[str, Handover]) -> set[str]:
    """The takers that, while the plan was made, went past the items they keep (or home)."""
    return {v.id for v in takers if not can_take_more(v) or v.link.seq > len(handovers[v.id].keep) + 1}


def _amend(taker: Vehicle, lost: Vehicle, u, route: Sequence[int], sub: Scenario, free: Handover,
           todo: Sequence[Region], known: Mapping[str, Region], options, origin, takeovers: Takeovers, out) -> None:
    """Give ``taker`` (UAV ``u`` of ``sub``) its amended mission: its kept items, ``route``'s regions, RTL;
    uploaded in flight, and the take-over recorded."""
    airframe = airframe_for(sub, u)
    if u.fixed_wing:
        items = list(free.keep) + _wing_route(taker, u, route, sub, free)
    else:
        items, here = list(free.keep), free.at
        for s, k in enumerate(route):
            region = sub.regions[k]
            following = sub.regions[route[s + 1]].center if s + 1 < len(route) else taker.mission.home
            flown, here = pass_items(region, u, region_lines(region, u, here, following, airframe.wind), airframe,
                                     keep_out(sub, u), sub.terrain)
            items += flown
        items.append(MissionItem(Command.NAV_RETURN_TO_LAUNCH, *taker.mission.home, 0.0, kind="return"))
        routed = routed_items(items[len(free.keep):], free.at, keep_out(sub, u))
        items = list(free.keep) + over_terrain(routed, taker.mission.home, sub.terrain, u,
                                               start=(*free.at[:2], _kept_height(free, u)))
    taken = [sub.regions[k].id for k in route if sub.regions[k].id in {r.id for r in todo}]
    if items == taker.items:
        return
    seq = _upload_amendment(taker, items, len(free.keep), origin, out)
    if taker.status is Phase.OUT:
        # its link failed during the upload: what it was given is its work now, handed on with the rest of it
        takeovers.pieces.update((r.id, r) for r in todo if r.id not in known)
        return
    if seq is None:
        return
    # the amended mission as the simulator flies it from the ground (its flown prefix unchanged)
    taker.sim_flight = fly_mission(taker.items, taker.mission, airframe)
    taker.simulated_s = simulated_end(taker.sim_flight, options.objective)
    takeovers.pieces.update((r.id, r) for r in todo if r.id not in known)
    if taken:
        takeovers.recovered.append({"from": lost.id, "to": taker.id, "regions": taken,
                                    "at_s": lost.t(lost.state.at_ms)})
        print(f"RECOVERY: {taker.id} takes {', '.join(taken)} from {lost.id} "
              f"(amended mission of {len(taker.rows)} items uploaded, continuing at item {seq})", file=out)


def _wing_route(taker: Vehicle, u, route: Sequence[int], sub: Scenario, free: Handover) -> list[MissionItem]:
    """The items a fixed wing or VTOL flies after the ones it keeps: Dubins transits and ``route``'s passes
    from the pose it is free in (it flies on: it cannot stop for the upload), then its planned landing."""
    start = Pose(*free.at, u.altitude, _course_after(taker, free))
    passes = wing_passes([sub.regions[k] for k in route], u, free.at, wind=airframe_for(sub, u).wind)
    return wing_route_items(sub, u, [(sub.regions[k], p.lines) for k, p in zip(route, passes)], start=start,
                            heading=taker.mission.heading)


def _course_after(v: Vehicle, free: Handover) -> float:
    """The course, radians counter-clockwise from east, ``v`` flies at its handover: along its last kept leg
    (the run-out of a line), or where it flies now when it keeps no leg of its own there (on its way home)."""
    points = [(i.x, i.y) for i in free.keep if i.command in _POSITIONED_NAV]
    if free.keep and returning(v) and v.link.course is not None:
        return v.link.course
    for a, b in zip(reversed(points[:-1]), reversed(points)):
        if math.hypot(b[0] - a[0], b[1] - a[1]) > 1.0:
            return math.atan2(b[1] - a[1], b[0] - a[0])
    return v.mission.heading if v.link.course is None else v.link.course


def region_lines(region: Region, u, here, following, wind=None) -> np.ndarray:
    """The lines ``[k, 2, 2]`` UAV ``u`` flies over ``region`` from ``here`` on towards ``following`` (local m), as
    :func:`mission.stages.missions.uav_mission` lays them (in ``wind``, east, north m/s): a ``crosshatch``
    region's second pass after its first."""
    sweeps = region_pass_sweeps(region, u, wind=wind)
    second = crosshatch_sweeps(region, u, sweeps)
    if second is None:
        return flying_order(sweeps, here, following)
    return crosshatched(flying_order(sweeps, here), second, following)


def _upload_amendment(v: Vehicle, items: Sequence[MissionItem], kept: int, origin, out) -> int | None:
    """Upload ``items`` (the first ``kept`` of them flown on unchanged) to ``v`` in flight and continue at the
    item it flies to; the item, or None after a refusal (its own mission then restored, or ``v`` marked out)."""
    seq, previous = v.link.seq, list(v.items)
    v.set_items(items, origin)
    try:
        ml.upload_verified(v.link.conn, v.rows, clear=False)
        # the item it flies now: a MISSION_CURRENT after the upload, and whatever else came in since
        heard = ml.wait_for(v.link.conn, ["MISSION_CURRENT"], CURRENT_WAIT_S) is not None
        ml.drain(v.link.conn)
        seq = max(seq, v.link.seq)  # it may have reached an item during the upload: never send it back
        # unless it flew on past the items it keeps (a slow link): its index then counts the old mission's
        # rows, and the autopilot would skip that many of the new ones; the new work starts after the kept
        seq = min(seq, kept + 1)
        _continue_at(v, seq, kept, known=heard)
    except ml.LinkLost as exc:
        # which mission it flies is unknown; the amended one holds all its work (its own and what it was given)
        ml.lose_link(v, exc, out)
        return None
    except ml.LinkError as exc:
        print(f"RECOVERY: {v.id} did not take its amended mission ({exc}); restoring its own", file=out)
        v.set_items(previous, origin)
        try:
            ml.upload_verified(v.link.conn, v.rows, clear=False)
            _continue_at(v, seq, kept)
        except ml.LinkLost as again:
            ml.lose_link(v, again, out)
        except ml.LinkError as again:
            v.mark_out(f"mission unknown after a failed amendment: {again}", out)
        return None
    return seq


def _continue_at(v: Vehicle, seq: int, kept: int, known: bool = True) -> None:
    """Send ``v`` to item ``seq`` unless it flies it already and it is one of the first ``kept`` items, those its
    new mission holds unchanged (``known``: its current item was heard after the upload; unknown, it is sent).
    ArduPilot flies a replaced current item as loaded until restarted, and restarts it on every
    ``MISSION_SET_CURRENT``, tracking it from where the aircraft is (``AP_Mission::replace_cmd``,
    ``set_current_cmd``): a fixed wing turning onto a sweep line would leave the line."""
    if not known or v.link.seq > kept or v.link.seq != seq:
        ml.set_current(v.link.conn, seq)
