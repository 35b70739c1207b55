"""Simulate every UAV's mission of a plan: flights, coverage, makespan, and the ``plan.json`` ``"sim"`` fields."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from sim import COVERAGE_MIN
from sim.airframe import Airframe
from sim.coverage import coverage_of
from sim.flight import SAMPLE_DT, Flight, fly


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

    @property
    def under_covered(self) -> tuple[str, ...]:
        """Region ids seen less than :data:`COVERAGE_MIN`."""
        return tuple(rid for rid, value in self.coverage.items() if value < COVERAGE_MIN)


def airframe_for(scenario, uav) -> Airframe:
    """The airframe of ``uav``: defaults, overridden by the scenario's ``sim:`` and then the UAV's ``sim:``."""
    values = {**dict(getattr(scenario, "sim", None) or {}), **dict(getattr(uav, "sim", None) or {})}
    return Airframe(**values)


def simulate_missions(scenario, missions: Sequence, *, sample_dt: float = SAMPLE_DT) -> SimResult:
    """Fly every :class:`mission.missions.UAVMission` of ``scenario`` and check the regions' coverage."""
    flights, airframes = [], {}
    for mission in missions:
        airframe = airframe_for(scenario, mission.uav)
        airframes[mission.uav.id] = airframe
        flights.append(fly(mission.items, airframe, max_speed=mission.uav.max_speed, home=mission.home,
                           uav=mission.uav.id, sample_dt=sample_dt))
    widths = {m.uav.id: m.uav.scan_width for m in missions}
    coverage = coverage_of(((f.track, widths[f.uav]) for f in flights), {r.id: r.polygon for r in scenario.regions})
    makespan = max((f.finish_s for f in flights), default=0.0)
    return SimResult(flights=tuple(flights), coverage=coverage, makespan_s=float(makespan), airframes=airframes)


def _seconds(value: float) -> float | None:
    return round(float(value), 3) if math.isfinite(value) else None


def sim_document(result: SimResult, *, objective: str = "scanned") -> dict:
    """The ``plan.json`` ``"sim"`` fields: makespan (in the sense of ``objective``: the last sweep, or with
    ``landed`` the last disarm), per-UAV events, coverage per region and the regions below
    :data:`COVERAGE_MIN`."""
    makespan = result.makespan_s if objective != "landed" else result.landed_makespan_s
    return {
        "makespan_s": _seconds(makespan),
        "uavs": [{"id": f.uav, "takeoff_s": _seconds(f.takeoff_s), "finish_s": _seconds(f.finish_s),
                  "landed_s": _seconds(f.landed_s), "distance_m": round(f.distance_m, 1),
                  "regions": [{"id": v.region, "enter_s": _seconds(v.enter_s), "leave_s": _seconds(v.leave_s)}
                              for v in f.regions]}
                 for f in result.flights],
        "coverage": {rid: math.floor(value * 1e4) / 1e4 for rid, value in result.coverage.items()},
        "coverage_min": COVERAGE_MIN,
        "under_covered": list(result.under_covered),
    }
