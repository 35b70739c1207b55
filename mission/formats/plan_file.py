"""``plan.json``, written and read here, and nowhere else: :class:`PlanFile`, the typed document (one frozen
dataclass per part: :class:`UAVPlan`, :class:`SortiePlan`, :class:`Survey`, :class:`RegionPlan`,
:class:`RoundsRecord`, :class:`MissionFilesRecord`, and the simulation :class:`PlanSim` with :class:`SimUAV`,
:class:`SimVisit`, :class:`SimSortie`), built by the pipeline (:meth:`PlanFile.of_plan`, :meth:`PlanFile.with_missions`,
:meth:`PlanFile.with_sim`) and read back by :meth:`PlanFile.read` (a bounded regular file, JSON without a
non-finite number, every field the tool writes checked against :data:`PLAN_SCHEMA`: types, ranges, no negative
time; then typed) and checked against its scenario by :meth:`PlanFile.check_scenario` (ids, every region in
exactly one order of a UAV that can scan it).

:meth:`PlanFile.document` is the JSON document, field for field and in the same order as it has always been
written (:func:`write_plan_json`); the dict functions :func:`read_plan_json`, :func:`plan_document`,
:func:`add_missions` and :func:`sim_document` remain for the callers still on the dict API.

Reading errors are :class:`PlanFileError` of one line naming the file and the field, e.g.
``out/x/plan.json: regions[2].sweep_angle_deg: expected a number, got str``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mission.errors import PlanFileError
from mission.formats.document import (
    DocumentPart,
    items_of,
    mapping_of,
    optional_field,
    part_of,
    required_field,
    spread_field,
)
from mission.formats.plan_airspace import PlanAirspace
from mission.formats.plan_schema import read_plan_json
from mission.formats.plan_terrain import PlanTerrain
from mission.formats.plan_wind import PlanWind
from mission.model.limits import short
from mission.model.scenario import Scenario
from planner import Plan
from sim import COVERAGE_MIN


@dataclass(frozen=True, kw_only=True)
class Survey(DocumentPart):
    """A UAV's camera survey, ``uavs[].survey`` (:meth:`mission.model.camera.SurveyGeometry.document`):
    ground resolution cm/px, altitude m, line spacing m, trigger distance m, the speed cap m/s (None: none),
    the photo footprint ``(across, along)`` m and the overlaps ``(side, front)``."""

    gsd_cm: float = required_field()
    altitude_m: float = required_field()
    line_spacing_m: float = required_field()
    trigger_distance_m: float = required_field()
    speed_cap_ms: float | None = required_field()
    footprint_m: tuple[float, float] | None = optional_field(items_of())
    overlap: tuple[float, float] | None = optional_field(items_of())


@dataclass(frozen=True, kw_only=True)
class SortiePlan(DocumentPart):
    """One planned sortie, ``uavs[].sorties[]``: its ``regions`` (``id#k`` for a region flown in several), the
    ``[first, end)`` ``lines`` of each in its flying order, and the predicted take-off, landing and flight
    time, s from the UAV's first take-off command."""

    regions: tuple[str, ...] = required_field(items_of())
    lines: tuple[tuple[int, int], ...] | None = optional_field(items_of(items_of()))
    takeoff_s: float | None = optional_field()
    landed_s: float | None = optional_field()
    flight_s: float | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class UAVPlan(DocumentPart):
    """One UAV of ``uavs``: its ``order`` of region ids and predicted ``finish_s``; from the mission layer its
    mission item count (``waypoints``), ``flight_distance_m``, ``scan_distance_m``, camera ``survey`` and,
    with endurances, its ``sorties``; ``airframe`` for a fixed wing or VTOL (absent: a multirotor)."""

    id: str = required_field()
    order: tuple[str, ...] = required_field(items_of())
    finish_s: float | None = optional_field()
    airframe: str | None = optional_field()
    waypoints: int | None = optional_field()
    flight_distance_m: float | None = optional_field()
    scan_distance_m: float | None = optional_field()
    survey: Survey | None = optional_field(part_of(Survey))
    sorties: tuple[SortiePlan, ...] | None = optional_field(items_of(part_of(SortiePlan)))
    start_delay_s: float | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class RegionPlan(DocumentPart):
    """One region of ``regions`` (scenario order): the ``uav`` flying it, its ``sweep_angle_deg`` (ccw from
    east), ``turns``, ``sweep_length_m``, ``entry`` and ``exit`` (local m) and, with flight costs, the
    ``pattern`` flown; only ``id`` for a region nobody flies."""

    id: str = required_field()
    uav: str | None = optional_field()
    sweep_angle_deg: float | None = optional_field()
    turns: int | None = optional_field()
    sweep_length_m: float | None = optional_field()
    entry: tuple[float, float] | None = optional_field(items_of())
    exit: tuple[float, float] | None = optional_field(items_of())
    pattern: int | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class RoundsRecord(DocumentPart):
    """``cost_rounds``: how many plan-and-correct rounds ran, the kept one (from 1), and per round the
    predicted and the flown makespan, s (:class:`mission.pipeline.CostRounds`); ``refined_directions`` when the
    sweep direction search refined fewer candidate directions than it does by default, to fit a time limit, and
    ``candidate_directions`` when it tried only that many, ``flying_orders`` when a field's exact patterns timed only
    that many of its flying orders: the coarsest search the plan came to (fields made exact before it came there
    keep a finer search's directions and orders; each field's own direction is in ``regions``)."""

    rounds: int = required_field()
    chosen_round: int = required_field()
    predicted_s: tuple[float, ...] = required_field(items_of())
    flown_s: tuple[float, ...] = required_field(items_of())
    refined_directions: int | None = optional_field()
    candidate_directions: int | None = optional_field()
    flying_orders: int | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class MissionFilesRecord(DocumentPart):
    """``mission_files``: how ``plan`` wrote the mission files, which ``export DIR`` writes again by default: the
    ``firmware`` the ``.plan`` files are marked for and whether ``dji`` (``--dji``) wrote every DJI UAV's ``.kmz``.
    A plan.json without it was written as ``px4`` without ``dji`` (:data:`DEFAULT_MISSION_FILES`)."""

    firmware: str = required_field()
    dji: bool = required_field()


#: what a plan.json without ``mission_files`` was written with
DEFAULT_MISSION_FILES = MissionFilesRecord(firmware="px4", dji=False)


def _seconds(value: float) -> float | None:
    return round(float(value), 3) if math.isfinite(value) else None


@dataclass(frozen=True, kw_only=True)
class SimVisit(DocumentPart):
    """``sim.uavs[].regions[]``: when a simulated UAV entered and left a region, s."""

    id: str = required_field()
    enter_s: float | None = required_field()
    leave_s: float | None = required_field()


@dataclass(frozen=True, kw_only=True)
class SimSortie(DocumentPart):
    """``sim.uavs[].sorties[]``: a simulated sortie's take-off, landing and flight time, and the endurance left
    at its landing (None without one), s."""

    takeoff_s: float | None = required_field()
    landed_s: float | None = required_field()
    flight_s: float | None = required_field()
    reserve_s: float | None = required_field()


@dataclass(frozen=True, kw_only=True)
class SimUAV(DocumentPart):
    """``sim.uavs[]``: a simulated UAV's take-off, last sweep (``finish_s``) and landing (None if it does not
    land), s, its horizontal distance flown, m, its region visits and, with sorties, its sorties."""

    id: str = required_field()
    takeoff_s: float | None = required_field()
    finish_s: float | None = required_field()
    landed_s: float | None = required_field()
    distance_m: float = required_field()
    regions: tuple[SimVisit, ...] = required_field(items_of(part_of(SimVisit)))
    sorties: tuple[SimSortie, ...] | None = optional_field(items_of(part_of(SimSortie)))


@dataclass(frozen=True, kw_only=True)
class PlanSim(DocumentPart):
    """``sim``: the simulated makespan (in the sense of the plan's objective), per UAV its flight, the coverage
    per region (0..1, floored to 0.01 %), the minimum, the regions below it and, with sorties, the sorties that
    landed below their reserve."""

    makespan_s: float | None = required_field()
    uavs: tuple[SimUAV, ...] = required_field(items_of(part_of(SimUAV)))
    coverage: dict[str, float] = required_field(mapping_of)
    coverage_min: float = required_field()
    under_covered: tuple[str, ...] = required_field(items_of())
    below_reserve: tuple[str, ...] | None = optional_field(items_of())

    @classmethod
    def of(cls, result, *, objective: str = "scanned", delays: Mapping[str, float] | None = None) -> PlanSim:
        """The ``sim`` block of a :class:`sim.run.SimResult`, its makespan in the sense of ``objective`` (each
        UAV's flight ``delays[uav]`` s after the fleet's first take-off, when it was held back for separation)."""
        makespan = result.makespan_for(objective)
        if delays:
            makespan = max((delays.get(f.uav, 0.0) + (f.landed_s if objective == "landed" else f.finish_s)
                            for f in result.flights if f.regions), default=makespan)
        return cls(
            makespan_s=_seconds(makespan),
            uavs=tuple(SimUAV(id=f.uav, takeoff_s=_seconds(f.takeoff_s), finish_s=_seconds(f.finish_s),
                              landed_s=_seconds(f.landed_s), distance_m=round(f.distance_m, 1),
                              regions=tuple(SimVisit(id=v.region, enter_s=_seconds(v.enter_s),
                                                     leave_s=_seconds(v.leave_s)) for v in f.regions),
                              sorties=tuple(SimSortie(takeoff_s=_seconds(s.takeoff_s), landed_s=_seconds(s.landed_s),
                                                      flight_s=_seconds(s.flight_s),
                                                      reserve_s=_seconds(s.reserve_s) if s.reserve_s is not None
                                                      else None) for s in f.sorties) if f.sorties else None)
                       for f in result.flights),
            coverage={rid: math.floor(value * 1e4) / 1e4 for rid, value in result.coverage.items()},
            coverage_min=COVERAGE_MIN,
            under_covered=tuple(result.under_covered),
            below_reserve=tuple(result.below_reserve) if any(f.sorties for f in result.flights) else None)

    def uav(self, uav_id: str) -> SimUAV | None:
        """The simulated flight of ``uav_id``, or None."""
        return next((u for u in self.uavs if u.id == uav_id), None)


@dataclass(frozen=True, kw_only=True)
class PlanFile(DocumentPart):
    """A whole ``plan.json``: every field it has, typed, in the file's order.

    Attributes
    ----------
    scenario, planner, seed, runtime_s, costs, objective, cost_rounds, makespan_s, status
        the plan (:meth:`of_plan`): the scenario's name, the planner and its seed and wall time, s, the cost
        model and objective, the plan-and-correct rounds, the predicted makespan, s, and the status.
    extras
        the planner's extra fields (``best``, ``milp``, ...), and any other top-level field the file has,
        kept as they are; they are written between ``status`` and ``uavs``.
    uavs
        per UAV (scenario order) its order and predicted finish, and what :meth:`with_missions` adds.
    scenario_file, regions
        from :meth:`with_missions`: the scenario's absolute path, per region how it is flown.
    sim
        from :meth:`with_sim`: the simulated flights.
    airspace
        the no-fly zones, their cuts and the closest approaches (:class:`PlanAirspace`), with zones only.
    terrain
        the elevation model, the altitude frame of the mission files and the heights above the ground
        (:class:`PlanTerrain`), over a terrain only.
    wind
        the wind the simulation was flown in, per UAV the wind at its altitude and what it costs against calm air
        (:class:`PlanWind`), with a wind only.
    mission_files
        the firmware and ``--dji`` the mission files were written with (:class:`MissionFilesRecord`), with an
        origin only.

    Every field but ``uavs`` is None when the file lacks it (and left out of :meth:`document` then).
    """

    scenario: str | None = optional_field()
    planner: str | None = optional_field()
    seed: int | None = optional_field()
    runtime_s: float | None = optional_field()
    costs: str | None = optional_field()
    objective: str | None = optional_field()
    cost_rounds: RoundsRecord | None = optional_field(part_of(RoundsRecord))
    makespan_s: float | None = optional_field()
    status: str | None = optional_field()
    extras: dict[str, Any] = spread_field()
    uavs: tuple[UAVPlan, ...] = required_field(items_of(part_of(UAVPlan)))
    scenario_file: str | None = optional_field()
    regions: tuple[RegionPlan, ...] | None = optional_field(items_of(part_of(RegionPlan)))
    sim: PlanSim | None = optional_field(part_of(PlanSim))
    airspace: PlanAirspace | None = optional_field(part_of(PlanAirspace))
    terrain: PlanTerrain | None = optional_field(part_of(PlanTerrain))
    wind: PlanWind | None = optional_field(part_of(PlanWind))
    mission_files: MissionFilesRecord | None = optional_field(part_of(MissionFilesRecord))

    @classmethod
    def read(cls, path: Path) -> PlanFile:
        """A saved ``plan.json``: checked against :data:`PLAN_SCHEMA` (:func:`read_plan_json`), then typed.
        Errors are :class:`PlanFileError` naming the file and the field."""
        return cls.from_document(read_plan_json(path), source=path)

    def write(self, path: Path) -> None:
        """Write this plan as ``path`` (:func:`write_plan_json`)."""
        write_plan_json(path, self)

    @classmethod
    def of_plan(cls, scenario: Scenario, plan: Plan, *, costs: str = "paper", objective: str = "scanned",
                rounds: Mapping | RoundsRecord | None = None) -> PlanFile:
        """The planner's part: scenario, planner, seed, runtime_s, costs, objective, makespan_s, status and
        per-UAV order/finish_s (the planner's predicted times in the sense of ``objective``).

        ``rounds`` (flight-time costs: how plan-and-correct converged, :meth:`mission.pipeline.CostRounds.document`)
        becomes ``cost_rounds``. A planner's ``extras`` (for example ``{"milp": {...}}``) become top-level fields.
        """
        regions = [r.id for r in scenario.regions]
        if rounds and not isinstance(rounds, RoundsRecord):
            rounds = RoundsRecord.from_document(rounds, where="cost_rounds")
        return cls(
            scenario=scenario.name, planner=plan.planner, seed=plan.seed, runtime_s=round(plan.runtime, 4),
            costs=costs, objective=objective, cost_rounds=rounds or None, makespan_s=round(plan.makespan, 3),
            status=plan.status,
            extras={key: dict(value) if isinstance(value, dict) else value for key, value in plan.extras.items()},
            uavs=tuple(UAVPlan(id=uav.id, order=tuple(regions[k] for k in route), finish_s=round(float(finish), 3))
                       for uav, route, finish in zip(scenario.uavs, plan.routes, plan.finish_times)))

    def with_missions(self, scenario: Scenario, missions: Sequence, *,
                      patterns: Mapping[str, int] | None = None) -> PlanFile:
        """This plan with the flown missions (:class:`mission.stages.missions.UAVMission` per UAV).

        Adds ``scenario_file`` (absolute path, what ``export`` replays) and, per UAV, ``waypoints`` (mission
        item count), ``flight_distance_m`` and ``scan_distance_m`` (and ``survey``, the camera calculator's
        ``gsd_cm``, ``altitude_m``, ``line_spacing_m``, ``trigger_distance_m``, ``speed_cap_ms``, for a UAV with
        a camera; and, in a scenario with endurances, ``sorties``: per flight its ``regions`` (a region flown in
        several sorties as ``id#k``), the ``lines`` ``[first, end)`` of each in the region's flying order, and
        its predicted ``takeoff_s``, ``landed_s`` and ``flight_s``, s from the UAV's first take-off command); a
        ``regions`` list gives per region (scenario order) its ``uav``, ``sweep_angle_deg``, ``turns``,
        ``sweep_length_m``, ``entry`` and ``exit`` (local m), and with flight-time costs the ``pattern`` flown
        (index into :func:`mission.stages.multirotor_costs.pattern_lines`, or a fixed wing's
        :func:`mission.stages.missions.wing_pass_patterns`).
        """
        uavs = list(self.uavs)
        for k, (entry, mission) in enumerate(zip(self.uavs, missions)):
            survey = getattr(mission.uav, "survey", None)
            airframe = getattr(mission.uav, "airframe", "multirotor")
            uavs[k] = dataclasses.replace(
                entry, airframe=airframe if airframe != "multirotor" else None, waypoints=len(mission.items),
                flight_distance_m=round(mission.flight_distance_m, 2),
                scan_distance_m=round(mission.scan_distance_m, 2),
                survey=Survey.from_document(survey.document()) if survey is not None else entry.survey,
                sorties=tuple(SortiePlan(regions=tuple(p.name for p in s.parts),
                                         lines=tuple((p.first, p.end) for p in s.parts),
                                         takeoff_s=round(s.takeoff_s, 3), landed_s=round(s.landed_s, 3),
                                         flight_s=round(s.flight_s, 3)) for s in mission.sorties)
                if getattr(scenario, "sorties", False) else entry.sorties)
        flown = {p.region: (m.uav.id, p) for m in missions for p in m.passes}
        regions = []
        for region in scenario.regions:
            row = RegionPlan(id=region.id)
            if region.id in flown:
                uav, p = flown[region.id]
                row = RegionPlan(id=region.id, uav=uav, sweep_angle_deg=round(p.angle_deg, 6), turns=p.turns,
                                 sweep_length_m=round(p.sweep_length_m, 2), entry=tuple(round(v, 3) for v in p.entry),
                                 exit=tuple(round(v, 3) for v in p.exit),
                                 pattern=int(patterns[region.id]) if patterns is not None and region.id in patterns
                                 else None)
            regions.append(row)
        source = str(Path(scenario.source).resolve()) if scenario.source is not None else self.scenario_file
        return dataclasses.replace(self, uavs=tuple(uavs), scenario_file=source, regions=tuple(regions))

    def with_sim(self, result, *, objective: str | None = None) -> PlanFile:
        """This plan with the ``sim`` block of a :class:`sim.run.SimResult` (its makespan in the sense of
        ``objective``, by default the plan's own)."""
        objective = objective if objective is not None else self.objective or "scanned"
        return dataclasses.replace(self, sim=PlanSim.of(result, objective=objective, delays=self.start_delays()))

    def with_wind(self, scenario: Scenario, simulated=None, calm_simulated=None, *,
                  source: str | None = None) -> PlanFile:
        """This plan with the ``wind`` block of ``scenario``'s wind (:meth:`PlanWind.of`; none without a wind):
        ``simulated`` flown in it, ``calm_simulated`` the same missions in calm air, in the sense of the plan's
        objective and on the fleet's clock (:meth:`start_delays`)."""
        return dataclasses.replace(self, wind=PlanWind.of(scenario, simulated, calm_simulated,
                                                          objective=self.objective or "scanned",
                                                          delays=self.start_delays(), source=source))

    def start_delays(self) -> dict[str, float]:
        """Per UAV held back for separation, its take-off's delay after the fleet's first, s."""
        return {u.id: float(u.start_delay_s) for u in self.uavs if u.start_delay_s}

    def with_start_delays(self, delays: Mapping[str, float]) -> PlanFile:
        """This plan with UAVs held back ``delays`` s (``start_delay_s``; their ``finish_s`` stays on their own
        clock) and its ``makespan_s`` on the fleet's clock: the latest delay plus finish."""
        uavs = tuple(dataclasses.replace(u, start_delay_s=round(float(delays[u.id]), 3)) if delays.get(u.id) else u
                     for u in self.uavs)
        ends = [(delays.get(u.id, 0.0) + u.finish_s) for u in uavs if u.finish_s is not None and u.order]
        return dataclasses.replace(self, uavs=uavs, makespan_s=round(max(ends, default=self.makespan_s or 0.0), 3))

    def uav(self, uav_id: str) -> UAVPlan | None:
        """The entry of ``uav_id``, or None."""
        return next((u for u in self.uavs if u.id == uav_id), None)

    def owners(self) -> dict[str, str]:
        """Region id -> id of the UAV whose order holds it."""
        return {region: entry.id for entry in self.uavs for region in entry.order}

    def check_scenario(self, scenario: Scenario, *, source: str | Path = "plan.json") -> None:
        """Refuse a plan that does not fit ``scenario``, as a scenario is refused: a :class:`PlanFileError`
        naming ``source`` and the first field that does not fit.

        The plan's UAVs are the scenario's, once each and in its order; every order holds regions of the
        scenario, each region in exactly one order and only in that of a UAV that can scan it (``V_ij > 0``);
        ``regions`` (when present) lists every region of the scenario once, each with the ``uav`` whose order
        holds it; the ``sim`` block names only the scenario's UAVs and regions; a UAV's recorded ``airframe`` is
        its scenario's.
        """
        uav_ids = [u.id for u in scenario.uavs]
        known_uavs = set(uav_ids)
        regions = {r.id: r for r in scenario.regions}
        _check_ids(self.uavs, "uavs", uav_ids, "UAV", source)
        first: dict[str, str] = {}
        for i, entry in enumerate(self.uavs):
            airframe = getattr(scenario.uavs[i], "airframe", "multirotor")
            if entry.airframe is not None and entry.airframe != airframe:
                raise PlanFileError(source, f"uavs[{i}].airframe", f"{short(entry.airframe)}, where the scenario's "
                                                                   f"{entry.id} is a {airframe.replace('_', ' ')}")
            for k, rid in enumerate(entry.order):
                where = f"uavs[{i}].order[{k}]"
                if rid not in regions:
                    raise PlanFileError(source, where, f"{short(rid)} is not a region of the scenario")
                if rid in first:
                    raise PlanFileError(source, where, f"{short(rid)} is listed twice (also at {first[rid]}): every "
                                                       f"region is in exactly one order")
                if not regions[rid].scan_speed.get(entry.id, 0.0) > 0:
                    raise PlanFileError(source, where, f"{entry.id} cannot scan {rid} (no scan speed for it there)")
                first[rid] = where
        missing = [rid for rid in regions if rid not in first]
        if missing:
            raise PlanFileError(source, "uavs", f"region {short(missing[0])} is in no UAV's order: every region is "
                                                f"in exactly one order")
        owners = self.owners()
        if self.regions is not None:
            _check_ids(self.regions, "regions", list(regions), "region", source, ordered=False)
            for k, row in enumerate(self.regions):
                if row.uav is None:
                    continue
                if row.uav not in known_uavs:
                    raise PlanFileError(source, f"regions[{k}].uav", f"{short(row.uav)} is not a UAV of the scenario")
                if row.uav != owners[row.id]:
                    raise PlanFileError(source, f"regions[{k}].uav",
                                        f"{short(row.uav)} does not fly {row.id} ({owners[row.id]}'s order holds it)")
        if self.sim is not None:
            _check_ids(self.sim.uavs, "sim.uavs", uav_ids, "UAV", source, complete=False)
            for i, flight in enumerate(self.sim.uavs):
                for k, visit in enumerate(flight.regions):
                    if visit.id not in regions:
                        raise PlanFileError(source, f"sim.uavs[{i}].regions[{k}].id",
                                            f"{short(visit.id)} is not a region of the scenario")
            for rid in (*self.sim.coverage, *self.sim.under_covered):
                if rid not in regions:
                    field = "sim.coverage" if rid in self.sim.coverage else "sim.under_covered"
                    raise PlanFileError(source, field, f"{short(rid)} is not a region of the scenario")


def _check_ids(parts: Sequence, where: str, expected: Sequence[str], kind: str, source, *, ordered: bool = True,
               complete: bool = True) -> None:
    """Refuse parts (with an ``id``) at ``where`` that are not ``expected`` once each (in its order when
    ``ordered``; all of them when ``complete``), naming the first part that is not."""
    known, seen = set(expected), {}
    for k, part in enumerate(parts):
        field = f"{where}[{k}].id"
        if part.id not in known:
            raise PlanFileError(source, field, f"{short(part.id)} is not a {kind} of the scenario (its {kind}s: "
                                               f"{short(', '.join(expected), 120)})")
        if part.id in seen:
            raise PlanFileError(source, field, f"{short(part.id)} is listed twice (also at {where}[{seen[part.id]}])")
        seen[part.id] = k
    if complete:
        missing = [name for name in expected if name not in seen]
        if missing:
            raise PlanFileError(source, where, f"the scenario's {kind} {short(missing[0])} is missing")
        if ordered:
            for k, (part, name) in enumerate(zip(parts, expected)):
                if part.id != name:
                    raise PlanFileError(source, f"{where}[{k}].id", f"{short(part.id)}, where the scenario has "
                                                                    f"{short(name)} (its order: "
                                                                    f"{short(', '.join(expected), 120)})")


def as_plan_file(plan: PlanFile | Mapping, *, source: str | Path = "plan.json") -> PlanFile:
    """``plan`` typed: a :class:`PlanFile` as it is, a ``plan.json`` document through
    :meth:`PlanFile.from_document` (for callers still on the dict API)."""
    return plan if isinstance(plan, PlanFile) else PlanFile.from_document(plan, source=source)


def plan_document(scenario: Scenario, plan: Plan, *, costs: str = "paper", objective: str = "scanned",
                  rounds: dict | None = None) -> dict:
    """The document of :meth:`PlanFile.of_plan`."""
    return PlanFile.of_plan(scenario, plan, costs=costs, objective=objective, rounds=rounds).document()


def add_missions(document: dict, scenario: Scenario, missions, *, patterns: dict[str, int] | None = None) -> dict:
    """Augment a ``plan.json`` document in place with the flown missions (:meth:`PlanFile.with_missions`).
    Returns ``document``."""
    document.update(PlanFile.from_document(document).with_missions(scenario, missions, patterns=patterns).document())
    return document


def sim_document(result, *, objective: str = "scanned") -> dict:
    """The ``plan.json`` ``"sim"`` fields of a :class:`sim.run.SimResult` (:meth:`PlanSim.of`): makespan (in the
    sense of ``objective``: the last sweep, or with ``landed`` the last disarm), per-UAV events, coverage per
    region and the regions below :data:`sim.COVERAGE_MIN`."""
    return PlanSim.of(result, objective=objective).document()

def write_plan_json(path: Path, document: Mapping | PlanFile) -> None:
    """Write ``document`` (or a :class:`PlanFile`'s) as ``plan.json`` (one-space indented JSON, a final newline)."""
    if isinstance(document, PlanFile):
        document = document.document()
    path.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
