"""Regions from a GeoJSON file of lon/lat field boundaries (as QGIS or a farm system exports them).

Each feature is one region: a ``Polygon`` geometry (or a ``MultiPolygon`` of one part, as QGIS often
writes; WGS-84 lon/lat, RFC 7946; inner rings are no-scan holes) and properties ``id`` (or ``name``),
``scan_speed`` or ``drag`` (a mapping of UAV id to a number, as in the scenario file, or flat attributes
``scan_speed.<uav>`` / ``drag.<uav>`` as an attribute table holds them) and optionally ``sweep_angle``. Other
attributes are ignored with a warning. The outline is converted to the scenario's local metres around its
``origin`` with :mod:`mission.model.geodesy`.

Positions are refused, naming the feature, outside lon [-180, 180] / lat [-90, 90], further from the origin
than :data:`mission.model.geodesy.MAX_RANGE_M`, or when they look like [lat, lon] (swapping them would bring a field
beyond that range within it). A ``crs`` member (GeoJSON 2008; RFC 7946 removed it) other than WGS-84 lon/lat
is refused.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj

from mission.errors import ScenarioError
from mission.inputs.files import DuplicateKey, json_document, read_text
from mission.inputs.reader import Reader, parse_polygon, parse_speeds, with_holes
from mission.model.geodesy import MAX_RANGE_M, Origin
from mission.model.limits import MAX_REGIONS, MAX_VERTICES, short
from mission.model.scenario import UAV, Region

FEATURE_PROPERTIES = {"id", "name", "scan_speed", "drag", "sweep_angle", "crosshatch", "no_fly", "floor", "ceiling",
                      "margin"}


def read_fields(path: str | Path, origin: Origin, uavs: Mapping[str, UAV],
                default_speeds: Mapping[str, float] | None = None) -> tuple[Region, ...]:
    """The regions and no-fly zones (features with ``no_fly: true``, their ``floor``, ``ceiling`` and ``margin``)
    of a GeoJSON ``FeatureCollection`` (or single ``Feature``) of polygons, in local metres; a field feature
    without scan speeds takes ``default_speeds`` (the scenario's ``defaults:``)."""
    path = Path(path)
    reader = Reader(path)
    text = read_text(path)
    try:
        document = json_document(text)
    except DuplicateKey as exc:
        raise ScenarioError(str(path), "", f"malformed JSON: {exc}") from None
    except RecursionError:
        raise ScenarioError(str(path), "", "malformed JSON: nested too deeply") from None
    except json.JSONDecodeError as exc:
        raise ScenarioError(str(path), f"line {exc.lineno}", f"malformed JSON: {exc.msg}") from None
    if not isinstance(document, Mapping) or document.get("type") not in ("FeatureCollection", "Feature"):
        raise reader.fail("type", "expected a GeoJSON FeatureCollection or Feature")
    _check_crs(reader, document.get("crs"), "crs")
    features = document.get("features") if document["type"] == "FeatureCollection" else [document]
    if not isinstance(features, list) or not features:
        raise reader.fail("features", "expected a non-empty list of features")
    if len(features) > MAX_REGIONS:
        raise reader.fail("features", f"{len(features)} features: at most {MAX_REGIONS} regions")
    regions, zones, seen = [], [], set()
    for k, feature in enumerate(features):
        where = f"features[{k}]"
        if not isinstance(feature, Mapping) or feature.get("type") != "Feature":
            raise reader.fail(where, "expected a GeoJSON Feature")
        _check_crs(reader, feature.get("crs"), f"{where}.crs")
        props = region_properties(reader, feature.get("properties") or {}, f"{where}.properties")
        rid = reader.identifier(props.get("id", feature.get("id", props.get("name"))), f"{where}.properties.id")
        claim_id(reader, rid, seen, f"{where}.properties.id")
        polygon = geometry_polygon(reader, feature.get("geometry"), f"{where}.geometry", origin)
        if props.get("no_fly") is True:
            zones.append(feature_zone(reader, rid, polygon, props, f"{where}.properties"))
            continue
        regions.append(attributed_region(reader, rid, polygon, props, f"{where}.properties", uavs,
                                         default_speeds))
    return FieldFile(tuple(regions), tuple(zones))


@dataclass(frozen=True)
class FieldFile:
    """What a GeoJSON or KML field file holds: its regions, and its no-fly zones (features marked
    ``no_fly: true``)."""

    regions: tuple[Region, ...]
    zones: tuple = ()


def feature_zone(reader: Reader, zid: str, polygon, props: Mapping, where: str):
    """The no-fly zone ``zid`` over ``polygon`` with the ``floor``, ``ceiling`` and ``margin`` attributes of
    ``props`` (m, as a scenario's ``no_fly`` entry takes them)."""
    from mission.inputs.airspace import parse_zone

    item = {"id": zid, **{key: props[key] for key in ("floor", "ceiling", "margin") if props.get(key) is not None}}
    return parse_zone(reader, item, where, polygon=polygon)


def claim_id(reader: Reader, rid: str, seen: set, where: str) -> None:
    """Add ``rid`` to ``seen``; a duplicate is an error at ``where``."""
    if rid in seen:
        raise reader.fail(where, f"duplicate region id {short(rid)}")
    seen.add(rid)


def attributed_region(reader: Reader, rid: str, polygon, props: Mapping, where: str, uavs,
                      default_speeds: Mapping[str, float] | None = None) -> Region:
    """The region ``rid`` over ``polygon`` with the attributes ``props`` (folded by :func:`region_properties`) give:
    scan speeds, ``sweep_angle``, ``crosshatch``; errors name ``where`` (the properties' location)."""
    speeds = parse_speeds(reader, props, where, uavs, default_speeds)
    angle = reader.number(props["sweep_angle"], f"{where}.sweep_angle") if "sweep_angle" in props else None
    crosshatch = props.get("crosshatch", False)
    if not isinstance(crosshatch, bool):
        raise reader.fail(f"{where}.crosshatch", f"expected true or false, got {short(crosshatch)}")
    return Region(id=rid, polygon=polygon, scan_speed=speeds, sweep_angle=angle, crosshatch=crosshatch)


def region_properties(reader: Reader, value, where: str) -> dict:
    """The feature's properties with flat ``scan_speed.<uav>`` / ``drag.<uav>`` attributes folded into
    mappings; unknown attributes are dropped with a warning."""
    if not isinstance(value, Mapping):
        raise reader.fail(where, "expected a mapping")
    props, ignored = {}, []
    for key, item in value.items():
        table, dot, uav = str(key).partition(".")
        if dot and table in ("scan_speed", "drag"):
            if item is not None:
                props.setdefault(table, {})
                if not isinstance(props[table], dict):
                    raise reader.fail(f"{where}.{key}", f"give {table} either as a mapping or as {table}.<uav>")
                props[table][uav] = item
        elif key in FEATURE_PROPERTIES:
            if key in props:
                raise reader.fail(f"{where}.{key}", f"give {key} either as a mapping or as {key}.<uav>")
            if key in ("no_fly", "crosshatch") and item is not None and not isinstance(item, bool):
                # "true", 1, yes: a zone surveyed as a field, or a field taken for a zone, is no typo to pass
                raise reader.fail(f"{where}.{key}", f"expected true or false, got {short(item)}")
            props[key] = item
        else:
            ignored.append(str(key))
    if ignored:
        warnings.warn(f"{reader.path}: {where}: ignoring attributes {short(', '.join(ignored), 200)} "
                      f"(used: {', '.join(sorted(FEATURE_PROPERTIES))}, scan_speed.<uav>, drag.<uav>)", stacklevel=2)
    return props


def geometry_polygon(reader: Reader, geometry, where: str, origin: Origin):
    kind = geometry.get("type") if isinstance(geometry, Mapping) else type(geometry).__name__
    if kind == "MultiPolygon" and isinstance(geometry.get("coordinates"), list):
        parts = geometry["coordinates"]
        if len(parts) != 1:
            raise reader.fail(where, f"a MultiPolygon of {len(parts)} parts: give each part its own feature")
        geometry, where = {"type": "Polygon", "coordinates": parts[0]}, f"{where}.coordinates[0]"
    elif kind != "Polygon":
        raise reader.fail(where, f"expected a Polygon geometry, got {short(kind)}")
    rings = geometry.get("coordinates")
    if not isinstance(rings, list) or not rings:
        raise reader.fail(f"{where}.coordinates", "expected a list of linear rings")
    lonlat = [_ring(reader, ring, f"{where}.coordinates[{r}]") for r, ring in enumerate(rings)]
    _check_range(reader, np.concatenate(lonlat), where, origin)
    local = []
    for ring in lonlat:
        east, north, _ = origin.to_local(ring[:, 1], ring[:, 0])
        local.append([[float(e), float(n)] for e, n in zip(east, north)])
    polygon = parse_polygon(reader, local[0], f"{where}.coordinates[0]")
    if len(local) > 1:
        polygon = with_holes(reader, polygon, local[1:], f"{where}.coordinates", first_index=1)
    return polygon


def _ring(reader: Reader, ring, where: str) -> np.ndarray:
    """The ``[k, 2]`` lon/lat degrees of a linear ring."""
    if not isinstance(ring, list) or len(ring) < 3:
        raise reader.fail(where, "expected a ring of at least 3 [lon, lat] positions")
    if len(ring) > MAX_VERTICES:
        raise reader.fail(where, f"{len(ring)} positions: at most {MAX_VERTICES} per region")
    lonlat = []
    for p, position in enumerate(ring):
        if not isinstance(position, list) or len(position) < 2:
            raise reader.fail(f"{where}[{p}]", f"expected [lon, lat], got {short(position)}")
        lon = reader.number(position[0], f"{where}[{p}][0]")
        lat = reader.number(position[1], f"{where}[{p}][1]")
        if not -180.0 <= lon <= 180.0:
            raise reader.fail(f"{where}[{p}][0]", f"longitude {lon:g} outside [-180, 180] (positions are [lon, lat])")
        if not -90.0 <= lat <= 90.0:
            raise reader.fail(f"{where}[{p}][1]", f"latitude {lat:g} outside [-90, 90] (positions are [lon, lat])")
        lonlat.append((lon, lat))
    return np.array(lonlat)


def _check_range(reader: Reader, lonlat: np.ndarray, where: str, origin: Origin) -> None:
    """Refuse a polygon (``[k, 2]`` lon/lat) beyond the local frame's range, or one that looks [lat, lon]."""
    far = float(origin.distance_to(lonlat[:, 1], lonlat[:, 0]).max())
    if far <= MAX_RANGE_M:
        return
    if np.abs(lonlat[:, 0]).max() <= 90.0:
        swapped = float(origin.distance_to(lonlat[:, 0], lonlat[:, 1]).max())
        if swapped <= MAX_RANGE_M:
            raise reader.fail(where, f"lat/lon look swapped: GeoJSON positions are [lon, lat] (as given the field "
                                     f"is {far / 1000:.0f} km from the origin, swapped {swapped / 1000:.1f} km)")
    raise reader.fail(where, f"{far / 1000:.1f} km from the origin, beyond the {MAX_RANGE_M / 1000:.0f} km the "
                             "local projection is accurate for (move the scenario's origin nearer)")


#: the CRS every GeoJSON position is in (RFC 7946 sec. 4)
_LONLAT = pyproj.CRS("OGC:CRS84")


def _check_crs(reader: Reader, crs, where: str) -> None:
    """Accept no ``crs`` or a named WGS-84 lon/lat one (``urn:ogc:def:crs:OGC:1.3:CRS84``, ``EPSG:4326``)."""
    if crs is None:
        return
    properties = crs.get("properties") if isinstance(crs, Mapping) and crs.get("type") == "name" else None
    name = properties.get("name") if isinstance(properties, Mapping) else None
    known = None
    if isinstance(name, str) and len(name) <= 200:
        try:
            known = pyproj.CRS.from_user_input(name)
        except pyproj.exceptions.CRSError:
            known = None
    if known is not None and known.equals(_LONLAT, ignore_axis_order=True):
        return
    said = f"{name!r} ({known.name})" if known is not None else short(crs)
    raise reader.fail(where, f"{said} is not WGS-84 lon/lat: GeoJSON positions are WGS-84 [lon, lat] (RFC 7946 "
                             "removed the crs member); reproject the file to EPSG:4326, e.g. ogr2ogr -t_srs EPSG:4326")
