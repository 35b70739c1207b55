"""Regions from a KML or KMZ file of field boundaries (Google Earth, QGIS, farm management software).

Every ``Placemark`` with a ``Polygon`` (or a ``MultiGeometry`` of one polygon) is one region: its
``outerBoundaryIs`` ring the field, its ``innerBoundaryIs`` rings no-scan holes (coordinates ``lon,lat[,alt]``,
WGS-84, KML 2.2 sec. 16.9), its ``name`` the region id (an ``id`` data field wins), and its ``ExtendedData``
(``Data name=...`` or a schema's ``SimpleData name=...``) the same attributes as the GeoJSON features of
:mod:`mission.inputs.geojson`: ``scan_speed.<uav>`` / ``drag.<uav>`` (an empty value: cannot scan), ``sweep_angle``,
``crosshatch``. The attributes and the outlines are then checked by the GeoJSON loader's own functions, so
both formats give the same errors (with ``Placemark[k]`` in place of ``features[k]``). A ``.kmz`` is a ZIP
holding ``doc.kml`` (or its first ``.kml``).

The XML is parsed by lxml with entity expansion and network access off (no XXE, no billion laughs).
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Mapping
from pathlib import Path

from lxml import etree

from mission.errors import ScenarioError
from mission.inputs.files import read_bytes
from mission.inputs.geojson import (
    FieldFile,
    attributed_region,
    claim_id,
    feature_zone,
    geometry_polygon,
    region_properties,
)
from mission.inputs.reader import Reader
from mission.model.geodesy import Origin
from mission.model.limits import MAX_INPUT_BYTES, MAX_REGIONS, short
from mission.model.scenario import UAV, Region

_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_comments=True)


def _local(tag) -> str:
    return etree.QName(tag).localname if isinstance(tag, str) else ""


def _children(element, name: str) -> list:
    return [child for child in element if _local(child.tag) == name]


def _descendants(element, name: str) -> list:
    return [child for child in element.iter() if _local(child.tag) == name]


def read_kml_fields(path: str | Path, origin: Origin, uavs: Mapping[str, UAV],
                    default_speeds: Mapping[str, float] | None = None) -> tuple[Region, ...]:
    """The regions and no-fly zones (placemarks whose ExtendedData says ``no_fly`` true) of a KML (or KMZ) file's
    polygon placemarks, in local metres around ``origin``; a field placemark without scan speeds (a plain Google
    Earth one) takes ``default_speeds`` (the scenario's ``defaults:``)."""
    path = Path(path)
    reader = Reader(path)
    root = _parse(path)
    placemarks = _descendants(root, "Placemark")
    if not placemarks:
        raise reader.fail("Placemark", "no placemarks: expected one Polygon placemark per field")
    if len(placemarks) > MAX_REGIONS:
        raise reader.fail("Placemark", f"{len(placemarks)} placemarks: at most {MAX_REGIONS} regions")
    regions, zones, seen = [], [], set()
    for k, mark in enumerate(placemarks):
        where = f"Placemark[{k}]"
        props = region_properties(reader, _extended_data(mark), f"{where}.ExtendedData")
        names = _children(mark, "name")
        fallback = names[0].text.strip() if names and names[0].text else None
        rid = reader.identifier(props.get("id", fallback), f"{where}.name")
        claim_id(reader, rid, seen, f"{where}.name")
        polygon = geometry_polygon(reader, _geometry(reader, mark, where), f"{where}.geometry", origin)
        if props.get("no_fly") is True:
            zones.append(feature_zone(reader, rid, polygon, props, f"{where}.ExtendedData"))
            continue
        regions.append(attributed_region(reader, rid, polygon, props, f"{where}.ExtendedData", uavs,
                                         default_speeds))
    return FieldFile(tuple(regions), tuple(zones))


def _parse(path: Path):
    """The root element of the KML document (from the KMZ's ``doc.kml`` for a ZIP)."""
    data = read_bytes(path)
    where = str(path)
    if data[:4] == b"PK\x03\x04":
        try:
            with zipfile.ZipFile(io.BytesIO(data)) as archive:
                kmls = [i for i in archive.infolist() if i.filename.lower().endswith(".kml")]
                if not kmls:
                    raise ScenarioError(where, "", "a KMZ without a .kml document inside")
                info = next((i for i in kmls if i.filename.lower() == "doc.kml"), kmls[0])
                if info.file_size > MAX_INPUT_BYTES:
                    raise ScenarioError(where, info.filename, f"larger than the {MAX_INPUT_BYTES // 1_000_000} MB "
                                                              "input limit once unpacked")
                data = archive.read(info)[:MAX_INPUT_BYTES + 1]
        except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError, EOFError) as exc:
            raise ScenarioError(where, "", f"not a readable KMZ (ZIP) file: {exc}") from None
    try:
        root = etree.fromstring(data, _PARSER)
    except etree.XMLSyntaxError as exc:
        line = exc.position[0] if exc.position else exc.lineno
        raise ScenarioError(where, f"line {line}", f"malformed KML: {exc.msg}") from None
    if root is None or _local(root.tag) != "kml":
        raise ScenarioError(where, "kml", "expected a KML document (root element <kml>)")
    return root


def _extended_data(mark) -> dict:
    """``{name: value}`` of a placemark's ``ExtendedData`` (``Data`` and ``SimpleData``), numbers and booleans
    converted from their text, empty values as None (cannot scan, like GeoJSON's null)."""
    values = {}
    for data in _children(mark, "ExtendedData"):
        for item in data.iter():
            kind = _local(item.tag)
            if kind == "Data":
                value = next((v.text for v in _children(item, "value")), None)
            elif kind == "SimpleData":
                value = item.text
            else:
                continue
            name = item.get("name")
            if name in ("id", "name"):
                values[name] = value.strip() if value and value.strip() else None  # names stay text ("12")
            elif name:
                values[name] = _value(value)
    return values


def _value(text):
    if text is None or not text.strip():
        return None
    text = text.strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _geometry(reader: Reader, mark, where: str) -> dict:
    """The placemark's polygon as a GeoJSON ``Polygon`` (rings of ``[lon, lat]``), for :func:`geometry_polygon`."""
    polygons = _descendants(mark, "Polygon")
    if len(polygons) != 1:
        kinds = sorted({_local(g.tag) for g in mark.iter() if _local(g.tag) in
                        ("Point", "LineString", "LinearRing", "Model", "Track", "MultiTrack")})
        if not polygons:
            raise reader.fail(f"{where}.geometry", f"expected a Polygon geometry, got {', '.join(kinds) or 'none'}")
        raise reader.fail(f"{where}.geometry", f"a MultiGeometry of {len(polygons)} polygons: give each part its "
                                               "own placemark")
    polygon = polygons[0]
    rings = []
    for boundary in ("outerBoundaryIs", "innerBoundaryIs"):
        for b in _children(polygon, boundary):
            for ring in _children(b, "LinearRing"):
                rings.append(_coordinates(reader, ring, f"{where}.geometry.coordinates[{len(rings)}]"))
    if not rings or not _children(polygon, "outerBoundaryIs"):
        raise reader.fail(f"{where}.Polygon", "expected an outerBoundaryIs LinearRing")
    return {"type": "Polygon", "coordinates": rings}


def _coordinates(reader: Reader, ring, where: str) -> list:
    text = " ".join(c.text or "" for c in _children(ring, "coordinates"))
    points = []
    for k, position in enumerate(text.split()):
        parts = position.split(",")
        try:
            values = [float(p) for p in parts]
        except ValueError:
            raise reader.fail(f"{where}[{k}]", f"expected lon,lat[,alt], got {short(position)}") from None
        if len(values) < 2:
            raise reader.fail(f"{where}[{k}]", f"expected lon,lat[,alt], got {short(position)}")
        points.append(values[:2])
    return points
