"""Regions from a GeoJSON file of lon/lat polygons, holes, and bad geometry rejected in one line (exit 2,
nothing written)."""

import json

import numpy as np
import pytest
import yaml
from conftest import SCENARIOS

from mission.cli.main import main
from mission.inputs.scenario_file import load_scenario
from mission.model.geodesy import Origin

ORIGIN = {"lat": 46.4925, "lon": 6.734, "alt": 520.0}
UAVS = [{"id": "U1", "max_speed": 12, "altitude": 40, "scan_width": 25}]


def lonlat(points):
    """Local metres around ORIGIN -> GeoJSON [lon, lat] positions."""
    xy = np.asarray(points, float)
    lat, lon, _ = Origin(**ORIGIN).to_geodetic(xy[:, 0], xy[:, 1], 0.0)
    return [[float(a), float(b)] for a, b in zip(lon, lat)]


def feature(geometry, **properties):
    return {"type": "Feature", "properties": {"id": "F1", "scan_speed": {"U1": 8}, **properties},
            "geometry": geometry}


def polygon(*rings):
    return {"type": "Polygon", "coordinates": [lonlat(r) for r in rings]}


def write(tmp_path, features, *, origin=True, collection=True):
    (tmp_path / "fields.geojson").write_text(json.dumps(
        {"type": "FeatureCollection", "features": features} if collection else features))
    document = {"uavs": UAVS, "regions_geojson": "fields.geojson"}
    if origin:
        document["origin"] = ORIGIN
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


SQUARE = [[0, 0], [200, 0], [200, 150], [0, 150], [0, 0]]
HOLE = [[50, 50], [80, 50], [80, 90], [50, 90], [50, 50]]


def test_fields_become_regions_in_local_metres(tmp_path):
    """A lon/lat polygon with an inner ring becomes a region in local metres (< 1 cm) with a hole, its area
    excluding the hole."""
    scenario = load_scenario(write(tmp_path, [feature(polygon(SQUARE, HOLE))]))
    (region,) = scenario.regions
    assert region.id == "F1" and region.scan_speed == {"U1": 8.0}
    assert len(region.polygon.interiors) == 1
    assert region.area == pytest.approx(200 * 150 - 30 * 40, abs=0.5)
    xy = np.asarray(region.polygon.exterior.coords)
    assert np.abs(np.sort(xy[:, 0]) - np.sort(np.array(SQUARE)[:, 0])).max() < 0.01


def test_qgis_style_features_load(tmp_path, recwarn):
    """What QGIS writes: a one-part MultiPolygon, flat scan_speed.<uav> attributes (null = cannot scan) and
    other attributes, which are ignored with a warning naming them."""
    qgis = {"type": "Feature", "properties": {"name": "F7", "crop": "vines", "scan_speed.U1": 6.5,
                                              "scan_speed.U2": None},
            "geometry": {"type": "MultiPolygon", "coordinates": [[lonlat(SQUARE), lonlat(HOLE)]]}}
    (region,) = load_scenario(write(tmp_path, [qgis])).regions
    assert region.id == "F7" and region.scan_speed == {"U1": 6.5} and len(region.polygon.interiors) == 1
    assert region.area == pytest.approx(200 * 150 - 30 * 40, abs=0.5)
    assert any("crop" in str(w.message) for w in recwarn)


def test_shipped_terraces_read_their_geojson():
    """terraces.yaml takes five fields from terraces.geojson (two with holes) besides its two own regions."""
    scenario = load_scenario(SCENARIOS / "terraces.yaml")
    ids = [r.id for r in scenario.regions]
    assert ids[:2] == ["orchard-pond", "meadow"] and len(ids) == 7
    holes = {r.id: len(r.polygon.interiors) for r in scenario.regions}
    assert holes["terrace-chapel"] == 1 and holes["terrace-gully"] == 1 and holes["orchard-pond"] == 1
    assert all(not r.polygon.convex_hull.equals(r.polygon) for r in scenario.regions if r.id.startswith("terrace"))


BAD = {
    "point": ([feature({"type": "Point", "coordinates": lonlat([[0, 0]])[0]})], "Polygon"),
    "multipolygon": ([feature({"type": "MultiPolygon", "coordinates": [[lonlat(SQUARE)], [lonlat(HOLE)]]})],
                     "2 parts"),
    "line": ([feature({"type": "LineString", "coordinates": lonlat(SQUARE)})], "Polygon"),
    "self-intersecting": ([feature(polygon([[0, 0], [200, 150], [200, 0], [0, 150], [0, 0]]))],
                          "self-intersecting"),
    "zero-area": ([feature(polygon([[0, 0], [100, 0], [200, 0], [0, 0]]))], "zero area"),
    "hole-outside": ([feature(polygon(SQUARE, [[300, 0], [350, 0], [350, 40], [300, 0]]))],
                     "coordinates[1]: hole is not inside"),
    "no-speeds": ([{"type": "Feature", "properties": {"id": "F1"}, "geometry": polygon(SQUARE)}], "scan_speed"),
    "not-a-feature": ([{"type": "Polygon", "coordinates": [lonlat(SQUARE)]}], "Feature"),
    # a zone marked "true" or 1 was surveyed as a field, without a word
    "no-fly-a-string": ([{"type": "Feature", "properties": {"id": "Z", "no_fly": "true", "scan_speed.A": 5},
                          "geometry": polygon(SQUARE)}], "properties.no_fly: expected true or false, got 'true'"),
    "no-fly-a-number": ([{"type": "Feature", "properties": {"id": "Z", "no_fly": 1, "scan_speed.A": 5},
                          "geometry": polygon(SQUARE)}], "properties.no_fly: expected true or false, got 1"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_geojson_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, case):
    """Geometry that is not a valid polygon gets a one-line error naming the file and the feature, exit 2,
    and no output folder."""
    features, words = BAD[case]
    scenario = write(tmp_path, features)
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fields.geojson" in err and "features[0]" in err and words in err
    assert not out.exists()


def test_a_geojson_key_given_twice_is_refused_in_one_line(tmp_path, capsys):
    """A feature's properties giving ``no_fly`` twice (JSON keeps the last, so a zone could turn into a field
    unnoticed): one line naming the file and the key, exit 2, as YAML's key given twice is."""
    scenario = write(tmp_path, [{"type": "Feature", "properties": {"id": "F1", "scan_speed.A": 5},
                                 "geometry": polygon(SQUARE)}])
    path = tmp_path / "fields.geojson"
    path.write_text(path.read_text().replace('"id": "F1"', '"id": "F1", "no_fly": true, "no_fly": false', 1))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fields.geojson: malformed JSON: the key 'no_fly' is given twice" in err, err
    assert not out.exists()


def test_geojson_that_is_not_a_feature_collection_is_rejected(tmp_path, capsys):
    """A bare geometry instead of a FeatureCollection: one line, exit 2."""
    scenario = write(tmp_path, polygon(SQUARE), collection=False)
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(tmp_path / "out")]) == 2
    assert "FeatureCollection" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_geojson_needs_an_origin(tmp_path, capsys):
    """regions_geojson without origin cannot be placed in local metres: one line naming the field, exit 2."""
    scenario = write(tmp_path, [feature(polygon(SQUARE))], origin=False)
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "regions_geojson" in err and "origin" in err and err.count("\n") == 1


def test_malformed_geojson_names_the_line(tmp_path, capsys):
    """Broken JSON: one line with the file and the line number, exit 2."""
    scenario = write(tmp_path, [])
    (tmp_path / "fields.geojson").write_text('{"type": "FeatureCollection",\n "features": [}\n')
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "fields.geojson: line 2" in err and err.count("\n") == 1


@pytest.mark.parametrize("holes, words", [
    ([[[500, 500], [520, 500], [520, 520]]], "not inside"),
    ([[[10, 10], [60, 10], [60, 60], [10, 60]], [[40, 40], [90, 40], [90, 90], [40, 90]]], "overlaps"),
    ([[[10, 10], [60, 60], [60, 10], [10, 60]]], "self-intersecting"),
])
def test_bad_holes_in_yaml_exit_2(tmp_path, capsys, holes, words):
    """Holes outside the polygon, overlapping or self-intersecting: one line naming regions[0].holes, exit 2."""
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"uavs": UAVS, "regions": [
        {"id": "R", "polygon": [[0, 0], [200, 0], [200, 200], [0, 200]], "holes": holes,
         "scan_speed": {"U1": 5}}]}))
    assert main(["plan", "--no-pictures", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "regions[0].holes" in err and words in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("polygon_points, words", [
    ([[0, 0], [100, 100], [100, 0], [0, 100]], "self-intersecting"),
    ([[0, 0], [50, 50], [100, 100]], "zero area"),
])
def test_bad_yaml_polygons_exit_2(tmp_path, capsys, polygon_points, words):
    """Self-intersecting or zero-area polygons in the scenario: one line, exit 2, nothing written."""
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"uavs": UAVS, "origin": ORIGIN, "regions": [
        {"id": "R", "polygon": polygon_points, "scan_speed": {"U1": 5}}]}))
    assert main(["plan", "--no-pictures", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def swapped(ring):
    """GeoJSON positions written [lat, lon], the classic mistake."""
    return [[lat, lon] for lon, lat in ring]


def moved(ring, dlon):
    """The positions ``dlon`` degrees of longitude further east."""
    return [[lon + dlon, lat] for lon, lat in ring]


def named_crs(name):
    return {"type": "name", "properties": {"name": name}}


#: case -> (collection members besides features, the feature's outer ring, field named, words)
BAD_POSITIONS = {
    "crs-lv95": ({"crs": named_crs("urn:ogc:def:crs:EPSG::2056")}, lonlat(SQUARE), "crs",
                 "'urn:ogc:def:crs:EPSG::2056' (CH1903+ / LV95) is not WGS-84 lon/lat"),
    "crs-link": ({"crs": {"type": "link", "properties": {"href": "http://example.com/crs"}}}, lonlat(SQUARE),
                 "crs", "RFC 7946 removed the crs member"),
    "crs-unknown": ({"crs": named_crs("my-farm-grid")}, lonlat(SQUARE), "crs", "not WGS-84 lon/lat"),
    "longitude": ({}, [[200.0, 46.5], *lonlat(SQUARE)[1:]], "features[0].geometry.coordinates[0][0][0]",
                  "longitude 200 outside [-180, 180]"),
    "latitude": ({}, [[6.7, -95.0], *lonlat(SQUARE)[1:]], "features[0].geometry.coordinates[0][0][1]",
                 "latitude -95 outside [-90, 90]"),
    "swapped": ({}, swapped(lonlat(SQUARE)), "features[0].geometry",
                "lat/lon look swapped: GeoJSON positions are [lon, lat]"),
    "far": ({}, moved(lonlat(SQUARE), 4.0), "features[0].geometry",
            "km from the origin, beyond the 200 km the local projection is accurate for"),
}


@pytest.mark.parametrize("case", sorted(BAD_POSITIONS))
def test_positions_that_are_not_wgs84_lon_lat_near_the_origin_are_refused(tmp_path, capsys, case):
    """A crs other than WGS-84 lon/lat, a longitude or latitude out of bounds, [lat, lon] positions, or a field
    300 km from the origin: one line naming the file and the field, exit 2, no output folder."""
    members, ring, field, words = BAD_POSITIONS[case]
    scenario = write(tmp_path, [])
    geometry = {"type": "Polygon", "coordinates": [ring]}
    (tmp_path / "fields.geojson").write_text(json.dumps(
        {"type": "FeatureCollection", **members, "features": [feature(geometry)]}))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"fields.geojson: {field}: " in err and words in err
    assert not out.exists()


@pytest.mark.parametrize("name", ["urn:ogc:def:crs:OGC:1.3:CRS84", "urn:ogc:def:crs:OGC::CRS84", "EPSG:4326",
                                  "urn:ogc:def:crs:EPSG::4326"])
def test_a_wgs84_lon_lat_crs_member_is_accepted(tmp_path, name):
    """GeoJSON 2008 files naming WGS-84 lon/lat (CRS84 or EPSG:4326) load as if they named nothing."""
    scenario = write(tmp_path, [])
    (tmp_path / "fields.geojson").write_text(json.dumps(
        {"type": "FeatureCollection", "crs": named_crs(name), "features": [feature(polygon(SQUARE))]}))
    (region,) = load_scenario(scenario).regions
    assert region.area == pytest.approx(200 * 150, abs=0.5)
