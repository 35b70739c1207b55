"""Sorties of a battery-limited UAV: its mission cut into flights that each fit ``endurance - reserve``.

The planner (:mod:`planner.sorties`) chooses where each sortie ends, a region's share as a fraction of its
scan time. Here the cuts become whole sweep lines of the pattern the mission flies: a sortie's end is the
last line its planned share reaches, every sortie is a complete mission (take-off, transit, the sweeps of its
parts, return to launch; a fixed wing's or VTOL's own take-off and landing) and is timed exactly by the
simulator (a multirotor's leg model, :func:`sim.flight.chain_timing`; a wing flown by :func:`sim.run.fly_mission`).
A sortie that the exact time puts over its budget ends earlier (the last line that fits, found by bisection),
one that ends inside a region with time to spare flies on in it while the budget allows, and the next one
starts there, so no sortie exceeds its budget, every line is flown exactly once, and the
next sortie resumes at the first line the previous one left.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mission.errors import ScenarioError
from mission.model.scenario import Scenario
from mission.stages.detours import keep_out, routed_items
from mission.stages.missions import RegionPass, UAVMission, over_terrain, pass_items, path_distances
from mission.stages.wing_missions import wing_route_items
from sim.flight import chain_timing
from sim.items import Command, MissionItem, speed_item
from sim.run import airframe_for, fly_mission


@dataclass(frozen=True)
class SortiePart:
    """Lines ``[first, end)`` (indices into the region's flying order, :attr:`RegionPass.lines`) of one region
    flown in one sortie; ``name`` is the region id, or ``id#k`` for the ``k``-th part of a region flown in
    several sorties."""

    region: str
    name: str
    first: int
    end: int


@dataclass(frozen=True)
class Sortie:
    """One flight of a UAV: its mission (take-off ... return to launch), its parts, and its predicted take-off
    command and flight time (take-off command to disarm), s from the UAV's first take-off command."""

    mission: UAVMission
    parts: tuple[SortiePart, ...]
    takeoff_s: float
    flight_s: float

    @property
    def landed_s(self) -> float:
        return self.takeoff_s + self.flight_s


def sortie_mission(scenario: Scenario, mission: UAVMission, route: Sequence[int], split,
                   where: str = "uavs") -> UAVMission:
    """``mission`` (one flight over ``route``, its passes' lines as flown) cut into the sorties of ``split``
    (:class:`planner.sorties.Split` of the same route); returns the mission with ``sorties`` set, its ``items``
    all sorties' items one after another and its distances their sums.

    Raises :class:`ScenarioError` (``where`` names the UAV) if a single sweep line and the way there and back
    do not fit one sortie, or the sorties need more batteries than the UAV has.
    """
    uav = mission.uav
    cutter = _Cutter(scenario, mission)
    counts, offsets, total = cutter.counts, cutter.offsets, cutter.total
    segments, flight_time = cutter.segments, cutter.flight_time
    index = {k: q for q, k in enumerate(route)}
    targets = []
    for sortie in split.sorties:
        last = sortie.parts[-1]
        q = index[last.region]
        lines = counts[q] if last.end >= 1.0 - 1e-9 else int(math.floor(last.end * counts[q] + 1e-9))
        targets.append(int(offsets[q]) + lines)

    budget = uav.budget
    cuts, position, s = [], 0, 0
    while position < total:
        target = max(targets[s] if s < len(targets) else total, position + 1)
        target = min(target, total)
        if flight_time(position, target) <= budget:
            end = target
            q = int(np.searchsorted(offsets, target, side="right")) - 1
            if q < len(counts) and offsets[q] < target < offsets[q + 1]:
                # a cut inside a region: the planner's share is an estimate, fly on while the battery allows
                low, high = target, int(offsets[q + 1]) + 1
                while high - low > 1:
                    mid = (low + high) // 2
                    low, high = (mid, high) if flight_time(position, mid) <= budget else (low, mid)
                end = low
        else:
            low, high = position, target  # flight_time(low..) fits (low = position: nothing), high does not
            while high - low > 1:
                mid = (low + high) // 2
                low, high = (mid, high) if flight_time(position, mid) <= budget else (low, mid)
            if low == position:
                p, lo, _ = segments(position, position + 1)[0]
                raise ScenarioError(str(scenario.source or "<scenario>"), f"{where}.endurance",
                                    f"{uav.id} cannot fly one sweep line of {p.region} and back within "
                                    f"endurance - reserve = {budget:g} s "
                                    f"({flight_time(position, position + 1):.0f} s)")
            end = low
        cuts.append((position, end))
        position, s = end, s + 1
    if uav.batteries is not None and len(cuts) > uav.batteries:
        raise ScenarioError(str(scenario.source or "<scenario>"), f"{where}.batteries",
                            f"{uav.id}'s share of the survey needs {len(cuts)} flights, it has {uav.batteries} "
                            f"batteries")
    return _assemble(scenario, mission, cuts)


class _Cutter:
    """A one-flight mission's lines numbered across its passes (position ``p``: the first ``p`` lines flown),
    and the items and exact flight time of the sortie flying lines ``[start, end)``."""

    def __init__(self, scenario: Scenario, mission: UAVMission):
        self.scenario, self.mission, self.uav = scenario, mission, mission.uav
        self.airframe = airframe_for(scenario, mission.uav)
        self.regions = {r.id: r for r in scenario.regions}
        self.counts = [len(p.lines) for p in mission.passes]
        self.offsets = np.concatenate(([0], np.cumsum(self.counts))).astype(int)
        self.total = int(self.offsets[-1])
        self.obstacles = keep_out(scenario, mission.uav)

    def segments(self, start: int, end: int) -> list[tuple[RegionPass, int, int]]:
        """The passes lines ``[start, end)`` touch, each with its own line range ``[lo, hi)``."""
        out = []
        for q, p in enumerate(self.mission.passes):
            lo, hi = max(start, self.offsets[q]), min(end, self.offsets[q + 1])
            if lo < hi:
                out.append((p, int(lo - self.offsets[q]), int(hi - self.offsets[q])))
        return out

    def items(self, start: int, end: int) -> list[MissionItem]:
        uav, home, z = self.uav, self.mission.home, self.uav.altitude
        if uav.fixed_wing:  # its own take-off and landing, Dubins transits, the planned landing heading
            passes = [(self.regions[p.region], p.lines[lo:hi]) for p, lo, hi in self.segments(start, end)]
            return wing_route_items(self.scenario, uav, passes, heading=self.mission.heading)
        items = [MissionItem(Command.NAV_TAKEOFF, *home, z, kind="takeoff"), speed_item(uav.max_speed, home, z)]
        for p, lo, hi in self.segments(start, end):
            flown, _ = pass_items(self.regions[p.region], uav, p.lines[lo:hi], self.airframe, self.obstacles,
                                  self.scenario.terrain)
            items += flown
        items.append(MissionItem(Command.NAV_RETURN_TO_LAUNCH, *home, 0.0, kind="return"))
        return over_terrain(routed_items(items, home, self.obstacles), home, self.scenario.terrain, uav)

    def flight_time(self, start: int, end: int) -> float:
        """Take-off command to disarmed, s, of the sortie flying lines ``[start, end)``."""
        if self.uav.fixed_wing:
            return float(fly_mission(self.items(start, end), self.mission, self.airframe).landed_s)
        timing, _ = chain_timing(self.items(start, end), self.airframe, max_speed=self.uav.max_speed,
                                 home=self.mission.home)
        return float(timing.end[-1])


def _assemble(scenario: Scenario, mission: UAVMission, cuts: Sequence[tuple[int, int]]) -> UAVMission:
    """``mission`` with the sorties flying line positions ``cuts`` (``[(start, end), ...]``, in order)."""
    cutter = _Cutter(scenario, mission)
    segments, uav = cutter.segments, mission.uav
    # parts flown in several sorties are numbered id#1, id#2, ...
    pieces: dict[str, int] = {}
    for start, end in cuts:
        for p, _, _ in segments(start, end):
            pieces[p.region] = pieces.get(p.region, 0) + 1
    seen: dict[str, int] = {}
    sorties, clock = [], 0.0
    for start, end in cuts:
        items = cutter.items(start, end)
        parts, passes = [], []
        for p, lo, hi in segments(start, end):
            seen[p.region] = seen.get(p.region, 0) + 1
            name = p.region if pieces[p.region] == 1 else f"{p.region}#{seen[p.region]}"
            parts.append(SortiePart(region=p.region, name=name, first=lo, end=hi))
            lines = p.lines[lo:hi]
            passes.append(dataclasses.replace(p, entry=_point(lines[0, 0]), exit=_point(lines[-1, 1]),
                                              sweep_length_m=float(np.linalg.norm(lines[:, 1] - lines[:, 0],
                                                                                  axis=1).sum()),
                                              turns=len(lines) - 1, lines=lines))
        flight, scan = path_distances(items, mission.home)
        own = UAVMission(uav=uav, home=mission.home, items=tuple(items), passes=tuple(passes),
                         flight_distance_m=flight, scan_distance_m=scan, heading=mission.heading)
        seconds = cutter.flight_time(start, end)
        sorties.append(Sortie(mission=own, parts=tuple(parts), takeoff_s=clock, flight_s=seconds))
        clock += seconds + uav.swap_time
    return dataclasses.replace(mission, items=tuple(i for s in sorties for i in s.mission.items),
                               flight_distance_m=sum(s.mission.flight_distance_m for s in sorties),
                               scan_distance_m=sum(s.mission.scan_distance_m for s in sorties),
                               sorties=tuple(sorties))



def _point(p) -> tuple[float, float]:
    return float(p[0]), float(p[1])


def replay_sorties(scenario: Scenario, mission: UAVMission, entries, source: str, where: str) -> UAVMission:
    """``mission`` cut into the sorties a saved ``plan.json`` records (``entries``: its ``uavs[i].sorties``,
    each with ``lines``), rebuilt exactly as planned; raises :class:`PlanFileError` naming ``where`` if they
    do not fly the mission's lines once each, in order."""
    from mission.errors import PlanFileError

    cutter = _Cutter(scenario, mission)
    cuts, position = [], 0
    try:
        for s, entry in enumerate(entries):
            names, ranges = entry["regions"], entry["lines"]
            if not names or len(names) != len(ranges):
                raise ValueError(f"sorties[{s}]: regions and lines must pair up")
            start = end = None
            for name, (first, last) in zip(names, ranges):
                q = next(q for q, p in enumerate(mission.passes) if p.region == name.split("#")[0])
                if not 0 <= first < last <= cutter.counts[q]:
                    raise ValueError(f"sorties[{s}]: lines [{first}, {last}) outside {name}'s {cutter.counts[q]}")
                lo, hi = int(cutter.offsets[q]) + first, int(cutter.offsets[q]) + last
                if (start is None and lo != position) or (end is not None and lo != end):
                    raise ValueError(f"sorties[{s}]: {name} does not continue where the flight before stopped")
                start = lo if start is None else start
                end = hi
            cuts.append((start, end))
            position = end
        if position != cutter.total:
            raise ValueError(f"the sorties fly {position} of the {cutter.total} lines of the order")
    except StopIteration:
        raise PlanFileError(source, f"{where}.sorties", "names a region not in the UAV's order") from None
    except (KeyError, TypeError):
        raise PlanFileError(source, f"{where}.sorties", "expected a list of {regions, lines}") from None
    except ValueError as exc:
        raise PlanFileError(source, f"{where}.sorties", str(exc)) from None
    return _assemble(scenario, mission, cuts)
