"""Geofences (mission.formats.fence): the airspace scenario's zones written as ArduPilot fence items, read back by
pymavlink's ``MissionItemProtocol_Fence`` (the loader of MAVProxy's ``fence load``), and as QGroundControl's
``geoFence`` (the keys QGCFencePolygon and QGCFenceCircle save) with the base as rally point."""

from __future__ import annotations

import json

import pytest
from conftest import SCENARIOS
from pymavlink import mavutil, mavwp

from mission.cli.main import main
from mission.formats.fence import CIRCLE_EXCLUSION, POLYGON_EXCLUSION, POLYGON_INCLUSION, fence_shapes
from mission.inputs.scenario_file import load_scenario


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("fence")
    assert main(["plan", str(SCENARIOS / "airspace.yaml"), "--out", str(out), "--no-recording",
                 "--no-pictures"]) == 0
    return out


def _load(path):
    mavutil.set_dialect("ardupilotmega")
    if not mavutil.mavlink20():
        pytest.fail("pymavlink must run MAVLink 2 to load fence items (MAVLINK20=1)")
    loader = mavwp.MissionItemProtocol_Fence(target_system=1, target_component=1)
    loader.load(str(path))
    return [loader.wp(k) for k in range(loader.count())]


def test_the_fence_file_holds_each_zone_the_uav_keeps_out_of(folder, monkeypatch):
    """B (40 m) keeps out of the school, the pylon and the hangar (up to 35 m, plus its 10 m margin): three
    exclusions, read back by pymavlink as 4 + 4 polygon vertices (param1 the vertex count) and one circle
    (param1 its 25 m radius) at the zones' positions."""
    monkeypatch.setenv("MAVLINK20", "1")
    items = _load(folder / "B.fence.waypoints")
    assert [int(i.command) for i in items] == [POLYGON_EXCLUSION] * 4 + [CIRCLE_EXCLUSION] + [POLYGON_EXCLUSION] * 4
    assert [i.param1 for i in items] == [4.0] * 4 + [25.0] + [4.0] * 4
    scenario = load_scenario(SCENARIOS / "airspace.yaml")
    lat, lon, _ = scenario.origin.to_geodetic(400.0, 120.0, 0.0)
    assert items[4].x == pytest.approx(lat, abs=1e-7) and items[4].y == pytest.approx(lon, abs=1e-7)


def test_a_zone_below_the_uav_s_band_is_not_in_its_fence():
    """ArduPilot's fences have no floor or ceiling: a UAV flying above a zone's ceiling plus margin does not
    get it (the hangar, up to 35 m, for a UAV at 50 m), the others it does; an inclusion fence comes first."""
    scenario = load_scenario(SCENARIOS / "airspace.yaml")
    import dataclasses

    import shapely

    airspace = dataclasses.replace(scenario.airspace, fence=shapely.box(-1000, -1000, 1000, 1000))
    names = [s.name for s in fence_shapes(scenario.origin, airspace, 50.0)]
    assert names == ["fence", "school", "pylon"]
    assert fence_shapes(scenario.origin, None, 50.0) == []
    from mission.formats.fence import fence_rows

    rows = fence_rows(fence_shapes(scenario.origin, airspace, 50.0))
    assert [r[3] for r in rows[:4]] == [POLYGON_INCLUSION] * 4 and [r[0] for r in rows] == list(range(len(rows)))


def test_the_qgc_plan_holds_the_geofence_and_the_base_as_rally_point(folder):
    """A's .plan: ``geoFence`` version 2 with the pylon as an exclusion circle (``circle: {center, radius}``,
    ``inclusion: false``, version 1) and two exclusion polygons, and ``rallyPoints`` version 2 holding the base
    at A's altitude; mission.geojson names the zones ``no_fly: true``."""
    plan = json.loads((folder / "A.plan").read_text())
    fence = plan["geoFence"]
    assert fence["version"] == 2
    assert [c["circle"]["radius"] for c in fence["circles"]] == [25.0]
    assert all(c["inclusion"] is False and c["version"] == 1 for c in fence["circles"])
    assert [len(p["polygon"]) for p in fence["polygons"]] == [4, 4]
    assert all(p["inclusion"] is False and p["version"] == 1 for p in fence["polygons"])
    assert plan["rallyPoints"]["version"] == 2 and plan["rallyPoints"]["points"][0][2] == 30.0
    geo = json.loads((folder / "mission.geojson").read_text())
    zones = [f["properties"]["id"] for f in geo["features"] if f["properties"].get("no_fly")]
    assert zones == ["school", "pylon", "hangar"]


def test_a_fence_file_that_is_not_the_scenario_s_is_refused_naming_it(folder, tmp_path, capsys):
    """``simulate DIR`` (as ``fly``) checks that each ``<uav>.fence.waypoints`` is the geofence the scenario's zones
    give: one edited is refused in one line naming the file (exit 2)."""
    import shutil

    copy = tmp_path / "plan"
    shutil.copytree(folder, copy)
    path = copy / "A.fence.waypoints"
    path.write_text(path.read_text().replace("5004", "5003"))
    assert main(["simulate", str(copy), "--no-pictures"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and "geofence" in err, err
