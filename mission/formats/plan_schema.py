"""``plan.json``'s JSON schema (:data:`PLAN_SCHEMA`: types, ranges, no negative time, every field the tool
writes) and the reading of the raw document against it (:func:`read_plan_json`), one line naming the file and
the field for what does not fit; :mod:`mission.formats.plan_file` builds the typed document on it."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema

from mission.errors import PlanFileError
from mission.formats.plan_wind import SOURCES as WIND_SOURCES
from mission.inputs.files import DuplicateKey, NotANumber, json_document, read_text
from mission.model.choices import COST_MODELS, FIRMWARE, OBJECTIVES
from mission.model.limits import MAX_COORDINATE, MAX_ID_LENGTH, MAX_SWEEP_ANGLE, short
from sim.wing import AIRFRAMES

PLAN_ANGLE_RANGE = (-int(MAX_SWEEP_ANGLE), int(MAX_SWEEP_ANGLE))  # ints: messages say [-360, 360]
_ID = {"type": "string", "minLength": 1, "maxLength": MAX_ID_LENGTH}
#: a sortie's name, ``id#k`` for a region flown in several sorties
_PART_ID = {"type": "string", "minLength": 1, "maxLength": MAX_ID_LENGTH + 8}
_NUMBER = {"type": "number"}
_POSITIVE = {"type": "number", "exclusiveMinimum": 0}
#: a time, s (from a UAV's first take-off command, or a duration): never negative
_TIME = {"type": "number", "minimum": 0}
_TIME_OR_NULL = {"type": ["number", "null"], "minimum": 0}
_LENGTH = {"type": "number", "minimum": 0}
_COUNT = {"type": "integer", "minimum": 0}
#: a local position, m east and north of the origin
_POINT = {"type": "array", "items": {"type": "number", "minimum": -MAX_COORDINATE, "maximum": MAX_COORDINATE},
          "minItems": 2, "maxItems": 2}
_FRACTION = {"type": "number", "minimum": 0, "maximum": 1}
#: a UAV's camera survey (mission.model.camera.SurveyGeometry.document)
_SURVEY = {"type": "object",
           "required": ["gsd_cm", "altitude_m", "line_spacing_m", "trigger_distance_m", "speed_cap_ms"],
           "properties": {"gsd_cm": _POSITIVE, "altitude_m": _POSITIVE, "line_spacing_m": _POSITIVE,
                          "trigger_distance_m": _POSITIVE, "speed_cap_ms": {"anyOf": [_POSITIVE, {"type": "null"}]},
                          "footprint_m": {"type": "array", "items": _POSITIVE, "minItems": 2, "maxItems": 2},
                          "overlap": {"type": "array", "items": {"type": "number", "minimum": 0, "exclusiveMaximum": 1},
                                      "minItems": 2, "maxItems": 2}}}
#: the ``sim`` block (:class:`PlanSim`): times s (null: never reached), distances m, coverage 0..1
_SIM = {"type": "object",
        "required": ["makespan_s", "uavs", "coverage", "coverage_min", "under_covered"],
        "properties": {
            "makespan_s": _TIME_OR_NULL,
            "uavs": {"type": "array", "items": {
                "type": "object", "required": ["id", "takeoff_s", "finish_s", "landed_s", "distance_m", "regions"],
                "properties": {
                    "id": _ID, "takeoff_s": _TIME_OR_NULL, "finish_s": _TIME_OR_NULL, "landed_s": _TIME_OR_NULL,
                    "distance_m": _LENGTH,
                    "regions": {"type": "array", "items": {
                        "type": "object", "required": ["id", "enter_s", "leave_s"],
                        "properties": {"id": _ID, "enter_s": _TIME_OR_NULL, "leave_s": _TIME_OR_NULL}}},
                    "sorties": {"type": "array", "items": {
                        "type": "object", "required": ["takeoff_s", "landed_s", "flight_s", "reserve_s"],
                        "properties": {"takeoff_s": _TIME_OR_NULL, "landed_s": _TIME_OR_NULL,
                                       "flight_s": _TIME_OR_NULL, "reserve_s": {"type": ["number", "null"]}}}}}}},
            "coverage": {"type": "object", "additionalProperties": _FRACTION},
            "coverage_min": _FRACTION,
            "under_covered": {"type": "array", "items": _ID},
            "below_reserve": {"type": "array", "items": {"type": "string", "maxLength": 2 * MAX_ID_LENGTH + 16}}}}
_FROM = {"type": "number", "minimum": 0, "maximum": 360}
#: the ``wind`` block (:class:`mission.formats.plan_wind.PlanWind`): speeds m/s, directions it blows from, degrees
_WIND = {"type": "object", "required": ["source", "layers", "uavs"],
         "properties": {
             "source": {"enum": list(WIND_SOURCES)},
             "layers": {"type": "array", "minItems": 1, "items": {
                 "type": "object", "required": ["speed", "from"],
                 "properties": {"speed": _LENGTH, "from": _FROM, "up_to": _POSITIVE}}},
             "uavs": {"type": "array", "items": {
                 "type": "object", "required": ["uav", "speed", "from"],
                 "properties": {"uav": _ID, "speed": _LENGTH, "from": _FROM, "calm_finish_s": _TIME,
                                "difference_s": _NUMBER, "difference_pct": _NUMBER}}},
             "calm_makespan_s": _TIME, "difference_s": _NUMBER, "difference_pct": _NUMBER}}
#: every field of plan.json the tool writes; the planner's extras (``best``, ``milp``) are kept as they are, but
#: no number anywhere may be non-finite (:func:`read_plan_json`)
PLAN_SCHEMA = {
    "type": "object",
    "required": ["uavs"],
    "properties": {
        "scenario": {"type": "string"},
        "planner": {"type": "string", "maxLength": 64},
        "seed": {"type": "integer", "minimum": 0},
        "runtime_s": _TIME,
        "costs": {"enum": list(COST_MODELS)},
        "objective": {"enum": list(OBJECTIVES)},
        "cost_rounds": {"type": "object", "required": ["rounds", "chosen_round", "predicted_s", "flown_s"],
                        "properties": {"rounds": {"type": "integer", "minimum": 1},
                                       "chosen_round": {"type": "integer", "minimum": 1},
                                       "predicted_s": {"type": "array", "items": _TIME},
                                       "flown_s": {"type": "array", "items": _TIME},
                                       "refined_directions": {"type": "integer", "minimum": 0, "maximum": 2},
                                       "candidate_directions": {"type": "integer", "minimum": 1,
                                                                "maximum": 1000},
                                       "flying_orders": {"type": "integer", "minimum": 1, "maximum": 64}}},
        "makespan_s": _TIME,
        "status": {"type": "string", "maxLength": 64},
        "scenario_file": {"type": "string", "minLength": 1, "maxLength": 4096},
        "uavs": {"type": "array", "items": {
            "type": "object", "required": ["id", "order"],
            "properties": {"id": _ID, "order": {"type": "array", "items": _ID}, "finish_s": _TIME,
                           "airframe": {"enum": [a for a in AIRFRAMES if a != "multirotor"]}, "waypoints": _COUNT,
                           "flight_distance_m": _LENGTH, "scan_distance_m": _LENGTH,
                           "survey": _SURVEY, "start_delay_s": _TIME,
                           "sorties": {"type": "array", "items": {
                               "type": "object", "required": ["regions"],
                               "properties": {
                                   "regions": {"type": "array", "items": _PART_ID},
                                   "lines": {"type": "array", "items": {
                                       "type": "array", "minItems": 2, "maxItems": 2,
                                       "items": {"type": "integer", "minimum": 0}}},
                                   "takeoff_s": _TIME, "landed_s": _TIME, "flight_s": _TIME}}}}}},
        "regions": {"type": "array", "items": {
            "type": "object", "required": ["id"],
            "properties": {"id": _ID, "uav": _ID,
                           "sweep_angle_deg": {"type": "number", "minimum": PLAN_ANGLE_RANGE[0],
                                               "maximum": PLAN_ANGLE_RANGE[1]},
                           "turns": _COUNT, "sweep_length_m": _LENGTH, "entry": _POINT, "exit": _POINT,
                           "pattern": {"type": "integer", "minimum": 0, "maximum": 64}}}},
        "sim": _SIM,
        "terrain": {"type": "object",
                    "required": ["dem", "follow", "tolerance_m", "clearance_m", "base_amsl_m", "frame", "heights"],
                    "properties": {
                        "dem": {"type": "string"}, "follow": {"type": "boolean"}, "tolerance_m": _LENGTH,
                        "clearance_m": _LENGTH, "base_amsl_m": {"type": "number"},
                        "frame": {"enum": ["amsl", "terrain"]},
                        "heights": {"type": "array", "items": {
                            "type": "object", "required": ["uav"],
                            "properties": {"uav": _ID, "scan_min_m": {"type": "number"},
                                           "scan_max_m": {"type": "number"}, "transit_min_m": {"type": "number"},
                                           "transit_at": _POINT, "flown_min_m": {"type": "number"},
                                           "flown_t_s": _TIME, "flown_at": _POINT}}}}},
        "wind": _WIND,
        "airspace": {"type": "object", "required": ["zones", "cuts"], "properties": {
            "zones": {"type": "array", "items": _ID},
            "cuts": {"type": "array", "items": {
                "type": "object", "required": ["region", "zone", "area_m2"],
                "properties": {"region": _ID, "zone": _ID, "area_m2": _LENGTH}}},
            "clearance": {"type": "array", "items": {
                "type": "object", "required": ["uav", "zone", "distance_m", "t_s"],
                "properties": {"uav": _ID, "zone": _ID, "distance_m": {"type": "number"}, "t_s": _TIME}}},
            "closest_approach": {"type": "object", "required": ["uavs", "t_s", "horizontal_m", "vertical_m"],
                                 "properties": {"uavs": {"type": "array", "items": _ID, "minItems": 2,
                                                         "maxItems": 2},
                                                "t_s": _TIME, "horizontal_m": _LENGTH, "vertical_m": _LENGTH}}}},
        "mission_files": {"type": "object", "required": ["firmware", "dji"],
                          "properties": {"firmware": {"enum": sorted(FIRMWARE)}, "dji": {"type": "boolean"}}},
    },
}
_VALIDATOR = jsonschema.Draft202012Validator(PLAN_SCHEMA)


def read_plan_json(path: Path) -> dict:
    """The document of a saved ``plan.json``, checked against :data:`PLAN_SCHEMA`, with no non-finite number
    (``NaN``, ``Infinity``, ``1e400``, nor a whole number of more than :data:`~mission.inputs.files.MAX_DIGITS`
    digits) anywhere in it. The checks against its scenario are :meth:`PlanFile.check_scenario`."""
    text = read_text(path)
    try:
        document = json_document(text)
    except DuplicateKey as exc:
        raise PlanFileError(path, "", f"malformed JSON: {exc}") from None
    except json.JSONDecodeError as exc:
        raise PlanFileError(path, f"line {exc.lineno}", f"malformed JSON: {exc.msg}") from None
    except RecursionError:
        raise PlanFileError(path, "", "malformed JSON: nested too deeply") from None
    if not isinstance(document, dict):
        raise PlanFileError(path, "", "expected a plan.json object")
    where = _non_finite(document, ())
    if where is not None:
        parts, value = where
        raise PlanFileError(path, _field(parts) or "plan", f"expected a finite number, got {value}")
    error = jsonschema.exceptions.best_match(_VALIDATOR.iter_errors(document))
    if error is not None:
        parts = list(error.absolute_path)
        if error.validator == "required":
            parts.append(next(name for name in error.validator_value if name not in error.instance))
        raise PlanFileError(path, _field(parts) or "plan", _message(error))
    return document


def _non_finite(value, parts: tuple) -> tuple[tuple, str] | None:
    """The path to the first number no float holds (read as :class:`~mission.inputs.files.NotANumber`) in
    ``value``, and how it is described."""
    stack = [(value, parts)]
    while stack:
        value, parts = stack.pop()
        if isinstance(value, NotANumber):
            return parts, str(value)
        if isinstance(value, dict):
            stack.extend((item, (*parts, key)) for key, item in reversed(list(value.items())))
        elif isinstance(value, list):
            stack.extend((item, (*parts, k)) for k, item in reversed(list(enumerate(value))))
    return None


def _field(parts) -> str:
    out = ""
    for part in parts:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            name = part if len(part) <= MAX_ID_LENGTH else short(part)
            out += f".{name}" if out else name
    return out


def _message(error) -> str:
    value = error.instance
    got = (str(value) if isinstance(value, NotANumber)
           else "nothing" if value is None else type(value).__name__)
    if error.validator == "type":
        kinds = error.validator_value if isinstance(error.validator_value, list) else [error.validator_value]
        kind = " or ".join(kinds)
        return f"expected {'an' if kind[0] in 'aeiou' else 'a'} {kind}, got {got}"
    if error.validator == "required":
        return "missing"
    if error.validator in ("minimum", "maximum"):
        low, high = error.schema.get("minimum"), error.schema.get("maximum")
        if high is None:
            return f"{value:g} out of range (must be >= {low})"
        return f"{value:g} out of range [{low}, {high}]"
    if error.validator in ("exclusiveMinimum", "exclusiveMaximum"):
        sign = ">" if error.validator == "exclusiveMinimum" else "<"
        return f"{value:g} out of range (must be {sign} {error.validator_value})"
    if error.validator in ("minItems", "maxItems"):
        low, high = error.schema.get("minItems"), error.schema.get("maxItems")
        wanted = f"{low}" if low == high else f"{low} to {high}" if high is not None else f"at least {low}"
        return f"expected {wanted} items, got {len(value)}"
    if error.validator == "enum":
        return f"expected one of {', '.join(map(str, error.validator_value))}, got {short(value)}"
    if error.validator == "minLength":
        return "must not be empty"
    if error.validator == "maxLength":
        return f"longer than {error.validator_value} characters"
    return f"invalid ({error.validator})"
