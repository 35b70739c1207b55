"""``plan.json``'s ``wind`` block (:class:`PlanWind`): the wind a plan's simulation was flown in (its layers as
given, and where they came from), per UAV the wind at its altitude and, once simulated, its finish in calm air and
what the wind costs (or saves) against it, typed as the rest of :class:`mission.formats.plan_file.PlanFile`.

The block is present only with a wind; the calm-air flight is the same missions flown with no wind
(:meth:`mission.model.scenario.Scenario.in_calm_air`), so the difference is the wind's alone."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from mission.formats.document import DocumentPart, items_of, optional_field, part_of, required_field
from mission.model.wind import Wind

#: where a block's wind came from: the scenario's ``wind:``, its deprecated ``sim.wind``, or ``simulate --wind``
SOURCES = ("scenario", "sim.wind", "--wind")


@dataclass(frozen=True, kw_only=True)
class WindLayerRecord(DocumentPart):
    """One layer of ``wind.layers``, lowest first: ``speed`` m/s, blowing ``from`` degrees clockwise from north,
    up to ``up_to`` m above the base (absent for the top layer, which reaches every height)."""

    speed: float = required_field()
    from_deg: float = required_field(key="from")
    up_to: float | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class UAVWind(DocumentPart):
    """One UAV's entry of ``wind.uavs``: the wind at its altitude (``speed`` m/s, ``from`` degrees) and, once
    simulated and for a UAV that flies, its simulated finish in calm air (``calm_finish_s``, in the sense of the
    plan's objective) and the wind's cost against it (``difference_s``: finish in wind minus in calm air,
    negative where the wind saves time; ``difference_pct`` of the calm finish)."""

    uav: str = required_field()
    speed: float = required_field()
    from_deg: float = required_field(key="from")
    calm_finish_s: float | None = optional_field()
    difference_s: float | None = optional_field()
    difference_pct: float | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class PlanWind(DocumentPart):
    """``wind``: its ``source`` (:data:`SOURCES`), its ``layers`` (:class:`WindLayerRecord`), every UAV's wind
    (:class:`UAVWind`, scenario order) and, once simulated, the fleet's makespan in calm air and the wind's cost
    against it (``difference_s``, ``difference_pct``)."""

    source: str = required_field()
    layers: tuple[WindLayerRecord, ...] = required_field(items_of(part_of(WindLayerRecord)))
    uavs: tuple[UAVWind, ...] = required_field(items_of(part_of(UAVWind)))
    calm_makespan_s: float | None = optional_field()
    difference_s: float | None = optional_field()
    difference_pct: float | None = optional_field()

    @classmethod
    def of(cls, scenario, simulated=None, calm_simulated=None, *, objective: str = "scanned",
           delays: Mapping[str, float] | None = None, source: str | None = None) -> PlanWind | None:
        """The block of ``scenario``'s wind (None without one): its layers, each UAV's wind at its altitude (the
        wind its airframe was flown with in ``simulated``, a :class:`sim.run.SimResult`) and, with the same
        missions flown in calm air (``calm_simulated``), the finishes there and the differences, in the sense of
        ``objective`` (the makespans on the fleet's clock: each UAV ``delays[uav]`` s after the first).
        ``source`` defaults to ``sim.wind`` for a wind read from it, else ``scenario``."""
        wind: Wind | None = getattr(scenario, "wind", None)
        if wind is None:
            return None
        source = source or ("sim.wind" if wind.from_sim else "scenario")
        if source not in SOURCES:
            raise ValueError(f"source: expected one of {', '.join(SOURCES)}, got {source!r}")
        layers = tuple(WindLayerRecord(speed=_round(layer.speed), from_deg=_degrees(layer.from_deg),
                                       up_to=None if math.isinf(layer.up_to) else _round(layer.up_to))
                       for layer in wind.layers)
        flights = {f.uav: f for f in simulated.flights} if simulated is not None else {}
        calm = {f.uav: f for f in calm_simulated.flights} if calm_simulated is not None else {}
        airframes = getattr(simulated, "airframes", None) or {}
        uavs = []
        for uav in scenario.uavs:
            vector = airframes[uav.id].wind if uav.id in airframes else wind.at(uav.altitude)
            speed, source_deg = _speed_from(vector)
            entry = UAVWind(uav=uav.id, speed=speed, from_deg=source_deg)
            flight, still = flights.get(uav.id), calm.get(uav.id)
            if flight is not None and still is not None and flight.regions:
                finish, calm_finish = _finish(flight, objective), _finish(still, objective)
                entry = UAVWind(uav=uav.id, speed=speed, from_deg=source_deg, calm_finish_s=_seconds(calm_finish),
                                **_difference(finish, calm_finish))
            uavs.append(entry)
        block = cls(source=source, layers=layers, uavs=tuple(uavs))
        if simulated is None or calm_simulated is None:
            return block
        makespan, calm_makespan = (_makespan(r, objective, delays or {}) for r in (simulated, calm_simulated))
        return cls(source=source, layers=layers, uavs=tuple(uavs), calm_makespan_s=_seconds(calm_makespan),
                   **_difference(makespan, calm_makespan))

    def uav(self, uav_id: str) -> UAVWind | None:
        """The entry of ``uav_id``, or None."""
        return next((u for u in self.uavs if u.uav == uav_id), None)

    @property
    def steady(self) -> bool:
        """One layer: the same wind at every height."""
        return len(self.layers) == 1


def _speed_from(vector) -> tuple[float, float]:
    """The speed m/s and the direction it blows from (degrees clockwise from north) of a wind whose air moves
    ``vector`` (east, north) m/s."""
    east, north = (float(v) for v in vector)
    speed = math.hypot(east, north)
    return _round(speed), _degrees(math.degrees(math.atan2(-east, -north)) if speed > 0 else 0.0)


def _finish(flight, objective: str) -> float:
    return float(flight.landed_s if objective == "landed" else flight.finish_s)


def _makespan(result, objective: str, delays: Mapping[str, float]) -> float:
    """The simulated makespan as ``plan.json``'s ``sim`` block counts it (:meth:`PlanSim.of`)."""
    makespan = result.makespan_for(objective)
    if delays:
        makespan = max((delays.get(f.uav, 0.0) + _finish(f, objective) for f in result.flights if f.regions),
                       default=makespan)
    return float(makespan)


def _difference(in_wind: float, calm: float) -> dict:
    """``difference_s`` (in wind minus calm air) and ``difference_pct`` (of calm air), None where unknown."""
    if not (math.isfinite(in_wind) and math.isfinite(calm)):
        return {"difference_s": None, "difference_pct": None}
    seconds = in_wind - calm
    return {"difference_s": round(seconds, 3), "difference_pct": round(100.0 * seconds / calm, 2) if calm > 0
            else None}


def _seconds(value: float) -> float | None:
    return round(float(value), 3) if math.isfinite(value) else None


def _round(value: float) -> float:
    return round(float(value), 3)


def _degrees(value: float) -> float:
    """Degrees in [0, 360), rounded (360 after rounding is 0)."""
    value = round(float(value) % 360.0, 3)
    return 0.0 if value >= 360.0 else value


def wind_words(layers) -> str:
    """The wind in words, e.g. ``8 m/s from 250 deg (at every height)`` or ``6 m/s from 240 deg up to 60 m,
    8 m/s from 250 deg above``, from the layers (:class:`WindLayerRecord` or :class:`mission.model.wind.WindLayer`)."""
    layers = list(layers)
    if all(layer.speed == 0 for layer in layers):
        return "calm (0 m/s)"
    if len(layers) == 1:
        return f"{layer_words(layers[0])} (at every height)"
    parts = [f"{layer_words(layer)} up to {layer.up_to:g} m" for layer in layers[:-1]]
    return ", ".join([*parts, f"{layer_words(layers[-1])} above"])


def layer_words(layer) -> str:
    """One layer's (or a UAV's) wind in words: ``8 m/s from 250 deg``, or ``calm (0 m/s)``."""
    if layer.speed == 0:
        return "calm (0 m/s)"
    return f"{layer.speed:.3g} m/s from {layer.from_deg:.0f} deg"
