"""The scenario's ``wind:`` key (:class:`mission.model.wind.Wind`), read and checked against the fleet; the
simulator-only ``sim.wind`` of older scenarios is still read, as the same steady wind, with a note."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from mission.inputs.reader import Reader
from mission.model.limits import MAX_ALTITUDE, MAX_SPEED, short
from mission.model.wind import Wind, WindLayer

WIND_KEYS = {"speed", "from", "layers"}
LAYER_KEYS = {"up_to", "speed", "from"}
#: the slowest ground speed, m/s, a fixed wing or VTOL may make into the wind at its top airspeed
WING_GROUND_SPEED_FLOOR = 5.0
#: the least ground speed, m/s, a multirotor must make into the wind at its max_speed: slower, a leg against the
#: wind takes days (a wind 0.1 mm/s under max_speed planned a 58-day survey, and its separation check ran out of
#: memory)
MULTIROTOR_GROUND_SPEED_FLOOR = 1.0
#: the most layers a wind may have
MAX_LAYERS = 20


def parse_wind(reader: Reader, doc: Mapping, sim: dict) -> Wind | None:
    """The wind of a scenario document: its ``wind:`` (``{speed, from}``, and ``layers`` of ``{up_to, speed,
    from}`` below it), or the deprecated ``sim.wind`` (``[east, north]`` m/s, taken out of ``sim``); None for
    neither."""
    if "wind" in doc and "wind" in sim:
        raise reader.fail("sim.wind", "give the wind once: wind: {speed, from} (sim.wind is the older form)")
    if "wind" in sim:  # plan says it is deprecated (deprecation_note)
        east, north = sim.pop("wind")
        return Wind.of_vector(east, north)
    if "wind" not in doc:
        return None
    item = reader.mapping(doc["wind"], "wind", WIND_KEYS, required=("speed", "from"))
    top = _layer(reader, item, "wind", math.inf)
    layers, below = [], 0.0
    raw = item.get("layers", [])
    if not isinstance(raw, list) or len(raw) > MAX_LAYERS:
        raise reader.fail("wind.layers", f"expected a list of at most {MAX_LAYERS} {{up_to, speed, from}}")
    for k, value in enumerate(raw):
        where = f"wind.layers[{k}]"
        entry = reader.mapping(value, where, LAYER_KEYS, required=("up_to", "speed", "from"))
        up_to = reader.number(entry["up_to"], f"{where}.up_to", positive=True, maximum=MAX_ALTITUDE)
        if up_to <= below:
            raise reader.fail(f"{where}.up_to", f"{up_to:g} m: the layers go up, each above the one before "
                                                f"({below:g} m)")
        layers.append(_layer(reader, entry, where, up_to))
        below = up_to
    return Wind((*layers, top))


def deprecation_note(wind: Wind | None) -> str:
    """The line ``plan`` prints for a wind read from ``sim.wind``; empty otherwise."""
    if wind is None or not wind.from_sim:
        return ""
    top = wind.layers[0]
    return (f"note: sim.wind is deprecated: give wind: {{speed: {top.speed:.4g}, from: {top.from_deg:.4g}}} (m/s, and "
            "the degrees it blows from, clockwise from north)")


def _layer(reader: Reader, item: Mapping, where: str, up_to: float) -> WindLayer:
    speed = reader.number(item["speed"], f"{where}.speed", minimum=0.0, maximum=MAX_SPEED)
    source = reader.number(item["from"], f"{where}.from", minimum=0.0, maximum=360.0)
    return WindLayer(up_to=up_to, speed=speed, from_deg=source % 360.0)


def check_wind(reader: Reader, wind: Wind, uavs: Sequence, regions: Sequence = ()) -> None:
    """Refuse a UAV the wind at its altitude is too strong for: a multirotor that cannot make
    :data:`MULTIROTOR_GROUND_SPEED_FLOOR` against it at its ``max_speed``, a fixed wing or VTOL whose ground speed
    into it at its top airspeed, or at the airspeed it scans one of ``regions`` at (a line may run into the wind),
    falls below :data:`WING_GROUND_SPEED_FLOOR`."""
    for i, uav in enumerate(uavs):
        layer = wind.layer(uav.altitude)
        if uav.fixed_wing:
            where = f"{layer.speed:g} m/s from {layer.from_deg:g} at {uav.altitude:g} m: {uav.id} (uavs[{i}])"
            floor = f"(the floor is {WING_GROUND_SPEED_FLOOR:g} m/s)"
            top = uav.wing.speed(uav.max_speed)
            if top - layer.speed < WING_GROUND_SPEED_FLOOR:
                raise reader.fail("wind", f"{where} at its top airspeed {top:.1f} m/s would make "
                                          f"{top - layer.speed:.1f} m/s over the ground into it {floor}")
            for region in regions:
                scan = float(region.scan_speed.get(uav.id, 0.0) or 0.0)
                air = uav.wing.speed(scan) if scan > 0 else math.inf
                if air - layer.speed < WING_GROUND_SPEED_FLOOR:
                    raise reader.fail("wind", f"{where} scanning {short(region.id)} at {air:.1f} m/s airspeed would "
                                              f"make {air - layer.speed:.1f} m/s over the ground on a line into it "
                                              f"{floor}")
        elif layer.speed >= uav.max_speed:
            raise reader.fail("wind", f"{layer.speed:g} m/s at {uav.altitude:g} m is as strong as or stronger than "
                                      f"{uav.id}'s (uavs[{i}]) max_speed {uav.max_speed:g} m/s: it could not fly "
                                      "against it")
        elif uav.max_speed - layer.speed < MULTIROTOR_GROUND_SPEED_FLOOR:
            raise reader.fail("wind", f"{layer.speed:g} m/s at {uav.altitude:g} m leaves {uav.id} (uavs[{i}]) at its "
                                      f"max_speed {uav.max_speed:g} m/s {uav.max_speed - layer.speed:.2g} m/s over "
                                      f"the ground into it (the floor is {MULTIROTOR_GROUND_SPEED_FLOOR:g} m/s)")


def wind_document(wind: Wind) -> dict:
    """The ``wind:`` value that reads back to ``wind``."""
    top = wind.layers[-1]
    document = {"speed": top.speed, "from": top.from_deg}
    if len(wind.layers) > 1:
        document["layers"] = [{"up_to": layer.up_to, "speed": layer.speed, "from": layer.from_deg}
                              for layer in wind.layers[:-1]]
    return document
