"""No-fly zones and airspace limits in the scenario file (mission.inputs.airspace): what is accepted, how the
regions are cut, and what is refused (one line naming the file and field, exit 2, nothing written)."""

from __future__ import annotations

import math

import pytest
import shapely
import yaml

from mission.cli.main import main
from mission.inputs.scenario_file import parse_scenario, scenario_document

UAV = {"id": "A", "max_speed": 10, "altitude": 40, "scan_width": 30}
FIELD = {"id": "F", "polygon": [[200, 0], [400, 0], [400, 200], [200, 200]], "scan_speed": {"A": 8}}
SCHOOL = {"id": "school", "polygon": [[80, -50], [140, -50], [140, 50], [80, 50]]}

CASES = [
    ("polygon and circle", {"no_fly": [{**SCHOOL, "circle": {"center": [0, 0], "radius": 5}}]},
     ["no_fly[0]", "one of them"]),
    ("neither polygon nor circle", {"no_fly": [{"id": "z"}]}, ["no_fly[0]", "polygon or a circle"]),
    ("radius of 0", {"no_fly": [{"id": "z", "circle": {"center": [500, 500], "radius": 0}}]},
     ["no_fly[0].circle.radius", "> 0"]),
    ("ceiling under the floor", {"no_fly": [{**SCHOOL, "floor": 50, "ceiling": 30}]},
     ["no_fly[0].ceiling", "not above the floor"]),
    ("negative margin", {"no_fly": [{**SCHOOL, "margin": -1}]}, ["no_fly[0].margin", ">= 0"]),
    ("duplicate zone ids", {"no_fly": [SCHOOL, SCHOOL]}, ["no_fly[1].id", "duplicate zone id"]),
    ("unknown zone key", {"no_fly": [{**SCHOOL, "height": 3}]}, ["no_fly[0].height", "unknown field"]),
    ("zones not a list", {"no_fly": {"id": "x"}}, ["no_fly", "list of zones"]),
    ("UAV above max_altitude", {"airspace": {"max_altitude": 30}}, ["uavs[0].altitude", "max_altitude 30"]),
    ("base inside a zone", {"no_fly": [{"id": "z", "circle": {"center": [5, 5], "radius": 20}}]},
     ["base", "inside no_fly zone 'z'"]),
    ("base inside a zone's margin", {"no_fly": [{"id": "z", "circle": {"center": [30, 0], "radius": 20}}]},
     ["base", "10 m margin"]),
    ("base outside the fence", {"airspace": {"fence": [[100, -100], [500, -100], [500, 300], [100, 300]]}},
     ["airspace.fence", "outside the fence"]),
    ("a field wholly inside a zone", {"no_fly": [{"id": "z", "polygon": [[190, -10], [410, -10], [410, 210],
                                                                         [190, 210]]}]},
     ["regions[0]", "nothing left to survey"]),
    ("a fixed wing among zones", {"uavs": [{"id": "A", "airframe": "fixed_wing", "max_speed": 24, "min_speed": 13,
                                            "altitude": 40, "scan_width": 30}], "no_fly": [SCHOOL],
                                  "regions": [{**FIELD, "scan_speed": {"A": 20}}]},
     ["uavs[0].airframe", "no_fly zone 'school' keeps it out", "multirotors only"]),
]


@pytest.mark.parametrize("case, changes, words", CASES, ids=[c[0] for c in CASES])
def test_bad_airspace_values_end_in_one_line_naming_the_field(case, changes, words, tmp_path, capsys):
    """Each bad zone or limit: exit 2, one line naming the file and the field, nothing written."""
    path = tmp_path / "input.yaml"
    path.write_text(yaml.safe_dump({"uavs": [UAV], "regions": [FIELD], **changes}))
    assert main(["plan", str(path), "--no-pictures", "--no-recording", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert str(path) in err
    for word in words:
        assert word in err, (word, err)
    assert not (tmp_path / "o").exists()


def test_a_zone_over_a_field_cuts_it_with_its_margin_and_the_cut_is_recorded():
    """A zone over the field's corner takes the zone plus its margin (mitred: a square cut) out of the field; the
    cut names region and zone with its area; the field keeps the zones as the lines' keep-out."""
    zone = {"id": "tower", "polygon": [[350, 150], [450, 150], [450, 250], [350, 250]], "margin": 20}
    scenario = parse_scenario({"uavs": [UAV], "regions": [FIELD], "no_fly": [zone]})
    (field,) = scenario.regions
    assert field.area == pytest.approx(200 * 200 - 70 * 70)
    (cut,) = scenario.airspace.cuts
    assert (cut.region, cut.zone) == ("F", "tower") and cut.area_m2 == pytest.approx(70 * 70)
    assert field.keep_out is not None and field.keep_out.contains(scenario.airspace.zones[0].polygon)


def test_a_zone_above_or_below_the_uavs_cuts_nothing():
    """A zone whose band (widened by its margin) misses every UAV's altitude leaves the field whole: a roof up to
    20 m under a UAV at 40 m (margin 10), and airspace from 60 m up."""
    low = {"id": "roof", "polygon": [[250, 50], [350, 50], [350, 150], [250, 150]], "ceiling": 20}
    high = {"id": "corridor", "polygon": [[250, 50], [350, 50], [350, 150], [250, 150]], "floor": 60}
    scenario = parse_scenario({"uavs": [UAV], "regions": [FIELD], "no_fly": [low, high]})
    assert scenario.regions[0].area == pytest.approx(200 * 200) and scenario.airspace.cuts == ()
    inside = parse_scenario({"uavs": [UAV], "regions": [FIELD], "no_fly": [{**low, "ceiling": 35}]})
    assert inside.regions[0].area < 200 * 200  # 35 m + 10 m of margin holds the UAV at 40 m


def test_a_tiny_field_no_zone_touches_is_kept_as_it_is():
    """A 0.01 m^2 field far from the only zone is a region as without zones (the parts' least area applies to what
    a zone cuts; it was refused as "nothing left to survey outside the no_fly zones")."""
    tiny = {"id": "t", "center": [600, 600], "area": 0.01, "scan_speed": {"A": 8}}
    scenario = parse_scenario({"uavs": [UAV], "regions": [FIELD, tiny], "no_fly": [SCHOOL]})
    assert [r.id for r in scenario.regions] == ["F", "t"]
    assert scenario.regions[1].area == pytest.approx(parse_scenario({"uavs": [UAV], "regions": [tiny]}).regions[0].area)


def test_a_zone_across_a_field_splits_it_into_parts():
    """A zone across the whole field leaves two parts, ``F~1`` and ``F~2`` (largest first), their areas the
    field's outside the zone and its margin."""
    road = {"id": "road", "polygon": [[150, 80], [450, 80], [450, 100], [150, 100]], "margin": 5}
    scenario = parse_scenario({"uavs": [UAV], "regions": [FIELD], "no_fly": [road]})
    assert [r.id for r in scenario.regions] == ["F~1", "F~2"]
    assert [round(r.area) for r in scenario.regions] == [200 * 95, 200 * 75]


def test_a_circle_is_kept_whole_inside_its_polygon_and_written_back_as_a_circle():
    """A circle zone's polygon holds the whole circle (circumscribed), and the scenario document writes it back
    as its centre and radius, reading to the same zones."""
    zone = {"id": "mast", "circle": {"center": [300, 300], "radius": 40}, "floor": 0, "ceiling": 80}
    scenario = parse_scenario({"uavs": [UAV], "regions": [FIELD], "no_fly": [zone],
                               "airspace": {"margin": 5, "max_altitude": 100}})
    polygon = scenario.airspace.zones[0].polygon
    angles = [2 * math.pi * k / 997 for k in range(997)]
    assert all(polygon.covers(shapely.Point(300 + 40 * math.cos(a), 300 + 40 * math.sin(a)))
               for a in angles)
    document = scenario_document(scenario)
    assert document["no_fly"][0]["circle"] == {"center": [300.0, 300.0], "radius": 40.0}
    again = parse_scenario(document)
    assert again.airspace.zones == scenario.airspace.zones and again.airspace.margin == 5.0


def test_zones_come_from_geojson_and_kml_features_marked_no_fly(tmp_path):
    """A GeoJSON feature with ``no_fly: true`` (and its ``ceiling`` and ``margin``) is a zone, not a field: it cuts
    the file's field; a KML placemark whose ExtendedData says no_fly true is one too."""
    import json

    from mission.inputs.scenario_file import load_scenario
    from mission.model.geodesy import Origin

    origin = Origin(46.4925, 6.7340, 520.0)

    def ring(points):
        out = []
        for x, y in [*points, points[0]]:
            lat, lon, _ = origin.to_geodetic(x, y, 0.0)
            out.append([float(lon), float(lat)])
        return out

    field = ring([(200, 0), (400, 0), (400, 200), (200, 200)])
    zone = ring([(350, 150), (450, 150), (450, 250), (350, 250)])
    features = [{"type": "Feature", "properties": {"id": "F", "scan_speed.A": 8},
                 "geometry": {"type": "Polygon", "coordinates": [field]}},
                {"type": "Feature", "properties": {"id": "tower", "no_fly": True, "ceiling": 80, "margin": 20},
                 "geometry": {"type": "Polygon", "coordinates": [zone]}}]
    (tmp_path / "fields.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    doc = {"origin": {"lat": 46.4925, "lon": 6.7340, "alt": 520.0}, "uavs": [UAV], "regions_geojson": "fields.geojson"}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(doc))
    scenario = load_scenario(tmp_path / "s.yaml")
    assert [r.id for r in scenario.regions] == ["F"]
    (tower,) = scenario.airspace.zones
    assert (tower.id, tower.ceiling, tower.margin) == ("tower", 80.0, 20.0)
    assert scenario.regions[0].area == pytest.approx(200 * 200 - 70 * 70, rel=1e-3)

    kml = f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document>
<Placemark><name>F</name><Polygon><outerBoundaryIs><LinearRing><coordinates>
{' '.join(f'{lon},{lat},0' for lon, lat in field)}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
<Placemark><name>tower</name><ExtendedData><Data name="no_fly"><value>true</value></Data></ExtendedData>
<Polygon><outerBoundaryIs><LinearRing><coordinates>
{' '.join(f'{lon},{lat},0' for lon, lat in zone)}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
</Document></kml>"""
    (tmp_path / "fields.kml").write_text(kml)
    doc = {"origin": {"lat": 46.4925, "lon": 6.7340, "alt": 520.0}, "uavs": [UAV], "regions_kml": "fields.kml",
           "defaults": {"scan_speed": {"A": 8}}}
    (tmp_path / "k.yaml").write_text(yaml.safe_dump(doc))
    scenario = load_scenario(tmp_path / "k.yaml")
    assert [z.id for z in scenario.airspace.zones] == ["tower"]
    assert scenario.regions[0].area == pytest.approx(200 * 200 - 60 * 60, rel=1e-3)  # the default 10 m margin


def test_a_fixed_wing_above_a_zone_s_ceiling_plans_with_the_zone_cutting_nothing_of_its_own():
    """A zone whose ceiling (plus margin) lies under a fixed wing's altitude does not keep it out: the scenario
    reads (no refusal), and the wing's field is not cut by it."""
    wing = {"id": "A", "airframe": "fixed_wing", "max_speed": 24, "min_speed": 13, "altitude": 100,
            "scan_width": 60}
    low = {"id": "roof", "polygon": [[250, 50], [350, 50], [350, 150], [250, 150]], "ceiling": 40}
    scenario = parse_scenario({"uavs": [wing], "regions": [{**FIELD, "scan_speed": {"A": 20}}], "no_fly": [low]})
    assert scenario.regions[0].area == pytest.approx(200 * 200) and scenario.airspace.cuts == ()
