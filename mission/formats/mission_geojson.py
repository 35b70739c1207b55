"""``mission.geojson``: the whole plan for GIS, RFC 7946 lon/lat: the base, regions, sweeps, photo footprints and
routes; lines crossing the antimeridian cut there into MultiLineStrings (RFC 7946 sec. 3.1.9).

Over a scenario's terrain the base and every route are 3-D, ``[lon, lat, altitude]`` (RFC 7946 sec. 3.1.1: the
third value is a height), the altitude in metres above mean sea level (the ground at the base plus the item's
height above home; the route starts and ends on the ground at the base), and those features say so in their
properties (``altitude_reference: "AMSL"``); regions, zones, sweeps and footprints stay 2-D (on the ground).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from shapely.geometry import Polygon

from mission.model.geodesy import Origin
from mission.model.scenario import Scenario, require_origin
from mission.stages.missions import UAVMission
from sim.items import Command

#: what the altitudes of a 3-D feature are: metres above mean sea level
AMSL = "AMSL"


def mission_geojson(scenario: Scenario, missions: Sequence[UAVMission]) -> dict:
    """A GeoJSON ``FeatureCollection``: the base (Point), every region (Polygon, holes as inner rings), each
    region's sweeps (MultiLineString, flying order), the photo footprints of every pass flown by a UAV with a
    camera survey (MultiPolygon, ``kind: footprints``), every UAV's route (LineString home ... home), and the
    no-fly zones (``kind: no_fly``, ``no_fly: true``, their band and margin) and the fence (``kind: fence``)."""
    origin = require_origin(scenario)
    terrain = getattr(scenario, "terrain", None)
    flown_by = {p.region: (m.uav.id, p) for m in missions for p in m.passes}
    if terrain is None:
        features = [_feature({"type": "Point", "coordinates": _lonlat(origin, [scenario.base])[0]}, kind="base")]
    else:
        ground = round(float(terrain.base_amsl), 3)
        features = [_feature({"type": "Point", "coordinates": [*_lonlat(origin, [scenario.base])[0], ground]},
                             kind="base", altitude_reference=AMSL)]
    for region in scenario.regions:
        uav, rp = flown_by.get(region.id, (None, None))
        props = {"kind": "region", "id": region.id, "area_m2": round(region.area, 1), "uav": uav}
        if rp is not None:
            props.update(sweep_angle_deg=round(rp.angle_deg, 3), turns=rp.turns)
        features.append(_feature(_polygon(origin, region.polygon), **props))
    airspace = scenario.airspace
    for zone in airspace.zones if airspace is not None else ():
        band = {key: getattr(zone, key) for key in ("floor", "ceiling") if getattr(zone, key) is not None}
        features.append(_feature(_polygon(origin, zone.polygon), kind="no_fly", no_fly=True, id=zone.id,
                                 margin_m=airspace.zone_margin(zone), **band,
                                 **({"radius_m": zone.circle[2]} if zone.circle is not None else {})))
    if airspace is not None and airspace.fence is not None:
        features.append(_feature(_polygon(origin, airspace.fence), kind="fence", max_altitude_m=airspace.max_altitude))
    for m in missions:
        if m.sorties:
            features += _sortie_features(origin, m, terrain)
            continue
        for rp in m.passes:
            features.append(_feature({"type": "MultiLineString",
                                      "coordinates": [part for line in rp.lines for part in _cut(origin, line)]},
                                     kind="sweeps", region=rp.region, uav=m.uav.id,
                                     sweep_angle_deg=round(rp.angle_deg, 3), turns=rp.turns,
                                     sweep_length_m=round(rp.sweep_length_m, 2), scan_speed_m_s=rp.scan_speed))
        features += _footprint_features(origin, m)
        if m.items:
            features.append(_feature(_route_geometry(origin, m.home, m.items, terrain), kind="route",
                                     uav=m.uav.id, altitude_m=m.uav.altitude,
                                     flight_distance_m=round(m.flight_distance_m, 2),
                                     scan_distance_m=round(m.scan_distance_m, 2), **_reference(terrain)))
    return {"type": "FeatureCollection", "name": scenario.name, "features": features}


def _footprint_features(origin: Origin, mission: UAVMission) -> list[dict]:
    """Per region pass of a UAV with a camera survey, the ground footprints of its photos (a MultiPolygon of
    rectangles, neighbours overlapping by the survey's overlaps) with the camera's numbers as properties."""
    from mission.stages.photos import pass_footprints

    survey = getattr(mission.uav, "survey", None)
    features = []
    for region, corners in pass_footprints(mission).items():
        if not len(corners):
            continue
        rings = [[[*ring, ring[0]]] for ring in (_lonlat(origin, c) for c in corners)]
        features.append(_feature({"type": "MultiPolygon", "coordinates": rings}, kind="footprints", region=region,
                                 uav=mission.uav.id, photos=len(corners), gsd_cm=round(survey.gsd_cm, 4),
                                 footprint_m=[round(survey.footprint_side_m, 3), round(survey.footprint_front_m, 3)],
                                 side_overlap=survey.side_overlap, front_overlap=survey.front_overlap,
                                 trigger_distance_m=round(survey.trigger_distance_m, 3)))
    return features


def _route_geometry(origin: Origin, home, items, terrain) -> dict:
    """A UAV's route home ... home through its nav items (return to launch left out): 2-D, or over a terrain
    3-D with the altitudes above mean sea level (home on the ground at the base)."""
    nav = [i for i in items if i.is_nav and i.command != Command.NAV_RETURN_TO_LAUNCH]
    path = [home, *((i.x, i.y) for i in nav), home]
    if terrain is None:
        return _line_geometry(_cut(origin, path))
    base = float(terrain.base_amsl)
    return _line_geometry(_cut(origin, path, [base, *(base + float(i.z) for i in nav), base]))


def _reference(terrain) -> dict:
    """The properties saying what a 3-D feature's altitudes are (none without a terrain)."""
    return {} if terrain is None else {"altitude_reference": AMSL}


def _sortie_features(origin: Origin, m: UAVMission, terrain=None) -> list[dict]:
    """A UAV flown in sorties: per sortie the sweeps of each of its parts and its route (home ... home),
    with ``sortie`` (1, 2, ...) and ``part`` (the region id, ``id#k`` for a part) properties."""
    out = []
    for k, sortie in enumerate(m.sorties, 1):
        for rp, part in zip(sortie.mission.passes, sortie.parts):
            out.append(_feature({"type": "MultiLineString",
                                 "coordinates": [seg for line in rp.lines for seg in _cut(origin, line)]},
                                kind="sweeps", region=rp.region, part=part.name, sortie=k, uav=m.uav.id,
                                sweep_angle_deg=round(rp.angle_deg, 3), turns=rp.turns,
                                sweep_length_m=round(rp.sweep_length_m, 2), scan_speed_m_s=rp.scan_speed))
        out.append(_feature(_route_geometry(origin, m.home, sortie.mission.items, terrain), kind="route",
                            uav=m.uav.id, sortie=k, altitude_m=m.uav.altitude, takeoff_s=round(sortie.takeoff_s, 3),
                            flight_s=round(sortie.flight_s, 3),
                            flight_distance_m=round(sortie.mission.flight_distance_m, 2),
                            scan_distance_m=round(sortie.mission.scan_distance_m, 2), **_reference(terrain)))
    return out


def _feature(geometry: dict, **properties) -> dict:
    return {"type": "Feature", "properties": properties, "geometry": geometry}


def _lonlat(origin: Origin, points) -> list[list[float]]:
    xy = np.asarray(points, float).reshape(-1, 2)
    lat, lon, _ = origin.to_geodetic(xy[:, 0], xy[:, 1], 0.0)
    return [[round(float(a), 8), round(float(b), 8)] for a, b in zip(np.atleast_1d(lon), np.atleast_1d(lat))]


def _line_geometry(parts: list[list[list[float]]]) -> dict:
    """A LineString of one part, else a MultiLineString."""
    if len(parts) == 1:
        return {"type": "LineString", "coordinates": parts[0]}
    return {"type": "MultiLineString", "coordinates": parts}


def _cut(origin: Origin, points, heights=None) -> list[list[list[float]]]:
    """The polyline ``points`` (``[k, 2]`` local m) in [lon, lat] (with ``heights`` ``[k]`` m, [lon, lat, height]),
    cut where it crosses the antimeridian.

    Each crossing is found on the local straight segment (by bisection) and ends one part at lon +-180 and
    starts the next at -+180, same latitude (and the height interpolated along the segment).
    """
    xy = np.asarray(points, float).reshape(-1, 2)
    lonlat = _lonlat(origin, xy)
    if heights is not None:
        lonlat = [[*p, round(float(h), 3)] for p, h in zip(lonlat, heights)]
    parts, part = [], [lonlat[0]]
    for k in range(1, len(xy)):
        if abs(lonlat[k][0] - lonlat[k - 1][0]) > 180.0:
            lat, t = _crossing_latitude(origin, xy[k - 1], xy[k], a_positive=lonlat[k - 1][0] > 0)
            side = 180.0 if lonlat[k - 1][0] > 0 else -180.0
            height = [] if heights is None else [round(float(heights[k - 1] + t * (heights[k] - heights[k - 1])), 3)]
            parts.append([*part, [side, lat, *height]])
            part = [[-side, lat, *height]]
        part.append(lonlat[k])
    parts.append(part)
    return parts


def _crossing_latitude(origin: Origin, a: np.ndarray, b: np.ndarray, *, a_positive: bool) -> tuple[float, float]:
    """Latitude (deg, 8 decimals) where the local segment ``a -> b`` (m) meets the antimeridian, and the fraction
    of the way from ``a`` there; ``a_positive``: ``a`` lies at lon > 0."""
    low, high = 0.0, 1.0  # fraction along a -> b: low on a's side, high on b's
    for _ in range(60):
        mid = 0.5 * (low + high)
        _, lon, _ = origin.to_geodetic(*(a + mid * (b - a)), 0.0)
        if (lon > 0) == a_positive:
            low = mid
        else:
            high = mid
    lat, _, _ = origin.to_geodetic(*(a + low * (b - a)), 0.0)
    return round(float(lat), 8), low


def _polygon(origin: Origin, polygon: Polygon) -> dict:
    from shapely.geometry.polygon import orient

    polygon = orient(polygon, 1.0)  # RFC 7946: exterior counter-clockwise, holes clockwise
    return {"type": "Polygon", "coordinates": [_lonlat(origin, polygon.exterior.coords),
                                               *(_lonlat(origin, r.coords) for r in polygon.interiors)]}
