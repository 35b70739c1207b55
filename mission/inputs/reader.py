"""The shared reader of scenario documents (YAML, GeoJSON and KML properties): typed access that raises
:class:`~mission.errors.ScenarioError` naming ``file: field``, and the parsers every input format shares
(polygons with holes, per-UAV scan speeds, simulator parameters)."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path

import shapely
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from mission.errors import ScenarioError
from mission.inputs.files import NotANumber
from mission.model.limits import (
    MAX_ALTITUDE,
    MAX_AREA,
    MAX_COORDINATE,
    MAX_ID_LENGTH,
    MAX_SIM_VALUE,
    MAX_SPEED,
    MAX_VERTICES,
    MIN_ACCEL,
    MIN_JERK,
    MIN_SPEED,
    has_control,
    short,
)
from mission.model.scenario import UAV

_EXPONENT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


class Reader:
    """Typed access to a parsed document that raises ScenarioError naming ``file: field``."""

    def __init__(self, path: Path | str):
        self.path = str(path)

    def fail(self, where: str, message: str) -> ScenarioError:
        return ScenarioError(self.path, where, message)

    def mapping(self, value, where: str, allowed: set[str], required: tuple[str, ...] = ()) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(where, f"expected a mapping, got {kind(value)}")
        for key in value:
            if key not in allowed:
                name = short(key) if not isinstance(key, str) or len(key) > MAX_ID_LENGTH else key
                raise self.fail(f"{where}.{name}" if where else name,
                                f"unknown field (expected one of: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                raise self.fail(f"{where}.{key}" if where else key, "missing")
        return value

    def number(self, value, where: str, *, positive: bool = False, minimum: float | None = None,
               maximum: float | None = None) -> float:
        if isinstance(value, str) and _EXPONENT.fullmatch(value):
            value = float(value)  # YAML 1.2 reads 1e5 as a number, PyYAML's YAML 1.1 as text
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"expected a number, got {kind(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(where, f"must be finite, got {value}")
        if positive and value <= 0:
            raise self.fail(where, f"must be > 0, got {value:g}")
        if minimum is not None and value < minimum:
            raise self.fail(where, f"must be >= {minimum:g}, got {value:g}")
        if maximum is not None and value > maximum:
            raise self.fail(where, f"must be <= {maximum:g}, got {value:g}")
        return value

    def point(self, value, where: str, *, bound: float = MAX_COORDINATE) -> tuple[float, float]:
        """``[x, y]`` with ``|x|, |y| <= bound`` (local metres unless stated)."""
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.fail(where, f"expected [x, y], got {short(value)}")
        return (self.number(value[0], f"{where}[0]", minimum=-bound, maximum=bound),
                self.number(value[1], f"{where}[1]", minimum=-bound, maximum=bound))

    def identifier(self, value, where: str) -> str:
        """A name of at most :data:`MAX_ID_LENGTH` characters without control characters."""
        if isinstance(value, bool) or not isinstance(value, (str, int)) or str(value).strip() == "":
            raise self.fail(where, f"expected a non-empty name, got {short(value)}")
        text = str(value)
        if len(text) > MAX_ID_LENGTH:
            raise self.fail(where, f"longer than {MAX_ID_LENGTH} characters: {short(text)}")
        if has_control(text):
            raise self.fail(where, f"contains a control character: {short(text)}")
        return text

    def items(self, value, where: str) -> list:
        if not isinstance(value, list) or not value:
            raise self.fail(where, "expected a non-empty list")
        return value


def kind(value) -> str:
    """How a wrong value is named in a message: ``nothing`` for None, a JSON number no float holds as it is
    described (:class:`~mission.inputs.files.NotANumber`), else its type's name."""
    return "nothing" if value is None else str(value) if isinstance(value, NotANumber) else type(value).__name__


def parse_sim(reader: Reader, value, where: str) -> dict[str, object]:
    """Simulator parameters ``{field: value}`` of :class:`sim.airframe.Airframe` (``wind`` is ``[east, north]``)."""
    from sim.airframe import AIRFRAME_FIELDS, Airframe

    item = reader.mapping(value, where, set(AIRFRAME_FIELDS))
    values = {}
    for key, raw in item.items():
        name = f"{where}.{key}" if where else key
        if key == "wind":
            values[key] = reader.point(raw, name, bound=MAX_SPEED)
        else:
            values[key] = reader.number(raw, name, minimum=_SIM_MINIMUM.get(key),
                                        maximum=_SIM_MAXIMUM.get(key, MAX_SIM_VALUE))
    try:
        Airframe(**values)
    except ValueError as exc:
        named = next((k for k in values if str(exc).startswith(k)), None)
        raise reader.fail((f"{where}.{named}" if where else named) if named else (where or "sim"), str(exc)) from None
    return values


#: the slowest rates the simulator is given: below them one climb or one speed-up takes days of flight
_SIM_MINIMUM = {"climb_rate": MIN_SPEED, "descent_rate": MIN_SPEED, "rtl_speed": MIN_SPEED, "land_speed": MIN_SPEED,
                "accel": MIN_ACCEL, "vertical_accel": MIN_ACCEL, "jerk": MIN_JERK, "vertical_jerk": MIN_JERK}
_SIM_MAXIMUM = {"climb_rate": MAX_SPEED, "descent_rate": MAX_SPEED, "rtl_speed": MAX_SPEED, "land_speed": MAX_SPEED,
                "rtl_alt": MAX_ALTITUDE, "land_alt_low": MAX_ALTITUDE}


def parse_sim_options(values: Mapping, source: str) -> dict[str, object]:
    """:func:`parse_sim` for parameters given outside a scenario (``source`` names them, e.g. ``--sim``)."""
    return parse_sim(Reader(source), values, "")


def parse_polygon(reader: Reader, value, where: str) -> Polygon:
    """A valid polygon of positive area from ``[[x, y], ...]`` (closing vertex optional)."""
    if not isinstance(value, list) or len(value) < 3:
        raise reader.fail(where, "expected a list of at least 3 [x, y] vertices")
    if len(value) > MAX_VERTICES:
        raise reader.fail(where, f"{len(value)} vertices: at most {MAX_VERTICES} per region")
    points = [reader.point(p, f"{where}[{k}]") for k, p in enumerate(value)]
    polygon = Polygon(points)
    xmin, ymin, xmax, ymax = polygon.bounds
    if polygon.convex_hull.area <= 1e-9 * max(xmax - xmin, ymax - ymin) ** 2:  # collinear up to rounding
        raise reader.fail(where, "polygon has zero area (its vertices are collinear)")
    if not polygon.is_valid:
        reason = explain_validity(polygon)
        if "Self-intersection" in reason or "Ring Self-intersection" in reason:
            raise reader.fail(where, f"polygon is self-intersecting ({reason})")
        raise reader.fail(where, f"invalid polygon ({reason})")
    if polygon.area > MAX_AREA:
        raise reader.fail(where, f"area {polygon.area:.4g} m^2: at most {MAX_AREA:g} m^2 per region")
    return shapely.normalize(polygon)


def with_holes(reader: Reader, polygon: Polygon, value, where: str, first_index: int = 0) -> Polygon:
    """``polygon`` with the no-scan islands ``[[[x, y], ...], ...]`` cut out; each hole must lie inside it and
    the holes must not overlap. Errors name hole ``k`` as ``where[k + first_index]``."""
    if not isinstance(value, list):
        raise reader.fail(where, "expected a list of polygons [[[x, y], ...], ...]")
    vertices = len(polygon.exterior.coords) + sum(len(h) if isinstance(h, list) else 0 for h in value)
    if vertices > MAX_VERTICES:
        raise reader.fail(where, f"{vertices} vertices with the holes: at most {MAX_VERTICES} per region")
    holes = [parse_polygon(reader, h, f"{where}[{k + first_index}]") for k, h in enumerate(value)]
    for k, hole in enumerate(holes):
        if not polygon.contains(hole):
            raise reader.fail(f"{where}[{k + first_index}]", "hole is not inside the region's polygon")
        for m in range(k):
            if hole.intersects(holes[m]):
                name = where.rsplit(".", 1)[-1]
                raise reader.fail(f"{where}[{k + first_index}]", f"hole overlaps {name}[{m + first_index}]")
    result = Polygon(polygon.exterior.coords, [h.exterior.coords for h in holes])
    if not result.is_valid:
        raise reader.fail(where, f"invalid polygon with holes ({explain_validity(result)})")
    if result.area <= 0:
        raise reader.fail(where, "the holes leave no area to scan")
    return shapely.normalize(result)


def parse_speeds(reader: Reader, item: Mapping, where: str, uavs: Mapping[str, UAV],
                 default: Mapping[str, float] | None = None) -> dict[str, float]:
    """A region's ``V_ij`` per UAV id, m/s, from its ``scan_speed`` (m/s per UAV) or ``drag`` (a fraction of each
    UAV's ``max_speed``: per UAV, or one number for the whole fleet); a region giving neither takes ``default``
    (the scenario's ``defaults:``) when there is one. UAVs at 0 cannot scan it and are left out."""
    if "scan_speed" not in item and "drag" not in item and default is not None:
        return dict(default)
    if ("scan_speed" in item) == ("drag" in item):
        hint = "" if default is not None else " (or give the scenario defaults: {drag: 0..1} for every field)"
        raise reader.fail(f"{where}.scan_speed", f"give exactly one of scan_speed (m/s) or drag (0..1){hint}")
    key = "scan_speed" if "scan_speed" in item else "drag"
    table = item[key]
    if key == "drag" and isinstance(table, (int, float, str)) and not isinstance(table, bool):
        table = {uid: table for uid in uavs}  # one drag factor for the whole fleet
    if not isinstance(table, Mapping) or not table:
        raise reader.fail(f"{where}.{key}", "expected a mapping of UAV id to a number")
    speeds = {}
    for uid, value in table.items():
        field_name = f"{where}.{key}.{short(uid) if not isinstance(uid, str) or len(uid) > MAX_ID_LENGTH else uid}"
        uid = str(uid) if isinstance(uid, (str, int)) and not isinstance(uid, bool) else short(uid)
        if uid not in uavs:
            raise reader.fail(field_name, f"unknown UAV id {short(uid)}")
        vmax = uavs[uid].max_speed
        if key == "drag":
            drag = reader.number(value, field_name, minimum=0.0, maximum=1.0)
            speed = drag * vmax
            if 0 < speed < MIN_SPEED:
                raise reader.fail(field_name, f"drag {drag:g} gives a scan speed of {speed:g} m/s: at least "
                                              f"{MIN_SPEED:g} m/s (or 0: cannot scan)")
        else:
            speed = reader.number(value, field_name, minimum=0.0)
            if 0 < speed < MIN_SPEED:
                raise reader.fail(field_name, f"scan_speed {speed:g} m/s: at least {MIN_SPEED:g} m/s (or 0: cannot "
                                              "scan)")
            if speed > vmax:
                raise reader.fail(field_name, f"scan_speed {speed:g} m/s exceeds {uid}'s max_speed {vmax:g} m/s")
        if speed > 0:
            speeds[uid] = speed
    if not speeds:
        raise reader.fail(f"{where}.{key}", "no UAV can scan this region (every speed is 0)")
    return speeds
