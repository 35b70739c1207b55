"""Simulate every UAV's mission of a plan: flights, coverage, makespan (:class:`SimResult`).

The ``plan.json`` ``"sim"`` fields are written by ``mission.formats.plan_file`` (``PlanSim.of``,
``sim_document``): the simulator does not know the plan.json format.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from sim import COVERAGE_MIN
from sim.airframe import Airframe
from sim.coverage import footprints, region_coverage
from sim.fixed_wing import fly_wing
from sim.flight import SAMPLE_DT, Flight, Track, finish_time, fly, visits_of

#: the track's state while a UAV waits on the ground between two sorties
SWAP_STATE = "on the ground: battery swap"


@dataclass(frozen=True)
class SortieFlight:
    """One simulated sortie, s since the UAV's first take-off command: its take-off command, its landing
    (disarmed), the flight time between them and the endurance left at the landing (``reserve_s``: endurance
    minus flight time; None without an endurance). ``below_reserve`` when it landed with less than the UAV's
    ``reserve`` left."""

    takeoff_s: float
    landed_s: float
    flight_s: float
    reserve_s: float | None
    below_reserve: bool = False


@dataclass(frozen=True)
class SimResult:
    """The simulated plan.

    Attributes
    ----------
    flights
        one per UAV, in scenario order.
    coverage
        fraction of each region's area seen by a camera, per region id (0..1).
    makespan_s
        latest ``finish_s`` over the UAVs, s since the take-off command.
    airframes
        the parameters each UAV was flown with, per UAV id.
    """

    flights: tuple[Flight, ...]
    coverage: dict[str, float]
    makespan_s: float
    airframes: Mapping[str, Airframe] = field(default_factory=dict)

    @property
    def landed_makespan_s(self) -> float:
        """Latest ``landed_s`` over the UAVs that fly, s since the take-off command."""
        return float(max((f.landed_s for f in self.flights if len(f.regions)), default=0.0))

    def makespan_for(self, objective: str) -> float:
        """The makespan as a plan of ``objective`` counts it: the last sweep, or with ``landed`` the last
        landing, s."""
        return self.landed_makespan_s if objective == "landed" else self.makespan_s

    @property
    def under_covered(self) -> tuple[str, ...]:
        """Region ids seen less than :data:`COVERAGE_MIN`."""
        return tuple(rid for rid, value in self.coverage.items() if value < COVERAGE_MIN)

    @property
    def below_reserve(self) -> tuple[str, ...]:
        """``"UAV sortie k"`` for every sortie that landed with less than its UAV's reserve left."""
        return tuple(f"{f.uav} sortie {k}" for f in self.flights for k, s in enumerate(f.sorties, 1)
                     if s.below_reserve)


def airframe_for(scenario, uav) -> Airframe:
    """The multirotor airframe of ``uav``: defaults, overridden by the scenario's ``sim:`` and then the UAV's
    ``sim:`` (a fixed wing's ``sim:`` is its wing's)."""
    own = {} if getattr(uav, "wing", None) is not None else dict(getattr(uav, "sim", None) or {})
    wind = getattr(scenario, "wind", None)
    values = {**dict(getattr(scenario, "sim", None) or {}), **own}
    if wind is not None and "wind" not in own:  # the scenario's wind at the UAV's altitude (its own sim.wind wins)
        values["wind"] = wind.at(uav.altitude)
    airframe = Airframe(**values)
    terrain = getattr(scenario, "terrain", None)  # its climb and descent limits, where lower
    if terrain is not None and (terrain.max_climb is not None or terrain.max_descent is not None):
        airframe = dataclasses.replace(
            airframe, climb_rate=min(airframe.climb_rate, terrain.max_climb or math.inf),
            descent_rate=min(airframe.descent_rate, terrain.max_descent or math.inf))
    return airframe


def simulate_missions(scenario, missions: Sequence, *, sample_dt: float = SAMPLE_DT,
                      mapper: Callable[[Callable, Sequence], list] | None = None, coverage: bool = True) -> SimResult:
    """Fly every :class:`mission.stages.missions.UAVMission` of ``scenario`` and check the regions' coverage;
    ``mapper(function, items)`` (default: a loop) gives ``[function(x) for x in items]``, e.g. over processes.
    Without ``coverage`` the flights only (the result's ``coverage`` empty): how the same missions are timed
    again in calm air, where the camera's footprints and their union are most of the work."""
    airframes = {m.uav.id: airframe_for(scenario, m.uav) for m in missions}

    def one(mission) -> tuple[Flight, np.ndarray]:
        """The flight and its camera's footprints (where the track is, in a worker)."""
        airframe = airframes[mission.uav.id]
        if getattr(mission, "sorties", ()):
            flight = fly_sorties(mission, airframe, sample_dt=sample_dt)
        else:
            flight = fly_mission(mission.items, mission, airframe, sample_dt=sample_dt)
        return flight, footprints(flight.track, swath(scenario, mission.uav, flight.track)) if coverage else []

    flown = list(mapper(one, missions)) if mapper is not None else [one(m) for m in missions]
    flights = [flight for flight, _ in flown]
    seen = region_coverage([s for _, seen in flown for s in seen], {r.id: r.polygon for r in scenario.regions},
                           mapper=mapper) if coverage else {}
    makespan = max((f.finish_s for f in flights), default=0.0)
    return SimResult(flights=tuple(flights), coverage=seen, makespan_s=float(makespan), airframes=airframes)


def swath(scenario, uav, track):
    """The swath width m ``uav``'s camera sees along ``track``: ``W_i``, or over a terrain ``[k]`` per sample,
    ``W_i`` scaled by the height above the ground against the UAV's altitude (NaN heights: none seen)."""
    terrain = getattr(scenario, "terrain", None)
    if terrain is None:
        return uav.scan_width
    above = terrain.above_ground(track.x, track.y, track.z)
    return np.nan_to_num(uav.scan_width * np.maximum(above, 0.0) / uav.altitude, nan=0.0)


def fly_mission(items: Sequence, mission, airframe: Airframe, *, sample_dt: float = SAMPLE_DT) -> Flight:
    """Fly ``items`` as ``mission``'s UAV flies them: a multirotor with ``airframe``, a fixed wing or VTOL
    with its wing (:func:`sim.fixed_wing.fly_wing`, standing at the mission's ``heading``, in the airframe's
    wind)."""
    uav = mission.uav
    if getattr(uav, "wing", None) is not None:
        return fly_wing(items, uav.wing, speed=uav.max_speed, home=mission.home,
                        heading=getattr(mission, "heading", 0.0), uav=uav.id, sample_dt=sample_dt,
                        wind=airframe.wind)
    return fly(items, airframe, max_speed=uav.max_speed, home=mission.home, uav=uav.id, sample_dt=sample_dt)


def fly_sorties(mission, airframe: Airframe, *, sample_dt: float = SAMPLE_DT) -> Flight:
    """Fly a mission's sorties one after another, each from the ground at home, with the UAV's ``swap_time``
    on the ground between them; one :class:`Flight` whose times count from the first take-off command, whose
    track holds every sortie (and :data:`SWAP_STATE` samples between them) and whose ``sorties`` report each."""
    uav = mission.uav
    clock, items, times, tracks, sorties, distance = 0.0, [], [], [], [], 0.0
    endurance = getattr(uav, "endurance", None)
    for k, sortie in enumerate(mission.sorties):
        if k:
            landed = clock - uav.swap_time
            if uav.swap_time > 0:
                gap = np.array([landed + min(1e-3, uav.swap_time / 3), clock - min(1e-3, uav.swap_time / 3)])
                tracks.append(Track(t=gap, x=np.full(2, mission.home[0]), y=np.full(2, mission.home[1]),
                                    z=np.zeros(2), speed=np.zeros(2), state=np.array([SWAP_STATE] * 2),
                                    region=np.array(["", ""])))
        flight = fly_mission(sortie.mission.items, mission, airframe, sample_dt=sample_dt)
        items += sortie.mission.items
        times.append(flight.item_times + clock)
        t = flight.track
        tracks.append(dataclasses.replace(t, t=t.t + clock))
        distance += flight.distance_m
        seconds = float(flight.landed_s)
        reserve = endurance - seconds if endurance is not None else None
        sorties.append(SortieFlight(takeoff_s=clock, landed_s=clock + seconds, flight_s=seconds, reserve_s=reserve,
                                    below_reserve=reserve is not None and reserve < uav.reserve - 1e-6))
        if k == 0:
            takeoff = float(flight.takeoff_s)
        clock += seconds + uav.swap_time
    item_times = np.concatenate(times)
    track = Track(*(np.concatenate([getattr(t, name) for t in tracks])
                    for name in ("t", "x", "y", "z", "speed", "state", "region")))
    return Flight(uav=uav.id, item_times=item_times, takeoff_s=takeoff, finish_s=finish_time(items, item_times),
                  landed_s=sorties[-1].landed_s, distance_m=distance, regions=visits_of(items, item_times), track=track,
                  sorties=tuple(sorties))
