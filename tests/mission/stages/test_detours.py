"""Planning around no-fly zones (mission.stages.detours, sweeps clipped at the zones): the shipped airspace
scenario's legs go round the zones, its simulated flights stay out of them, its cut fields are covered, and the
prediction is the simulation."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from conftest import SCENARIOS

from mission.inputs.scenario_file import load_scenario
from mission.pipeline import plan_mission
from mission.stages.detours import clearances, keep_out, routed_items
from mission.stages.sweeps import clipped, footprints, region_sweeps
from sim.items import Command, MissionItem

AIRSPACE = SCENARIOS / "airspace.yaml"


@pytest.fixture(scope="module")
def planned():
    return plan_mission(load_scenario(AIRSPACE))


def _path(mission) -> list[tuple[float, float]]:
    """The horizontal path a mission's items fly, from home (RTL: back to it)."""
    points = [mission.home]
    for item in mission.items:
        if item.command in (Command.NAV_WAYPOINT, Command.NAV_LAND):
            points.append((item.x, item.y))
        elif item.command == Command.NAV_RETURN_TO_LAUNCH:
            points.append(mission.home)
    return points


def test_no_leg_of_any_mission_enters_a_zone_or_its_margin(planned):
    """Every leg between consecutive waypoints of every mission (transits, returns, sweeps and turns) stays
    out of each zone grown by its margin, but for the metre a line may end inside it on the cut edge; the
    school between the base and the east field is gone round, not over."""
    airspace = planned.scenario.airspace
    for mission in planned.missions:
        grown = shapely.union_all(airspace.keep_out(mission.uav.altitude))
        path = shapely.LineString(_path(mission))
        assert path.intersection(grown.buffer(-1.0)).length == pytest.approx(0.0, abs=1e-6), mission.uav.id
    a = next(m for m in planned.missions if "F1" in {p.region for p in m.passes})
    straight = shapely.LineString([a.home, a.passes[0].entry])
    assert straight.intersects(airspace.zones[0].polygon)  # the way the routing avoided


def test_the_simulated_flights_keep_the_zones_margin(planned):
    """The simulated tracks (corners blended as ArduCopter does) come no closer to a zone than its margin,
    less 1 m; the clearance is what plan.json records."""
    found = clearances(planned.scenario, planned.simulation.flights)
    assert {c.uav for c in found} == {"A", "B"}
    margins = {z.id: planned.scenario.airspace.zone_margin(z) for z in planned.scenario.airspace.zones}
    for c in found:
        assert c.distance_m >= margins[c.zone] - 1.0, c
    recorded = {c.uav: c.distance_m for c in planned.plan_file.airspace.clearance}
    assert recorded == {c.uav: pytest.approx(c.distance_m, abs=0.01) for c in found}


def test_the_cut_fields_are_covered_and_the_prediction_is_the_simulation(planned):
    """What the zones left of each field is covered at least 99 % by the simulated tracks, and every UAV's
    predicted finish is within 2 % of its simulated one (the routed legs are in the costs)."""
    assert min(planned.simulation.coverage.values()) >= 0.99
    predicted = {u.id: u.finish_s for u in planned.plan_file.uavs}
    for flight in planned.simulation.flights:
        assert flight.finish_s == pytest.approx(predicted[flight.uav], rel=0.02), flight.uav
    cuts = {(c.region, c.zone) for c in planned.plan_file.airspace.cuts}
    assert cuts == {("F1", "pylon"), ("F2", "hangar")}


def test_a_leg_across_a_zone_is_routed_round_it_and_a_clear_one_is_left_alone():
    """A transit from the base across the school gets corner waypoints of its kind at its altitude, outside the
    grown zone; the same items with no zones in the way are unchanged."""
    scenario = load_scenario(AIRSPACE)
    obstacles = keep_out(scenario, scenario.uavs[0])
    items = [MissionItem(Command.NAV_TAKEOFF, 0.0, 0.0, 30.0, kind="takeoff"),
             MissionItem(Command.NAV_WAYPOINT, 300.0, 0.0, 30.0, kind="transit"),
             MissionItem(Command.NAV_WAYPOINT, 300.0, -80.0, 30.0, kind="sweep")]
    routed = routed_items(items, (0.0, 0.0), obstacles)
    corners = routed[1:-2]
    assert corners and all(c.kind == "transit" and c.z == 30.0 for c in corners)
    grown = shapely.union_all(scenario.airspace.keep_out(30.0))
    assert not shapely.LineString([(i.x, i.y) for i in routed]).intersects(grown.buffer(-0.5))
    clear = [items[0], MissionItem(Command.NAV_WAYPOINT, -100.0, -100.0, 30.0, kind="transit")]
    assert routed_items(clear, (0.0, 0.0), obstacles) == clear


def test_clipped_lines_stop_at_a_notch_and_a_fill_line_sees_what_they_no_longer_do():
    """On a field notched by a zone, the lines whose swath reached over the notch are cut short at it; the strip
    they no longer see is given its own line: without it 0.1 % of the field or more goes unseen, with it less."""
    field = shapely.Polygon([(0, 0), (200, 0), (200, 45), (130, 45), (130, 75), (200, 75), (200, 120), (0, 120)])
    notch = shapely.box(130, 45, 260, 75)
    sweeps = region_sweeps(field, 30.0, 0.0)
    assert any(shapely.LineString(line).intersection(notch).length > 1.0 for c in sweeps.cells for line in c)
    out = clipped(sweeps, notch, field)
    for line in np.concatenate(out.cells):
        assert shapely.LineString(line).intersection(notch).length < 1e-6
    short = clipped(sweeps, notch)  # cut short, no fill

    def unseen(s):
        return field.difference(shapely.union_all([footprints(c, 30.0) for c in s.cells])).area / field.area

    assert unseen(short) >= 0.001 and unseen(out) < 0.001
    assert sum(len(c) for c in out.cells) > sum(len(c) for c in short.cells)


def _crossing(tmp_path, altitude_b: float):
    """A sweeps the near field while B flies over it to the far one."""
    import yaml

    document = {"name": "crossing", "base": [0, 0],
                "uavs": [{"id": "A", "max_speed": 10, "altitude": 30, "scan_width": 30},
                         {"id": "B", "max_speed": 10, "altitude": altitude_b, "scan_width": 30}],
                "airspace": {"separation": {"horizontal": 20, "vertical": 10}},
                "regions": [{"id": "near", "polygon": [[100, -60], [220, -60], [220, 60], [100, 60]],
                             "scan_speed": {"A": 8}},
                            {"id": "far", "polygon": [[400, -60], [520, -60], [520, 60], [400, 60]],
                             "scan_speed": {"B": 8}}]}
    path = tmp_path / f"crossing-{altitude_b:g}.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


def test_two_uavs_at_one_altitude_over_one_field_are_kept_apart_by_holding_one_back(tmp_path, capsys):
    """B flies over the field A sweeps, both at 30 m: as planned they would come closer than 20 m across while
    under 10 m apart in height; the plan holds one back (``start_delay_s``) and its closest approach keeps the
    separation, the makespan on the fleet's clock counting the delay. With B at 40 m nobody is held back and
    ``closest_approach`` names the pair 10 m apart in height."""
    import json

    from mission.cli.main import main

    out = tmp_path / "level"
    assert main(["plan", str(_crossing(tmp_path, 30.0)), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    plan = json.loads((out / "plan.json").read_text())
    delays = {u["id"]: u["start_delay_s"] for u in plan["uavs"] if u.get("start_delay_s")}
    assert len(delays) == 1 and "takes off" in capsys.readouterr().out
    approach = plan["airspace"]["closest_approach"]
    assert approach["horizontal_m"] >= 20.0 or approach["vertical_m"] >= 10.0, approach
    assert plan["makespan_s"] == pytest.approx(max(u["finish_s"] + delays.get(u["id"], 0.0) for u in plan["uavs"]))
    out = tmp_path / "layered"
    assert main(["plan", str(_crossing(tmp_path, 40.0)), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    plan = json.loads((out / "plan.json").read_text())
    assert not any(u.get("start_delay_s") for u in plan["uavs"])
    approach = plan["airspace"]["closest_approach"]
    assert approach["uavs"] == ["A", "B"] and approach["vertical_m"] == pytest.approx(10.0, abs=0.5)


def test_uavs_that_share_their_airspace_all_flight_long_cannot_be_held_apart():
    """Two flights over the same spot at one height for the whole of both: no delay up to the limit separates
    them (``start_delays`` gives None, and the plan would be refused); one 30 m higher needs none."""
    from types import SimpleNamespace

    from mission.stages.separation import MAX_DELAY_S, closest_approach, start_delays
    from sim.flight import Track

    def flight(uav, z):
        t = np.arange(0.0, 2 * MAX_DELAY_S, 5.0)
        n = len(t)
        return SimpleNamespace(uav=uav, track=Track(t, np.full(n, 100.0), np.zeros(n), np.full(n, z), np.zeros(n),
                                                    np.full(n, "transit"), np.full(n, "")))

    level = [flight("A", 30.0), flight("B", 30.0)]
    assert closest_approach(level, (0.0, 0.0), 20.0, 10.0).conflict
    assert start_delays(level, (0.0, 0.0), 20.0, 10.0) is None
    assert start_delays([flight("A", 30.0), flight("B", 60.0)], (0.0, 0.0), 20.0, 10.0) == {}


def test_every_leg_stays_inside_the_fence_even_where_the_straight_way_leaves_it(tmp_path):
    """A U-shaped fence puts its notch between the base and the field: the transit goes round the notch inside
    the fence (the fence is kept as an obstacle's hole), and the plan's whole path stays in it."""
    import yaml

    fence = [[-50, -50], [400, -50], [400, 300], [250, 300], [250, 60], [150, 60], [150, 300], [-50, 300]]
    document = {"name": "fenced", "base": [0, 200],
                "uavs": [{"id": "A", "max_speed": 10, "altitude": 30, "scan_width": 30}],
                "airspace": {"fence": fence, "margin": 5},
                "regions": [{"id": "F", "polygon": [[280, 150], [380, 150], [380, 250], [280, 250]],
                             "scan_speed": {"A": 8}}]}
    path = tmp_path / "fenced.yaml"
    path.write_text(yaml.safe_dump(document))
    result = plan_mission(load_scenario(path))
    (mission,) = result.missions
    inside = shapely.Polygon(fence).buffer(1e-6)
    flown = shapely.LineString(_path(mission))
    assert inside.contains(flown)
    assert not shapely.Polygon(fence).contains(shapely.LineString([mission.home, mission.passes[0].entry]))


def test_a_fence_cutting_the_fields_plans_their_parts_inside_and_flies_on_its_edge():
    """The shipped airspace survey under a fence through its fields (x from -300 to 400): the plan is made (it
    was always refused, the simulated flight "leaving" the fence where a cut sweep ends on it), each field's part
    inside is covered, and no simulated position lies more than the check's centimetre outside the fence."""
    import yaml

    from mission.inputs.scenario_file import parse_scenario
    from mission.stages.flight_checks import FENCE_TOLERANCE_M

    document = yaml.safe_load(AIRSPACE.read_text())
    fence = [[-300, -1000], [400, -1000], [400, 1000], [-300, 1000]]
    document["airspace"] = {**document.get("airspace", {}), "fence": fence}
    result = plan_mission(parse_scenario(document, str(AIRSPACE)))
    assert min(result.simulation.coverage.values()) >= 0.99
    outside = shapely.Polygon(fence).buffer(FENCE_TOLERANCE_M)
    for flight in result.simulation.flights:
        t = flight.track
        assert shapely.contains_xy(outside, t.x[t.z > 1.0], t.y[t.z > 1.0]).all(), flight.uav


def _airspace_with(zones):
    import yaml

    document = yaml.safe_load(AIRSPACE.read_text())
    document["no_fly"] = document["no_fly"] + zones
    return document


def test_zones_with_more_route_corners_than_the_graph_takes_are_one_line_naming_no_fly(tmp_path, capsys):
    """190 small circles (64 route corners each, within every zone limit): one line naming the file and no_fly
    with the count, exit 2, nothing written (it was a ValueError traceback from the visibility graph)."""
    import yaml

    from mission.cli.main import main

    circles = [{"id": f"c{k}", "circle": {"center": [-1000 + 40 * (k % 40), -600 - 40 * (k // 40)], "radius": 5}}
               for k in range(190)]
    path = tmp_path / "many.yaml"
    path.write_text(yaml.safe_dump(_airspace_with(circles)))
    assert main(["plan", str(path), "--out", str(tmp_path / "o"), "--no-recording", "--no-pictures"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: no_fly: at A's altitude") and "route corners" in err[0]
    assert not (tmp_path / "o").exists()


def test_a_field_part_a_zone_closes_in_is_refused_naming_it(tmp_path, capsys):
    """A ring-shaped zone around the middle of F2 leaves a part of it no way round the zones reaches: one line
    naming the file, no_fly and the part, exit 2 (it was a traceback: the planner's flight table held inf)."""
    import yaml

    from mission.cli.main import main

    ring = {"id": "ring", "polygon": [[-380, 70], [-220, 70], [-220, 230], [-380, 230]],
            "holes": [[[-340, 110], [-260, 110], [-260, 190], [-340, 190]]], "margin": 0}
    path = tmp_path / "ring.yaml"
    path.write_text(yaml.safe_dump(_airspace_with([ring])))
    assert main(["plan", str(path), "--out", str(tmp_path / "o"), "--no-recording", "--no-pictures"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: no_fly: no way round the zones") and "'F2" in err[0]
    assert not (tmp_path / "o").exists()


def test_a_uav_held_back_keeps_apart_even_taking_off_a_few_seconds_off_its_delay():
    """The SITL airspace flight's two copters at one altitude (``tests/data/fly_airspace.yaml``): the one held back
    keeps the 20 m separation if it takes off up to ``TAKEOFF_SLACK_S`` sooner or later than its delay (vehicles
    are armed one after another; an operator's launch is not to the second). Without the slack the least delay
    that separates them as planned was taken, 5 s, and 3 s early they came 17 m close."""
    import warnings
    from pathlib import Path

    from mission.inputs.scenario_file import load_scenario
    from mission.pipeline import plan_mission
    from mission.stages.separation import TAKEOFF_SLACK_S, closest_approach

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = load_scenario(Path(__file__).resolve().parents[2] / "data" / "fly_airspace.yaml")
    result = plan_mission(scenario, planner="appa")
    delays = {u["id"]: u["start_delay_s"] for u in result.document["uavs"] if u.get("start_delay_s")}
    (held, delay), = delays.items()
    horizontal, vertical = scenario.airspace.separation
    assert TAKEOFF_SLACK_S == 3.0
    for slack in (-3.0, -1.5, 0.0, 1.5, 3.0):
        approach = closest_approach(result.simulation.flights, scenario.base, horizontal, vertical,
                                    {held: delay + slack})
        assert not approach.conflict, (slack, approach)


def test_a_flight_on_a_zones_edge_is_outside_it_and_a_centimetre_in_is_not(monkeypatch):
    """``check_zones`` takes a simulated position up to ``FENCE_TOLERANCE_M`` inside a zone for one on its edge
    (a sweep laid on a margin-0 zone's edge, from coordinates read from lon/lat, was refused as "entering it by
    0.0 m"); deeper in, the plan is refused naming the zone."""
    from types import SimpleNamespace

    from mission.errors import MissionError
    from mission.stages import flight_checks

    scenario = SimpleNamespace(airspace=None)
    for depth, refused in ((0.005, False), (0.5, True)):
        crossing = SimpleNamespace(distance_m=-depth, uav="A", zone="z", t_s=10.0, at=(1.0, 2.0))
        monkeypatch.setattr(flight_checks, "clearances", lambda s, f, crossing=crossing: [crossing])
        if refused:
            with pytest.raises(MissionError, match="enters no_fly zone z by 0.5 m"):
                flight_checks.check_zones(scenario, SimpleNamespace(flights=[]))
        else:
            flight_checks.check_zones(scenario, SimpleNamespace(flights=[]))
