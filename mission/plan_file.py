"""Reading a saved ``plan.json``: a bounded regular file, strict JSON, the fields ``export`` and ``simulate`` use.

Errors are :class:`MissionError` of one line naming the file and the field, e.g.
``out/x/plan.json: regions[2].sweep_angle_deg: expected a number, got str``.
"""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema

from mission.errors import MissionError
from mission.limits import MAX_ID_LENGTH, read_text, short

PLAN_ANGLE_RANGE = (-360, 360)
_ID = {"type": "string", "minLength": 1, "maxLength": MAX_ID_LENGTH}
_NUMBER = {"type": "number"}
#: the fields of plan.json that export and simulate read (others are kept as they are)
PLAN_SCHEMA = {
    "type": "object",
    "required": ["uavs"],
    "properties": {
        "scenario": {"type": "string"},
        "planner": {"type": "string", "maxLength": 64},
        "seed": {"type": "integer"},
        "runtime_s": _NUMBER,
        "makespan_s": _NUMBER,
        "status": {"type": "string", "maxLength": 64},
        "scenario_file": {"type": "string", "minLength": 1, "maxLength": 4096},
        "uavs": {"type": "array", "items": {
            "type": "object", "required": ["id", "order"],
            "properties": {"id": _ID, "order": {"type": "array", "items": _ID}, "finish_s": _NUMBER}}},
        "regions": {"type": "array", "items": {
            "type": "object", "required": ["id"],
            "properties": {"id": _ID, "sweep_angle_deg": {"type": "number", "minimum": PLAN_ANGLE_RANGE[0],
                                                    "maximum": PLAN_ANGLE_RANGE[1]}}}},
    },
}
_VALIDATOR = jsonschema.Draft202012Validator(PLAN_SCHEMA)


class _NotANumber(str):
    """What ``NaN`` and ``Infinity`` parse to, so the schema refuses them as "not a number" naming the field."""


def read_plan_json(path: Path) -> dict:
    """The document of a saved ``plan.json``, checked against :data:`PLAN_SCHEMA`."""
    text = read_text(path)
    try:
        document = json.loads(text, parse_constant=_NotANumber)
    except json.JSONDecodeError as exc:
        raise MissionError(f"{path}: line {exc.lineno}: malformed JSON: {exc.msg}") from None
    except RecursionError:
        raise MissionError(f"{path}: malformed JSON: nested too deeply") from None
    if not isinstance(document, dict):
        raise MissionError(f"{path}: expected a plan.json object")
    error = jsonschema.exceptions.best_match(_VALIDATOR.iter_errors(document))
    if error is not None:
        raise MissionError(f"{path}: {_field(error.absolute_path) or 'plan'}: {_message(error)}")
    return document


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
    got = ("a non-finite number" if isinstance(value, _NotANumber)
           else "nothing" if value is None else type(value).__name__)
    if error.validator == "type":
        kind = error.validator_value
        return f"expected {'an' if kind[0] in 'aeiou' else 'a'} {kind}, got {got}"
    if error.validator == "required":
        return short(error.message, 120)
    if error.validator in ("minimum", "maximum"):
        return f"{value:g} out of range [{PLAN_ANGLE_RANGE[0]}, {PLAN_ANGLE_RANGE[1]}]"
    if error.validator == "minLength":
        return "must not be empty"
    if error.validator == "maxLength":
        return f"longer than {error.validator_value} characters"
    return f"invalid ({error.validator})"
