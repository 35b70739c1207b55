"""Exported mission files: .waypoints through pymavlink's loader, .plan and mission.geojson through json,
with the expected items, speeds and altitudes; geodesy round trips; the plan and export verbs; a saved plan.json
that does not fit its schema or its scenario refused by export and simulate."""

import copy
import json
import shutil

import numpy as np
import pytest
import yaml
from conftest import FARM, SCENARIOS
from pymavlink import mavwp

from mission.cli.main import main
from mission.export import mission_files
from mission.formats.qgc_plan import qgc_plan
from mission.inputs.scenario_file import load_scenario
from mission.model.geodesy import Origin
from mission.stages.missions import build_missions
from planner import solve
from sim.items import Command

TERRACES = SCENARIOS / "terraces.yaml"


def farm_without_origin(folder):
    """The small test farm without its origin (local metres only), written into ``folder``."""
    document = yaml.safe_load(FARM.read_text())
    del document["origin"]
    path = folder / "no-origin.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


def mission_files_in(directory):
    """Names of mission-layer files (.waypoints, .plan, mission.geojson) in ``directory``."""
    return sorted(p.name for p in directory.iterdir() if p.suffix in (".waypoints", ".plan", ".geojson"))


@pytest.fixture(scope="module")
def terraces():
    scenario = load_scenario(TERRACES)
    missions = build_missions(scenario, solve(scenario.problem(), "appa", seed=0))
    return scenario, missions, mission_files(scenario, missions)


def test_geodesy_round_trip_under_a_centimetre_at_20_km():
    """Local metres -> lon/lat -> local metres is exact to < 1 cm 20 km from the origin, in every direction."""
    origin = Origin(lat=46.4925, lon=6.734, alt=520.0)
    bearing = np.radians(np.arange(0, 360, 15))
    east, north = 20_000 * np.cos(bearing), 20_000 * np.sin(bearing)
    lat, lon, alt = origin.to_geodetic(east, north, 0.0)
    e2, n2, u2 = origin.to_local(lat, lon, alt)
    assert np.hypot(e2 - east, n2 - north).max() < 0.01 and np.abs(u2).max() < 0.01


def test_geodesy_is_not_flat_earth():
    """1 km north of 60 N is 1/111.4 of a degree of latitude (WGS-84), not 1/111.2 (a sphere)."""
    lat, _, _ = Origin(lat=60.0, lon=0.0).to_geodetic(0.0, 1000.0, 0.0)
    assert (lat - 60.0) * 111_412.0 == pytest.approx(1000.0, abs=0.5)


def test_waypoints_round_trip_through_pymavlink(terraces, tmp_path):
    """Each .waypoints file loads in MAVWPLoader: home row in frame 0, items in frame 3 with our commands,
    DO_CHANGE_SPEED param 2 the speeds, waypoints at the UAV's altitude and at our positions (< 1 cm)."""
    scenario, missions, files = terraces
    for mission in missions:
        path = tmp_path / f"{mission.uav.id}.waypoints"
        path.write_text(files[path.name])
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) == len(mission.items) + 1
        home = loader.wp(0)
        assert home.frame == 0 and home.command == Command.NAV_WAYPOINT
        e, n, _ = scenario.origin.to_local(home.x, home.y, home.z)
        assert np.hypot(e - mission.home[0], n - mission.home[1]) < 0.01
        for k, item in enumerate(mission.items, start=1):
            w = loader.wp(k)
            assert w.seq == k and w.frame == 3 and w.command == item.command
            if item.command == Command.DO_CHANGE_SPEED:
                assert (w.param1, w.param2) == (1, pytest.approx(item.params[1]))
            if item.command == Command.NAV_WAYPOINT:
                assert w.z == mission.uav.altitude
                e, n, _ = scenario.origin.to_local(w.x, w.y, scenario.origin.alt)
                assert np.hypot(e - item.x, n - item.y) < 0.01
            if item.command == Command.NAV_TAKEOFF:
                assert w.z == mission.uav.altitude
        speeds = [loader.wp(k).param2 for k in range(1, loader.count()) if loader.wp(k).command == 178]
        assert speeds[0] == mission.uav.max_speed
        assert set(speeds[1:]) == {mission.uav.max_speed} | {p.scan_speed for p in mission.passes}


def test_camera_triggering_only_for_a_uav_with_trigger_spacing(terraces):
    """Quad declares trigger_spacing 20 m: DO_SET_CAM_TRIGG_DIST 20 on entering and 0 on leaving each region."""
    _, missions, files = terraces
    for mission in missions:
        rows = [line.split("\t") for line in files[f"{mission.uav.id}.waypoints"].splitlines()[2:]]
        triggers = [float(r[4]) for r in rows if r[3] == "206"]
        if mission.uav.trigger_spacing:
            assert triggers == [20.0, 0.0] * len(mission.passes)
        else:
            assert triggers == []


def test_qgc_plan_round_trips_through_json(terraces):
    """The .plan is QGroundControl's format: fileType Plan, version 1, mission version 2, home, speeds, and
    one SimpleItem per mission item with the same command, altitude and speed parameters."""
    scenario, missions, files = terraces
    for mission in missions:
        plan = json.loads(files[f"{mission.uav.id}.plan"])
        assert plan["fileType"] == "Plan" and plan["version"] == 1 and plan["groundStation"] == "QGroundControl"
        body = plan["mission"]
        assert body["version"] == 2 and body["firmwareType"] == 12 and body["globalPlanAltitudeMode"] == 1
        assert body["cruiseSpeed"] == body["hoverSpeed"] == mission.uav.max_speed
        lat, lon, alt = scenario.origin.to_geodetic(*mission.home, 0.0)
        assert body["plannedHomePosition"][:2] == pytest.approx([lat, lon], abs=1e-8)
        assert body["plannedHomePosition"][2] == pytest.approx(alt, abs=1e-3)
        assert len(body["items"]) == len(mission.items)
        for seq, (entry, item) in enumerate(zip(body["items"], mission.items), start=1):
            assert entry["type"] == "SimpleItem" and entry["doJumpId"] == seq and entry["command"] == item.command
            assert len(entry["params"]) == 7 and entry["autoContinue"] is True
            if item.command == Command.NAV_WAYPOINT:
                assert entry["frame"] == 3 and entry["Altitude"] == entry["params"][6] == mission.uav.altitude
                e, n, _ = scenario.origin.to_local(entry["params"][4], entry["params"][5], scenario.origin.alt)
                assert np.hypot(e - item.x, n - item.y) < 0.01
            if item.command == Command.DO_CHANGE_SPEED:
                assert entry["params"][:3] == [1, item.params[1], -1]


def test_qgc_plan_for_ardupilot(terraces):
    """firmware="ardupilot" marks the plan with MAV_AUTOPILOT_ARDUPILOTMEGA (3)."""
    scenario, missions, _ = terraces
    mission = missions[2]
    assert qgc_plan(scenario.origin, mission, firmware="ardupilot")["mission"]["firmwareType"] == 3


def test_mission_geojson_holds_regions_sweeps_and_routes(terraces):
    """mission.geojson: the base, every region (holes as inner rings), each region's sweeps and every route."""
    scenario, missions, files = terraces
    document = json.loads(files["mission.geojson"])
    assert document["type"] == "FeatureCollection"
    by_kind = {}
    for feature in document["features"]:
        by_kind.setdefault(feature["properties"]["kind"], []).append(feature)
    assert len(by_kind["base"]) == 1
    regions = {f["properties"]["id"]: f for f in by_kind["region"]}
    assert sorted(regions) == sorted(r.id for r in scenario.regions)
    for region in scenario.regions:
        assert len(regions[region.id]["geometry"]["coordinates"]) == 1 + len(region.polygon.interiors)
    sweeps = {f["properties"]["region"]: f for f in by_kind["sweeps"]}
    for mission in missions:
        for p in mission.passes:
            lines = sweeps[p.region]["geometry"]["coordinates"]
            assert len(lines) == p.turns + 1
            lon, lat = lines[0][0]
            e, n, _ = scenario.origin.to_local(lat, lon, scenario.origin.alt)
            assert np.hypot(e - p.entry[0], n - p.entry[1]) < 0.01
    routes = {f["properties"]["uav"]: f for f in by_kind["route"]}
    assert sorted(routes) == sorted(m.uav.id for m in missions if m.items)
    for route in routes.values():
        assert route["geometry"]["coordinates"][0] == route["geometry"]["coordinates"][-1]


def test_plan_writes_mission_files_and_export_rewrites_them_identically(tmp_path, capsys):
    """`plan` on a scenario with an origin writes the files next to plan.json; `export DIR` rebuilds the same
    bytes from plan.json alone; plan.json carries the mission fields."""
    out = tmp_path / "farm"
    assert main(["plan", "--no-pictures", "--no-recording", str(FARM), "--out", str(out), "--planner",
                 "appa"]) == 0
    expected = {"mission.geojson", *(f"{u}.{ext}" for u in ("Quad", "Wing") for ext in ("waypoints", "plan"))}
    mine = sorted(expected.intersection(p.name for p in out.iterdir()))
    assert mine == sorted(expected) and (out / "plan.json").exists()
    first = {name: (out / name).read_bytes() for name in mine}
    for name in mine:
        (out / name).unlink()
    assert main(["export", str(out)]) == 0
    assert {name: (out / name).read_bytes() for name in mine} == first
    document = json.loads((out / "plan.json").read_text())
    for uav in document["uavs"]:
        assert uav["waypoints"] > 0 and uav["flight_distance_m"] > uav["scan_distance_m"] > 0
    assert all({"sweep_angle_deg", "turns", "uav"} <= set(r) for r in document["regions"])
    printed = capsys.readouterr().out
    assert "sweep angle" in printed and "turns" in printed


def test_export_rebuilds_a_plan_without_building_a_cost_table(tmp_path, monkeypatch):
    """`export DIR` and `simulate DIR` replay plan.json's orders as they are: they build no problem (whose paper
    table is n x (m + 1)^2 times, several GB at 5000 regions), and export writes the bytes `plan` wrote."""
    from mission.model.scenario import Scenario

    out = tmp_path / "farm"
    assert main(["plan", "--no-pictures", "--no-recording", str(FARM), "--out", str(out), "--planner",
                 "appa"]) == 0
    written = {p.name: p.read_bytes() for p in out.glob("*.waypoints")}
    for name in written:
        (out / name).unlink()

    def no_table(self, *args, **kwargs):
        raise AssertionError("replaying a plan built a cost table")

    monkeypatch.setattr(Scenario, "problem", no_table)
    assert main(["export", str(out)]) == 0
    assert written and {name: (out / name).read_bytes() for name in written} == written
    assert main(["simulate", str(out), "--no-pictures"]) == 0


def test_plan_without_origin_says_so_in_one_line(tmp_path, capsys):
    """Without an origin plan writes plan.json only and prints one line naming the missing origin."""
    out = tmp_path / "no-origin"
    assert main(["plan", "--no-pictures", "--no-recording", str(farm_without_origin(tmp_path)), "--out", str(out),
                 "--planner", "appa"]) == 0
    assert (out / "plan.json").exists() and mission_files_in(out) == []
    lines = [line for line in capsys.readouterr().out.splitlines() if "needs an origin" in line]
    assert len(lines) == 1


def test_export_without_origin_fails_and_writes_nothing(tmp_path, capsys):
    """export on a plan whose scenario has no origin: one-line error, exit 2, no file added."""
    out = tmp_path / "no-origin"
    assert main(["plan", "--no-pictures", str(farm_without_origin(tmp_path)), "--out", str(out), "--planner", "appa",
                 "--no-recording"]) == 0
    capsys.readouterr()
    assert main(["export", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "origin" in err
    assert mission_files_in(out) == []


def test_export_rejects_a_plan_that_does_not_match_the_scenario(tmp_path, capsys):
    """A plan.json naming a region the scenario lacks: one-line error, exit 2, nothing written."""
    out = tmp_path / "t"
    assert main(["plan", "--no-pictures", str(FARM), "--out", str(out), "--planner", "appa", "--no-recording"]) == 0
    document = json.loads((out / "plan.json").read_text())
    document["uavs"][0]["order"][0] = "no-such-field"
    (out / "plan.json").write_text(json.dumps(document))
    for name in mission_files_in(out):
        (out / name).unlink()
    capsys.readouterr()
    assert main(["export", str(out)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert mission_files_in(out) == []


def test_sweep_angle_option_reaches_the_files(tmp_path):
    """--sweep-angle 45 makes every region's recorded direction 45 degrees."""
    out = tmp_path / "t"
    assert main(["plan", "--no-pictures", str(FARM), "--out", str(out), "--sweep-angle", "45", "--planner", "appa",
                 "--no-recording"]) == 0
    document = json.loads((out / "plan.json").read_text())
    assert {r["sweep_angle_deg"] for r in document["regions"]} == {45.0}


def test_generated_scenarios_keep_planning(tmp_path, capsys):
    """A generated scenario (no origin, center + area regions) still plans, with missions in plan.json."""
    assert main(["generate", "--regions", "6", "--uavs", "2", "--seed", "4"]) == 0
    path = tmp_path / "gen.yaml"
    path.write_text(capsys.readouterr().out)
    assert "origin" not in yaml.safe_load(path.read_text())
    assert main(["plan", "--no-pictures", "--no-recording", str(path), "--out", str(tmp_path / "gen"), "--planner",
                 "appa"]) == 0
    document = json.loads((tmp_path / "gen" / "plan.json").read_text())
    assert sum(u["waypoints"] > 0 for u in document["uavs"]) >= 1


def test_export_of_a_folder_without_a_readable_plan_fails_in_one_line(tmp_path, capsys):
    """export DIR with no plan.json, or a malformed one: one-line error, exit 2, nothing written."""
    assert main(["export", str(tmp_path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    (tmp_path / "plan.json").write_text('{"uavs": [\n')
    assert main(["export", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "plan.json: line" in err and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


ORCHARDS = SCENARIOS / "orchards.yaml"


def orchards_with(tmp_path, change):
    """A copy of orchards.yaml in ``tmp_path`` after ``change(document)`` edits its YAML document."""
    document = yaml.safe_load(ORCHARDS.read_text())
    change(document)
    path = tmp_path / "orchards.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def test_export_and_simulate_reject_a_region_given_to_a_uav_that_cannot_scan_it(tmp_path, capsys):
    """A plan.json handing the farm's west field to Wing (no scan speed there): export and simulate each fail in
    one line naming plan.json, the UAV and the region, exit 2, and write nothing (plan.json untouched)."""
    out = tmp_path / "farm"
    assert main(["plan", "--no-pictures", str(FARM), "--out", str(out), "--planner", "appa", "--no-recording"]) == 0
    document = json.loads((out / "plan.json").read_text())
    for uav in document["uavs"]:
        uav["order"] = [r for r in uav["order"] if r != "west"] + (["west"] if uav["id"] == "Wing" else [])
    (out / "plan.json").write_text(json.dumps(document))
    for name in mission_files_in(out):
        (out / name).unlink()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    for verb in ("export", "simulate"):
        assert main([verb, str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "plan.json" in err and "Wing" in err and "west" in err
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.mark.parametrize("uav_id, stem", [(".", "_"), ("..", "__"), ("../../x", "___.._x"), (".hidden", "_hidden"),
                                          ("Quad-A", "Quad-A"), ("a.b", "a.b")])
def test_a_uav_ids_file_name_is_never_hidden(uav_id, stem):
    """A UAV id starting with dots (``.``, ``../../x``) names visible files: its leading dots become ``_``, as its
    separators do (they gave ``..waypoints`` and ``.._.._x.plan``, hidden in the output folder); other ids keep
    their names."""
    from mission.export import file_stem

    assert file_stem(uav_id) == stem


@pytest.mark.parametrize("ids", [("U 1", "U_1"), ("Quad", "quad")])
def test_uav_ids_sharing_a_file_name_are_rejected_before_anything_is_written(tmp_path, capsys, ids):
    """Two UAV ids that give the same file name (``U 1`` and ``U_1`` -> ``U_1.waypoints``; ``Quad`` and
    ``quad`` on a case-insensitive disk): plan fails in one line naming both ids, exit 2, no folder."""
    rename = {"M300": ids[0], "Mavic3M": ids[1]}

    def change(document):
        for uav in document["uavs"]:
            uav["id"] = rename.get(uav["id"], uav["id"])
        for region in document["regions"]:
            region["scan_speed"] = {rename.get(k, k): v for k, v in region["scan_speed"].items()}

    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(orchards_with(tmp_path, change)), "--out", str(out), "--planner", "appa",
                 "--no-recording"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and repr(ids[0]) in err and repr(ids[1]) in err
    assert not out.exists()


def plan_then_export(scenario_path, out, *options):
    """The mission files ``plan`` writes and those ``export`` then rebuilds from plan.json: two name -> bytes
    dicts."""
    assert main(["plan", "--no-pictures", str(scenario_path), "--out", str(out), "--planner", "appa", "--no-recording",
                 *options]) == 0
    planned = {name: (out / name).read_bytes() for name in mission_files_in(out)}
    for name in planned:
        (out / name).unlink()
    assert main(["export", str(out)]) == 0
    return planned, {name: (out / name).read_bytes() for name in mission_files_in(out)}


@pytest.mark.parametrize("angle", ["33.33333333", "179.9999996", "0.0000004"])
def test_export_rebuilds_the_same_bytes_with_a_fixed_sweep_angle(tmp_path, angle):
    """plan --sweep-angle DEG (more decimals than plan.json keeps) then export: byte-identical mission files."""
    planned, exported = plan_then_export(FARM, tmp_path / "farm", "--sweep-angle", angle)
    assert len(planned) == 5 and exported == planned


def test_export_rebuilds_the_same_bytes_with_regions_own_sweep_angles(tmp_path):
    """Regions whose scenario sweep_angle has more decimals than plan.json keeps: export gives the bytes plan
    wrote."""
    angles = {"north": 33.33333333, "east": 179.9999996, "west": 0.0000004}
    document = yaml.safe_load(FARM.read_text())
    for region in document["regions"]:
        region["sweep_angle"] = angles[region["id"]]
    scenario = tmp_path / "farm.yaml"
    scenario.write_text(yaml.safe_dump(document, sort_keys=False))
    planned, exported = plan_then_export(scenario, tmp_path / "farm")
    assert len(planned) == 5 and exported == planned


@pytest.fixture(scope="module")
def farm_folder(tmp_path_factory):
    """The small farm planned with appa (mission files, plan.json, no pictures or recording)."""
    out = tmp_path_factory.mktemp("farm") / "farm"
    assert main(["plan", "--no-pictures", "--no-recording", str(FARM), "--out", str(out), "--planner", "appa"]) == 0
    return out


def _set(path, value):
    def change(document):
        for part in path[:-1]:
            document = document[part]
        document[path[-1]] = value
    return change


def _append_first_region_again(document):
    flying = next(u for u in document["uavs"] if u["order"])
    flying["order"].append(flying["order"][0])


def _drop_a_region_from_its_order(document):
    next(u for u in document["uavs"] if u["order"])["order"].pop()


def _give_a_region_to_another_uav(document):
    row = document["regions"][0]
    row["uav"] = next(u["id"] for u in document["uavs"] if u["id"] != row["uav"])


#: (case, edit, the field the one error line names, a word of its message)
BAD_PLANS = [
    ("makespan-negative", _set(["makespan_s"], -1), "makespan_s", "out of range"),
    ("runtime-negative", _set(["runtime_s"], -0.5), "runtime_s", "out of range"),
    ("finish-negative", _set(["uavs", 0, "finish_s"], -5), "uavs[0].finish_s", "out of range"),
    ("round-infinite", _set(["cost_rounds", "flown_s", 0], float("inf")), "cost_rounds.flown_s[0]", "non-finite"),
    ("sim-makespan-negative", _set(["sim", "makespan_s"], -3), "sim.makespan_s", "out of range"),
    ("sim-takeoff-nan", _set(["sim", "uavs", 1, "takeoff_s"], float("nan")), "sim.uavs[1].takeoff_s", "non-finite"),
    ("sim-leave-negative", _set(["sim", "uavs", 0, "regions", 0, "leave_s"], -1),
     "sim.uavs[0].regions[0].leave_s", "out of range"),
    ("extras-nan", _set(["note"], {"t_s": float("nan")}), "note.t_s", "non-finite"),
    ("distance-negative", _set(["uavs", 1, "flight_distance_m"], -1.0), "uavs[1].flight_distance_m", "out of range"),
    ("region-uav-unknown", _set(["regions", 0, "uav"], "Ghost"), "regions[0].uav", "not a UAV of the scenario"),
    ("region-uav-not-its-flyer", _give_a_region_to_another_uav, "regions[0].uav", "does not fly"),
    ("uav-unknown", _set(["uavs", 0, "id"], "Ghost"), "uavs[0].id", "not a UAV of the scenario"),
    ("sim-uav-unknown", _set(["sim", "uavs", 0, "id"], "Ghost"), "sim.uavs[0].id", "not a UAV of the scenario"),
    ("sim-coverage-unknown", _set(["sim", "coverage", "nowhere"], 1.0), "sim.coverage", "not a region"),
    ("region-twice-in-orders", _append_first_region_again, "].order[", "listed twice"),
    ("region-in-no-order", _drop_a_region_from_its_order, "uavs", "in no UAV's order"),
    ("region-listed-twice", lambda d: d["regions"].append(dict(d["regions"][0])), "regions[3].id", "listed twice"),
    ("region-row-missing", lambda d: d["regions"].pop(), "regions", "is missing"),
    ("airframe-not-the-scenarios", _set(["uavs", 0, "airframe"], "fixed_wing"), "uavs[0].airframe",
     "where the scenario's"),
    ("pattern-beyond-the-schema", _set(["regions", 0, "pattern"], 99), "regions[0].pattern", "out of range"),
    ("pattern-beyond-the-regions", _set(["regions", 0, "pattern"], 9), "pattern", "expected 0.."),
]


@pytest.mark.parametrize("verb", ["export", "simulate"])
@pytest.mark.parametrize("case, edit, field, words", BAD_PLANS, ids=[c[0] for c in BAD_PLANS])
def test_a_plan_json_that_does_not_fit_its_schema_or_scenario_is_refused(farm_folder, tmp_path, capsys, verb, case,
                                                                        edit, field, words):
    """A saved plan.json with a negative or non-finite time, a region given to an unknown UAV or to a UAV whose
    order does not hold it, an unknown UAV, a region listed twice or in no order: export and simulate exit 2
    with one line naming plan.json and the field, and the folder stays byte for byte as it was."""
    folder = tmp_path / "farm"
    shutil.copytree(farm_folder, folder)
    document = json.loads((folder / "plan.json").read_text())
    edited = copy.deepcopy(document)
    edit(edited)
    assert edited != document
    (folder / "plan.json").write_text(json.dumps(edited))
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    capsys.readouterr()
    assert main([verb, str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{folder / 'plan.json'}: " in err[0] and f"{field}" in err[0] and words in err[0], err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_a_pattern_written_as_a_whole_float_exports_as_the_whole_number(farm_folder, tmp_path, capsys):
    """``"pattern": 1.0`` is the pattern 1, as plan.json's schema (an integer, which takes 1.0) reads it: export
    rewrites the very files (it was refused with "expected 0..3, got 1.0")."""
    folder = tmp_path / "farm"
    shutil.copytree(farm_folder, folder)
    document = json.loads((folder / "plan.json").read_text())
    assert all(isinstance(row["pattern"], int) for row in document["regions"])
    files = {p.name: p.read_bytes() for p in folder.iterdir() if p.suffix == ".waypoints"}
    for row in document["regions"]:
        row["pattern"] = float(row["pattern"])
    (folder / "plan.json").write_text(json.dumps(document))
    assert main(["export", str(folder)]) == 0
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.suffix == ".waypoints"} == files


SORTIES = SCENARIOS.parent / "tests" / "data" / "sorties" / "two-uavs.yaml"


def test_check_mission_files_reads_every_sortie_file_and_names_an_edited_one(tmp_path):
    """check_mission_files (what fly is to call before uploading): with Quad in sorties, it reads Quad-1.waypoints,
    Quad-2.waypoints, ... and Hex.waypoints as plan wrote them and accepts them; a moved waypoint in Quad-2 is a
    ScenarioError naming that file, its line and the column; a folder without the files has nothing to check."""
    from mission.errors import ScenarioError
    from mission.export import check_mission_files, replay_plan
    from mission.formats.plan_file import PlanFile

    document = yaml.safe_load(SORTIES.read_text())
    document["uavs"][0].update(endurance=700, reserve=100, swap_time=60)
    path = tmp_path / "two-uavs.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", "--no-recording", str(path), "--out", str(out), "--planner", "appa"]) == 0
    scenario = load_scenario(path)
    missions = replay_plan(PlanFile.read(out / "plan.json"), scenario, source=out / "plan.json")
    checked = check_mission_files(out, scenario, missions)
    names = sorted(p.name for p in checked)
    assert names == sorted(p.name for p in out.glob("*.waypoints")) and "Quad-2.waypoints" in names
    edited = out / "Quad-2.waypoints"
    lines = edited.read_text().splitlines()
    row = next(k for k, line in enumerate(lines) if line.split("\t")[3:4] == ["16"])
    fields = lines[row].split("\t")
    fields[9] = f"{float(fields[9]) + 1e-5:.8f}"
    lines[row] = "\t".join(fields)
    edited.write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError) as error:
        check_mission_files(out, scenario, missions)
    assert str(error.value).startswith(f"{edited}: line {row + 1}: column 10 (longitude): {fields[9]} where the plan")
    assert check_mission_files(tmp_path, scenario, missions) == []
