"""The fleet of a scenario document: each UAV's speeds, altitude and swath (given, or from its camera and
survey), its battery (endurance, reserve, swap time, batteries) and its export format."""

from __future__ import annotations

from collections.abc import Mapping

from mission.inputs.reader import Reader, parse_sim
from mission.model.limits import (
    MAX_ALTITUDE,
    MAX_LENGTH,
    MAX_SCAN_WIDTH,
    MAX_SIM_VALUE,
    MAX_SPEED,
    MAX_UAVS,
    MIN_ACCEL,
    MIN_SCAN_WIDTH,
    MIN_SPEED,
    short,
)
from mission.model.scenario import (
    DEFAULT_APPROACH_DISTANCE,
    DEFAULT_RESERVE_SHARE,
    DEFAULT_SWAP_TIME,
    UAV,
    UAV_FORMATS,
)
from sim.wing import AIRFRAMES, WING_FIELDS, Wing

WING_KEYS = ("min_speed", "max_bank", "turn_radius", "climb_rate", "sink_rate", "landing_heading",
             "approach_distance")
UAV_KEYS = {"id", "max_speed", "altitude", "scan_width", "trigger_spacing", "turnaround", "sim", "camera", "survey",
            "format", "endurance", "reserve", "swap_time", "batteries", "airframe", *WING_KEYS}
UAV_REQUIRED = ("altitude", "id", "max_speed", "scan_width")
#: most ``batteries`` a UAV may list
MAX_BATTERIES = 1000
#: largest turn radius a fixed wing may turn with at its max_speed, m
MAX_TURN_RADIUS = 2000.0
#: the farthest, m, a fixed wing's sweeps may reach past a region's edges (``edge_margin``; 5 km hung the plan)
MAX_EDGE_MARGIN = 200.0
#: the fixed-wing model's ``sim:`` values given a range of their own, ``(least, most)``: below the least rates,
#: bank and pitch, and above the most periods, one climb, speed-up or turn takes days of flight, every step of it
#: sampled (:mod:`sim.fixed_wing`); the guidance's as ArduPlane bounds them (NAVL1_PERIOD 1-60 s); every other
#: value in ``[0, MAX_SIM_VALUE]``, and ``Wing``'s own checks after
WING_SIM_RANGE = {
    "roll_limit": (5.0, 75.0), "roll_tau": (0.01, 10.0), "l1_period": (1.0, 60.0), "l1_damping": (0.1, 2.0),
    "wp_radius": (1.0, MAX_LENGTH), "takeoff_pitch": (1.0, 45.0), "glide_slope": (0.5, 45.0),
    **dict.fromkeys(("takeoff_climb", "takeoff_speed", "hover_climb", "hover_descent", "hover_land_speed"),
                    (MIN_SPEED, MAX_SPEED)),
    **dict.fromkeys(("speed_accel", "takeoff_accel", "landing_decel", "transition_accel", "transition_decel"),
                    (MIN_ACCEL, MAX_SIM_VALUE)),
    "hover_land_alt": (0.0, MAX_ALTITUDE),
    "edge_margin": (0.0, MAX_EDGE_MARGIN),
    # a scenario gives these as the UAV's own keys (``--sim`` as these): the same ranges
    **dict.fromkeys(("min_speed", "climb_rate", "sink_rate"), (MIN_SPEED, MAX_SPEED)),
    "max_bank": (1.0, 75.0), "turn_radius": (1.0, MAX_TURN_RADIUS),
}


def parse_uavs(reader: Reader, value, survey: Mapping | None = None) -> tuple[UAV, ...]:
    uavs, seen = [], set()
    if isinstance(value, list) and len(value) > MAX_UAVS:
        raise reader.fail("uavs", f"{len(value)} UAVs: at most {MAX_UAVS}")
    for i, item in enumerate(reader.items(value, "uavs")):
        where = f"uavs[{i}]"
        required = ("id", "max_speed") if isinstance(item, Mapping) and "camera" in item else UAV_REQUIRED
        item = reader.mapping(item, where, UAV_KEYS, required=required)
        uid = reader.identifier(item["id"], f"{where}.id")
        if uid in seen:
            raise reader.fail(f"{where}.id", f"duplicate UAV id {short(uid)}")
        seen.add(uid)
        camera, geometry, altitude, width, trigger = _parse_camera(reader, item, where, survey)
        fmt = item.get("format")
        if fmt is not None and fmt not in UAV_FORMATS:
            raise reader.fail(f"{where}.format", f"expected one of {', '.join(UAV_FORMATS)}, got {short(fmt)}")
        max_speed = reader.number(item["max_speed"], f"{where}.max_speed", minimum=MIN_SPEED, maximum=MAX_SPEED)
        sim = _parse_uav_sim(reader, item, where)
        uavs.append(UAV(id=uid, max_speed=max_speed,
                        altitude=altitude,
                        scan_width=width,
                        trigger_spacing=trigger,
                        turnaround=reader.number(item.get("turnaround", 0.0), f"{where}.turnaround", minimum=0.0,
                                                 maximum=MAX_LENGTH),
                        sim=sim,
                        camera=camera, survey=geometry, format=fmt,
                        **_parse_battery(reader, item, where), **_parse_airframe(reader, item, where, max_speed, sim)))
        if fmt == "dji":
            _check_dji(reader, uavs[-1], where)
    if survey is not None and not any(u.camera is not None for u in uavs):
        raise reader.fail("survey", "no UAV has a camera: give the UAVs a camera (or altitude and scan_width "
                                    "without a survey)")
    return tuple(uavs)


def _parse_camera(reader: Reader, item: Mapping, where: str, survey: Mapping | None):
    """``(camera, survey geometry, altitude m, scan width m, trigger spacing m or None)`` of one UAV: from its
    camera and survey (its own ``survey:`` keys over the scenario's) when it has a camera, else as given."""
    if "camera" not in item:
        if "survey" in item:
            raise reader.fail(f"{where}.survey", "needs a camera (camera: NAME or {sensor_width, ...})")
        return (None, None,
                reader.number(item["altitude"], f"{where}.altitude", positive=True, maximum=MAX_ALTITUDE),
                reader.number(item["scan_width"], f"{where}.scan_width", minimum=MIN_SCAN_WIDTH,
                              maximum=MAX_SCAN_WIDTH),
                # a photo at least every 10 cm, as a camera survey's trigger distance (1e-9 m passed to the files)
                (reader.number(item["trigger_spacing"], f"{where}.trigger_spacing", minimum=MIN_SCAN_WIDTH,
                               maximum=MAX_LENGTH) if "trigger_spacing" in item else None))
    from mission.inputs.survey import parse_camera, parse_survey
    from mission.model.camera import DEFAULT_OVERLAP, survey_geometry

    for key in ("scan_width", "trigger_spacing"):
        if key in item:
            raise reader.fail(f"{where}.{key}", f"comes from the camera and the survey overlaps: give {key} or a "
                                                "camera, not both")
    camera = parse_camera(reader, item["camera"], f"{where}.camera")
    own = parse_survey(reader, item["survey"], f"{where}.survey") if "survey" in item else {}
    if "altitude" in item:
        if "gsd" in own or "altitude" in own:
            raise reader.fail(f"{where}.altitude", f"give either altitude or {where}.survey.gsd/altitude, not both")
        own["altitude"] = reader.number(item["altitude"], f"{where}.altitude", positive=True, maximum=MAX_ALTITUDE)
    merged = dict(survey or {})
    if "gsd" in own or "altitude" in own:
        merged.pop("gsd", None)
        merged.pop("altitude", None)
    merged.update(own)
    if "gsd" not in merged and "altitude" not in merged:
        raise reader.fail(f"{where}.survey.gsd", "missing: a UAV with a camera needs a ground resolution (survey: "
                                                 "{gsd: cm/px}) or an altitude (survey: {altitude: m})")
    at = f"{where}.survey" if "survey" in item or "altitude" in item else "survey"
    geometry = survey_geometry(camera, gsd_cm=merged.get("gsd"), altitude_m=merged.get("altitude"),
                               side_overlap=merged.get("side_overlap", DEFAULT_OVERLAP),
                               front_overlap=merged.get("front_overlap", DEFAULT_OVERLAP))
    checks = (("altitude", geometry.altitude_m, 0.0, MAX_ALTITUDE, "altitude"),
              ("line spacing", geometry.line_spacing_m, MIN_SCAN_WIDTH, MAX_SCAN_WIDTH, "side_overlap"),
              ("trigger distance", geometry.trigger_distance_m, MIN_SCAN_WIDTH, MAX_LENGTH, "front_overlap"))
    for name, got, low, high, key in checks:
        if not low < got <= high:
            raise reader.fail(f"{at}", f"gives a {name} of {got:.4g} m for {short(item['id'])}'s camera: it must be "
                                       f"in ({low:g}, {high:g}] m (check gsd/altitude and {key})")
    return camera, geometry, geometry.altitude_m, geometry.line_spacing_m, geometry.trigger_distance_m


def _check_dji(reader: Reader, uav: UAV, where: str) -> None:
    """A ``format: dji`` UAV is a multirotor with a DJI camera (the KMZ names the drone and the payload) within
    DJI's wayline speeds (:meth:`mission.model.scenario.UAV.dji_problem`)."""
    from mission.model.camera import CAMERAS, MAX_WAYLINE_SPEED

    problem = uav.dji_problem()
    if problem is None:
        return
    field = problem[0]
    if field == "format":
        raise reader.fail(f"{where}.format", f"dji: DJI waylines fly multirotors only, and {short(uav.id)} is a "
                                             f"{uav.airframe}")
    if field == "camera":
        known = ", ".join(name for name, c in CAMERAS.items() if c.dji is not None)
        raise reader.fail(f"{where}.format", f"dji needs a DJI camera (camera: {known}) to name the drone and "
                                             "payload in the KMZ")
    raise reader.fail(f"{where}.max_speed", f"{uav.max_speed:g} m/s: DJI waylines fly at most "
                                            f"{MAX_WAYLINE_SPEED:g} m/s (format: dji)")


def _parse_battery(reader: Reader, item: Mapping, where: str) -> dict:
    """A UAV's ``endurance``, ``reserve``, ``swap_time`` and ``batteries`` (all optional; the last three only
    with an endurance)."""
    if "endurance" not in item:
        for key in ("reserve", "swap_time", "batteries"):
            if key in item:
                raise reader.fail(f"{where}.{key}", "needs an endurance (s of flight per battery) to mean anything")
        return {}
    endurance = reader.number(item["endurance"], f"{where}.endurance", positive=True, maximum=MAX_SIM_VALUE * 10)
    reserve = reader.number(item.get("reserve", DEFAULT_RESERVE_SHARE * endurance), f"{where}.reserve", minimum=0.0)
    if reserve >= endurance:
        raise reader.fail(f"{where}.reserve", f"{reserve:g} s leaves nothing of the endurance {endurance:g} s to fly")
    swap = reader.number(item.get("swap_time", DEFAULT_SWAP_TIME), f"{where}.swap_time", minimum=0.0,
                         maximum=MAX_SIM_VALUE * 10)
    batteries = None
    if "batteries" in item:
        value = item["batteries"]
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_BATTERIES:
            raise reader.fail(f"{where}.batteries", f"expected a whole number of flights 1..{MAX_BATTERIES}, "
                                                    f"got {short(value)}")
        batteries = int(value)
    return {"endurance": endurance, "reserve": reserve, "swap_time": swap, "batteries": batteries}




def _parse_uav_sim(reader: Reader, item: Mapping, where: str) -> dict:
    """A UAV's ``sim:`` overrides: multirotor model fields (:class:`sim.airframe.Airframe`), or for a fixed
    wing or VTOL the fixed-wing model's (:class:`sim.wing.Wing`; checked with the UAV's wing)."""
    if "sim" not in item:
        return {}
    if item.get("airframe", "multirotor") == "multirotor":
        return parse_sim(reader, item["sim"], f"{where}.sim")
    own = set(WING_FIELDS) - {"min_speed", "max_speed", "max_bank", "turn_radius", "climb_rate", "sink_rate"}
    return parse_wing_sim(reader, reader.mapping(item["sim"], f"{where}.sim", own), f"{where}.sim")


def parse_wing_sim(reader: Reader, values: Mapping, where: str) -> dict[str, float]:
    """Fixed-wing model values ``{field: value}`` of :class:`sim.wing.Wing`, each within :data:`WING_SIM_RANGE`
    (``[0, MAX_SIM_VALUE]`` if it has none); ``where`` prefixes the fields' names (``""``: none, as for ``--sim``)."""
    out = {}
    for key, raw in values.items():
        least, most = WING_SIM_RANGE.get(key, (0.0, MAX_SIM_VALUE))
        out[key] = reader.number(raw, f"{where}.{key}" if where else key, minimum=least, maximum=most)
    return out


def _parse_airframe(reader: Reader, item: Mapping, where: str, max_speed: float, sim: Mapping) -> dict:
    """``airframe`` and, for a fixed wing or VTOL, its :class:`sim.wing.Wing` and landing: ``min_speed``
    (required), ``max_bank`` (degrees, default 30) or ``turn_radius`` (m), ``climb_rate`` and ``sink_rate``
    (m/s), ``landing_heading`` (degrees clockwise from north) and ``approach_distance`` (m, default 300);
    ``sim`` is the UAV's parsed ``sim:`` (:func:`_parse_uav_sim`), the rest of its wing."""
    airframe = item.get("airframe", "multirotor")
    if airframe not in AIRFRAMES:
        raise reader.fail(f"{where}.airframe", f"expected one of {', '.join(AIRFRAMES)}, got {short(airframe)}")
    if airframe == "multirotor":
        for key in WING_KEYS:
            if key in item:
                raise reader.fail(f"{where}.{key}", "is for a fixed wing or VTOL: give airframe: fixed_wing or vtol")
        return {}
    if "min_speed" not in item:
        raise reader.fail(f"{where}.min_speed", f"missing: a {airframe} needs its slowest safe airspeed (m/s)")
    min_speed = reader.number(item["min_speed"], f"{where}.min_speed", minimum=MIN_SPEED, maximum=MAX_SPEED)
    if min_speed > max_speed:
        raise reader.fail(f"{where}.min_speed", f"{min_speed:g} m/s exceeds max_speed {max_speed:g} m/s")
    if "max_bank" in item and "turn_radius" in item:
        raise reader.fail(f"{where}.turn_radius", "give max_bank or turn_radius, not both")
    values: dict = {"min_speed": min_speed, "max_speed": max_speed}
    if "max_bank" in item:
        bank = reader.number(item["max_bank"], f"{where}.max_bank")
        if not 0 < bank < 75:
            raise reader.fail(f"{where}.max_bank", f"{bank:g} degrees: a bank must be in (0, 75) degrees")
        values["max_bank"] = bank
    if "turn_radius" in item:
        values["turn_radius"] = reader.number(item["turn_radius"], f"{where}.turn_radius", positive=True,
                                              maximum=MAX_TURN_RADIUS)
    for key in ("climb_rate", "sink_rate"):
        if key in item:
            values[key] = reader.number(item[key], f"{where}.{key}", minimum=MIN_SPEED, maximum=MAX_SPEED)
    try:
        wing = Wing(**values, **sim)
    except ValueError as exc:
        raise reader.fail(f"{where}.sim", str(exc)) from None
    radius = wing.radius(max_speed)
    if radius > MAX_TURN_RADIUS:
        raise reader.fail(f"{where}.{'turn_radius' if 'turn_radius' in item else 'max_bank'}",
                          f"turns on a {radius:.0f} m radius at max_speed {max_speed:g} m/s: no region is flown with "
                          f"turns wider than {MAX_TURN_RADIUS:g} m")
    heading = None
    if "landing_heading" in item:
        heading = reader.number(item["landing_heading"], f"{where}.landing_heading", minimum=0.0)
        if heading >= 360:
            raise reader.fail(f"{where}.landing_heading", f"{heading:g}: a heading in [0, 360) degrees clockwise from "
                                                          "north")
    approach = reader.number(item.get("approach_distance", DEFAULT_APPROACH_DISTANCE), f"{where}.approach_distance",
                             positive=True, maximum=MAX_LENGTH)
    return {"airframe": airframe, "wing": wing, "landing_heading": heading, "approach_distance": approach}
