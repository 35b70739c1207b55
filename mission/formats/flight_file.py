"""``DIR/flight.json``: what a fleet really flew (``python -m mission fly``), checked against its JSON schema.

Contract (README, "Flying real vehicles"): ``{"uavs": [{"id", "status": "landed" | "out", "finish_s",
"landed_s", "regions_done": [...]}], "coverage": {"R1": 0.998, ...}, "recovered": [{"from", "to", "regions",
"at_s"}]}``, times in s from the first take-off command on the vehicles' own clocks (null where it did not
happen). Additive fields: per UAV ``reason`` (why it is out), ``predicted_s`` and ``simulated_s`` (the plan's finish
times by its ``objective``, also given: the finish for ``scanned``, the landing for ``landed``), ``tlog``,
``sorties`` (for a plan in sorties or a vehicle re-launched, each flown one's ``takeoff_s``, ``landed_s`` and
``flight_s``, the landing null where it did not land), ``banked_line_s`` (a fixed wing or VTOL: the seconds it flew
its sweep lines banked, its camera off the strip), ``fence`` (with no-fly zones: its geofence's ``items``, the fence
``params`` fly changed, ``{name: [before, after]}``, and the ``breaches`` it reported); ``under_covered``,
``coverage_min``, ``complete``,
``scenario``; per entry of ``recovered`` ``relaunched`` (true: its ``to`` had landed and was re-launched for it).

:class:`FlightFile` is the document typed (:class:`FlightUAV`, :class:`FlightSortie`, :class:`Recovery`), with
:meth:`FlightFile.read`, :meth:`FlightFile.write` and :meth:`FlightFile.document` (the same JSON, field for field
in the same order, as :func:`write_flight_json` writes); :func:`flight_document`, :func:`read_flight_json` and
:func:`write_flight_json` are its dict API.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import jsonschema

from mission.formats.document import (
    DocumentPart,
    items_of,
    mapping_of,
    nullable_field,
    optional_field,
    part_of,
    required_field,
)

_TIME = {"type": ["number", "null"]}
SCHEMA = {
    "type": "object",
    "required": ["uavs", "coverage", "recovered"],
    "properties": {
        "uavs": {"type": "array", "items": {
            "type": "object",
            "required": ["id", "status", "finish_s", "landed_s", "regions_done"],
            "properties": {"id": {"type": "string"}, "status": {"enum": ["landed", "out"]},
                           "finish_s": _TIME, "landed_s": _TIME, "predicted_s": _TIME, "simulated_s": _TIME,
                           "regions_done": {"type": "array", "items": {"type": "string"}},
                           "reason": {"type": "string"}, "banked_line_s": {"type": "number", "minimum": 0},
                           "fence": {"type": "object", "required": ["items", "params", "breaches"],
                                     "properties": {"items": {"type": "integer", "minimum": 0},
                                                    "params": {"type": "object"},
                                                    "breaches": {"type": "integer", "minimum": 0}}},
                           "sorties": {"type": "array", "items": {
                               "type": "object", "required": ["takeoff_s", "landed_s", "flight_s"],
                               "properties": {"takeoff_s": _TIME, "landed_s": _TIME, "flight_s": _TIME}}}}}},
        "coverage": {"type": "object", "additionalProperties": {"type": "number", "minimum": 0, "maximum": 1}},
        "recovered": {"type": "array", "items": {
            "type": "object", "required": ["from", "to", "regions", "at_s"],
            "properties": {"from": {"type": "string"}, "to": {"type": "string"},
                           "regions": {"type": "array", "items": {"type": "string"}}, "at_s": _TIME,
                           "relaunched": {"type": "boolean"}}}},
        "under_covered": {"type": "array", "items": {"type": "string"}},
        "complete": {"type": "boolean"},
        "objective": {"enum": ["scanned", "landed"]},
    },
}


def _seconds(value) -> float | None:
    return None if value is None else round(float(value), 3)


def flight_document(scenario: str, uavs: list[dict], coverage: dict[str, float], recovered: list[dict], *,
                    coverage_min: float, objective: str = "scanned") -> dict:
    """The ``flight.json`` document; ``uavs`` entries carry the contract's keys (times s or None)."""
    for entry in uavs:
        for key in ("finish_s", "landed_s", "predicted_s", "simulated_s", "banked_line_s"):
            if key in entry:
                entry[key] = _seconds(entry[key])
        for sortie in entry.get("sorties", []):
            sortie.update({key: _seconds(value) for key, value in sortie.items()})
    under = [rid for rid, value in coverage.items() if value < coverage_min]
    document = {"scenario": scenario, "objective": objective, "uavs": uavs,
                "coverage": {rid: float(int(value * 1e4) / 1e4) for rid, value in coverage.items()},
                "coverage_min": coverage_min, "under_covered": under,
                "recovered": [{**r, "at_s": _seconds(r["at_s"])} for r in recovered],
                "complete": not under}
    jsonschema.validate(document, SCHEMA)
    return document


def write_flight_json(path: Path, document: dict) -> None:
    jsonschema.validate(document, SCHEMA)
    Path(path).write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")


def read_flight_json(path: Path) -> dict:
    document = json.loads(Path(path).read_text(encoding="utf-8"))
    jsonschema.validate(document, SCHEMA)
    return document


def _invalid(source, where: str, message: str) -> jsonschema.ValidationError:
    return jsonschema.ValidationError(f"{source}: {where}: {message}")


class _FlightPart(DocumentPart):
    error = staticmethod(_invalid)


@dataclass(frozen=True, kw_only=True)
class FlightSortie(_FlightPart):
    """One flown sortie of ``uavs[].sorties``: take-off, landing (None where it did not land) and flight time, s."""

    takeoff_s: float | None = required_field()
    landed_s: float | None = required_field()
    flight_s: float | None = required_field()


@dataclass(frozen=True, kw_only=True)
class FlightUAV(_FlightPart):
    """One UAV of ``uavs``: ``landed`` or ``out``, its finish (the last sweep point reached; for a fixed wing or
    VTOL the run-out after its last line, as the plan's finish counts it) and its landing, s (None where it
    did not happen), the regions it finished, the plan's and the simulator's finish times (null without them),
    why it is out, its telemetry log, for a plan in sorties its flown sorties, and for a fixed wing or VTOL the
    seconds it flew its sweep lines banked."""

    id: str = required_field()
    status: str = required_field()
    finish_s: float | None = required_field()
    landed_s: float | None = required_field()
    regions_done: tuple[str, ...] = required_field(items_of())
    predicted_s: float | None = nullable_field()
    simulated_s: float | None = nullable_field()
    reason: str | None = optional_field()
    tlog: str | None = optional_field()
    sorties: tuple[FlightSortie, ...] | None = optional_field(items_of(part_of(FlightSortie)))
    banked_line_s: float | None = optional_field()
    fence: dict | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class Recovery(_FlightPart):
    """One entry of ``recovered``: the regions UAV ``from_uav`` (JSON ``from``) left that ``to`` took over, at
    ``at_s`` s; ``relaunched`` when ``to`` had landed and was re-launched for them."""

    from_uav: str = required_field(key="from")
    to: str = required_field()
    regions: tuple[str, ...] = required_field(items_of())
    at_s: float | None = required_field()
    relaunched: bool | None = optional_field()


@dataclass(frozen=True, kw_only=True)
class FlightFile(_FlightPart):
    """A whole ``flight.json``, typed, its fields in the file's order; the fields the contract calls additive
    are None when the file lacks them. ``predicted_s`` and ``simulated_s`` of a UAV are always written (null
    when None)."""

    scenario: str | None = optional_field()
    objective: str | None = optional_field()
    uavs: tuple[FlightUAV, ...] = required_field(items_of(part_of(FlightUAV)))
    coverage: dict[str, float] = required_field(mapping_of)
    coverage_min: float | None = optional_field()
    under_covered: tuple[str, ...] | None = optional_field(items_of())
    recovered: tuple[Recovery, ...] = required_field(items_of(part_of(Recovery)))
    complete: bool | None = optional_field()

    @classmethod
    def from_document(cls, document: Mapping, *, source: str | Path = "flight.json", where: str = "") -> FlightFile:
        """The typed document, checked against :data:`SCHEMA` first (``jsonschema.ValidationError``)."""
        jsonschema.validate(document, SCHEMA)
        return super().from_document(document, source=source, where=where)

    @classmethod
    def read(cls, path: Path) -> FlightFile:
        """A saved ``flight.json``, checked against :data:`SCHEMA` once (in :meth:`from_document`)."""
        return cls.from_document(json.loads(Path(path).read_text(encoding="utf-8")), source=path)

    def write(self, path: Path) -> None:
        """Write this flight as ``path`` (:func:`write_flight_json`)."""
        write_flight_json(path, self.document())

    def uav(self, uav_id: str) -> FlightUAV | None:
        """The entry of ``uav_id``, or None."""
        return next((u for u in self.uavs if u.id == uav_id), None)


def as_flight_file(flight: FlightFile | Mapping) -> FlightFile:
    """``flight`` typed: a :class:`FlightFile` as it is, a ``flight.json`` document through
    :meth:`FlightFile.from_document`."""
    return flight if isinstance(flight, FlightFile) else FlightFile.from_document(flight)
