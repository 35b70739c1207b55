"""build_missions: the items of the agreed interface, region passes, distances, and every shipped scenario's
missions covering its regions."""

import numpy as np
import pytest
import shapely
from conftest import SCENARIOS

from mission.inputs.scenario_file import load_scenario, parse_scenario
from mission.stages.missions import build_missions, pass_end_run
from mission.stages.sweeps import footprints
from planner import Plan, finish_times
from sim.items import Command


def plan_for(scenario, routes):
    """A Plan with the given routes (region indices per UAV), times from the evaluator."""
    finish = finish_times(scenario.problem(), routes)
    return Plan(routes=tuple(map(tuple, routes)), finish_times=finish, makespan=float(finish.max()),
                planner="test", seed=0, runtime=0.0)


@pytest.fixture(scope="module")
def farm():
    """Two UAVs, an L-shaped field with a hole, a rectangle and a triangle; U2 flies nothing."""
    return parse_scenario({
        "base": [-100, -50],
        "uavs": [{"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25, "trigger_spacing": 18},
                 {"id": "U2", "max_speed": 15, "altitude": 60, "scan_width": 40}],
        "regions": [
            {"id": "L", "polygon": [[0, 0], [300, 0], [300, 80], [90, 80], [90, 260], [0, 260]],
             "holes": [[[120, 20], [170, 20], [170, 50], [120, 50]]], "scan_speed": {"U1": 7, "U2": 9}},
            {"id": "rect", "polygon": [[400, 300], [650, 300], [650, 420], [400, 420]], "scan_speed": {"U1": 8}},
            {"id": "tri", "polygon": [[-300, 200], [-120, 220], [-250, 380]], "scan_speed": {"U1": 6}}]})


@pytest.fixture(scope="module")
def farm_missions(farm):
    return build_missions(farm, plan_for(farm, [[0, 1, 2], []]))


def run_of(scenario, uav, region_id):
    """The automatic run-out m of a region's first and last line for ``uav`` (scenario airframe)."""
    from sim.run import airframe_for

    region = next(r for r in scenario.regions if r.id == region_id)
    return pass_end_run(region, uav, airframe_for(scenario, uav))


def test_items_follow_the_agreed_sequence(farm, farm_missions):
    """Take-off to H at home, speed Vmax, then per region: transit to entry, speed V_ij, camera on, sweep and
    turn waypoints, camera off, speed Vmax; return to launch last. These fields are small for a 25 m swath
    (under 4.2 ha), so the transit ends the run-out before the first line's start and the last sweep waypoint
    lies the run-out past the last line's end, both on the line's axis; every other waypoint is a line end."""
    mission = farm_missions[0]
    items = mission.items
    assert items[0].command == Command.NAV_TAKEOFF and items[0].kind == "takeoff"
    assert (items[0].x, items[0].y, items[0].z) == (-100, -50, 45)
    assert items[1].command == Command.DO_CHANGE_SPEED and items[1].params == (1, 12, -1, 0)
    assert items[-1].command == Command.NAV_RETURN_TO_LAUNCH and items[-1].kind == "return"
    body = items[2:-1]
    for region, rp in zip(farm.regions, mission.passes):
        mine = [i for i in body if i.region == region.id]
        run = run_of(farm, mission.uav, region.id)
        first = (rp.lines[0, 1] - rp.lines[0, 0]) / np.linalg.norm(rp.lines[0, 1] - rp.lines[0, 0])
        last = (rp.lines[-1, 1] - rp.lines[-1, 0]) / np.linalg.norm(rp.lines[-1, 1] - rp.lines[-1, 0])
        assert run > 0
        assert mine[0].command == Command.NAV_WAYPOINT and mine[0].kind == "transit"
        assert np.allclose((mine[0].x, mine[0].y), np.asarray(rp.entry) - run * first)
        assert mine[1].command == Command.DO_CHANGE_SPEED and mine[1].params[1] == region.scan_speed["U1"]
        assert mine[2].command == Command.DO_SET_CAM_TRIGG_DIST and mine[2].params[0] == 18
        assert mine[-2].command == Command.DO_SET_CAM_TRIGG_DIST and mine[-2].params[0] == 0
        assert mine[-1].command == Command.DO_CHANGE_SPEED and mine[-1].params[1] == 12
        sweep = mine[3:-2]
        assert [i.kind for i in sweep] == ["sweep", "turn"] * rp.turns + ["sweep"]
        assert np.allclose([(i.x, i.y) for i in sweep[:-1]], rp.lines.reshape(-1, 2)[1:-1])
        assert np.allclose((sweep[-1].x, sweep[-1].y), np.asarray(rp.exit) + run * last)
    assert all(i.z == 45 for i in items if i.command == Command.NAV_WAYPOINT)


def test_idle_uav_gets_an_empty_mission(farm_missions):
    """A UAV with an empty route has no items, no passes and flies nothing."""
    idle = farm_missions[1]
    assert idle.items == () and idle.passes == () and idle.flight_distance_m == 0 == idle.scan_distance_m


def test_passes_record_the_route_and_the_sweeps(farm, farm_missions):
    """Passes are in route order; sweep length is the lines' total; turns = lines - 1; entry and exit are
    the first and last sweep points."""
    mission = farm_missions[0]
    assert [p.region for p in mission.passes] == ["L", "rect", "tri"]
    for p in mission.passes:
        assert p.sweep_length_m == pytest.approx(np.linalg.norm(p.lines[:, 1] - p.lines[:, 0], axis=1).sum())
        assert p.turns == len(p.lines) - 1
        assert p.entry == tuple(p.lines[0, 0]) and p.exit == tuple(p.lines[-1, 1])
        assert 0 <= p.angle_deg < 180


def test_distances_add_up_the_legs(farm, farm_missions):
    """Flight distance is home -> every waypoint -> home; scan distance the sweep and turn legs, the first
    and last line of each pass longer by its run-out (the first line's run-in is flown at scan speed)."""
    mission = farm_missions[0]
    points = [mission.home] + [(i.x, i.y) for i in mission.items
                               if i.command in (Command.NAV_WAYPOINT, Command.NAV_TAKEOFF)] + [mission.home]
    legs = np.linalg.norm(np.diff(np.array(points), axis=0), axis=1)
    assert mission.flight_distance_m == pytest.approx(legs.sum())
    inside = sum(p.sweep_length_m for p in mission.passes)
    cross = sum(np.linalg.norm(p.lines[1:, 0] - p.lines[:-1, 1], axis=1).sum() for p in mission.passes)
    runs = sum(2 * run_of(farm, mission.uav, p.region) for p in mission.passes)
    assert mission.scan_distance_m == pytest.approx(inside + cross + runs)


def test_fixed_sweep_angle_is_used_everywhere(farm):
    """--sweep-angle fixes every region's direction; a mapping fixes only the regions it names."""
    plan = plan_for(farm, [[0, 1, 2], []])
    fixed = build_missions(farm, plan, sweep_angle=30.0)[0]
    assert [p.angle_deg for p in fixed.passes] == pytest.approx([30.0, 30.0, 30.0])
    for p in fixed.passes:
        d = p.lines[:, 1] - p.lines[:, 0]
        assert np.allclose(np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180, 30.0)
    some = build_missions(farm, plan, sweep_angle={"rect": 45.0})[0]
    assert some.passes[1].angle_deg == 45.0 and some.passes[0].angle_deg != 45.0


@pytest.mark.parametrize("given, flown", [(33.33333333, 33.333), (179.9999996, 0.0), (-0.0004, 0.0),
                                          (200.12345, 20.123)])
def test_fixed_sweep_angles_are_flown_at_a_thousandth_of_a_degree(farm, given, flown):
    """A fixed direction is rounded to 0.001 degrees in [0, 180), as a searched one is, so plan.json (which
    keeps 6 decimals) holds exactly the direction flown: 179.9999996 is flown (and recorded) as 0."""
    plan = plan_for(farm, [[0, 1, 2], []])
    passes = build_missions(farm, plan, sweep_angle=given)[0].passes
    assert [p.angle_deg for p in passes] == [flown] * 3
    again = build_missions(farm, plan, sweep_angle={p.region: round(p.angle_deg, 6) for p in passes})[0].passes
    for p, q in zip(passes, again):
        assert q.angle_deg == p.angle_deg and np.array_equal(q.lines, p.lines)


def test_region_sweep_angle_in_the_scenario_is_honoured():
    """A region's own sweep_angle fixes its direction."""
    scenario = parse_scenario({"uavs": [{"id": "U", "max_speed": 10, "altitude": 30, "scan_width": 20}],
                               "regions": [{"id": "R", "polygon": [[0, 0], [400, 0], [400, 60], [0, 60]],
                                            "sweep_angle": 90, "scan_speed": {"U": 5}}]})
    (mission,) = build_missions(scenario, plan_for(scenario, [[0]]))
    assert mission.passes[0].angle_deg == 90.0 and mission.passes[0].turns == 19


def test_best_direction_for_a_long_field_is_along_it():
    """Without a fixed angle a 400 x 60 m field is swept along its length: 3 lines, 2 turns."""
    scenario = parse_scenario({"uavs": [{"id": "U", "max_speed": 10, "altitude": 30, "scan_width": 20}],
                               "regions": [{"id": "R", "polygon": [[0, 0], [400, 0], [400, 60], [0, 60]],
                                            "scan_speed": {"U": 5}}]})
    (mission,) = build_missions(scenario, plan_for(scenario, [[0]]))
    assert mission.passes[0].angle_deg == 0.0 and mission.passes[0].turns == 2


def test_a_regions_fastest_sweeps_are_searched_once_and_kept_read_only(monkeypatch):
    """The direction search runs once per polygon, swath and scan speed: asked again (a plan costs every pair,
    then builds the missions of the pairs it chose) region_pass_sweeps returns the same sweeps without
    searching, equal to best_sweeps' own; their lines cannot be changed in place under the next caller; another
    speed is searched anew, and after forget_sweeps the same ask is too."""
    import dataclasses

    import mission.stages.missions as missions
    from mission.stages.sweeps import CoverageTime, best_sweeps

    scenario = parse_scenario({"uavs": [{"id": "U", "max_speed": 10, "altitude": 30, "scan_width": 20}],
                               "regions": [{"id": "R", "polygon": [[0, 0], [300, 40], [260, 160], [10, 90]],
                                            "scan_speed": {"U": 5}}]})
    region, uav = scenario.regions[0], scenario.uavs[0]
    searches = []
    monkeypatch.setattr(missions, "best_sweeps",
                        lambda *args, **kw: searches.append(args) or best_sweeps(*args, **kw))
    missions.forget_sweeps()
    first = missions.region_pass_sweeps(region, uav)
    assert missions.region_pass_sweeps(region, uav) is first and len(searches) == 1
    direct = best_sweeps(region.polygon, uav.scan_width, CoverageTime(5.0))
    assert first.angle_deg == direct.angle_deg and np.array_equal(first.lines, direct.lines)
    with pytest.raises(ValueError, match="read-only"):
        first.cells[0][0, 0, 0] += 1.0
    missions.region_pass_sweeps(dataclasses.replace(region, scan_speed={"U": 8.0}), uav)
    assert len(searches) == 2
    missions.forget_sweeps()
    missions.region_pass_sweeps(region, uav)
    assert len(searches) == 3


def test_missions_whose_directions_are_still_to_search_are_built_over_the_cores_as_one_by_one(monkeypatch):
    """From ``PARALLEL_SEARCHES`` regions whose sweep direction is still to search (lowered here to one), the UAVs'
    missions are built in forked workers (no search runs in this process where there are two cores) and are the
    missions built one by one: the same items, passes, lines and distances."""
    import mission.stages.missions as missions
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.sweeps import best_sweeps
    from mission.stages.workers import cores
    from planner import solve
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=12, uavs=3), FieldSpec(), 4)
    plan = solve(scenario.problem(), "sdf")
    missions.forget_sweeps()
    alone = build_missions(scenario, plan)
    searches = []
    monkeypatch.setattr(missions, "best_sweeps", lambda *args, **kw: searches.append(args) or best_sweeps(*args, **kw))
    monkeypatch.setattr(missions, "PARALLEL_SEARCHES", 1)
    missions.forget_sweeps()
    together = build_missions(scenario, plan)
    assert (searches == []) == (cores() >= 2)
    assert len(together) == len(alone) == len(scenario.uavs)
    for a, b in zip(alone, together):
        assert a.uav == b.uav and a.items == b.items
        assert (a.flight_distance_m, a.scan_distance_m) == (b.flight_distance_m, b.scan_distance_m)
        assert [(p.region, p.angle_deg) for p in a.passes] == [(p.region, p.angle_deg) for p in b.passes]
        assert all(np.array_equal(p.lines, q.lines) for p, q in zip(a.passes, b.passes))
    assert sum(len(m.passes) for m in together) == len(scenario.regions)


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_missions_cover_their_regions(path):
    """Every shipped scenario's missions cover each region >= 99.5 % with sweep points within W/2 of it."""
    from planner import solve

    scenario = load_scenario(path)
    plan = solve(scenario.problem(), "appa", seed=0)
    missions = build_missions(scenario, plan)
    regions = {r.id: r for r in scenario.regions}
    flown = [p.region for m in missions for p in m.passes]
    assert sorted(flown) == sorted(regions)
    for m in missions:
        width = m.uav.scan_width
        for p in m.passes:
            polygon = regions[p.region].polygon
            covered = polygon.intersection(footprints(p.lines, width)).area / polygon.area
            assert covered >= 0.995, (p.region, covered)
            distance = shapely.distance(polygon, shapely.points(p.lines.reshape(-1, 2)))
            assert distance.max() <= width / 2 + 1e-6


def test_turnaround_runs_every_line_in_and_out_by_that_distance():
    """turnaround: 10 keeps the sweep waypoints on the line ends (no automatic run-out on top) but adds a
    run-in 10 m before each line and a run-out 10 m past it on the line's own axis, and the transit ends at
    the first run-in."""
    def scenario(turnaround):
        return parse_scenario({"uavs": [{"id": "U", "max_speed": 10, "altitude": 30, "scan_width": 20,
                                         "turnaround": turnaround}],
                               "regions": [{"id": "R", "polygon": [[0, 0], [300, 0], [300, 100], [0, 100]],
                                            "scan_speed": {"U": 5}}]})
    wide = build_missions(scenario(10), plan_for(scenario(10), [[0]]))[0]
    lines = wide.passes[0].lines
    sweep = [(i.x, i.y) for i in wide.items if i.kind == "sweep"]
    assert np.allclose(sweep, lines[:, 1])
    direction = (lines[:, 1] - lines[:, 0]) / np.linalg.norm(lines[:, 1] - lines[:, 0], axis=1)[:, None]
    nav = [i for i in wide.items if i.command == Command.NAV_WAYPOINT]
    assert nav[0].kind == "transit" and np.allclose((nav[0].x, nav[0].y), lines[0, 0] - 10 * direction[0])
    run_outs = np.array([(i.x, i.y) for i in nav if i.kind == "turn"])
    assert len(run_outs) == 3 * len(lines) - 1
    for k in range(len(lines)):
        assert np.min(np.linalg.norm(run_outs - (lines[k, 1] + 10 * direction[k]), axis=1)) < 1e-9
        assert np.min(np.linalg.norm(run_outs - (lines[k, 0] - 10 * direction[k]), axis=1)) < 1e-9 or k == 0
    inside = np.linalg.norm(lines[:, 1] - lines[:, 0], axis=1).sum()
    cross = np.linalg.norm((lines[1:, 0] - 10 * direction[1:]) - (lines[:-1, 1] + 10 * direction[:-1]), axis=1).sum()
    assert wide.scan_distance_m == pytest.approx(inside + cross + 20 * len(lines), abs=1e-6)


def windy_field(wind, *, sweep_angle=None, height=300):
    """One multirotor (Vmax 12 m/s, scanning at 11, 30 m swath) and a 600 m x ``height`` field, in ``wind``."""
    import dataclasses

    region = {"id": "F", "polygon": [[0, 0], [600, 0], [600, height], [0, height]], "scan_speed": {"U": 11}}
    if sweep_angle is not None:
        region["sweep_angle"] = sweep_angle
    scenario = parse_scenario({"base": [300, -300],
                               "uavs": [{"id": "U", "max_speed": 12, "altitude": 50, "scan_width": 30}],
                               "regions": [region]})
    return dataclasses.replace(scenario, wind=wind)


def test_a_strong_wind_near_vmax_turns_the_sweeps_across_it_and_the_flight_is_faster():
    """Calm, the 600 x 300 m field is swept along its length (10 lines). In a 6 m/s wind from the east, at 11 of
    12 m/s, every westbound line would make 6 m/s over the ground: the search turns the lines across the wind
    (90 degrees, 20 lines at 10.4 m/s), and the simulator flies that mission in the wind about 9 % faster (833
    s against 915 to the last sweep) than the calm direction's flown in the same wind."""
    from mission.model.wind import Wind
    from sim.run import airframe_for, simulate_missions

    scenario = windy_field(Wind.steady(6.0, 90.0))
    region, uav = scenario.regions[0], scenario.uavs[0]
    calm = missions_module().region_pass_sweeps(region, uav)
    windy = missions_module().region_pass_sweeps(region, uav, wind=airframe_for(scenario, uav).wind)
    assert calm.angle_deg == 0.0 and len(calm.lines) == 10
    assert windy.angle_deg == pytest.approx(90.0) and len(windy.lines) == 20
    plan = plan_for(scenario, [[0]])
    knowing = simulate_missions(scenario, build_missions(scenario, plan)).makespan_s
    unaware = simulate_missions(scenario, build_missions(scenario, plan, sweep_angle=calm.angle_deg)).makespan_s
    assert build_missions(scenario, plan)[0].passes[0].angle_deg == pytest.approx(90.0)
    assert knowing < 0.95 * unaware


def test_across_the_wind_is_not_always_best():
    """In a 2 m/s wind from the east the westbound lines still make 10 m/s: the field's shape wins, its lines
    stay along its length (and along the wind), as in calm air, and the mission in the wind says so."""
    from mission.model.wind import Wind
    from sim.run import airframe_for

    scenario = windy_field(Wind.steady(2.0, 90.0))
    region, uav = scenario.regions[0], scenario.uavs[0]
    windy = missions_module().region_pass_sweeps(region, uav, wind=airframe_for(scenario, uav).wind)
    assert windy.angle_deg == 0.0
    assert build_missions(scenario, plan_for(scenario, [[0]]))[0].passes[0].angle_deg == 0.0


def test_calm_air_and_a_wind_that_caps_nothing_give_the_calm_sweeps(farm):
    """No wind, a zero wind and a wind too weak to cap V_ij (at most Vmax - |wind|) all return the very sweeps
    the calm search keeps (one search), on every region of the farm; a strong wind is searched apart."""
    missions = missions_module()
    uav = farm.uavs[0]
    for region in farm.regions:
        calm = missions.region_pass_sweeps(region, uav)
        for wind in ((0.0, 0.0), (1.0, -2.0)):
            same = missions.region_pass_sweeps(region, uav, wind=wind)
            assert same.angle_deg == calm.angle_deg and np.array_equal(same.lines, calm.lines)
    square = farm.regions[1]
    strong = missions.region_pass_sweeps(square, uav, wind=(0.0, 11.0))
    assert strong is missions.region_pass_sweeps(square, uav, wind=(0.0, 11.0))
    assert strong is not missions.region_pass_sweeps(square, uav)


def test_flight_costs_fly_an_odd_count_of_lines_from_the_upwind_end_in_wind():
    """Five 600 m lines along a 6 m/s wind from the west (fixed direction), at 11 of 12 m/s: a line flown
    upwind makes 6 m/s, downwind 11. Of the four orders the flight-time costs time, the chosen one flies its
    first line downwind (three downwind lines, two upwind), about 40 s faster than starting upwind; in calm air
    the four take the same time."""
    from mission.model.wind import Wind
    from mission.stages import multirotor_costs
    from mission.stages.costs import FlightCosts

    scenario = windy_field(Wind.steady(6.0, 270.0), sweep_angle=0, height=150)
    angle, lines, index = FlightCosts(scenario).chosen_patterns([[0]], "scanned")["F"]
    assert len(lines) == 5 and lines[0, 1, 0] > lines[0, 0, 0]        # the first line eastbound: downwind
    vehicle = multirotor_costs.vehicle(scenario, scenario.uavs[0])
    sweeps = missions_module().region_pass_sweeps(scenario.regions[0], scenario.uavs[0])
    times = multirotor_costs.time_patterns(scenario.regions[0], vehicle, sweeps).time
    downwind_first = np.array([o[0, 1, 0] > o[0, 0, 0] for o in multirotor_costs.pattern_lines(sweeps)])
    assert times[downwind_first].max() < times[~downwind_first].min() - 30.0
    calm = windy_field(None, sweep_angle=0, height=150)
    calm_times = multirotor_costs.time_patterns(calm.regions[0], multirotor_costs.vehicle(calm, calm.uavs[0]),
                                                sweeps).time
    assert np.ptp(calm_times) < 1.0


def test_flight_costs_search_the_sweep_direction_in_the_uavs_wind():
    """The flight-time costs' exact pattern of a region is the mission layer's sweep direction in the UAV's
    wind (90 degrees for the 600 x 300 m field in a 6 m/s wind from the east), so a plan made on them flies it."""
    from mission.model.wind import Wind
    from mission.stages.costs import FlightCosts

    scenario = windy_field(Wind.steady(6.0, 90.0))
    angle, _, _ = FlightCosts(scenario).chosen_patterns([[0]], "scanned")["F"]
    assert angle == pytest.approx(90.0)


def missions_module():
    import mission.stages.missions as missions

    return missions
