"""Scenario files: read and validate a YAML scenario into a :class:`~mission.model.scenario.Scenario`, and
write a scenario back as a document that reads to an equal one.

Every error is a :class:`~mission.errors.ScenarioError` naming the file and the field, e.g.
``farm.yaml: regions[2].scan_speed.U4: unknown UAV id 'U4'``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import yaml
from shapely.geometry import Polygon, box

from mission.inputs.airspace import airspace_document, check_airspace, cut_regions, parse_airspace
from mission.inputs.files import load_yaml, read_text
from mission.inputs.reader import Reader, parse_polygon, parse_sim, parse_speeds, with_holes
from mission.inputs.uavs import parse_uavs
from mission.inputs.wind import check_wind, parse_wind, wind_document
from mission.model.choices import OBJECTIVES
from mission.model.geodesy import Origin
from mission.model.limits import (
    MAX_ALTITUDE,
    MAX_AREA,
    MAX_HOLES,
    MAX_ORIGIN_ALT,
    MAX_REGIONS,
    MAX_SWEEP_ANGLE,
    MAX_SWEEP_LINES,
    MIN_SPEED,
    short,
)
from mission.model.scenario import UAV, Region, Scenario

SCENARIO_KEYS = {"name", "base", "uavs", "regions", "origin", "regions_geojson", "sim", "objective", "survey",
                 "regions_kml", "defaults", "no_fly", "airspace", "terrain", "wind"}
#: what ``defaults:`` may give every region that gives none of its own
DEFAULTS_KEYS = {"scan_speed", "drag"}
REGION_KEYS = {"id", "polygon", "holes", "center", "area", "scan_speed", "drag", "sweep_angle", "crosshatch"}
ORIGIN_KEYS = {"lat", "lon", "alt"}


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    path = Path(path)
    return parse_scenario(load_yaml(read_text(path), str(path)), path)


def parse_scenario(document, path: str | Path = "<scenario>") -> Scenario:
    """Validate an already parsed scenario document (a mapping as YAML gives it)."""
    reader = Reader(path)
    doc = reader.mapping(document, "", SCENARIO_KEYS, required=("uavs",))
    if "regions" not in doc and "regions_geojson" not in doc and "regions_kml" not in doc:
        raise reader.fail("regions", "missing (give regions, regions_geojson, regions_kml or several)")
    default_name = Path(path).stem if str(path) != "<scenario>" else "scenario"
    name = reader.identifier(doc.get("name", default_name), "name")
    base = reader.point(doc.get("base", [0.0, 0.0]), "base")
    origin = _parse_origin(reader, doc["origin"]) if "origin" in doc else None
    survey = None
    if "survey" in doc:
        from mission.inputs.survey import parse_survey

        survey = parse_survey(reader, doc["survey"], "survey")
    uavs = parse_uavs(reader, doc["uavs"], survey)
    by_id = {u.id: u for u in uavs}
    default_speeds, camera_driven = None, False
    if "defaults" in doc:
        defaults = reader.mapping(doc["defaults"], "defaults", DEFAULTS_KEYS)
        default_speeds = parse_speeds(reader, defaults, "defaults", by_id)
    elif camera := camera_speeds(uavs):
        default_speeds, camera_driven = camera, True
    regions = _parse_regions(reader, doc["regions"], by_id, default_speeds) if "regions" in doc else ()
    files = {}  # key -> the field file read
    file_zones: tuple = ()  # the no-fly zones the field files hold
    for key in ("regions_geojson", "regions_kml"):
        if key not in doc:
            continue
        if origin is None:
            raise reader.fail(key, "needs an origin: {lat, lon, alt} to turn lon/lat into metres")
        file = doc[key]
        if not isinstance(file, str) or not file:
            raise reader.fail(key, f"expected a file name, got {short(file)}")
        files[key] = Path(path).parent / file
        taken = {r.id for r in regions}
        held = _read_field_file(key, files[key], origin, by_id, default_speeds)
        for r in held.regions:
            if r.id in taken:
                raise reader.fail(key, f"duplicate region id {short(r.id)}")
            taken.add(r.id)
            regions = (*regions, r)
        file_zones += held.zones
    geojson, kml = files.get("regions_geojson"), files.get("regions_kml")
    if len(regions) > MAX_REGIONS:
        raise reader.fail("regions", f"{len(regions)} regions: at most {MAX_REGIONS}")
    sim = parse_sim(reader, doc["sim"], "sim") if "sim" in doc else {}
    _check_airframes(reader, sim, uavs)
    wind = parse_wind(reader, doc, sim)  # takes sim.wind out of sim
    if camera_driven:
        _say_camera_speeds(reader, regions, default_speeds)
    regions = _cap_scan_speeds(reader, regions, uavs)
    if wind is not None:
        check_wind(reader, wind, uavs, regions)
    airspace = parse_airspace(reader, doc, file_zones)
    if airspace is not None:
        check_airspace(reader, airspace, base, uavs)
        regions, cuts = cut_regions(reader, airspace, regions, by_id)
        airspace = replace(airspace, cuts=cuts)
        if len(regions) > MAX_REGIONS:
            raise reader.fail("no_fly", f"the zones split the fields into {len(regions)} regions: at most "
                                        f"{MAX_REGIONS}")
    _check_wing_speeds(reader, regions, uavs)
    _check_sweep_lines(reader, regions, by_id)
    terrain = None
    if "terrain" in doc:
        from mission.inputs.terrain import parse_terrain

        terrain = parse_terrain(reader, doc["terrain"], origin, base, regions, Path(path).parent, uavs)
    objective = doc.get("objective")
    if objective is not None and objective not in OBJECTIVES:
        raise reader.fail("objective", f"expected one of {', '.join(OBJECTIVES)}, got {short(objective)}")
    if objective == "scanned" and any(u.endurance is not None for u in uavs):
        raise reader.fail("objective", "a scenario with endurances is planned to the last landing: give 'landed' "
                                       "or leave it out")
    return Scenario(name=name, base=base, uavs=uavs, regions=regions, source=Path(path), origin=origin, sim=sim,
                    objective=objective, geojson=geojson, kml=kml, airspace=airspace, terrain=terrain, wind=wind)


def _check_airframes(reader: Reader, sim: Mapping, uavs: tuple[UAV, ...]) -> None:
    """Every UAV's simulator parameters (the scenario's, then its own) together, and its wind against its
    ``max_speed``: a wind the UAV cannot fly against is refused before any work starts."""
    from sim.airframe import Airframe

    for i, uav in enumerate(uavs):
        if uav.fixed_wing:  # its wing was checked with it; the scenario's sim: is the multirotors' model
            continue
        values = {**sim, **uav.sim}
        where = f"uavs[{i}].sim" if uav.sim else "sim"
        try:
            Airframe(**values)
        except ValueError as exc:
            raise reader.fail(where, str(exc)) from None
        wind = math.hypot(*values.get("wind", (0.0, 0.0)))
        if wind >= uav.max_speed:
            where = f"uavs[{i}].sim.wind" if "wind" in uav.sim else "sim.wind"
            raise reader.fail(where, f"wind of {wind:g} m/s is as strong as or stronger than {uav.id}'s "
                                     f"max_speed {uav.max_speed:g} m/s: it could not fly against it")


def _check_wing_speeds(reader: Reader, regions, uavs: tuple[UAV, ...]) -> None:
    """Refuse a scan speed below a fixed wing's or VTOL's ``min_speed``: it would stall over the field."""
    for uav in uavs:
        if not uav.fixed_wing:
            continue
        for k, region in enumerate(regions):
            speed = region.scan_speed.get(uav.id)
            if speed is not None and speed < uav.wing.min_speed - 1e-9:
                raise reader.fail(f"regions[{k}].scan_speed.{uav.id}",
                                  f"{speed:g} m/s over {short(region.id)} is below {uav.id}'s min_speed "
                                  f"{uav.wing.min_speed:g} m/s (a {uav.airframe} cannot fly slower)")


def _check_sweep_lines(reader: Reader, regions, uavs: Mapping[str, UAV]) -> None:
    """Refuse a region with more than :data:`MAX_HOLES` holes, or whose sweeps would need more than
    :data:`MAX_SWEEP_LINES` lines for a UAV that may scan it, estimated as its bounding box's diagonal / the UAV's
    scan width (the widest it can be across)."""
    for region in regions:
        if len(region.polygon.interiors) > MAX_HOLES:
            raise reader.fail(f"region {short(region.id)}", f"{len(region.polygon.interiors)} holes (its own and the "
                                                            f"no_fly zones' inside it): at most {MAX_HOLES}")
        xmin, ymin, xmax, ymax = region.polygon.bounds
        extent = math.hypot(xmax - xmin, ymax - ymin)
        for uid in region.scan_speed:
            lines = extent / uavs[uid].scan_width
            if lines > MAX_SWEEP_LINES:
                raise reader.fail(f"region {short(region.id)}",
                                  f"about {lines:.0f} sweep lines for {uid} ({extent:.0f} m across / scan_width "
                                  f"{uavs[uid].scan_width:g} m): at most {MAX_SWEEP_LINES} per region")


def _parse_origin(reader: Reader, value) -> Origin:
    item = reader.mapping(value, "origin", ORIGIN_KEYS, required=("lat", "lon"))
    return Origin(lat=reader.number(item["lat"], "origin.lat", minimum=-90.0, maximum=90.0),
                  lon=reader.number(item["lon"], "origin.lon", minimum=-180.0, maximum=180.0),
                  alt=reader.number(item.get("alt", 0.0), "origin.alt", minimum=-MAX_ALTITUDE,
                                     maximum=MAX_ORIGIN_ALT))


def _read_field_file(key: str, path: Path, origin: Origin, uavs: Mapping[str, UAV],
                     default_speeds: Mapping[str, float] | None):
    """The regions and no-fly zones (:class:`mission.inputs.geojson.FieldFile`) of the GeoJSON
    (``regions_geojson``) or KML/KMZ (``regions_kml``) file ``path``."""
    if key == "regions_kml":
        from mission.inputs.kml import read_kml_fields

        return read_kml_fields(path, origin, uavs, default_speeds)
    from mission.inputs.geojson import read_fields

    return read_fields(path, origin, uavs, default_speeds)


def camera_speeds(uavs: tuple[UAV, ...]) -> dict[str, float]:
    """The speed, m/s, at which each UAV whose camera has a trigger interval takes every photo of its survey
    (``min(max_speed, trigger distance / interval)``): a field that gives no speed of its own (a plain KML from
    Google Earth) is scanned by these UAVs at these speeds when the scenario has no ``defaults:``. A UAV whose camera
    speed is below the least it may scan at (a fixed wing's ``min_speed``) has none."""
    speeds = {u.id: min(u.max_speed, u.survey.speed_cap_ms) for u in uavs
              if u.survey is not None and u.survey.speed_cap_ms is not None}
    slowest = {u.id: max(MIN_SPEED, u.wing.min_speed if u.fixed_wing else 0.0) for u in uavs}
    return {uid: v for uid, v in speeds.items() if v >= slowest[uid] - 1e-9}  # a camera too slow for its airframe


def _say_camera_speeds(reader: Reader, regions, speeds: Mapping[str, float]) -> None:
    """One warning line when some fields took the camera-driven speeds (:func:`camera_speeds`)."""
    import warnings

    took = [r.id for r in regions if r.scan_speed == speeds]
    if took:
        names = ", ".join(took[:5]) + (f" and {len(took) - 5} more" if len(took) > 5 else "")
        fleet = ", ".join(f"{uid} {v:.2f} m/s" for uid, v in speeds.items())
        warnings.warn(f"{reader.path}: {names}: no scan_speed or drag (and no defaults:): scanned at the speed each "
                      f"camera takes every photo at ({fleet}); the other UAVs cannot scan them", stacklevel=3)


def _cap_scan_speeds(reader: Reader, regions, uavs: tuple[UAV, ...]):
    """Lower every ``V_ij`` above UAV ``i``'s camera speed cap (trigger distance / trigger interval) to the cap,
    with one warning line per UAV naming the regions."""
    import dataclasses
    import warnings

    lowered: dict[str, list[tuple[str, float]]] = {}
    caps = {u.id: u.survey.speed_cap_ms for u in uavs if u.survey is not None and u.survey.speed_cap_ms is not None}
    out = []
    for region in regions:
        speeds = dict(region.scan_speed)
        for uid, speed in region.scan_speed.items():
            if uid in caps and speed > caps[uid]:
                speeds[uid] = caps[uid]
                lowered.setdefault(uid, []).append((region.id, speed))
        out.append(dataclasses.replace(region, scan_speed=speeds) if speeds != region.scan_speed else region)
    for i, uav in enumerate(uavs):
        if uav.id not in lowered:
            continue
        rows = lowered[uav.id]
        names = ", ".join(rid for rid, _ in rows[:5]) + (f" and {len(rows) - 5} more" if len(rows) > 5 else "")
        warnings.warn(f"{reader.path}: uavs[{i}].camera: {uav.id}'s camera takes a photo every "
                      f"{uav.camera.trigger_interval:g} s at most, {uav.survey.trigger_distance_m:.1f} m apart: "
                      f"scan_speed lowered to {caps[uav.id]:.2f} m/s (from up to {max(v for _, v in rows):g}) over "
                      f"{names}", stacklevel=3)
    return tuple(out)


def _parse_regions(reader: Reader, value, uavs: Mapping[str, UAV],
                   default_speeds: Mapping[str, float] | None = None) -> tuple[Region, ...]:
    regions, seen = [], set()
    if isinstance(value, list) and len(value) > MAX_REGIONS:
        raise reader.fail("regions", f"{len(value)} regions: at most {MAX_REGIONS}")
    for j, item in enumerate(reader.items(value, "regions")):
        where = f"regions[{j}]"
        item = reader.mapping(item, where, REGION_KEYS, required=("id",))
        rid = reader.identifier(item["id"], f"{where}.id")
        if rid in seen:
            raise reader.fail(f"{where}.id", f"duplicate region id {short(rid)}")
        seen.add(rid)
        polygon, square = _parse_shape(reader, item, where)
        speeds = parse_speeds(reader, item, where, uavs, default_speeds)
        angle = (reader.number(item["sweep_angle"], f"{where}.sweep_angle", minimum=-MAX_SWEEP_ANGLE,
                               maximum=MAX_SWEEP_ANGLE)
                 if "sweep_angle" in item else None)
        crosshatch = item.get("crosshatch", False)
        if not isinstance(crosshatch, bool):
            raise reader.fail(f"{where}.crosshatch", f"expected true or false, got {short(crosshatch)}")
        regions.append(Region(id=rid, polygon=polygon, scan_speed=speeds, from_center=square is not None,
                              sweep_angle=angle, crosshatch=crosshatch, square=square))
    return tuple(regions)


def _parse_shape(reader: Reader, item: Mapping, where: str) -> tuple[Polygon, tuple[float, float, float] | None]:
    """The region's polygon, and ``(center x, center y, area)`` when it is given as a centre and an area."""
    if "polygon" in item:
        for key in ("center", "area"):
            if key in item:
                raise reader.fail(f"{where}.{key}", "give either polygon or center and area, not both")
        polygon = parse_polygon(reader, item["polygon"], f"{where}.polygon")
        if "holes" in item:
            polygon = with_holes(reader, polygon, item["holes"], f"{where}.holes")
        return polygon, None
    if "holes" in item:
        raise reader.fail(f"{where}.holes", "holes need a polygon (not center and area)")
    for key in ("center", "area"):
        if key not in item:
            raise reader.fail(f"{where}.{key}", "missing (a region needs a polygon, or a center and an area)")
    cx, cy = reader.point(item["center"], f"{where}.center")
    area = reader.number(item["area"], f"{where}.area", positive=True, maximum=MAX_AREA)
    return _square(cx, cy, area), (cx, cy, area)




class Outline(list):
    """A vertex list written in YAML flow style (``[[x, y], ...]``)."""


class _Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """PyYAML's safe dumper, libyaml's when installed (it writes the same text, some 20 times faster)."""


_Dumper.add_representer(Outline, lambda dumper, value: dumper.represent_sequence(
    "tag:yaml.org,2002:seq", value, flow_style=True))


def document_yaml(document: dict, *, width: int | None = None) -> str:
    """The YAML text of a scenario document; lists of vertices in flow style, lines up to ``width``
    characters (None: PyYAML's 80)."""
    return yaml.dump(document, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=width)



def scenario_document(scenario: Scenario) -> dict:
    """The scenario document of ``scenario`` that :func:`parse_scenario` reads to an equal scenario (every field
    of every UAV and region, ``sim:`` included): regions from GeoJSON or KML written inline in local metres,
    each UAV's camera survey as the camera and the survey that give it."""
    document: dict = {"name": scenario.name, "base": [float(v) for v in scenario.base]}
    if scenario.origin is not None:
        o = scenario.origin
        document["origin"] = {"lat": o.lat, "lon": o.lon, "alt": o.alt}
    if scenario.objective is not None:
        document["objective"] = scenario.objective
    if scenario.sim:
        document["sim"] = _sim_document(scenario.sim)
    document["uavs"] = [_uav_document(u) for u in scenario.uavs]
    document["regions"] = [_region_document(r) for r in scenario.regions]
    if scenario.airspace is not None:
        document.update(airspace_document(scenario.airspace))
    if scenario.wind is not None:
        document["wind"] = wind_document(scenario.wind)
    if scenario.terrain is not None:
        from mission.inputs.terrain import terrain_document

        document["terrain"] = terrain_document(scenario.terrain)
    return document


def scenario_yaml(scenario: Scenario) -> str:
    """The YAML text of :func:`scenario_document`."""
    return document_yaml(scenario_document(scenario))


def _sim_document(values: Mapping) -> dict:
    return {k: [float(x) for x in v] if k == "wind" else v for k, v in values.items()}


def _uav_document(u: UAV) -> dict:
    entry: dict = {"id": u.id, "max_speed": u.max_speed}
    if u.camera is None:
        entry.update(altitude=u.altitude, scan_width=u.scan_width)
        if u.trigger_spacing is not None:
            entry["trigger_spacing"] = u.trigger_spacing
    else:
        entry["camera"] = camera_document(u.camera)
        entry["survey"] = survey_document(u.camera, u.survey)
    if u.turnaround:
        entry["turnaround"] = u.turnaround
    if u.sim:
        entry["sim"] = _sim_document(u.sim)
    if u.format is not None:
        entry["format"] = u.format
    if u.fixed_wing:
        entry.update(_wing_document(u))
    if u.endurance is not None:
        entry.update(endurance=u.endurance, reserve=u.reserve, swap_time=u.swap_time)
        if u.batteries is not None:
            entry["batteries"] = u.batteries
    return entry


def _wing_document(u: UAV) -> dict:
    """A fixed wing's or VTOL's ``airframe`` and wing keys, as :func:`mission.inputs.uavs.parse_uavs` reads them."""
    from sim.wing import Wing

    wing, default = u.wing, Wing()
    entry: dict = {"airframe": u.airframe, "min_speed": wing.min_speed}
    if wing.turn_radius is not None:
        entry["turn_radius"] = wing.turn_radius
    elif wing.max_bank != default.max_bank:
        entry["max_bank"] = wing.max_bank
    for key in ("climb_rate", "sink_rate"):
        if getattr(wing, key) != getattr(default, key):
            entry[key] = getattr(wing, key)
    if u.landing_heading is not None:
        entry["landing_heading"] = u.landing_heading
    entry["approach_distance"] = u.approach_distance
    return entry


def camera_document(camera) -> str | dict:
    """A ``camera:`` value that reads to ``camera``: its preset's name (with the interval and orientation
    when they differ), else all its values."""
    from mission.model.camera import CAMERAS

    extra = {"trigger_interval": camera.trigger_interval, "orientation": camera.orientation}
    preset = CAMERAS.get(camera.name) if camera.name else None
    if preset is not None and replace(preset, **extra) == camera:
        changed = {k: v for k, v in extra.items() if getattr(preset, k) != v}
        return {"model": camera.name, **changed} if changed else camera.name
    values = {k: getattr(camera, k) for k in ("sensor_width", "sensor_height", "focal_length", "image_width",
                                              "image_height")}
    if camera.trigger_interval is not None:
        values["trigger_interval"] = camera.trigger_interval
    values["orientation"] = camera.orientation
    return values


def survey_document(camera, geometry) -> dict:
    """A ``survey:`` value that gives ``geometry`` with ``camera``: the altitude where it gives the same
    geometry to the bit, else the ground resolution."""
    from mission.model.camera import survey_geometry

    overlaps = {"side_overlap": geometry.side_overlap, "front_overlap": geometry.front_overlap}
    if survey_geometry(camera, altitude_m=geometry.altitude_m, **overlaps) == geometry:
        return {"altitude": geometry.altitude_m, **overlaps}
    return {"gsd": geometry.gsd_cm, **overlaps}


def _region_document(r: Region) -> dict:
    entry: dict = {"id": r.id}
    square = _center_and_area(r)
    if square is not None:
        entry.update(center=list(square[0]), area=square[1])
    else:
        entry["polygon"] = Outline([list(p) for p in r.polygon.exterior.coords[:-1]])
        if r.polygon.interiors:
            entry["holes"] = [Outline([list(p) for p in ring.coords[:-1]]) for ring in r.polygon.interiors]
    entry["scan_speed"] = dict(r.scan_speed)
    if r.sweep_angle is not None:
        entry["sweep_angle"] = r.sweep_angle
    if r.crosshatch:
        entry["crosshatch"] = True
    return entry


def _center_and_area(region: Region) -> tuple[tuple[float, float], float] | None:
    """The ``center`` and ``area`` given for ``region`` when they still make its polygon, else None."""
    if not region.from_center or region.square is None:
        return None
    x, y, area = region.square
    if _square(x, y, area).equals_exact(region.polygon, 0.0):
        return (x, y), area
    return None


def _square(x: float, y: float, area: float) -> Polygon:
    """The axis-aligned square of ``area`` m^2 centred on ``(x, y)``, as a region's ``center`` and ``area`` give."""
    half = math.sqrt(area) / 2
    return box(x - half, y - half, x + half, y + half)
