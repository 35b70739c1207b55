"""Flight-time costs (mission.stages.costs) against the simulator that flies the exported missions.

The simulator (sim.flight.fly) is the yardstick: its calibration against ArduCopter is tested elsewhere and
never changes to suit the costs. Here every exact route time must equal what fly() reports for the very
mission the mission layer builds, for several airframe settings, one region and several.
"""

import dataclasses
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mission.inputs.scenario_file import parse_scenario
from mission.stages.costs import FlightCosts
from mission.stages.missions import uav_mission
from mission.stages.multirotor_costs import pattern_lines
from mission.stages.sweeps import region_sweeps
from sim.flight import fly
from sim.run import airframe_for

AIRFRAMES = {
    "default": {},
    "wind": {"wind": [3.0, -2.0]},
    "stop-and-turn": {"corner_blend": 0.0},
    "sharp": {"jerk": 50.0, "accel": 5.0, "speed_change_lag": 0.0},
    "slow-climb": {"climb_rate": 1.0, "rtl_alt": 80.0, "takeoff_delay": 6.0},
}


def farm(sim: dict, turnaround: float = 0.0):
    """Two UAVs, an L-shaped field with a hole (two cells and more), a rectangle and a triangle."""
    return parse_scenario({
        "base": [-100, -50],
        "sim": sim,
        "uavs": [{"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25, "turnaround": turnaround},
                 {"id": "U2", "max_speed": 15, "altitude": 60, "scan_width": 40}],
        "regions": [
            {"id": "L", "polygon": [[0, 0], [300, 0], [300, 80], [90, 80], [90, 260], [0, 260]],
             "holes": [[[120, 20], [170, 20], [170, 50], [120, 50]]], "scan_speed": {"U1": 7, "U2": 9}},
            {"id": "rect", "polygon": [[400, 300], [650, 300], [650, 420], [400, 420]],
             "scan_speed": {"U1": 8, "U2": 15}},
            {"id": "tri", "polygon": [[-300, 200], [-120, 220], [-250, 380]], "scan_speed": {"U1": 6, "U2": 10}}]})


def flown(scenario, costs: FlightCosts, uav: int, route, objective: str):
    """(predicted, simulated) time of one UAV flying ``route`` with the patterns the costs choose."""
    timing = costs.route(uav, route, objective)
    lines = {}
    for k, w in zip(route, timing.patterns):
        p = costs.patterns[uav][k]
        lines[scenario.regions[k].id] = (p.angle_deg, p.lines[w])
    u = scenario.uavs[uav]
    mission = uav_mission(scenario, u, route, lines_for=lines)
    flight = fly(mission.items, airframe_for(scenario, u), max_speed=u.max_speed, home=mission.home, sample_dt=10.0)
    if objective == "landed":
        return timing.landed, flight.landed_s
    return timing.scanned, flight.finish_s


@pytest.mark.parametrize("setting", sorted(AIRFRAMES))
def test_exact_route_time_is_the_simulated_time(setting):
    """For every airframe setting, one region and three in a row, both UAVs and both objectives, the cost
    model's time of a route equals the simulator's flight of the built mission to 1e-9."""
    scenario = farm(AIRFRAMES[setting])
    costs = FlightCosts(scenario, sweep_angle=None if setting == "default" else 30.0)
    for uav, route, objective in itertools.product((0, 1), ([1], [0], [2, 0, 1]), ("scanned", "landed")):
        predicted, simulated = flown(scenario, costs, uav, route, objective)
        assert predicted == pytest.approx(simulated, rel=1e-9), (setting, uav, route, objective)


@pytest.mark.parametrize("name", ["mixed-fleet", "windy-fleet"])
def test_a_wings_exact_route_time_is_the_simulated_time(name):
    """For the fixed wing and the VTOL of a shipped mixed fleet (calm, and in a wind aloft), one region and three in
    a row, both objectives: the cost model's time of a route is what the simulator flies for the very mission the
    mission layer builds with the patterns the costs choose (their Dubins transits alone were 0.5-0.8 % short), and
    its arcs add up to it."""
    from mission.inputs.scenario_file import load_scenario
    from sim.run import fly_mission

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / f"{name}.yaml")
    costs = FlightCosts(scenario)
    wings = [i for i, u in enumerate(scenario.uavs) if u.fixed_wing]
    assert len(wings) == 2
    for i, objective in itertools.product(wings, ("scanned", "landed")):
        can = [k for k in range(costs.m) if costs.scan_speed[i, k] > 0]
        for route in (can[:1], can[:3]):
            timing = costs.route(i, route, objective)
            lines = {scenario.regions[k].id: (costs.patterns[i][k].angle_deg, costs.patterns[i][k].lines[w])
                     for k, w in zip(route, timing.patterns)}
            u = scenario.uavs[i]
            mission = uav_mission(scenario, u, route, lines_for=lines)
            flight = fly_mission(mission.items, mission, airframe_for(scenario, u))
            assert (timing.scanned, timing.landed) == (flight.finish_s, flight.landed_s), (u.id, route, objective)
            ends = np.cumsum([timing.arcs[a, b] for a, b in zip([0, *(k + 1 for k in route)],
                                                                  [k + 1 for k in route])])
            assert ends == pytest.approx([visit.leave_s for visit in flight.regions], abs=1e-9)
            assert sum(timing.arcs.values()) == pytest.approx(flight.landed_s, abs=1e-9)


def test_flying_the_wings_routes_is_reserved_before_a_plan_and_kept_out_of_the_exact_patterns_deadline():
    """A fleet without fixed wings reserves nothing for flying routes; a mixed fleet reserves each wing's flight of
    ``PLAN_TO_LOAD`` times the balanced load at ``FLOWN_S_PER_S``; ``refine`` hands its exact patterns a deadline
    earlier by what flying its wing routes takes (their matrices' durations), and the same deadline where no
    route is a wing's."""
    from mission.inputs.scenario_file import load_scenario
    from mission.stages import route_timing, workers

    root = Path(__file__).resolve().parents[3] / "scenarios"
    quads = FlightCosts(load_scenario(root / "orchards.yaml"))
    assert not any(u.fixed_wing for u in quads.scenario.uavs) and quads.flying_reserve(quads.problem()) == 0.0
    scenario = load_scenario(root / "mixed-fleet.yaml")
    costs = FlightCosts(scenario)
    problem = costs.problem()
    load = np.nanmin(np.where(np.isfinite(problem.scan_time), problem.scan_time, np.nan), axis=0).sum() / costs.n
    spread = max(1.0, workers.POOL_EFFICIENCY * min(workers.cores(), 2))  # two wings flown over the cores
    expected = route_timing.FLOWN_S_PER_S * 2 * route_timing.PLAN_TO_LOAD * load / spread
    assert costs.flying_reserve(problem) == pytest.approx(expected)
    seen = []
    costs.make_exact_all = lambda pairs, deadline=None, give_up=False: seen.append(deadline) or True
    costs.fly_routes = lambda routes, objective, deadline=None: [True] * len(routes)
    costs.route = lambda uav, route, objective, fly=True: route_timing.RouteTiming([], {}, 0.0, 0.0)
    wing, quad = (next(i for i, u in enumerate(scenario.uavs) if u.fixed_wing == w) for w in (True, False))
    routes = [()] * costs.n
    routes[wing], routes[quad] = (0, 1), (2,)
    arcs, _ = costs._matrices[wing]
    route_timing.refine(costs, routes, "scanned", {}, deadline=100.0)
    flight = arcs[0, 1] + arcs[1, 2] + arcs[2, 0]
    assert seen[-1] == pytest.approx(100.0 - route_timing.FLOWN_S_PER_S * flight) and flight > 0
    routes[wing] = ()
    route_timing.refine(costs, routes, "scanned", {}, deadline=100.0)
    assert seen[-1] == 100.0


def test_wing_routes_are_flown_over_the_cores_and_those_past_a_deadline_keep_their_dubins_sums():
    """``fly_routes`` flies the wings' routes (the very timings ``route`` gives, computed once) and says which; past
    its deadline it flies none, and ``refine`` then records their Dubins sums, the multirotors' routes exact either
    way."""
    import time

    from mission.inputs.scenario_file import load_scenario
    from mission.stages.route_timing import refine

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "mixed-fleet.yaml")
    routes = [[k for k in range(len(scenario.regions)) if scenario.regions[k].scan_speed.get(u.id, 0) > 0][:2]
              for u in scenario.uavs]
    wings = [u.fixed_wing for u in scenario.uavs]
    late = FlightCosts(scenario)
    assert late.fly_routes(routes, "scanned", deadline=time.perf_counter() - 1.0) == [not w for w in wings]
    overrides = {}
    finish = refine(late, routes, "scanned", overrides, deadline=time.perf_counter() - 1.0)
    costs = FlightCosts(scenario)
    assert costs.fly_routes(routes, "scanned") == [True] * len(routes)
    for i, route in enumerate(routes):
        flown, dubins = costs.route(i, route), costs.route(i, route, fly=False)
        assert finish[i] == dubins.scanned
        assert all(overrides[(i, j, k)] == value for (j, k), value in dubins.arcs.items())
        if wings[i]:
            assert flown.scanned > dubins.scanned and flown.patterns == dubins.patterns
        else:
            assert flown == dubins


def test_the_chosen_patterns_of_a_wings_route_are_those_its_flight_keeps_without_flying_it(monkeypatch):
    """``chosen_patterns`` gives, for a mixed fleet's routes, the patterns each route's exact timing chose, those
    the flown route keeps too, and flies no route to find them (the plan's missions fly them afterwards)."""
    from mission.inputs.scenario_file import load_scenario

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "mixed-fleet.yaml")
    routes = [[k for k in range(len(scenario.regions)) if scenario.regions[k].scan_speed.get(u.id, 0) > 0][:2]
              for u in scenario.uavs]
    flown = FlightCosts(scenario)
    expected = {}
    for i, route in enumerate(routes):
        for k, w in zip(route, flown.route(i, route, "scanned", fly=True).patterns):
            p = flown.patterns[i][k]
            expected[scenario.regions[k].id] = (p.angle_deg, p.lines[w], p.index_of(w))
    costs = FlightCosts(scenario)
    monkeypatch.setattr(FlightCosts, "_flown", lambda self, task: pytest.fail("a route was flown"))
    chosen = costs.chosen_patterns(routes, "scanned")
    assert chosen.keys() == expected.keys() and any(u.fixed_wing for u in scenario.uavs)
    for rid, (angle, lines, index) in chosen.items():
        assert angle == expected[rid][0] and index == expected[rid][2] and np.array_equal(lines, expected[rid][1])


def test_turnaround_runs_are_costed():
    """With a turnaround (extra run-in and run-out waypoints) the exact time still equals the simulated one,
    and it is longer than without, by more than the extra distance alone at scan speed would say is zero."""
    with_runs, plain = farm({}, turnaround=15.0), farm({})
    t_runs = flown(with_runs, FlightCosts(with_runs), 0, [1, 2], "scanned")
    t_plain = flown(plain, FlightCosts(plain), 0, [1, 2], "scanned")
    assert t_runs[0] == pytest.approx(t_runs[1], rel=1e-9)
    assert t_runs[0] > t_plain[0] + 10


def test_pattern_choice_is_the_best_combination():
    """The dynamic programme's patterns give the shortest route among all combinations of patterns, as the
    simulator flies them (brute force over every combination)."""
    scenario = farm({})
    costs = FlightCosts(scenario, sweep_angle=20.0)
    u = scenario.uavs[0]
    for route, objective in (([2, 1], "landed"), ([1, 0], "scanned")):
        chosen = costs.route(0, route, objective)
        options = [range(len(costs.make_exact(0, k).time)) for k in route]
        best = np.inf
        for combo in itertools.product(*options):
            lines = {scenario.regions[k].id: (costs.patterns[0][k].angle_deg, costs.patterns[0][k].lines[w])
                     for k, w in zip(route, combo)}
            mission = uav_mission(scenario, u, route, lines_for=lines)
            flight = fly(mission.items, airframe_for(scenario, u), max_speed=u.max_speed, home=mission.home,
                         sample_dt=10.0)
            best = min(best, flight.landed_s if objective == "landed" else flight.finish_s)
        assert (chosen.landed if objective == "landed" else chosen.scanned) == pytest.approx(best, rel=1e-9)


def test_pattern_lines_fly_every_line_once():
    """Every pattern of a one-cell and of a many-cell region flies each sweep line exactly once (in either
    direction), and a one-cell region has its four serpentines, each starting at a different corner."""
    scenario = farm({})
    for region, cells in ((scenario.regions[1], 1), (scenario.regions[0], None)):
        sweeps = region_sweeps(region.polygon, 25.0, 0.0)
        if cells:
            assert len(sweeps.cells) == cells
        expected = sorted(tuple(np.round(np.sort(line, axis=0).ravel(), 6)) for line in sweeps.lines)
        orders = pattern_lines(sweeps)
        for lines in orders:
            got = sorted(tuple(np.round(np.sort(line, axis=0).ravel(), 6)) for line in lines)
            assert got == expected
        if cells == 1:
            assert len(orders) == 4
            assert len({tuple(np.round(o[0, 0], 6)) for o in orders}) == 4


def test_estimate_is_near_the_exact_time_on_rectangles():
    """On a rectangle the minimum-rectangle estimate of a region's pattern time is within 5 % of the exact
    pattern time (it is only an estimate for pairs no plan has used yet)."""
    scenario = farm({})
    costs = FlightCosts(scenario)
    for uav in (0, 1):
        estimate = float(costs.patterns[uav][1].time.min())
        exact = float(costs.make_exact(uav, 1).time.min())
        assert estimate == pytest.approx(exact, rel=0.05)


@pytest.mark.parametrize("name, far", [("mixed-fleet.yaml", False), ("airspace.yaml", False), ("hills.yaml", False),
                                       ("mixed-fleet.yaml", True), ("windy-fleet.yaml", True)])
def test_a_matrix_updated_for_changed_regions_is_the_full_build(name, far, monkeypatch):
    """After some (UAV, region) pairs are made exact, each UAV's arc matrix recomputes only those regions' rows
    and columns (multirotors and fixed wings, round zones, over terrain, and with far arcs estimated, here from one
    region on): the problem is exactly the one a full build on the same patterns gives; and the exact patterns
    computed over the worker pool are the ones computed one by one."""
    from pathlib import Path

    from mission.inputs.scenario_file import load_scenario
    from mission.stages import costs as module
    from mission.stages import patterns, workers

    if far:
        monkeypatch.setattr(module, "FAR_FROM", 1)
        monkeypatch.setattr(patterns, "NEAR_REGIONS", 2)
    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / name)
    pairs = lambda costs: [(i, k) for i in range(costs.n) for k in range(costs.m)  # noqa: E731
                           if costs.scan_speed[i, k] > 0][::2]
    updated = FlightCosts(scenario, exact_pairs=0)
    updated.problem()  # every matrix built on the estimates
    monkeypatch.setattr(workers, "MIN_ITEMS", 1)
    monkeypatch.setenv(workers.WORKERS_ENV, "2")
    updated.make_exact_all(pairs(updated))
    fresh = FlightCosts(scenario, exact_pairs=0)
    monkeypatch.setattr(workers, "MIN_ITEMS", 10 ** 9)  # one by one, in this process
    for i, k in pairs(fresh):
        fresh.make_exact(i, k)
    for i, k in pairs(fresh):
        assert np.array_equal(updated.patterns[i][k].time, fresh.patterns[i][k].time)
        assert np.array_equal(updated.patterns[i][k].approach, fresh.patterns[i][k].approach, equal_nan=True)
    a, b = updated.problem(), fresh.problem()
    assert np.array_equal(a.flight_time, b.flight_time) and np.array_equal(a.scan_time, b.scan_time)
    assert len(updated._changed) == 0  # the changes were applied, not left pending
    assert (updated._near is not None) == far


def test_calibrate_scales_a_regions_estimates_by_how_far_its_exact_pattern_found_them():
    """Once one UAV's pattern of a region is exact, ``calibrate`` scales the other UAVs' estimated times of that
    region by the ratio of its exact fastest pattern to its estimate (the other UAVs' problem costs follow);
    regions with no exact pattern keep their estimates, and a second call changes nothing."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=3), FieldSpec(), 7)
    costs = FlightCosts(scenario)  # 90 pairs: all estimated
    before = [[p.time.copy() for p in row] for row in costs.patterns]
    costs.problem()
    exact = costs.make_exact(0, 4)
    ratio = exact.time.min() / before[0][4].min()
    assert ratio != pytest.approx(1.0, abs=1e-3)  # the estimate was off: the case calibrate is for
    assert costs.calibrate() == 2
    for i in (1, 2):
        assert np.allclose(costs.patterns[i][4].time, before[i][4] * ratio) and not costs.patterns[i][4].exact
        assert costs.problem().scan_time[i, 4] == pytest.approx(before[i][4].min() * ratio)
    assert all(np.array_equal(costs.patterns[i][k].time, before[i][k]) for i in range(3) for k in range(30) if k != 4)
    assert costs.calibrate() == 0


def test_the_matrices_built_over_the_cores_are_the_ones_built_here(monkeypatch):
    """From ``POOL_REGIONS`` regions on the UAVs' matrices are built in the worker pool, which writes the problem's
    rows too: the problem is exactly the one built in this process, and after a calibration (every region of the
    other UAVs changed: rebuilt whole, not updated) the matrices are again the ones a fresh build on the same
    patterns gives."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages import costs as costs_module
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=costs_module.POOL_REGIONS, uavs=2), FieldSpec(), 3)
    monkeypatch.setenv("MISSION_WORKERS", "2")
    pooled = FlightCosts(scenario).problem()
    monkeypatch.setattr(costs_module, "POOL_REGIONS", 10 ** 9)
    here = FlightCosts(scenario)
    assert np.array_equal(pooled.flight_time, here.problem().flight_time)
    monkeypatch.setattr(costs_module, "POOL_REGIONS", 1)
    here.make_exact_all((0, k) for k in range(0, here.m, 2))
    here.calibrate()
    assert len(here._changed[1]) * 3 >= here.m  # enough changed for a whole rebuild
    updated = here.problem()
    fresh = FlightCosts(scenario)
    fresh.patterns = [list(row) for row in here.patterns]
    assert np.array_equal(updated.flight_time, fresh.problem().flight_time)


def test_a_corrected_problem_has_the_full_builds_scan_times_and_plan_arcs():
    """``corrected`` (how a plan's last round keeps its costs without rebuilding every matrix) gives the scan times
    and the exact arcs of the routes just timed that the full rebuild gives, so the plan's finish times are the
    same; the arcs no route uses keep the values of the problem it corrects."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.route_timing import refine
    from planner import finish_times
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=3), FieldSpec(), 11)
    costs = FlightCosts(scenario)  # 90 pairs: all estimated
    searched = costs.problem()
    routes = (tuple(range(0, 10)), tuple(range(10, 22)), tuple(range(22, 30)))
    own = {}
    refine(costs, routes, "scanned", own)
    full, corrected = costs.problem(overrides=own), costs.corrected(searched, own)
    assert np.array_equal(corrected.scan_time, full.scan_time)
    assert not np.array_equal(corrected.scan_time, searched.scan_time)  # the routes' regions were made exact
    for i, j, k in own:
        assert corrected.flight_time[i, j, k] == full.flight_time[i, j, k]
    assert np.array_equal(finish_times(corrected, routes), finish_times(full, routes))
    unused = np.ones(searched.flight_time.shape, bool)
    unused[tuple(np.array(list(own)).T)] = False
    assert np.array_equal(corrected.flight_time[unused], searched.flight_time[unused])


def test_a_donated_problem_gives_its_flight_table_to_the_next_one_with_the_same_values():
    """``problem(donor=)`` and ``corrected(donate=True)`` (how a thousand fields' plan keeps from allocating a new
    400 MB table each time) give bitwise the problems that a new table gives, read-only, in the donor's memory; a
    donor of another size is not reused."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.route_timing import refine
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=20, uavs=3), FieldSpec(), 5)
    costs = FlightCosts(scenario)
    first = costs.problem()
    routes = (tuple(range(0, 7)), tuple(range(7, 15)), tuple(range(15, 20)))
    own = {}
    refine(costs, routes, "scanned", own)
    fresh = costs.problem(overrides=own)
    donated = costs.problem(overrides=own, donor=first)
    assert np.shares_memory(donated.flight_time, first.flight_time) and not donated.flight_time.flags.writeable
    assert np.array_equal(donated.flight_time, fresh.flight_time)
    assert np.array_equal(donated.scan_time, fresh.scan_time)
    copied = costs.corrected(fresh, own)
    corrected = costs.corrected(donated, own, donate=True)
    assert np.shares_memory(corrected.flight_time, donated.flight_time) and not corrected.flight_time.flags.writeable
    assert not np.shares_memory(copied.flight_time, fresh.flight_time)
    assert np.array_equal(corrected.flight_time, copied.flight_time)
    assert np.array_equal(corrected.scan_time, copied.scan_time)
    other = FlightCosts(field_scenario(InstanceSpec(regions=10, uavs=3), FieldSpec(), 5)).problem()
    again = costs.problem(overrides=own, donor=other)
    assert not np.shares_memory(again.flight_time, other.flight_time)
    assert np.array_equal(again.flight_time, fresh.flight_time)


def _in_a_fresh_process(script: str):
    """What ``script`` prints (JSON), run by a new interpreter with two workers allowed and one thread, as ``plan``
    runs: there the worker pool forks (a test suite's worker has other threads, which keep the work in its
    process, where memory that is not shared would pass unnoticed)."""
    root = Path(__file__).resolve().parents[3]
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(root), "MISSION_WORKERS": "2"})
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.splitlines()[-1])


def test_a_donated_problem_built_over_forked_workers_is_the_fresh_build():
    """With the matrices built in forked workers (``POOL_REGIONS`` regions), a donor whose table is shared memory
    (as ``problem`` makes it) and one whose table is this process's own (a copy ``corrected`` made), both holding
    the values from before a calibration, give the problem a fresh build on the calibrated patterns gives (the
    workers write their rows of the first, this process those of the second: a fork's writes to this process's own
    memory would be lost); so does the build in this process alone."""
    script = """
import json
import numpy as np
from bench.generated import field_scenario
from mission.inputs.generate import FieldSpec
from mission.stages import costs as module
from mission.stages.workers import is_shared
from planner.instances import InstanceSpec

scenario = field_scenario(InstanceSpec(regions=module.POOL_REGIONS, uavs=3), FieldSpec(), 3)
costs = module.FlightCosts(scenario)
first = costs.problem()
own = costs.corrected(first, {})
checks = [is_shared(first.flight_time), not is_shared(own.flight_time)]
costs.make_exact_all((0, k) for k in range(0, costs.m, 2))
costs.calibrate()
calibrated = module.FlightCosts(scenario)
calibrated.patterns = [list(row) for row in costs.patterns]
expected = calibrated.problem().flight_time
checks.append(not np.array_equal(expected, own.flight_time))  # the donors hold other values
for donor in (first, own):
    costs._matrices.clear()  # every matrix built whole, in the workers
    again = costs.problem(donor=donor)
    checks += [np.shares_memory(again.flight_time, donor.flight_time),
               bool(np.array_equal(again.flight_time, expected))]
module.POOL_REGIONS = 10 ** 9
here = module.FlightCosts(scenario)
here.patterns = [list(row) for row in costs.patterns]
checks.append(bool(np.array_equal(here.problem().flight_time, expected)))
print(json.dumps(checks))
"""
    assert _in_a_fresh_process(script) == [True] * 8


def test_an_exact_timing_in_forked_batches_times_each_batch_with_its_search():
    """Past its deadline, with the batches' workers forked once for all of them, the first batch's pairs have the
    full search's patterns and the later batches' those of the search made coarser after it (each task carries
    its search): the same patterns as computed one by one in this process."""
    script = """
import json, time
import numpy as np
from bench.generated import field_scenario
from mission.inputs.generate import FieldSpec
from mission.stages import costs as module
from mission.stages.direction_search import FULL_SEARCH
from planner.instances import InstanceSpec

scenario = field_scenario(InstanceSpec(regions=50, uavs=2), FieldSpec(), 7)
costs = module.FlightCosts(scenario, exact_pairs=0)
pairs = [(i, k) for k in range(costs.m) for i in range(costs.n) if costs.scan_speed[i, k] > 0][::2]
last = costs.coarsest().coarser(past_deadline=True)
costs.make_exact_all(pairs, deadline=time.perf_counter())
first = max(module.MIN_ITEMS, -(-len(pairs) // module.DEADLINE_BATCHES))
here = module.FlightCosts(scenario, exact_pairs=0)
same = [costs.search == last]
for n, pair in enumerate(pairs):
    expected = here._exact(pair, FULL_SEARCH if n < first else last)
    got = costs.patterns[pair[0]][pair[1]]
    same.append(got.angle_deg == expected.angle_deg and bool(np.array_equal(got.time, expected.time)))
print(json.dumps([all(same), len(same) > first + 1]))
"""
    assert _in_a_fresh_process(script) == [True, True]


def test_a_coarser_direction_search_times_the_sweeps_it_finds():
    """``coarser`` makes the direction search cheaper one step at a time (one direction fewer refined, down to
    none, then only the eight candidates of lowest bound; then it says no, 0), each step with the ratio of its
    expected time per field to the step before, the pairs made exact after it have the
    direction ``best_sweeps`` finds with that search, and those exact before keep theirs; on these fields the
    coarsest search finds other directions than the full one (what a time limit trades)."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.direction_search import (
        COARSEST_CANDIDATES,
        COARSEST_ORDERS,
        FULL_SEARCH,
        SEARCH_TIME,
        DirectionSearch,
    )
    from mission.stages.missions import forget_sweeps
    from mission.stages.sweeps import CoverageTime, best_sweeps
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=1), FieldSpec(), 4)
    forget_sweeps()
    costs = FlightCosts(scenario, exact_pairs=0)
    before = costs.make_exact(0, 0)
    assert costs.search == FULL_SEARCH
    searches, ratios = [], []
    while ratio := costs.coarser():
        searches.append(costs.search)
        ratios.append(ratio)
    assert searches == [DirectionSearch(1), DirectionSearch(0), DirectionSearch(0, 8), DirectionSearch(0, 4),
                        DirectionSearch(0, 2), DirectionSearch(0, 2, COARSEST_ORDERS)]
    assert all(0 < r < 1 for r in ratios)  # each step expected cheaper than the one before
    assert np.prod(ratios) == pytest.approx(SEARCH_TIME[searches[-1]] / SEARCH_TIME[FULL_SEARCH])
    uav, differ, reversed_pairs = scenario.uavs[0], 0, 0
    for k, region in enumerate(scenario.regions[1:], start=1):
        objective = CoverageTime(float(region.scan_speed[uav.id]))
        coarse = best_sweeps(region.polygon, uav.scan_width, objective, refine=0,
                             candidates=COARSEST_CANDIDATES).angle_deg
        full = best_sweeps(region.polygon, uav.scan_width, objective).angle_deg
        patterns = costs.make_exact(0, k)
        assert patterns.angle_deg == coarse
        # two of the region's own orders, the very lines the export rebuilds from the pattern index plan.json keeps;
        # one cell: a serpentine and the same path backwards
        sweeps = region_sweeps(region.polygon, uav.scan_width, coarse)
        every = pattern_lines(sweeps)
        assert 1 <= len(patterns.lines) == min(COARSEST_ORDERS, len(every))
        assert all(np.array_equal(lines, every[patterns.index_of(w)]) for w, lines in enumerate(patterns.lines))
        if len([c for c in sweeps.cells if len(c)]) == 1 and len(every) > 1:
            assert np.array_equal(patterns.lines[1], patterns.lines[0][::-1, ::-1])
            reversed_pairs += 1
        differ += coarse != full
    assert differ > 0 and reversed_pairs > 0
    assert costs.patterns[0][0] is before


def test_past_its_deadline_an_exact_timing_goes_one_step_past_the_coarsest_search():
    """``coarser(past_deadline=True)`` (what a plan's exact timing running late takes, never a plan's choice before
    it) goes one step past the coarsest search: one candidate direction, two flying orders, expected cheaper; the
    pairs made exact after it have the direction ``best_sweeps`` finds with one candidate (here, on some fields,
    not the coarsest's); from there no step is left."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.direction_search import COARSEST_ORDERS, PAST_DEADLINE_CANDIDATES, DirectionSearch
    from mission.stages.missions import forget_sweeps
    from mission.stages.sweeps import CoverageTime, best_sweeps
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=1), FieldSpec(), 4)
    forget_sweeps()
    costs = FlightCosts(scenario, exact_pairs=0)
    costs.search = costs.coarsest()
    assert costs.coarser() == 0.0
    assert 0 < costs.coarser(past_deadline=True) < 1
    assert costs.search == DirectionSearch(0, PAST_DEADLINE_CANDIDATES, COARSEST_ORDERS)
    assert costs.coarser(past_deadline=True) == 0.0
    uav, differ = scenario.uavs[0], 0
    for k, region in enumerate(scenario.regions):
        objective = CoverageTime(float(region.scan_speed[uav.id]))
        one = best_sweeps(region.polygon, uav.scan_width, objective, refine=0, candidates=1).angle_deg
        assert costs.make_exact(0, k).angle_deg == one
        differ += one != best_sweeps(region.polygon, uav.scan_width, objective, refine=0, candidates=2).angle_deg
    assert differ > 0


def test_a_reserve_probe_of_the_cheapest_search_is_kept_aside_until_the_model_comes_to_it():
    """``exact_reserve(coarsest)`` times its sample with the cheapest direction search without making anything
    exact (a model that keeps the full search keeps its patterns, its own sample then made exact with it); once
    ``coarser`` reaches that search, the sample's patterns are stored as exact, the very ones ``make_exact`` would
    compute with it."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.direction_search import COARSEST_CANDIDATES, COARSEST_ORDERS, FULL_SEARCH, DirectionSearch
    from mission.stages.missions import forget_sweeps
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=2), FieldSpec(), 4)
    forget_sweeps()
    costs = FlightCosts(scenario, exact_pairs=0)
    coarsest = costs.coarsest()
    assert coarsest == DirectionSearch(0, COARSEST_CANDIDATES, COARSEST_ORDERS) and costs.search == FULL_SEARCH
    assert costs.exact_reserve(coarsest) > 0
    assert not any(p.exact for row in costs.patterns for p in row)  # the probe is kept aside
    assert costs.exact_reserve() > 0  # the full search's own sample: made exact with it
    full = {(i, k): p for i, row in enumerate(costs.patterns) for k, p in enumerate(row) if p.exact}
    assert full
    other = FlightCosts(scenario, exact_pairs=0)
    other.exact_reserve(coarsest)
    probed = set(other._probes[coarsest])
    assert probed == set(full)  # the same sample: each region for the UAV fastest on it
    while other.coarser():
        pass
    assert other.search == coarsest
    for i, k in probed:
        stored = other.patterns[i][k]
        assert stored.exact
        again = FlightCosts(scenario, exact_pairs=0, search=coarsest).make_exact(i, k)
        assert stored.angle_deg == again.angle_deg and np.array_equal(stored.time, again.time)


def test_a_rectangles_shape_factor_is_one_and_a_notched_fields_more():
    """The shape factor compares a region's own sweeps with its estimate's rectangle: 1 for a rectangle (the same
    lines), above 1 for an L and a comb (cells, extra turns, uneven lines)."""
    from mission.stages.multirotor_costs import shape_factor
    from mission.stages.patterns import Rectangles

    scenario = parse_scenario({
        "uavs": [{"id": "U", "max_speed": 12, "altitude": 45, "scan_width": 25}],
        "regions": [
            {"id": "rect", "polygon": [[0, 0], [400, 0], [400, 150], [0, 150]], "scan_speed": {"U": 8}},
            {"id": "L", "polygon": [[0, 0], [300, 0], [300, 80], [90, 80], [90, 260], [0, 260]],
             "scan_speed": {"U": 8}},
            {"id": "comb", "polygon": [[0, 0], [400, 0], [400, 300], [300, 300], [300, 60], [250, 60], [250, 300],
                                       [150, 300], [150, 60], [100, 60], [100, 300], [0, 300]],
             "scan_speed": {"U": 8}}]})
    rect, uav = Rectangles.of(scenario), scenario.uavs[0]
    factors = [shape_factor(region, uav, rect, k) for k, region in enumerate(scenario.regions)]
    assert factors[0] == pytest.approx(1.0, rel=1e-9)
    assert factors[1] > 1.05 and factors[2] > 1.05
    # a plan's fixed direction (--sweep-angle) is the layout the factor times: along the comb's teeth, another one
    along = shape_factor(scenario.regions[2], uav, rect, 2, sweep_angle=90.0)
    assert along != pytest.approx(factors[2], rel=1e-3)
    model = FlightCosts(dataclasses.replace(scenario, regions=scenario.regions * 15), sweep_angle=90.0, shaped=True)
    assert model._shape_factor((0, 2)) == pytest.approx(along, rel=1e-12)


def test_a_fixed_wings_estimates_are_shaped_without_a_limit_and_a_multirotors_only_when_asked():
    """Beyond the pairs timed exactly at once, a fixed wing's and a VTOL's estimates are scaled by their shape
    factors whether or not ``shaped`` is asked (their rectangles were 2.6 times short on notched fields, too far for
    the rounds to mend), a multirotor's only when it is."""
    from mission.inputs.scenario_file import load_scenario
    from mission.stages import multirotor_costs, wing_costs
    from mission.stages.costs import EXACT_PAIRS
    from mission.stages.patterns import Rectangles

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "mixed-fleet.yaml")
    scenario = dataclasses.replace(scenario, regions=scenario.regions * 4)
    rect = Rectangles.of(scenario)
    for shaped in (False, True):
        costs = FlightCosts(scenario, shaped=shaped)
        assert (costs.scan_speed > 0).sum() > EXACT_PAIRS
        for i, (model, vehicle) in enumerate(zip(costs.models, costs.vehicles)):
            raw = [p.time for p in model.estimates(scenario, vehicle, rect)]
            same = [np.array_equal(p.time, r) for p, r in zip(costs.patterns[i], raw)]
            if model is wing_costs or shaped:
                assert not all(same), (i, shaped)
            else:
                assert model is multirotor_costs and all(same)


def test_shaped_estimates_are_nearer_the_exact_times():
    """Asked for (``shaped``, as a time-limited plan does), beyond the pairs timed exactly at once, every
    multirotor's estimate of a region is scaled by one shape factor (computed for the UAV that scans it fastest):
    on a generated survey of notched fields the estimates' mean error against the exact patterns falls, and every
    UAV's estimate of a region moved by the same ratio; not asked for, the estimates are the rectangles'."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages import multirotor_costs
    from mission.stages.patterns import Rectangles
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=3), FieldSpec(), 5)
    shaped = FlightCosts(scenario, shaped=True)
    exact = FlightCosts(scenario, exact_pairs=len(scenario.regions) * 3)  # every pair exact at once
    rect = Rectangles.of(scenario)
    raw = [multirotor_costs.estimates(scenario, vehicle, rect) for vehicle in shaped.vehicles]
    errors = {"shaped": [], "plain": []}
    for k in range(shaped.m):
        ratios = [shaped.patterns[i][k].time.min() / raw[i][k].time.min() for i in range(shaped.n)]
        assert np.allclose(ratios, ratios[0], rtol=1e-12)
        for i in np.flatnonzero(shaped.scan_speed[:, k] > 0):
            assert exact.patterns[i][k].exact
            fastest = exact.patterns[i][k].time.min()
            errors["shaped"].append(abs(shaped.patterns[i][k].time.min() / fastest - 1))
            errors["plain"].append(abs(raw[i][k].time.min() / fastest - 1))
    assert np.mean(errors["shaped"]) < 0.8 * np.mean(errors["plain"])  # measured: 6.8 % against 9.4 %
    unshaped = FlightCosts(scenario)
    assert all(np.array_equal(unshaped.patterns[i][k].time, raw[i][k].time) for i in range(3) for k in range(30))


def _field_costs(regions: int, seed: int, sim: dict | None = None) -> FlightCosts:
    """Flight costs of a generated field survey of ``regions`` fields and two multirotors (``sim`` keys for all)."""
    from mission.inputs.generate import FieldSpec, field_scenario_document
    from planner.instances import InstanceSpec

    document = field_scenario_document(InstanceSpec(regions=regions, uavs=2), FieldSpec(),
                                       np.random.default_rng(seed), "far")
    if sim:
        document["sim"] = {**document.get("sim", {}), **sim}
    return FlightCosts(parse_scenario(document, "<far>"), exact_pairs=0)


def _estimated_and_full(model, vehicle, patterns, speed, near):
    """A cost model's matrix with its far arcs estimated (``near``), the full build, and ``[m + 1, m + 1]`` where the
    two may differ (the pairs not near)."""
    estimated, _ = model.arc_matrix(vehicle, patterns, speed, near=near)
    full, _ = model.arc_matrix(vehicle, patterns, speed)
    far = np.zeros(full.shape, bool)
    far[1:, 1:] = ~near
    return estimated, full, far


def test_in_a_wind_exact_patterns_keep_the_calm_direction_if_faster_except_at_the_cheapest_search():
    """In a wind a field's exact patterns are the faster of the wind search's direction and the calm-air one's at the
    full search (the calm one is taken on some fields of this survey); at the cheapest step (two flying orders) only
    the wind search's are timed, even on the fields where the calm direction would have been faster."""
    from mission.stages import multirotor_costs as mc
    from mission.stages.direction_search import FULL_SEARCH, DirectionSearch
    from mission.stages.missions import region_pass_sweeps

    costs = _field_costs(60, 0, {"wind": [4.0, -3.0]})
    vehicle = costs.vehicles[0]
    cheapest = DirectionSearch(0, 2, 2)
    calm_faster = {}
    for search in (FULL_SEARCH, cheapest):
        calm_faster[search] = 0
        for region in costs.scenario.regions:
            own = mc.time_patterns(region, vehicle, region_pass_sweeps(region, vehicle.uav, wind=vehicle.airframe.wind,
                                                                       search=search), orders=search.orders)
            calm = mc.time_patterns(region, vehicle, region_pass_sweeps(region, vehicle.uav, search=search),
                                    orders=search.orders)
            kept = mc.exact_patterns(region, vehicle, None, search=search)
            faster = calm.time.min() < own.time.min() - 1e-9
            calm_faster[search] += faster
            expected = calm if faster and search is FULL_SEARCH else own
            assert np.array_equal(kept.time, expected.time) and np.array_equal(kept.approach, expected.approach)
    assert calm_faster[FULL_SEARCH] > 10 and calm_faster[cheapest] > 0


def test_near_pairs_hold_each_regions_nearest_both_ways():
    """``near_pairs`` marks, for every region, the ``count`` regions whose centres are nearest (itself included),
    and the pair both ways; with ``count`` at least the regions, every pair."""
    from mission.stages.patterns import near_pairs

    centres = np.random.default_rng(5).uniform(0, 5000, (40, 2))
    near = near_pairs(centres, count=6)
    gaps = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    for j in range(40):
        assert near[j, np.argsort(gaps[j])[:6]].all()
    assert np.array_equal(near, near.T) and near.diagonal().all()
    assert 6 * 40 <= near.sum() < 12 * 40  # no more than the nearest, both ways
    assert near_pairs(centres, count=40).all()


@pytest.mark.parametrize("sim", [None, {"wind": [4.0, -3.0]}])
def test_far_arcs_are_the_closed_form_between_the_fastest_patterns_and_near_ones_exact(sim):
    """With ``near`` pairs a multirotor's matrix keeps the full build's value on every near pair (the base row and
    the returns too); every other arc is the leg model's own time of the transit from the fastest pattern's end to
    the fastest pattern's start, both corner blends and that pattern (recomputed here with ``_legs``; in a wind at
    the ground speed of its heading), and errs long by no more than the fields' size allows at the slowest ground
    speed."""
    from mission.stages import multirotor_costs as mc
    from mission.stages.patterns import near_pairs
    from sim.flight import junction_blend

    costs = _field_costs(60, 2, sim)
    i = 0
    costs.make_exact_all([(i, k) for k in range(0, costs.m, 2) if costs.scan_speed[i, k] > 0])
    vehicle, patterns, speed = costs.vehicles[i], costs.patterns[i], costs.scan_speed[i]
    near = near_pairs(costs._rect.corners.mean(axis=1), count=8)
    estimated, exact, far = _estimated_and_full(mc, vehicle, patterns, speed, near)
    assert far.sum() > 0.7 * costs.m ** 2
    assert np.array_equal(estimated[~far], exact[~far])
    cb = vehicle.airframe.corner_blend
    for j, k in np.argwhere(~near)[::97]:
        p, q = patterns[j], patterns[k]
        v, w = int(np.argmin(p.time)), int(np.argmin(q.time))
        d, lost = mc._legs(vehicle, p.leave[v][None], q.approach[w][None], vehicle.uav.max_speed,
                           speed[j] if speed[j] > 0 else np.nan)
        expected = (d - junction_blend(cb, p.last[v, 0], p.last[v, 1], d, lost)
                    - junction_blend(cb, d, lost, q.first[w, 0], q.first[w, 1]) + q.time[w])[0]
        assert estimated[j + 1, k + 1] == pytest.approx(expected, rel=1e-9)
    # the transit is longer by at most how far apart the two fields' pattern ends lie (flown at Vmax), the pattern
    # of the target shorter than the nearest one's by at most the spread of its pattern times
    spread = lambda points: max(np.linalg.norm(a - b) for a in points for b in points)  # noqa: E731
    out = np.array([spread(p.leave) for p in patterns])
    into = np.array([spread(p.approach) for p in patterns])
    times = np.array([p.time.max() - p.time.min() for p in patterns])
    j, k = np.nonzero(~near)
    error = estimated[j + 1, k + 1] - exact[j + 1, k + 1]
    wind = float(np.linalg.norm(vehicle.airframe.wind))
    assert np.any(error != 0) and np.all(error <= (out[j] + into[k]) / (vehicle.uav.max_speed - wind) + 1.0)
    # in a wind the fastest patterns' ends may also lie on a faster heading than the nearest ends: short by up to
    # 2 % of the arc more (1.2 % here)
    assert np.all(error >= -times[k] - 1.0 - (0.02 * exact[j + 1, k + 1] if wind else 0.0))


def test_far_estimates_update_as_a_full_build_does():
    """A matrix with far estimates, updated for regions made exact since, is the one a full build with the same
    near pairs gives (their rows and columns estimated or timed the same way)."""
    from mission.stages import multirotor_costs as mc
    from mission.stages.patterns import near_pairs

    costs = _field_costs(60, 3)
    i = 1
    near = near_pairs(costs._rect.corners.mean(axis=1), count=8)
    before, _ = mc.arc_matrix(costs.vehicles[i], costs.patterns[i], costs.scan_speed[i], near=near)
    changed = [k for k in (3, 17, 40) if costs.scan_speed[i, k] > 0]
    costs.make_exact_all([(i, k) for k in changed])
    updated, _ = mc.arc_matrix(costs.vehicles[i], costs.patterns[i], costs.scan_speed[i], arcs=before.copy(),
                               changed=changed, near=near)
    full, _ = mc.arc_matrix(costs.vehicles[i], costs.patterns[i], costs.scan_speed[i], near=near)
    assert changed and np.array_equal(updated, full) and not np.array_equal(updated, before)
    exact, _ = mc.arc_matrix(costs.vehicles[i], costs.patterns[i], costs.scan_speed[i])
    assert not np.array_equal(full, exact)  # far arcs estimated, in the update as in the build


@pytest.mark.parametrize("sim", [{"accel": 0.2}, {"accel": 0.2, "wind": [4.0, -3.0]}])
def test_far_arcs_are_timed_exactly_where_a_leg_cannot_cruise(sim):
    """With an acceleration so low that legs between neighbouring fields never reach their speed, those far pairs
    are timed exactly (the closed form holds only for legs that cruise), the others estimated; in a wind too."""
    from mission.stages import multirotor_costs as mc
    from mission.stages.patterns import near_pairs

    costs = _field_costs(40, 4, sim)
    i = 0
    vehicle, patterns, speed = costs.vehicles[i], costs.patterns[i], costs.scan_speed[i]
    near = near_pairs(costs._rect.corners.mean(axis=1), count=1)  # every region alone: every other pair far
    estimated, _ = mc.arc_matrix(vehicle, patterns, speed, near=near)
    exact, _ = mc.arc_matrix(vehicle, patterns, speed)
    same = estimated == exact
    a = vehicle.airframe
    shortest = (vehicle.uav.max_speed - float(np.linalg.norm(a.wind))) ** 2 / a.accel  # a leg at its slowest
    assert 0 < same[1:, 1:].mean() < 1 and shortest > 500
    # where the fastest patterns are nearer than the shortest leg that cruises, the arc is timed exactly
    quickest = [int(np.argmin(p.time)) for p in patterns]
    gaps = np.array([[np.linalg.norm(patterns[k].approach[quickest[k]] - patterns[j].leave[quickest[j]])
                      for k in range(costs.m)] for j in range(costs.m)])
    assert same[1:, 1:][gaps < 0.9 * shortest].all()


def test_a_thousand_fields_plan_on_far_estimates_and_fly_as_predicted(monkeypatch):
    """From ``FAR_FROM`` regions on, the matrices estimate their far arcs (here lowered to a survey of 60 fields):
    the plan still flies exactly as predicted, each arc it uses timed exactly."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.pipeline import plan_mission
    from mission.stages import costs as module
    from mission.stages import patterns
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=60, uavs=3), FieldSpec(), 6)
    monkeypatch.setattr(module, "FAR_FROM", 50)
    monkeypatch.setattr(patterns, "NEAR_REGIONS", 8)
    assert FlightCosts(scenario, exact_pairs=0)._near is not None
    # APPA: quick, and any plan's arcs are timed alike
    result = plan_mission(scenario, planner="appa", time_limit=None, rounds=3)
    assert result.document["sim"]["makespan_s"] == pytest.approx(result.plan.makespan, rel=1e-6)


def test_an_exact_timing_past_its_deadline_goes_on_with_a_coarser_search():
    """Under a deadline the pairs are made exact in batches: once the rest would end past it, the direction search
    is made coarser for them (here down to the coarsest and the one step past it, the deadline being now), the
    first batch keeping the search it was timed with; a deadline far off changes nothing, and every pair is exact
    either way."""
    import time

    from mission.stages import costs as module
    from mission.stages.direction_search import FULL_SEARCH, PAST_DEADLINE_CANDIDATES
    from mission.stages.missions import forget_sweeps

    costs = _field_costs(50, 7)
    pairs = [(i, k) for k in range(costs.m) for i in range(costs.n) if costs.scan_speed[i, k] > 0][::2]
    assert len(pairs) >= 2 * module.MIN_ITEMS
    forget_sweeps()
    last = costs.coarsest().coarser(past_deadline=True)
    costs.make_exact_all(pairs, deadline=time.perf_counter())
    assert costs.search == last and last.candidates == PAST_DEADLINE_CANDIDATES
    assert all(costs.patterns[i][k].exact for i, k in pairs)
    first = max(module.MIN_ITEMS, -(-len(pairs) // module.DEADLINE_BATCHES))  # the first batch
    full = _field_costs(50, 7)
    coarse = _field_costs(50, 7)
    coarse.search = last
    differ = 0
    for n, (i, k) in enumerate(pairs):
        forget_sweeps()
        expected = (full if n < first else coarse).make_exact(i, k)
        assert costs.patterns[i][k].angle_deg == expected.angle_deg
        differ += n >= first and full.make_exact(i, k).angle_deg != expected.angle_deg
    assert differ > 0  # the batches after the first did fly the coarser search's directions
    later = _field_costs(50, 7)
    later.make_exact_all(pairs[:40], deadline=time.perf_counter() + 3600)
    assert later.search == FULL_SEARCH


def test_an_exact_timing_that_may_give_up_stops_after_a_batch_past_its_deadline():
    """With ``give_up`` a timing whose rest would end past its deadline even at the coarsest search stops after
    its first batch and says so (False), the rest not made exact; with the deadline far off it times every pair
    and returns True."""
    import time

    from mission.stages import costs as module

    costs = _field_costs(50, 7)
    pairs = [(i, k) for k in range(costs.m) for i in range(costs.n) if costs.scan_speed[i, k] > 0][::2]
    first = max(module.MIN_ITEMS, -(-len(pairs) // module.DEADLINE_BATCHES))
    assert len(pairs) > first
    assert costs.make_exact_all(pairs, deadline=time.perf_counter(), give_up=True) is False
    assert [costs.patterns[i][k].exact for i, k in pairs] == [n < first for n in range(len(pairs))]
    later = _field_costs(50, 7)
    assert later.make_exact_all(pairs, deadline=time.perf_counter() + 3600, give_up=True) is True
    assert all(later.patterns[i][k].exact for i, k in pairs)


def test_a_wings_far_arcs_are_the_dubins_transit_between_its_fastest_patterns():
    """With ``near`` pairs a fixed wing's matrix keeps the full build's value on every near pair; every other arc is
    the Dubins transit (in the wind) from the fastest pattern's exit to the fastest pattern's entry plus that
    pattern, never shorter than the fastest over every pair of patterns; an update is the full build's."""
    from pathlib import Path

    from mission.inputs.scenario_file import load_scenario
    from mission.stages import wing_costs
    from mission.stages.patterns import near_pairs

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "windy-fleet.yaml")
    costs = FlightCosts(scenario, exact_pairs=0)
    i = next(k for k, u in enumerate(scenario.uavs) if u.fixed_wing)
    vehicle, patterns, speed = costs.vehicles[i], costs.patterns[i], costs.scan_speed[i]
    near = near_pairs(costs._rect.corners.mean(axis=1), count=2)
    estimated, full, far = _estimated_and_full(wing_costs, vehicle, patterns, speed, near)
    assert far.any() and np.array_equal(estimated[~far], full[~far])
    assert np.all(estimated[far] >= full[far] - 1e-9) and np.any(estimated[far] > full[far] + 1e-6)
    wind, uav = wing_costs._wind(vehicle), vehicle.uav
    for j, k in np.argwhere(~near):
        p, q = patterns[j], patterns[k]
        v, w = int(np.argmin(p.time)), int(np.argmin(q.time))
        flying = speed[j] if speed[j] > 0 else uav.wing.min_speed
        expected = wing_costs.transit_times(uav, p.poses()[1][v], q.poses()[0][w], flying, wind) + q.time[w]
        assert estimated[j + 1, k + 1] == pytest.approx(float(expected), rel=1e-9)
    # a region without a pattern to fly (no poses) is as far from every other as in the full build
    blank = patterns[0]
    patterns[0] = dataclasses.replace(blank, approach=np.full_like(blank.approach, np.nan),
                                      leave=np.full_like(blank.leave, np.nan))
    lone, _ = wing_costs.arc_matrix(vehicle, patterns, speed, near=near)
    lone_full, _ = wing_costs.arc_matrix(vehicle, patterns, speed)
    for matrix in (lone_full, lone):
        assert np.isinf(matrix[1, 2:]).all() and np.isinf(matrix[2:, 1]).all()
    patterns[0] = blank
    changed = [k for k in range(costs.m) if speed[k] > 0][:2]
    costs.make_exact_all([(i, k) for k in changed])
    updated, _ = wing_costs.arc_matrix(vehicle, patterns, speed, arcs=estimated.copy(), changed=changed, near=near)
    rebuilt, _ = wing_costs.arc_matrix(vehicle, patterns, speed, near=near)
    assert np.array_equal(updated, rebuilt) and not np.array_equal(updated, estimated)


def test_a_wings_shape_factor_is_one_on_a_rectangle_and_counts_a_combs_cells():
    """A fixed wing's shape factor compares a region's own sweeps (with a circle and the way between cells, which
    a wing flies) with its estimate's rectangle: 1 for a rectangle, well above 1 for a comb whose teeth are cells."""
    from mission.stages.patterns import Rectangles
    from mission.stages.wing_costs import shape_factor

    scenario = parse_scenario({
        "uavs": [{"id": "W", "airframe": "fixed_wing", "max_speed": 24, "min_speed": 13, "max_bank": 35,
                  "altitude": 120, "scan_width": 60}],
        "regions": [
            {"id": "rect", "polygon": [[0, 0], [900, 0], [900, 400], [0, 400]], "scan_speed": {"W": 20}},
            {"id": "comb", "polygon": [[0, 0], [900, 0], [900, 700], [700, 700], [700, 150], [550, 150],
                                       [550, 700], [350, 700], [350, 150], [200, 150], [200, 700], [0, 700]],
             "scan_speed": {"W": 20}}]})
    rect, uav = Rectangles.of(scenario), scenario.uavs[0]
    factors = [shape_factor(region, uav, rect, k) for k, region in enumerate(scenario.regions)]
    assert factors[0] == pytest.approx(1.0, rel=1e-9)
    assert factors[1] > 1.5


def test_shaped_wing_estimates_are_nearer_the_exact_times():
    """A fixed wing's estimates are scaled by its own shape factor (asked for or not, ``shaped``): on generated
    notched fields its mean error against the exact patterns (of the log ratio) falls by more than half (0.59 to
    0.21 here: the rectangles' estimates are up to several times short), each model by its own factor."""
    from bench.generated import field_scenario_document
    from mission.inputs.generate import FieldSpec
    from mission.stages import wing_costs
    from mission.stages.patterns import Rectangles
    from planner.instances import InstanceSpec

    document = field_scenario_document(InstanceSpec(regions=12, uavs=3), FieldSpec(), np.random.default_rng(8), "w")
    document["uavs"][0] = {"id": document["uavs"][0]["id"], "airframe": "fixed_wing", "max_speed": 24.0,
                           "min_speed": 13.0, "max_bank": 35, "altitude": 120.0, "scan_width": 110.0}
    scenario = parse_scenario(document, "<w>")
    shaped = FlightCosts(scenario, shaped=True, exact_pairs=0)
    plain = FlightCosts(scenario, exact_pairs=0)
    raw = wing_costs.estimates(scenario, shaped.vehicles[0], Rectangles.of(scenario))
    errors = {"shaped": [], "plain": []}
    for k in np.flatnonzero(shaped.scan_speed[0] > 0):
        assert np.array_equal(plain.patterns[0][k].time, shaped.patterns[0][k].time)  # the wing's shaped either way
        fastest = plain.make_exact(0, k).time.min()
        errors["shaped"].append(abs(np.log(shaped.patterns[0][k].time.min() / fastest)))
        errors["plain"].append(abs(np.log(raw[k].time.min() / fastest)))
    assert len(errors["plain"]) >= 8 and np.mean(errors["shaped"]) < 0.5 * np.mean(errors["plain"])
    # one factor per model and region: the two multirotors' alike, the wing's its own
    rect = Rectangles.of(scenario)
    raws = [model.estimates(scenario, vehicle, rect) for model, vehicle in zip(shaped.models, shaped.vehicles)]
    ratio = np.array([[shaped.patterns[i][k].time.min() / raws[i][k].time.min() for k in range(shaped.m)]
                      for i in range(3)])
    assert np.allclose(ratio[1], ratio[2], rtol=1e-12) and not np.allclose(ratio[0], ratio[1])


def test_a_multirotors_far_arcs_round_no_fly_zones_are_timed_in_full():
    """Round no-fly zones (a transit is the shortest way round them) every arc of a multirotor is timed from the
    nearest pattern ends, near pairs or not: the far estimate's straight leg would cut through the zones."""
    from pathlib import Path

    from mission.inputs.scenario_file import load_scenario
    from mission.stages import multirotor_costs as mc
    from mission.stages.patterns import near_pairs

    scenario = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "airspace.yaml")
    costs = FlightCosts(scenario, exact_pairs=0)
    near = near_pairs(costs._rect.corners.mean(axis=1), count=1)
    checked = 0
    for i, vehicle in enumerate(costs.vehicles):
        if costs.models[i] is not mc or vehicle.obstacles is None:
            continue
        estimated, _ = mc.arc_matrix(vehicle, costs.patterns[i], costs.scan_speed[i], near=near)
        full, _ = mc.arc_matrix(vehicle, costs.patterns[i], costs.scan_speed[i])
        assert np.array_equal(estimated, full)
        checked += 1
    assert checked > 0 and not near.all()


def test_the_deadline_batches_keep_the_reserve_probes_a_coarser_search_stores():
    """Pairs that a reserve probe of the coarsest search timed are stored as exact once the batches come to that
    search, and are not timed again by a later batch: the very probe patterns stay."""
    import time

    from mission.stages import costs as module
    from mission.stages.missions import forget_sweeps

    costs = _field_costs(50, 7)
    forget_sweeps()
    coarsest = costs.coarsest()
    costs.exact_reserve(coarsest)
    probes = dict(costs._probes[coarsest])
    first = [(i, k) for k in range(costs.m) for i in range(costs.n)
             if costs.scan_speed[i, k] > 0 and (i, k) not in probes][:module.MIN_ITEMS]
    costs.make_exact_all([*first, *probes], deadline=time.perf_counter())
    assert costs.search == coarsest.coarser(past_deadline=True) and probes  # through the coarsest, and past it
    assert all(costs.patterns[i][k] is patterns for (i, k), patterns in probes.items())


@pytest.mark.parametrize("count", [1, 2, 5, 6])
def test_order_and_reverse_finds_the_serpentine_flown_backwards(count):
    """Of a cell's four serpentines, ``order_and_reverse`` keeps the first and the one flying the same path the
    other way (for odd and even line counts a different one of the four); a single order alone."""
    from mission.stages.patterns import order_and_reverse
    from mission.stages.sweeps import serpentine

    lines = np.array([[[0.0, 10.0 * i], [100.0, 10.0 * i]] for i in range(count)])
    orders = [serpentine(lines, reverse=r, flip=f) for r in (False, True) for f in (False, True)]
    first, other = order_and_reverse(orders)
    assert first == 0 and np.array_equal(orders[other], orders[0][::-1, ::-1])
    assert other == (3 if count % 2 else 2) or count == 1
    assert order_and_reverse(orders[:1]) == (0,)
