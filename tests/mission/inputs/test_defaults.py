"""The scenario's ``defaults:`` give every field that names no scan speed of its own a speed for the fleet: a
plain KML from Google Earth (no ExtendedData) plans; a field truly without a speed for anyone is still refused."""

import pytest
import yaml

from mission.errors import ScenarioError
from mission.inputs.scenario_file import load_scenario

KML_NS = "http://www.opengis.net/kml/2.2"
# What Google Earth writes for a drawn polygon: a name and the ring, lon,lat,alt, nothing else.
GOOGLE_EARTH = f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="{KML_NS}"><Document><name>fields.kml</name>
<Placemark><name>north field</name><Polygon><outerBoundaryIs><LinearRing><coordinates>
6.7340,46.4930,0 6.7360,46.4930,0 6.7360,46.4945,0 6.7340,46.4945,0 6.7340,46.4930,0
</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
<Placemark><name>south field</name><Polygon><outerBoundaryIs><LinearRing><coordinates>
6.7340,46.4900,0 6.7355,46.4900,0 6.7355,46.4912,0 6.7340,46.4912,0 6.7340,46.4900,0
</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
</Document></kml>
"""
FLEET = [{"id": "Quad", "max_speed": 12.0, "altitude": 60.0, "scan_width": 30.0},
         {"id": "Wing", "max_speed": 20.0, "altitude": 100.0, "scan_width": 60.0}]


def _scenario(tmp_path, **extra):
    (tmp_path / "fields.kml").write_text(GOOGLE_EARTH, encoding="utf-8")
    document = {"name": "ge", "origin": {"lat": 46.4925, "lon": 6.7340, "alt": 500.0}, "uavs": FLEET,
                "regions_kml": "fields.kml", **extra}
    path = tmp_path / "ge.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    return path


def test_a_plain_google_earth_kml_is_refused_without_defaults_with_a_hint(tmp_path):
    """No per-Placemark speeds and no defaults: one error naming the placemark, saying how to give them."""
    with pytest.raises(ScenarioError, match=r"fields.kml: Placemark\[0\].ExtendedData.scan_speed: .*defaults:"):
        load_scenario(_scenario(tmp_path))


def test_one_fleet_wide_drag_in_defaults_gives_every_field_a_speed(tmp_path):
    """``defaults: {drag: 0.75}`` flies each field at 0.75 of each UAV's max speed."""
    scenario = load_scenario(_scenario(tmp_path, defaults={"drag": 0.75}))
    assert [r.id for r in scenario.regions] == ["north field", "south field"]
    assert all(dict(r.scan_speed) == {"Quad": 9.0, "Wing": 15.0} for r in scenario.regions)


def test_per_uav_default_speeds_and_a_fields_own_speeds_win(tmp_path):
    """Per-UAV ``defaults: {scan_speed: ...}`` for fields without their own; an inline region's own speeds
    override them (here it is scanned by Quad alone)."""
    own = {"id": "orchard", "center": [50.0, -400.0], "area": 20_000.0, "scan_speed": {"Quad": 7.0}}
    scenario = load_scenario(_scenario(tmp_path, defaults={"scan_speed": {"Quad": 8.0, "Wing": 0}},
                                       regions=[own]))
    speeds = {r.id: dict(r.scan_speed) for r in scenario.regions}
    assert speeds == {"orchard": {"Quad": 7.0}, "north field": {"Quad": 8.0}, "south field": {"Quad": 8.0}}


@pytest.mark.parametrize("defaults, field", [
    ({"drag": {"Quad": 0.5, "Tank": 0.5}}, r"defaults\.drag\.Tank: unknown UAV id"),
    ({"drag": 0.0}, r"defaults\.drag: no UAV can scan"),
    ({"scan_speed": 9.0}, r"defaults\.scan_speed: expected a mapping"),
    ({"speed": 9.0}, r"defaults\.speed: unknown field"),
])
def test_bad_defaults_are_refused_naming_the_field(tmp_path, defaults, field):
    """Defaults are checked as a region's speeds are, and named ``defaults.KEY``."""
    with pytest.raises(ScenarioError, match=field):
        load_scenario(_scenario(tmp_path, defaults=defaults))


def test_a_plain_kml_is_scanned_by_each_camera_uav_at_the_speed_its_camera_keeps_up_with(tmp_path):
    """No per-Placemark speeds and no defaults, but a UAV with a camera that has a trigger interval and a survey
    (a DJI Mavic 3 Enterprise at 2 cm/px): every field is scanned by it at the speed its camera takes every photo
    at, ``min(max_speed, trigger distance / trigger interval)`` (issue 31: a plain KML was refused although the
    camera gives the speed), the UAVs without one cannot scan them, and one warning line says so."""
    m3e = {"id": "M3E", "max_speed": 15.0, "camera": "mavic3e", "survey": {"gsd": 2.0, "front_overlap": 0.9}}
    document = yaml.safe_load(_scenario(tmp_path).read_text())
    document["uavs"] = [*FLEET, m3e]
    path = tmp_path / "camera.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    with pytest.warns(UserWarning, match=r"north field, south field: no scan_speed or drag .*M3E \d+\.\d\d m/s"):
        scenario = load_scenario(path)
    survey = next(u for u in scenario.uavs if u.id == "M3E").survey
    expected = survey.trigger_distance_m / 0.7  # the mavic3e preset's interval, s
    assert survey.speed_cap_ms == pytest.approx(expected) and expected < 15.0  # the camera, not the airframe
    assert all(dict(r.scan_speed) == {"M3E": pytest.approx(expected)} for r in scenario.regions)


def test_a_fixed_wing_whose_camera_is_slower_than_it_can_fly_gets_no_camera_driven_speed(tmp_path):
    """A fixed wing whose camera takes every photo only below its ``min_speed`` cannot scan a field without
    speeds at its camera's pace: the plain KML's fields go to the multirotor camera UAV alone (before, the
    scenario was refused naming the KML field's scan_speed as below the wing's min_speed)."""
    m3e = {"id": "M3E", "max_speed": 15.0, "camera": "mavic3e", "survey": {"gsd": 2.0, "front_overlap": 0.9}}
    wing = {"id": "W", "airframe": "fixed_wing", "max_speed": 20.0, "min_speed": 12.0, "camera": "sony-a6000-16mm",
            "survey": {"gsd": 1.0, "front_overlap": 0.9}}
    document = yaml.safe_load(_scenario(tmp_path).read_text())
    document["uavs"] = [m3e, wing]
    path = tmp_path / "slow-wing.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    with pytest.warns(UserWarning, match="no scan_speed or drag"):
        scenario = load_scenario(path)
    assert next(u for u in scenario.uavs if u.id == "W").survey.speed_cap_ms < 12.0
    assert all(set(r.scan_speed) == {"M3E"} for r in scenario.regions)
