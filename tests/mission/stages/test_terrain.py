"""mission.stages.terrain and the pipeline over terrain: sweeps at the altitude above the ground within the
tolerance, transits at least the clearance above it, the prediction against the simulation and the coverage on the
shipped hilly scenario, and the refusals."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENARIOS

from mission.errors import MissionError, ScenarioError
from mission.formats.wpl import read_wpl, wpl_rows
from mission.inputs.dem import geotiff_bytes
from mission.inputs.scenario_file import load_scenario
from mission.model.geodesy import Origin
from mission.model.terrain import Grid, Terrain
from mission.pipeline import plan_mission
from mission.stages.heights import lowest_legs
from mission.stages.terrain import SCAN_KINDS, follow_pass, lift_transits
from sim.coverage import coverage_of
from sim.flight import Track
from sim.items import Command, MissionItem


def write_tif(path, grid):
    """Write ``grid`` as the GeoTIFF ``path`` (:func:`mission.inputs.dem.geotiff_bytes`)."""
    path.write_bytes(geotiff_bytes(grid, path))

ORIGIN = Origin(47.0, 8.0, 500.0)


def ridge_terrain(**settings) -> Terrain:
    """A north-south ridge 80 m high 600 m east of the origin on a 3 % slope up to the north, 10 m samples."""
    step = 10.0 / 111_320.0
    lon = 8.0 - 0.02 + np.arange(400) * step / math.cos(math.radians(47.0))
    lat = 47.0 + 0.02 - np.arange(400) * step
    lon_g, lat_g = np.meshgrid(lon, lat)
    east = (lon_g - 8.0) * 111_320.0 * math.cos(math.radians(47.0))
    north = (lat_g - 47.0) * 111_320.0
    heights = 500.0 + 80.0 * np.exp(-((east - 600.0) / 200.0) ** 2) + 0.03 * north
    grid = Grid(heights, "EPSG:4326", float(lon[0]), float(lat[0]), float(lon[1] - lon[0]), float(-step))
    terrain = Terrain(grid=grid, origin=ORIGIN, follow=True, **settings)
    return Terrain(grid=grid, origin=ORIGIN, follow=True, base_amsl=float(terrain.height(0.0, 0.0)), **settings)


def dense_heights(items, home, terrain, step=2.0):
    """Per nav leg (kind, heights above the ground sampled every ``step`` m along the straight leg)."""
    out, here = [], None
    for item in items:
        if not item.is_nav:
            continue
        if item.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF):
            here = (home[0], home[1], item.z)
            continue
        if item.command in (Command.NAV_RETURN_TO_LAUNCH, Command.NAV_LAND, Command.NAV_VTOL_LAND) or here is None:
            here = None
            continue
        length = math.hypot(item.x - here[0], item.y - here[1])
        if length < 1e-6:  # a vertical climb or descent at a pass (from or to its height, by design)
            here = (item.x, item.y, item.z)
            continue
        f = np.linspace(0.0, 1.0, max(int(length / step), 1) + 1)
        x, y = here[0] + f * (item.x - here[0]), here[1] + f * (item.y - here[1])
        z = here[2] + f * (item.z - here[2])
        out.append((item.kind, terrain.above_ground(x, y, z)))
        here = (item.x, item.y, item.z)
    return out


def test_a_sweep_across_a_ridge_stays_within_the_tolerance_above_the_ground():
    """A sweep line over the ridge is split where the ground bends: sampled every 2 m, the straight legs between
    its waypoints are never below the altitude above the ground and at most the tolerance above it (half a metre
    of slack for the bilinear ground between DEM samples), with far fewer waypoints than samples."""
    terrain = ridge_terrain(tolerance=4.0)
    items = [MissionItem(Command.NAV_WAYPOINT, 200, 0, 60, kind="transit", region="F"),
             MissionItem(Command.NAV_WAYPOINT, 1000, 0, 60, kind="sweep", region="F")]
    flown = follow_pass(items, terrain, 60.0)
    heights = dense_heights([MissionItem(Command.NAV_TAKEOFF, 200, 0, flown[0].z), *flown], (200, 0), terrain)
    along = np.concatenate([h for kind, h in heights if kind == "sweep"])
    assert along.min() >= 60.0 - 0.5
    assert along.max() <= 64.0 + 0.5
    assert 3 <= len(flown) <= 20  # split, and not at every one of the 160 samples


def test_a_transit_over_the_ridge_keeps_the_clearance_and_climbs_before_it():
    """A transit from a field west of the ridge to one east of it, both at 20 m above the ground, is lifted: it
    climbs vertically to the clearance, passes the ridge at least the clearance above every point of the ground
    under it (sampled every 2 m, not only at waypoints), and is already above the ridge's crest height before the
    crest."""
    terrain = ridge_terrain(clearance=40.0)
    z = lambda x: float(terrain.height(x, 0.0)) - terrain.base_amsl + 20.0  # noqa: E731
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 20.0, kind="takeoff"),
             MissionItem(Command.NAV_WAYPOINT, 100, 0, z(100), kind="sweep", region="W"),
             MissionItem(Command.NAV_WAYPOINT, 1100, 0, z(1100), kind="transit", region="E"),
             MissionItem(Command.NAV_WAYPOINT, 1200, 0, z(1200), kind="sweep", region="E"),
             MissionItem(Command.NAV_RETURN_TO_LAUNCH, 0, 0, 0.0, kind="return")]
    lifted = lift_transits(items, (0.0, 0.0), terrain, 20.0)
    legs = dense_heights(lifted, (0.0, 0.0), terrain)
    transit = np.concatenate([h for kind, h in legs if kind not in SCAN_KINDS])
    assert transit.min() >= 40.0 - 0.01
    # it climbs on the way to the crest (600 m east), not at it
    before = [i.z for i in lifted if i.is_nav and i.kind == "transit" and 100 < i.x < 600]
    assert before and max(before) > z(100) + 60.0
    # the return flies home over the ridge too, to above home, and RTL only lands
    assert lifted[-2].command == Command.NAV_WAYPOINT and (lifted[-2].x, lifted[-2].y) == (0.0, 0.0)
    assert all(leg.height_m >= 40.0 - 0.01 for leg in lowest_legs(lifted, (0.0, 0.0), terrain)
               if leg.kind not in SCAN_KINDS and leg.index > 1)


def test_the_swath_narrows_where_the_camera_is_lower_over_the_ground():
    """Coverage takes the swath at each sample's height above the ground: a line flown at half the UAV's altitude
    sees a strip half as wide, so a 40 m wide field swept once down its middle with a 40 m swath is half seen."""
    from shapely.geometry import box

    n = 101
    track = Track(t=np.arange(n, dtype=float), x=np.linspace(0, 100, n), y=np.full(n, 20.0), z=np.full(n, 30.0),
                  speed=np.ones(n), state=np.array(["scanning"] * n), region=np.array(["F"] * n))
    field = {"F": box(0, 0, 100, 40)}
    assert coverage_of([(track, 40.0)], field)["F"] == pytest.approx(1.0, abs=1e-3)
    assert coverage_of([(track, np.full(n, 20.0))], field)["F"] == pytest.approx(0.5, abs=1e-3)


@pytest.fixture(scope="module")
def hills(tmp_path_factory):
    """The shipped hilly scenario planned, simulated and written out."""
    from mission.cli.main import main

    out = tmp_path_factory.mktemp("hills") / "out"
    assert main(["plan", str(SCENARIOS / "hills.yaml"), "--out", str(out), "--no-pictures"]) == 0
    return load_scenario(SCENARIOS / "hills.yaml"), out


def test_every_exported_sweep_is_at_the_altitude_above_the_dem_and_every_transit_above_the_clearance(hills):
    """Done-when of issue 29 on the shipped scenario: along every sweep and turn of every exported .waypoints
    (read back, altitudes AMSL in frame 0), sampled every 2 m, the height above the DEM is the UAV's altitude
    within the tolerance; no transit comes closer to the ground than the clearance."""
    import json

    scenario, out = hills
    terrain = scenario.terrain
    plan = json.loads((out / "plan.json").read_text())
    result = plan_mission(scenario, simulate=False)
    for mission in result.missions:
        if not mission.items:
            continue
        rows = read_wpl(out / f"{mission.uav.id}.waypoints").rows
        assert rows[0].alt == pytest.approx(terrain.base_amsl, abs=1e-3)
        nav = [r for r in rows[1:] if r.command == Command.NAV_WAYPOINT]
        assert {r.frame for r in nav} == {0}
        kinds = [i.kind for i in mission.items if i.command == Command.NAV_WAYPOINT]
        assert len(kinds) == len(nav)
        x, y, _ = scenario.origin.to_local([r.lat for r in nav], [r.lon for r in nav])
        amsl = np.array([r.alt for r in nav])
        for k in range(1, len(nav)):
            f = np.linspace(0.0, 1.0, max(int(math.hypot(x[k] - x[k - 1], y[k] - y[k - 1]) / 2.0), 1) + 1)
            ground = terrain.height(x[k - 1] + f * (x[k] - x[k - 1]), y[k - 1] + f * (y[k] - y[k - 1]))
            above = amsl[k - 1] + f * (amsl[k] - amsl[k - 1]) - ground
            if kinds[k] in SCAN_KINDS:
                assert above.min() >= mission.uav.altitude - 0.5, (mission.uav.id, k)
                assert above.max() <= mission.uav.altitude + terrain.tolerance + 0.5, (mission.uav.id, k)
            else:
                assert above.min() >= terrain.clearance - 0.01, (mission.uav.id, k)
    heights = {h["uav"]: h for h in plan["terrain"]["heights"]}
    assert plan["terrain"]["frame"] == "amsl" and plan["terrain"]["follow"] is True
    assert all(h["transit_min_m"] >= terrain.clearance for h in heights.values())


def test_over_terrain_the_prediction_is_the_simulated_flight_and_every_field_is_covered(hills):
    """On the shipped hilly scenario the planner's predicted makespan is within 2 % of the simulated one (climbs,
    descents and the lifted transits are in the costs) and every region is at least 99 % covered with the swath
    at the camera's height above the ground."""
    import json

    _, out = hills
    plan = json.loads((out / "plan.json").read_text())
    sim = plan["sim"]
    assert abs(sim["makespan_s"] - plan["makespan_s"]) <= 0.02 * plan["makespan_s"]
    assert min(sim["coverage"].values()) >= 0.99


def test_terrain_frame_rows_give_the_height_above_the_ground_at_each_waypoint(hills):
    """With the terrain frame, every positioned nav row is frame 10 and its altitude is the item's height above
    the DEM under it: the UAV's altitude on its sweeps (to the tolerance)."""
    scenario, _ = hills
    result = plan_mission(scenario, simulate=False)
    mission = next(m for m in result.missions if m.items)
    rows = wpl_rows(scenario.origin, mission.items, mission.home, terrain=scenario.terrain, terrain_frame=True)
    for row, item in zip(rows[1:], mission.items):
        if item.command == Command.NAV_WAYPOINT:
            assert row[2] == 10
            assert row[7] == pytest.approx(float(scenario.terrain.above_ground(item.x, item.y, item.z)), abs=1e-6)
            if item.kind == "sweep":
                assert mission.uav.altitude - 0.01 <= row[7] <= mission.uav.altitude + scenario.terrain.tolerance


def hill_scenario(tmp_path: Path, terrain: str, uavs: str = "", origin_alt: float | None = None) -> Path:
    """A copy of the shipped DEM and a small scenario over it with ``terrain:`` (YAML flow text)."""
    shutil.copy(SCENARIOS / "hills.tif", tmp_path / "hills.tif")
    alt = 812.0 if origin_alt is None else origin_alt
    path = tmp_path / "s.yaml"
    path.write_text(f"""origin: {{lat: 46.9480, lon: 7.7460, alt: {alt}}}
terrain: {terrain}
uavs:
  - {{id: Q, max_speed: 10, altitude: 40, scan_width: 30}}
{uavs}regions:
  - {{id: F, polygon: [[-900, -900], [-400, -950], [-350, -500], [-850, -450]], scan_speed: {{Q: 6}}}}
""")
    return path


def test_without_follow_a_leg_closer_to_the_ground_than_the_clearance_is_refused(tmp_path):
    """Without ``follow`` the altitudes stay above the base; the orchard lies below it and its ground rises, so a
    40 m flight over it with a 60 m clearance is refused, naming the UAV and where."""
    scenario = load_scenario(hill_scenario(tmp_path, "{dem: hills.tif, clearance: 60}"))
    with pytest.raises(MissionError, match=r"Q's .* leg .* above the ground at .* under terrain.clearance 60 m"):
        plan_mission(scenario, simulate=False)


@pytest.mark.parametrize("terrain, uavs, origin_alt, field, message", [
    ("{dem: missing.tif}", "", None, "terrain.dem", "missing.tif"),
    ("{dem: hills.tif, follow: yes please}", "", None, "terrain.follow", "true or false"),
    ("{dem: hills.tif, tolerance: 0}", "", None, "terrain.tolerance", ">= 0.5"),
    ("{dem: hills.tif}", "", 900.0, "origin.alt", "puts the ground at the base at 812"),
    ("{dem: hills.tif, follow: true}",
     "  - {id: W, airframe: fixed_wing, max_speed: 20, min_speed: 12, altitude: 25, scan_width: 70}\n", None,
     "uavs[1].altitude", "W at 25 m above the ground is below terrain.clearance 30 m"),
])
def test_bad_terrain_input_is_one_line_naming_the_field(tmp_path, terrain, uavs, origin_alt, field, message):
    """Every refusal of a ``terrain:`` value names the scenario file and the field, in one line."""
    with pytest.raises(ScenarioError) as caught:
        load_scenario(hill_scenario(tmp_path, terrain, uavs, origin_alt))
    text = str(caught.value)
    assert "\n" not in text and field in text and message in text and "s.yaml" in text


def test_a_field_off_the_dem_is_refused_naming_it(tmp_path):
    """A field that reaches beyond the elevation model is refused, naming the region and a point without height."""
    origin = Origin(46.9480, 7.7460, 812.0)
    small = Grid(np.full((3, 3), 812.0), "EPSG:4326", 7.7460 - 0.001, 46.9480 + 0.001, 0.001, -0.001)
    write_tif(tmp_path / "small.tif", small)
    path = tmp_path / "s.yaml"
    path.write_text(f"""origin: {{lat: {origin.lat}, lon: {origin.lon}, alt: 812}}
terrain: {{dem: small.tif}}
uavs: [{{id: Q, max_speed: 10, altitude: 40, scan_width: 30}}]
regions: [{{id: far, polygon: [[0, 0], [400, 0], [400, 100], [0, 100]], scan_speed: {{Q: 6}}}}]
""")
    with pytest.raises(ScenarioError, match=r"regions\[0\]: far: small.tif has no height at"):
        load_scenario(path)


def test_a_base_mismatch_of_a_few_metres_is_a_warning_and_the_plan_flies_over_the_dem(tmp_path):
    """An ``origin.alt`` 8 m off the DEM at the base warns (naming both heights) and the plan's AMSL altitudes use
    the DEM's ground at the base."""
    with pytest.warns(UserWarning, match=r"origin.alt: 820 m, but hills.tif puts the ground at the base at 812"):
        scenario = load_scenario(hill_scenario(tmp_path, "{dem: hills.tif, follow: true}", origin_alt=820.0))
    assert scenario.terrain.base_amsl == pytest.approx(812.0, abs=0.5)


def test_plan_with_the_terrain_frame_writes_frame_10_files_that_export_and_simulate_keep(tmp_path):
    """``plan --terrain-frame`` records ``terrain.frame: terrain`` and writes every positioned nav row in frame 10
    at its height above the DEM (a sweep's first waypoint at the UAV's altitude); ``simulate`` accepts those files
    and ``export`` writes them again in the same frame."""
    import json

    from mission.cli.main import main

    out = tmp_path / "out"
    assert main(["plan", str(SCENARIOS / "hills.yaml"), "--terrain-frame", "--out", str(out), "--no-pictures"]) == 0
    assert json.loads((out / "plan.json").read_text())["terrain"]["frame"] == "terrain"
    before = (out / "Scout.waypoints").read_text()
    rows = read_wpl(out / "Scout.waypoints").rows
    nav = [r for r in rows[1:] if r.command == Command.NAV_WAYPOINT]
    assert {r.frame for r in nav} == {10}
    assert nav[0].alt == pytest.approx(80.0, abs=1e-3)  # the entry of its first field, 80 m above the ground
    assert main(["simulate", str(out), "--no-pictures"]) == 0
    assert main(["export", str(out)]) == 0
    assert (out / "Scout.waypoints").read_text() == before


def test_a_transit_over_a_void_of_the_dem_is_refused_in_one_line(tmp_path):
    """A DEM with a void between two fields (both on good ground) is refused when a transit crosses the void: one
    line naming the DEM and the point, not a traceback."""
    heights = np.full((41, 81), 812.0)
    heights[:, 30:33] = np.nan  # a north-south void 150-200 m east of the base
    step = 0.0002
    grid = Grid(heights, "EPSG:4326", 7.7460 - 20 * step, 46.9480 + 20 * step, step, -step)
    write_tif(tmp_path / "void.tif", grid)
    path = tmp_path / "s.yaml"
    path.write_text("""origin: {lat: 46.9480, lon: 7.7460, alt: 812}
terrain: {dem: void.tif, follow: true}
uavs: [{id: Q, max_speed: 10, altitude: 40, scan_width: 30}]
regions: [{id: east, polygon: [[400, -100], [600, -100], [600, 100], [400, 100]], scan_speed: {Q: 6}}]
""")
    scenario = load_scenario(path)
    with pytest.raises(MissionError, match=r"^terrain.dem void.tif has no height at \(\d+, -?\d+\)") as caught:
        plan_mission(scenario, simulate=False)
    assert "\n" not in str(caught.value)


def test_a_fixed_wing_over_hills_keeps_the_clearance_but_lands_on_its_approach(tmp_path):
    """Without ``follow`` a fixed wing flies at its altitude above the base: its cruise must keep the clearance
    (at 40 m over these hills it does not, and is refused naming it), while its landing approach, which ends low
    by design, only keeps 10 m above the ground (at 150 m the plan is made)."""
    wing = "  - {id: W, airframe: fixed_wing, max_speed: 20, min_speed: 12, altitude: %d, scan_width: 70}\n"
    low = load_scenario(hill_scenario(tmp_path, "{dem: hills.tif}", wing % 40))
    with pytest.raises(MissionError, match=r"W's .* leg .* under terrain.clearance 30 m: raise its altitude;"):
        plan_mission(dataclasses_replace_speeds(low), simulate=False)
    high = load_scenario(hill_scenario(tmp_path, "{dem: hills.tif, clearance: 30}", (wing % 150).replace(
        "altitude: 40", "altitude: 150")))
    result = plan_mission(dataclasses_replace_speeds(high), simulate=False)
    heights = {h["uav"]: h for h in result.document["terrain"]["heights"]}
    assert heights["W"]["transit_min_m"] >= 10.0


def dataclasses_replace_speeds(scenario):
    """``scenario`` with its one field flown by the wing only (the quadcopter's altitude above the base is
    beside the point here)."""
    import dataclasses

    region = dataclasses.replace(scenario.regions[0], scan_speed={"W": 15.0})
    return dataclasses.replace(scenario, regions=(region,))


def test_plan_prints_each_uavs_heights_above_the_ground(hills):
    """``plan``'s terrain table: per UAV its sweep heights above the ground, its lowest transit and the lowest
    point of its simulated flight, when and where, as plan.json records them."""
    import json

    from mission.cli.report import terrain_table

    _, out = hills
    plan = json.loads((out / "plan.json").read_text())
    text = terrain_table(plan)
    assert text.startswith("terrain hills.tif: sweeps follow the ground (tolerance 5 m), transits at least 30 m")
    for h in plan["terrain"]["heights"]:
        row = next(line for line in text.splitlines() if line.startswith(h["uav"] + " "))
        assert f"{h['scan_min_m']:.1f}-{h['scan_max_m']:.1f}" in row
        assert f"{h['flown_min_m']:.1f} at {h['flown_t_s']:.0f} s" in row
    assert terrain_table({"uavs": []}) == ""


@pytest.mark.parametrize("airframe", ["fixed_wing", "vtol"])
def test_a_fixed_wing_or_vtol_follows_the_ground_within_its_climb_and_the_plan_holds(tmp_path, airframe):
    """A fixed wing (or a VTOL) following the ground over the hills: along every sweep of its mission, sampled
    every 2 m, its height above the DEM is its altitude within the tolerance; no piece of its pass climbs or sinks
    steeper than it can at its scan speed; its transits (its landing approach apart) keep the clearance; and the
    simulation flies its sweeps within the tolerance plus 3 m of altitude lag, its prediction as good as over flat
    ground, and the field covered."""
    wing = (f"  - {{id: W, airframe: {airframe}, max_speed: 22, min_speed: 13, max_bank: 35, altitude: 120, "
            "scan_width: 100}\n")
    path = hill_scenario(tmp_path, "{dem: hills.tif, follow: true}", wing)
    import dataclasses

    scenario = load_scenario(path)
    region = dataclasses.replace(scenario.regions[0], scan_speed={"W": 17.0})
    scenario = dataclasses.replace(scenario, regions=(region,))
    result = plan_mission(scenario)
    mission = next(m for m in result.missions if m.uav.id == "W")
    terrain, uav = scenario.terrain, mission.uav
    legs = dense_heights(mission.items, mission.home, terrain)
    sweeps = np.concatenate([h for kind, h in legs if kind == "sweep"])
    assert sweeps.min() >= uav.altitude - 0.5 and sweeps.max() <= uav.altitude + terrain.tolerance + 0.5
    air = uav.wing.speed(17.0)
    here = None
    for item in mission.items:
        if item.is_nav and item.region == region.id:
            if here is not None and math.hypot(item.x - here.x, item.y - here.y) > 1e-6:
                slope = (item.z - here.z) / math.hypot(item.x - here.x, item.y - here.y)
                assert -uav.wing.sink_rate / air * 1.01 <= slope <= uav.wing.climb_rate / air * 1.01
            here = item
    heights = {h["uav"]: h for h in result.document["terrain"]["heights"]}["W"]
    assert heights["transit_min_m"] >= terrain.clearance
    flight = next(f for f in result.simulation.flights if f.uav == "W")
    scan = flight.track.state == "scanning"
    flown = terrain.above_ground(flight.track.x[scan], flight.track.y[scan], flight.track.z[scan])
    assert flown.min() >= uav.altitude - 3.0 and flown.max() <= uav.altitude + terrain.tolerance + 3.0
    # the wing model's own error on this 6-minute mission (about 2 % for the fixed wing, flat or not) is not made
    # worse by the ground: the climbs and descents cost a wing no time
    flat = plan_mission(dataclasses.replace(scenario, terrain=dataclasses.replace(terrain, follow=False))).document
    error = result.document["sim"]["makespan_s"] / result.document["makespan_s"] - 1
    assert abs(error) <= abs(flat["sim"]["makespan_s"] / flat["makespan_s"] - 1) + 0.005
    assert abs(error) <= 0.025
    assert result.document["sim"]["coverage"][region.id] >= 0.99


def test_simulate_rewrites_the_heights_above_the_ground_of_its_flight(tmp_path):
    """``simulate DIR`` after the scenario's airframe changed (a copter that accelerates at half the rate) writes
    plan.json's terrain block again from the new flight: the same frame and planned heights, the lowest simulated
    points of this flight (at other times)."""
    import json

    from mission.cli.main import main

    shutil.copy(SCENARIOS / "hills.tif", tmp_path / "hills.tif")
    scenario = tmp_path / "hills.yaml"
    scenario.write_text((SCENARIOS / "hills.yaml").read_text())
    out = tmp_path / "out"
    assert main(["plan", str(scenario), "--out", str(out), "--no-pictures", "--no-recording"]) == 0
    before = json.loads((out / "plan.json").read_text())["terrain"]
    scenario.write_text(scenario.read_text().replace("uavs:\n", "sim: {accel: 1.25}\nuavs:\n", 1))
    assert main(["simulate", str(out), "--no-pictures"]) == 0
    after = json.loads((out / "plan.json").read_text())["terrain"]
    assert after["frame"] == before["frame"]
    strip = ("flown_min_m", "flown_t_s", "flown_at")
    assert [{k: v for k, v in h.items() if k not in strip} for h in after["heights"]] == \
        [{k: v for k, v in h.items() if k not in strip} for h in before["heights"]]
    assert [h["flown_t_s"] for h in after["heights"]] != [h["flown_t_s"] for h in before["heights"]]


def test_without_follow_the_flight_home_over_a_ridge_is_checked_too():
    """Without ``follow`` a multirotor's NAV_RETURN_TO_LAUNCH flies home at the height it is at: over the ridge
    between its field and home that leg comes 16 m above the ground, under a 30 m clearance, and is reported as the
    return leg (so the plan is refused); the final descent at home is not a leg."""
    import dataclasses

    terrain = dataclasses.replace(ridge_terrain(), follow=False)
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 100, kind="takeoff"),
             MissionItem(Command.NAV_WAYPOINT, 1000, 100, 100, kind="transit", region="F"),
             MissionItem(Command.NAV_WAYPOINT, 1000, 200, 100, kind="sweep", region="F"),
             MissionItem(Command.NAV_RETURN_TO_LAUNCH, 0, 0, 0, kind="return")]
    legs = lowest_legs(items, (0.0, 0.0), terrain)
    assert [leg.kind for leg in legs] == ["transit", "sweep", "return"]
    assert legs[-1].height_m < 30.0 and 500 < legs[-1].at[0] < 700


def test_the_simulators_swath_is_the_camera_at_its_height_above_the_ground():
    """``sim.run.swath`` scales a UAV's swath by its height above the ground over its altitude at every sample of
    a track: 30 m over ground 30 m above home at 60 m (half its altitude above the ground) sees half its swath;
    without a terrain it is the swath."""
    from mission.model.scenario import UAV
    from sim.run import swath

    terrain = ridge_terrain()
    ground = float(terrain.height(600.0, 0.0)) - terrain.base_amsl  # the ridge's top above home
    uav = UAV(id="Q", max_speed=10.0, altitude=60.0, scan_width=40.0)
    track = Track(t=np.array([0.0, 1.0]), x=np.array([0.0, 600.0]), y=np.zeros(2),
                  z=np.array([60.0, ground + 30.0]), speed=np.ones(2), state=np.array(["scanning"] * 2),
                  region=np.array(["F", "F"]))

    class Scenario:  # what swath reads of a scenario
        pass

    scenario = Scenario()
    scenario.terrain = terrain
    assert swath(scenario, uav, track) == pytest.approx([40.0, 20.0], abs=1e-6)
    scenario.terrain = None
    assert swath(scenario, uav, track) == 40.0
