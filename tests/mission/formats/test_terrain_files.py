"""Mission files over a terrain, read back: the altitudes of every waypoint are the elevation model's, above mean
sea level (MAVLink frame 0) or above the ground under the waypoint (frame 10, ``terrain_frame``), in the
``.waypoints`` (pymavlink's MAVWPLoader), the QGroundControl ``.plan`` and ``mission.geojson`` (json) and the DJI
``.kmz`` (zipfile and lxml); the check of existing ``.waypoints`` against the plan reads frames 0, 3 and 10; the
``--terrain-frame`` option of ``plan`` and ``export``.

References for the expected values:

- QGroundControl ``src/QmlControls/QGroundControlQmlGlobal.h`` ``enum AltMode``: ``AltitudeModeMixed`` 0,
  ``AltitudeModeRelative`` 1, ``AltitudeModeAbsolute`` 2, ``AltitudeModeCalcAboveTerrain`` 3,
  ``AltitudeModeTerrainFrame`` 4; ``src/MissionManager/SimpleMissionItem.cc``: ``save`` writes the keys
  ``AltitudeMode``, ``Altitude``, ``AMSLAltAboveTerrain``; ``_altitudeModeChanged`` gives "calc above terrain"
  ``MAV_FRAME_GLOBAL`` and the terrain frame ``MAV_FRAME_GLOBAL_TERRAIN_ALT``; ``_terrainAltChanged`` sets
  ``AMSLAltAboveTerrain`` = terrain altitude + ``Altitude`` and, for "calc above terrain", param 7 to it;
  ``_altitudeChanged`` sets param 7 = ``Altitude`` in every other mode.
- DJI Cloud API "DJI WPML" (https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/):
  template-kml.html ``waylineCoordinateSysParam/heightMode``: ``EGM96`` (altitudes above mean sea level),
  ``relativeToStartPoint``, ``aboveGroundLevel`` (FlightHub 2 only), ``realTimeFollowSurface`` (mapping
  templates only); waylines-wpml.html ``executeHeightMode``: ``WGS84`` (ellipsoid heights),
  ``relativeToStartPoint``, ``realTimeFollowSurface``: there is no EGM96 executable mode. The ellipsoid heights
  need the geoid undulation N; PROJ's EGM96 grid is not installed here, so ``ellipsoidHeight`` and
  ``takeOffRefPoint`` are the AMSL heights, **approximations off by N**, and the wayline stays relative to the
  take-off point (exact); with a grid (faked below) the wayline is WGS84 with AMSL + N.
"""

from __future__ import annotations

import dataclasses
import io
import json
import shutil
import zipfile

import numpy as np
import pytest
import yaml
from conftest import FARM, SCENARIOS
from lxml import etree
from pymavlink import mavwp

from mission.cli.main import main
from mission.errors import PlanFileError, ScenarioError
from mission.export import check_mission_files, mission_files, planned_terrain_frame, terrain_frame_name
from mission.formats import wpml
from mission.inputs.scenario_file import load_scenario
from mission.model.terrain import Grid, Terrain
from mission.stages.missions import build_missions
from planner import solve
from sim.items import Command

NS = {"kml": "http://www.opengis.net/kml/2.2", "wpml": "http://www.dji.com/wpmz/1.0.2"}
NO_HEIGHT = {Command.DO_CHANGE_SPEED, Command.DO_SET_CAM_TRIGG_DIST, Command.NAV_RETURN_TO_LAUNCH}
TAKEOFFS = {Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF}
DJI = {"name": "dji-hill", "origin": {"lat": 44.99, "lon": 4.87, "alt": 110.0},
       "survey": {"gsd": 1.5, "side_overlap": 0.65, "front_overlap": 0.8},
       "uavs": [{"id": "M300", "max_speed": 14.0, "camera": "zenmuse-p1", "format": "dji"}],
       "regions": [{"id": "A", "polygon": [[200, 100], [600, 100], [600, 400], [200, 400]], "drag": 0.7},
                   {"id": "B", "polygon": [[-500, -300], [-200, -300], [-200, -50], [-500, -50]], "drag": 0.7}]}


def hill(scenario, *, half_width_deg: float = 0.05):
    """``scenario`` over a made-up hillside around its origin: a grid in lon/lat (EPSG:4326, 201 x 201 samples)
    rising 60 m per km to the north-east with a 25 m bump, the base's ground its ``base_amsl``."""
    lat0, lon0 = scenario.origin.lat, scenario.origin.lon
    step = 2 * half_width_deg / 200
    lat = lat0 + half_width_deg - step * np.arange(201)
    lon = lon0 - half_width_deg + step * np.arange(201)
    glon, glat = np.meshgrid(lon, lat)
    north, east = (glat - lat0) * 111_000.0, (glon - lon0) * 78_000.0
    heights = 300.0 + 0.06 * (north + east) + 25.0 * np.sin(east / 300.0) * np.cos(north / 400.0)
    grid = Grid(heights, "EPSG:4326", x0=lon[0], y0=lat[0], dx=step, dy=-step)
    flat = Terrain(grid=grid, origin=scenario.origin)
    base = float(flat.height(*scenario.base))
    return dataclasses.replace(scenario, terrain=dataclasses.replace(flat, base_amsl=base))


@pytest.fixture(scope="module")
def terraces():
    """terraces.yaml (a multirotor, a multispectral one and a VTOL) over the hill, and its missions."""
    flat = load_scenario(SCENARIOS / "terraces.yaml")
    return hill(flat), build_missions(flat, solve(flat.problem(), "appa", seed=0))


@pytest.fixture(scope="module")
def dji(tmp_path_factory):
    """A DJI M300 scenario over the hill, and its missions."""
    path = tmp_path_factory.mktemp("dji") / "dji.yaml"
    path.write_text(yaml.safe_dump(DJI, sort_keys=False))
    flat = load_scenario(path)
    return hill(flat), build_missions(flat, solve(flat.problem(), "sdf", seed=0))


def expected_altitude(terrain, item, terrain_frame: bool) -> float:
    """What an item with a position is written at: base_amsl + z (frame 0), or minus the ground (frame 10)."""
    amsl = terrain.base_amsl + item.z
    return amsl - float(terrain.height(item.x, item.y)) if terrain_frame else amsl


def positioned(item) -> bool:
    return item.command not in NO_HEIGHT and item.command not in TAKEOFFS and item.is_nav


@pytest.mark.parametrize("terrain_frame", [False, True])
def test_waypoints_over_terrain_read_back_with_pymavlink(terraces, tmp_path, terrain_frame):
    """Every .waypoints loads in MAVWPLoader: home at the ground of the base (frame 0), every item with a position
    at base_amsl + z in frame 0, or base_amsl + z - ground in frame 10 with terrain_frame, the take-off relative
    (frame 3), to the file's 6 decimals."""
    scenario, missions = terraces
    terrain = scenario.terrain
    files = mission_files(scenario, missions, terrain_frame=terrain_frame)
    frames = set()
    for mission in missions:
        path = tmp_path / f"{mission.uav.id}.waypoints"
        path.write_text(files[path.name])
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) == len(mission.items) + 1
        assert loader.wp(0).frame == 0 and loader.wp(0).z == pytest.approx(terrain.base_amsl, abs=1e-6)
        for k, item in enumerate(mission.items, start=1):
            w = loader.wp(k)
            if positioned(item):
                frames.add(w.frame)
                assert w.frame == (10 if terrain_frame else 0)
                assert w.z == pytest.approx(expected_altitude(terrain, item, terrain_frame), abs=2e-6)
            else:
                assert w.frame == 3
                if item.command in TAKEOFFS:
                    assert w.z == pytest.approx(item.z)
    assert frames == {10 if terrain_frame else 0}


@pytest.mark.parametrize("terrain_frame", [False, True])
def test_qgc_plan_over_terrain_has_qgroundcontrols_terrain_keys(terraces, terrain_frame):
    """Each .plan: plannedHomePosition at the base's ground, globalPlanAltitudeMode mixed (0); every item with a
    position "calc above terrain" (AltitudeMode 3, frame 0, param 7 = AMSLAltAboveTerrain = base_amsl + z) or in
    the terrain frame (4, frame 10, param 7 = Altitude = base_amsl + z - ground); in both AMSLAltAboveTerrain =
    ground + Altitude, as SimpleMissionItem::_terrainAltChanged computes it; the take-off relative (1, frame 3);
    param 7 the same as the .waypoints' altitude."""
    scenario, missions = terraces
    terrain = scenario.terrain
    files = mission_files(scenario, missions, terrain_frame=terrain_frame)
    for mission in missions:
        body = json.loads(files[f"{mission.uav.id}.plan"])["mission"]
        assert body["globalPlanAltitudeMode"] == 0
        assert body["plannedHomePosition"][2] == pytest.approx(terrain.base_amsl, abs=1e-3)
        rows = [line.split("\t") for line in files[f"{mission.uav.id}.waypoints"].splitlines()[2:]]
        for entry, item, row in zip(body["items"], mission.items, rows):
            if item.command in TAKEOFFS:
                assert (entry["AltitudeMode"], entry["frame"], entry["Altitude"]) == (1, 3, item.z)
                continue
            if not positioned(item) or "AltitudeMode" not in entry:
                continue
            ground = float(terrain.height_at(entry["params"][4], entry["params"][5]))
            amsl = terrain.base_amsl + item.z
            assert entry["AMSLAltAboveTerrain"] == pytest.approx(amsl, abs=1e-9)
            assert entry["AMSLAltAboveTerrain"] == pytest.approx(ground + entry["Altitude"], abs=1e-3)
            assert (entry["AltitudeMode"], entry["frame"]) == ((4, 10) if terrain_frame else (3, 0))
            assert entry["params"][6] == pytest.approx(expected_altitude(terrain, item, terrain_frame), abs=1e-9)
            if terrain_frame:
                assert entry["params"][6] == entry["Altitude"]
            assert float(row[10]) == pytest.approx(entry["params"][6], abs=2e-6)


def test_mission_geojson_over_terrain_is_3d_above_mean_sea_level(terraces):
    """mission.geojson over a terrain: the base a 3-D point at its ground, every route 3-D from the base's ground
    through base_amsl + z of each nav item back to the ground, marked altitude_reference AMSL; the regions
    stay 2-D."""
    scenario, missions = terraces
    base = scenario.terrain.base_amsl
    document = json.loads(mission_files(scenario, missions)["mission.geojson"])
    features = document["features"]
    point = next(f for f in features if f["properties"]["kind"] == "base")
    assert point["geometry"]["coordinates"][2] == pytest.approx(base, abs=1e-3)
    assert point["properties"]["altitude_reference"] == "AMSL"
    routes = {f["properties"]["uav"]: f for f in features if f["properties"]["kind"] == "route"}
    for mission in missions:
        if not mission.items:
            continue
        route = routes[mission.uav.id]
        assert route["properties"]["altitude_reference"] == "AMSL"
        coordinates = route["geometry"]["coordinates"]
        nav = [i for i in mission.items if i.is_nav and i.command != Command.NAV_RETURN_TO_LAUNCH]
        assert [c[2] for c in coordinates] == pytest.approx([base, *(base + i.z for i in nav), base], abs=1e-3)
    for region in (f for f in features if f["properties"]["kind"] == "region"):
        assert all(len(c) == 2 for c in region["geometry"]["coordinates"][0])


def read_kmz(data: bytes):
    """``(template root, waylines root)`` of a KMZ's bytes."""
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        return etree.fromstring(archive.read("wpmz/template.kml")), etree.fromstring(archive.read("wpmz/waylines.wpml"))


def heights_of(root, tag: str) -> list[float]:
    """Every Placemark's ``wpml:<tag>``, m."""
    return [float(v) for v in root.xpath(f"//kml:Placemark/wpml:{tag}/text()", namespaces=NS)]


def test_wpml_over_terrain_without_a_geoid_grid(dji, monkeypatch):
    """No EGM96 grid (as here): the template is EGM96 (heightMode) with height = base_amsl + z at every
    waypoint and globalHeight base_amsl + the UAV's altitude; the wayline relativeToStartPoint with the exact
    heights above the take-off point; ellipsoidHeight and takeOffRefPoint the AMSL heights (approximations off
    by the undulation N)."""
    monkeypatch.setattr(wpml, "geoid_undulation", lambda lat, lon: None)
    scenario, missions = dji
    base = scenario.terrain.base_amsl
    (mission,) = [m for m in missions if m.items]
    template, waylines = read_kmz(mission_files(scenario, missions)["M300.kmz"])
    z = [i.z for i in mission.items if i.command == Command.NAV_WAYPOINT]
    assert template.xpath("string(//wpml:waylineCoordinateSysParam/wpml:heightMode)", namespaces=NS) == "EGM96"
    assert heights_of(template, "height") == pytest.approx([base + h for h in z], abs=1e-3)
    assert heights_of(template, "ellipsoidHeight") == pytest.approx([base + h for h in z], abs=1e-3)
    assert float(template.xpath("string(//kml:Folder/wpml:globalHeight)", namespaces=NS)) == \
        pytest.approx(base + mission.uav.altitude, abs=1e-3)
    assert waylines.xpath("string(//wpml:executeHeightMode)", namespaces=NS) == "relativeToStartPoint"
    assert heights_of(waylines, "executeHeight") == pytest.approx(z, abs=1e-3)
    for root in (template, waylines):
        reference = root.xpath("string(//wpml:takeOffRefPoint)", namespaces=NS).split(",")
        assert float(reference[2]) == pytest.approx(base, abs=1e-3)


def test_wpml_over_terrain_with_a_geoid_grid_writes_ellipsoid_heights(dji, monkeypatch):
    """With an EGM96 grid (faked: N = 47.25 m) the wayline is WGS84 with executeHeight = base_amsl + z + N, the
    template's ellipsoidHeight the same, its height still base_amsl + z, takeOffRefPoint base_amsl + N."""
    monkeypatch.setattr(wpml, "geoid_undulation", lambda lat, lon: 47.25)
    scenario, missions = dji
    base = scenario.terrain.base_amsl
    (mission,) = [m for m in missions if m.items]
    template, waylines = read_kmz(mission_files(scenario, missions)["M300.kmz"])
    z = [i.z for i in mission.items if i.command == Command.NAV_WAYPOINT]
    assert waylines.xpath("string(//wpml:executeHeightMode)", namespaces=NS) == "WGS84"
    assert heights_of(waylines, "executeHeight") == pytest.approx([base + h + 47.25 for h in z], abs=1e-3)
    assert heights_of(template, "ellipsoidHeight") == pytest.approx([base + h + 47.25 for h in z], abs=1e-3)
    assert heights_of(template, "height") == pytest.approx([base + h for h in z], abs=1e-3)
    reference = waylines.xpath("string(//wpml:takeOffRefPoint)", namespaces=NS).split(",")
    assert float(reference[2]) == pytest.approx(base + 47.25, abs=1e-3)


def test_pyproj_has_no_egm96_grid_here():
    """The environment the approximations are stated for: PROJ offers only its ballpark EGM96 transformation
    (no us_nga_egm96_15.tif), so geoid_undulation gives None; skipped where the grid is installed."""
    n = wpml.geoid_undulation(44.99, 4.87)
    if n is not None:
        pytest.skip(f"an EGM96 grid is installed (N = {n:.2f} m)")
    assert n is None


@pytest.mark.parametrize("terrain_frame", [False, True])
def test_check_reads_frames_0_and_10_through_the_terrain(terraces, tmp_path, terrain_frame):
    """The files written in either frame pass the check, with the frame given and with it inferred from the
    file; against the other frame a file is refused at its first positioned row; a frame-10 altitude 1 m off is
    refused as a height above home; a flat (frame 3) file is refused over the terrain."""
    scenario, missions = terraces
    files = mission_files(scenario, missions, terrain_frame=terrain_frame)
    names = [n for n in files if n.endswith(".waypoints") and ".fence." not in n]
    for name in names:
        (tmp_path / name).write_text(files[name])
    assert len(check_mission_files(tmp_path, scenario, missions, terrain_frame=terrain_frame)) >= len(names)
    assert len(check_mission_files(tmp_path, scenario, missions)) >= len(names)
    if terrain_frame:  # a frame-10 file where the plan has frame 0
        with pytest.raises(ScenarioError, match=r"frame 10 where the plan has 0"):
            check_mission_files(tmp_path, scenario, missions, terrain_frame=False)
    else:  # frame 0 is absolute: it stands for the terrain frame too, as it does for frame 3
        assert check_mission_files(tmp_path, scenario, missions, terrain_frame=True)
    name = names[0]
    lines = files[name].splitlines()
    k = next(i for i, line in enumerate(lines[2:], 2) if line.split("\t")[2] in ("0", "10"))
    fields = lines[k].split("\t")
    fields[10] = f"{float(fields[10]) + 1.0:.6f}"
    lines[k] = "\t".join(fields)
    (tmp_path / name).write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match=rf"line {k + 1}: column 11 \(altitude\): .* m above home"):
        check_mission_files(tmp_path, scenario, missions, terrain_frame=terrain_frame)
    flat = mission_files(dataclasses.replace(scenario, terrain=None), missions)[name]
    (tmp_path / name).write_text(flat)
    with pytest.raises(ScenarioError, match=r"line 2: column 11 \(altitude\): home at 520 m where the plan has"):
        check_mission_files(tmp_path, scenario, missions, terrain_frame=False)
    lines = flat.splitlines()
    fields = lines[1].split("\t")
    fields[10] = f"{scenario.terrain.base_amsl:.6f}"  # home moved to the ground the terrain gives: frames differ
    lines[1] = "\t".join(fields)
    (tmp_path / name).write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match=r"frame 3 where the plan has 0"):
        check_mission_files(tmp_path, scenario, missions, terrain_frame=False)


def test_a_terrain_frame_file_is_refused_without_a_terrain(terraces, tmp_path):
    """A frame-10 .waypoints against the same scenario without its terrain: the plan has frame 3 there."""
    scenario, missions = terraces
    files = mission_files(scenario, missions, terrain_frame=True)
    name = f"{missions[0].uav.id}.waypoints"
    lines = files[name].splitlines()
    fields = lines[1].split("\t")
    fields[10] = f"{scenario.origin.alt:.6f}"  # home where the flat scenario has it: only the frames differ
    lines[1] = "\t".join(fields)
    (tmp_path / name).write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match=r"frame 10 where the plan has 3"):
        check_mission_files(tmp_path, dataclasses.replace(scenario, terrain=None), missions)


def test_without_terrain_the_files_do_not_change(terraces):
    """terrain=None and terrain_frame=False write what the writers wrote before terrains: frame 3, 2-D GeoJSON
    (the golden files of tests/data/sorties check the bytes)."""
    scenario, missions = terraces
    files = mission_files(dataclasses.replace(scenario, terrain=None), missions)
    assert "AMSL" not in files["mission.geojson"]
    assert all(line.split("\t")[2] in ("0", "3") for line in files[f"{missions[0].uav.id}.waypoints"].splitlines()[1:])
    with pytest.raises(ValueError, match="terrain_frame needs"):
        mission_files(dataclasses.replace(scenario, terrain=None), missions, terrain_frame=True)


def test_a_waypoint_off_the_elevation_model_is_refused(terraces):
    """A DEM that does not reach every waypoint: mission_files refuses in one line naming the file and item."""
    scenario, missions = terraces
    small = hill(scenario, half_width_deg=0.0015)
    with pytest.raises(ScenarioError, match=r"terrain: .*item \d+ lies where the elevation model has no ground"):
        mission_files(small, missions, terrain_frame=True)


def test_plan_json_terrain_frame_names():
    """plan.json's terrain.frame: "amsl" and "terrain" both ways, none means amsl, another value is refused
    naming the field."""
    assert terrain_frame_name(True) == "terrain" and terrain_frame_name(False) == "amsl"
    assert planned_terrain_frame({"terrain": {"frame": "terrain"}}) is True
    assert planned_terrain_frame({"terrain": {"frame": "amsl"}}) is False
    assert planned_terrain_frame({"uavs": []}) is False and planned_terrain_frame(None) is False
    with pytest.raises(PlanFileError, match=r"terrain\.frame: expected one of amsl, terrain"):
        planned_terrain_frame({"terrain": {"frame": "agl"}})


def test_terrain_frame_option_without_terrain_is_one_line_exit_2(tmp_path, capsys):
    """plan --terrain-frame and export --terrain-frame on a scenario without a terrain: one line, exit 2,
    nothing written by the refused run."""
    out = tmp_path / "out"
    assert main(["plan", str(FARM), "--terrain-frame", "--no-recording", "--no-pictures", "--out", str(out)]) == 2
    assert not out.exists()
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--terrain-frame: the scenario has no terrain" in err
    assert main(["plan", str(FARM), "--no-recording", "--no-pictures", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert main(["export", str(out), "--terrain-frame"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--terrain-frame: the scenario has no terrain" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.fixture(scope="module")
def hills(tmp_path_factory):
    """A generated hilly scenario (generate --terrain: a synthetic GeoTIFF beside it) planned by ``plan
    --terrain-frame``: its folder."""
    root = tmp_path_factory.mktemp("hills")
    scenario = root / "hills.yaml"
    assert main(["generate", "--regions", "3", "--uavs", "2", "--seed", "1", "--origin", "46.5,6.7,500",
                 "--terrain", "--out", str(scenario)]) == 0
    out = root / "out"
    assert main(["plan", str(scenario), "--terrain-frame", "--planner", "sdf", "--no-recording", "--no-pictures",
                 "--out", str(out)]) == 0
    return out


def frames_of(path) -> set[int]:
    return {int(line.split("\t")[2]) for line in path.read_text().splitlines()[2:]
            if line.split("\t")[3] == str(int(Command.NAV_WAYPOINT))}


def test_export_writes_the_frame_plan_json_records_or_the_terrain_frame_asked(hills, capsys):
    """plan --terrain-frame records terrain.frame "terrain" in plan.json; export then writes every waypoint in
    frame 10 (and the .plan in QGroundControl's terrain frame, AltitudeMode 4), as does export --terrain-frame;
    simulate's check of the files passes."""
    assert json.loads((hills / "plan.json").read_text())["terrain"]["frame"] == "terrain"
    for options in ([], ["--terrain-frame"]):
        assert main(["export", str(hills), *options]) == 0
        for path in hills.glob("*.waypoints"):
            assert frames_of(path) == {10}
            items = json.loads(path.with_suffix(".plan").read_text())["mission"]["items"]
            assert {e["AltitudeMode"] for e in items if e["command"] == Command.NAV_WAYPOINT} == {4}
    capsys.readouterr()
    assert main(["simulate", str(hills), "--no-pictures"]) == 0


def test_export_of_an_amsl_plan_writes_frame_0_unless_asked(hills, tmp_path):
    """The same plan with terrain.frame "amsl": export writes frame 0 ("calc above terrain", AltitudeMode 3),
    export --terrain-frame frame 10."""
    folder = tmp_path / "amsl"
    shutil.copytree(hills, folder)
    document = json.loads((folder / "plan.json").read_text())
    document["terrain"]["frame"] = "amsl"
    (folder / "plan.json").write_text(json.dumps(document, indent=1))
    assert main(["export", str(folder)]) == 0
    for path in folder.glob("*.waypoints"):
        assert frames_of(path) == {0}
        items = json.loads(path.with_suffix(".plan").read_text())["mission"]["items"]
        assert {e["AltitudeMode"] for e in items if e["command"] == Command.NAV_WAYPOINT} == {3}
    assert main(["export", str(folder), "--terrain-frame"]) == 0
    assert all(frames_of(path) == {10} for path in folder.glob("*.waypoints"))
