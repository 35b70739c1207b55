"""The scenario's ``no_fly:`` zones and ``airspace:`` limits (:mod:`mission.model.airspace`), read and checked,
and the regions cut by them. Every error is a :class:`~mission.errors.ScenarioError` naming the file and field."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import shapely
from shapely.geometry import MultiPolygon, Point, Polygon

from mission.inputs.reader import Reader, parse_polygon, with_holes
from mission.model.airspace import (
    DEFAULT_MARGIN,
    DEFAULT_MAX_ALTITUDE,
    DEFAULT_SEPARATION,
    Airspace,
    Cut,
    Zone,
    circle_polygon,
)
from mission.model.limits import MAX_ALTITUDE, MAX_LENGTH, short
from mission.model.scenario import UAV, Region

ZONE_KEYS = {"id", "polygon", "holes", "circle", "floor", "ceiling", "margin"}
CIRCLE_KEYS = {"center", "radius"}
AIRSPACE_KEYS = {"margin", "max_altitude", "fence", "separation"}
SEPARATION_KEYS = {"horizontal", "vertical"}
#: at most this many zones
MAX_ZONES = 200
#: a region's part smaller than this, m^2, is not worth a flight (a sliver the zones left)
MIN_PIECE_M2 = 1.0


def parse_airspace(reader: Reader, doc: Mapping, extra_zones: Sequence[Zone] = ()) -> Airspace | None:
    """The ``no_fly`` zones and ``airspace`` limits of a scenario document, with ``extra_zones`` (from its field
    files) after its own; None when there are neither zones nor limits."""
    if "no_fly" not in doc and "airspace" not in doc and not extra_zones:
        return None
    limits = reader.mapping(doc.get("airspace", {}), "airspace", AIRSPACE_KEYS)
    margin = reader.number(limits.get("margin", DEFAULT_MARGIN), "airspace.margin", minimum=0.0, maximum=MAX_LENGTH)
    top = reader.number(limits.get("max_altitude", DEFAULT_MAX_ALTITUDE), "airspace.max_altitude", positive=True,
                        maximum=MAX_ALTITUDE)
    fence = parse_polygon(reader, limits["fence"], "airspace.fence") if "fence" in limits else None
    gap = reader.mapping(limits.get("separation", {}), "airspace.separation", SEPARATION_KEYS)
    separation = tuple(reader.number(gap.get(key, default), f"airspace.separation.{key}", minimum=0.0,
                                     maximum=MAX_LENGTH) for key, default in zip(("horizontal", "vertical"),
                                                                                 DEFAULT_SEPARATION))
    zones: list[Zone] = []
    raw = doc.get("no_fly", [])
    if not isinstance(raw, list):
        raise reader.fail("no_fly", "expected a list of zones")
    if len(raw) > MAX_ZONES:
        raise reader.fail("no_fly", f"{len(raw)} zones: at most {MAX_ZONES}")
    for k, item in enumerate(raw):
        zone = parse_zone(reader, item, f"no_fly[{k}]")
        if any(z.id == zone.id for z in zones):
            raise reader.fail(f"no_fly[{k}].id", f"duplicate zone id {short(zone.id)}")
        zones.append(zone)
    for zone in extra_zones:
        if any(z.id == zone.id for z in zones):
            raise reader.fail("no_fly", f"duplicate zone id {short(zone.id)} (in the scenario and a field file)")
        zones.append(zone)
    if len(zones) > MAX_ZONES:
        raise reader.fail("no_fly", f"{len(zones)} zones: at most {MAX_ZONES}")
    return Airspace(zones=tuple(zones), margin=margin, max_altitude=top, fence=fence, separation=separation)


def parse_zone(reader: Reader, value, where: str, *, polygon: Polygon | None = None) -> Zone:
    """One zone of ``no_fly`` (``polygon``: its outline read already, from a field file's feature)."""
    item = reader.mapping(value, where, ZONE_KEYS, required=("id",))
    zid = reader.identifier(item["id"], f"{where}.id")
    if polygon is not None:
        item = {**item, "polygon": None}
    if ("polygon" in item) == ("circle" in item):
        raise reader.fail(where, "give a polygon or a circle: {center, radius}, one of them")
    circle = None
    if polygon is not None:
        pass
    elif "polygon" in item:
        polygon = parse_polygon(reader, item["polygon"], f"{where}.polygon")
        if "holes" in item:
            polygon = with_holes(reader, polygon, item["holes"], f"{where}.holes")
    else:
        if "holes" in item:
            raise reader.fail(f"{where}.holes", "a circle has no holes")
        c = reader.mapping(item["circle"], f"{where}.circle", CIRCLE_KEYS, required=("center", "radius"))
        center = reader.point(c["center"], f"{where}.circle.center")
        radius = reader.number(c["radius"], f"{where}.circle.radius", positive=True, maximum=MAX_LENGTH)
        circle, polygon = (*center, radius), circle_polygon(center, radius)
    floor = reader.number(item["floor"], f"{where}.floor", minimum=0.0, maximum=MAX_ALTITUDE) \
        if "floor" in item else None
    ceiling = reader.number(item["ceiling"], f"{where}.ceiling", positive=True, maximum=MAX_ALTITUDE) \
        if "ceiling" in item else None
    if floor is not None and ceiling is not None and floor >= ceiling:
        raise reader.fail(f"{where}.ceiling", f"{ceiling:g} m is not above the floor {floor:g} m")
    margin = reader.number(item["margin"], f"{where}.margin", minimum=0.0, maximum=MAX_LENGTH) \
        if "margin" in item else None
    return Zone(id=zid, polygon=polygon, floor=floor, ceiling=ceiling, margin=margin, circle=circle)


def check_airspace(reader: Reader, airspace: Airspace, base: tuple[float, float], uavs: Sequence[UAV]) -> None:
    """Refuse a UAV above ``max_altitude``, a fixed wing or VTOL that a zone keeps out (its band holds the
    wing's altitude) or a fence keeps in (their turns are not yet routed round them; a zone under or over it is
    no matter), and a base inside a zone a UAV keeps out of or outside the fence."""
    for i, uav in enumerate(uavs):
        if uav.altitude > airspace.max_altitude + 1e-9:
            raise reader.fail(f"uavs[{i}].altitude", f"{uav.altitude:g} m is above airspace.max_altitude "
                                                     f"{airspace.max_altitude:g} m")
        blocking = [z.id for z in airspace.zones if airspace.applies(z, uav.altitude)]
        if uav.fixed_wing and (blocking or airspace.fence is not None):
            what = f"no_fly zone {short(blocking[0])} keeps it out" if blocking else "the fence keeps it in"
            raise reader.fail(f"uavs[{i}].airframe", f"{uav.id} is a {uav.airframe} and {what}: its turns and run-ins "
                                                     "are planned round zones for multirotors only so far")
    here = Point(base)
    for uav in uavs:
        for zone in airspace.zones:
            if airspace.applies(zone, uav.altitude) and airspace.grown(zone).covers(here):
                raise reader.fail("base", f"{base[0]:g}, {base[1]:g} is inside no_fly zone {short(zone.id)} or its "
                                          f"{airspace.zone_margin(zone):g} m margin ({uav.id} at "
                                          f"{uav.altitude:g} m could not leave it)")
    if airspace.fence is not None and not airspace.fence.contains(here):
        raise reader.fail("airspace.fence", f"the base {base[0]:g}, {base[1]:g} is outside the fence")


def cut_regions(reader: Reader, airspace: Airspace, regions: Sequence[Region], uavs: Mapping[str, UAV]
                ) -> tuple[tuple[Region, ...], tuple[Cut, ...]]:
    """``regions`` without what the zones (grown by their margins) take at the altitude of any UAV that may
    scan each, and without what lies outside the fence; a region split in parts becomes ``id~1``, ``id~2``, ...
    (largest first). Returns the regions and the cuts (region, zone, m^2). A region left with nothing is
    refused, naming it."""
    out, cuts = [], []
    for k, region in enumerate(regions):
        altitudes = {uavs[u].altitude for u in region.scan_speed}
        rest, near = region.polygon, []
        reach = region.polygon.buffer(region_reach(uavs, region))
        for zone in airspace.zones:
            if not any(airspace.applies(zone, a) for a in altitudes):
                continue
            kept_out = airspace.grown(zone)
            taken = rest.intersection(kept_out).area
            if taken > 0:
                rest = rest.difference(kept_out)
                cuts.append(Cut(region=region.id, zone=zone.id, area_m2=float(taken)))
            if reach.intersects(kept_out):
                near.append(kept_out)
        if airspace.fence is not None:
            taken = rest.difference(airspace.fence).area
            if taken > 0:
                rest = rest.intersection(airspace.fence)
                cuts.append(Cut(region=region.id, zone="fence", area_m2=float(taken)))
        keep_out = shapely.union_all(near) if near else None
        if rest.equals(region.polygon):  # no zone takes any of it: the region as it is, however small
            out.append(replace(region, keep_out=keep_out) if keep_out is not None else region)
            continue
        pieces = sorted((p for p in _polygons(rest) if p.area >= MIN_PIECE_M2), key=lambda p: -p.area)
        if not pieces:
            raise reader.fail(f"regions[{k}]", f"{short(region.id)} has nothing left to survey outside the no_fly "
                                               "zones and their margins (and inside the fence)")
        for n, piece in enumerate(pieces, start=1):
            out.append(replace(region, id=region.id if len(pieces) == 1 else f"{region.id}~{n}",
                               polygon=shapely.normalize(piece), square=None, from_center=False, keep_out=keep_out))
    return tuple(out), tuple(cuts)


def region_reach(uavs: Mapping[str, UAV], region: Region) -> float:
    """How far past a region's edge its sweep lines can reach, m: half the widest swath of a UAV scanning it."""
    return max(uavs[u].scan_width for u in region.scan_speed) / 2


def _polygons(geometry) -> list[Polygon]:
    if isinstance(geometry, Polygon):
        return [] if geometry.is_empty else [geometry]
    if isinstance(geometry, MultiPolygon):
        return list(geometry.geoms)
    return [g for g in getattr(geometry, "geoms", []) if isinstance(g, Polygon)]


def airspace_document(airspace: Airspace) -> dict:
    """The ``no_fly`` and ``airspace`` entries of a scenario document that read to ``airspace``."""
    zones = []
    for z in airspace.zones:
        entry: dict = {"id": z.id}
        if z.circle is not None:
            entry["circle"] = {"center": [z.circle[0], z.circle[1]], "radius": z.circle[2]}
        else:
            entry["polygon"] = [[float(x), float(y)] for x, y in list(z.polygon.exterior.coords)[:-1]]
            if z.polygon.interiors:
                entry["holes"] = [[[float(x), float(y)] for x, y in list(h.coords)[:-1]] for h in z.polygon.interiors]
        for key in ("floor", "ceiling", "margin"):
            if getattr(z, key) is not None:
                entry[key] = getattr(z, key)
        zones.append(entry)
    limits: dict = {"margin": airspace.margin, "max_altitude": airspace.max_altitude,
                    "separation": {"horizontal": airspace.separation[0], "vertical": airspace.separation[1]}}
    if airspace.fence is not None:
        limits["fence"] = [[float(x), float(y)] for x, y in list(airspace.fence.exterior.coords)[:-1]]
    return {"no_fly": zones, "airspace": limits}

