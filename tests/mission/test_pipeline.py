"""mission.pipeline.plan_mission: the one chain the CLI, the benchmarks and the tests call."""

import pytest

from mission.errors import MissionError
from mission.inputs.scenario_file import parse_scenario
from mission.pipeline import plan_mission
from mission.stages.missions import build_missions
from planner import solve


def farm():
    """Two UAVs of different speed and swath, four fields (an L with a hole, a rectangle, a triangle, a small
    square) spread around the base."""
    return parse_scenario({
        "base": [-100, -50],
        "uavs": [{"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25},
                 {"id": "U2", "max_speed": 15, "altitude": 60, "scan_width": 40, "turnaround": 10}],
        "regions": [
            {"id": "L", "polygon": [[0, 0], [300, 0], [300, 80], [90, 80], [90, 260], [0, 260]],
             "holes": [[[120, 20], [170, 20], [170, 50], [120, 50]]], "scan_speed": {"U1": 7, "U2": 9}},
            {"id": "rect", "polygon": [[400, 300], [650, 300], [650, 420], [400, 420]],
             "scan_speed": {"U1": 8, "U2": 12}},
            {"id": "tri", "polygon": [[-300, 200], [-120, 220], [-250, 380]], "scan_speed": {"U1": 6, "U2": 10}},
            {"id": "sq", "center": [-400, -300], "area": 6400, "scan_speed": {"U1": 5, "U2": 8}}]})


@pytest.mark.parametrize("planner", ["appa", "best", "sdf"])
def test_paper_costs_are_the_legacy_chain(planner):
    """--costs paper plans exactly what solve() on the scenario's Eq. 1-2 problem plans, and flies the
    missions build_missions() builds from it, item for item (today's plans, unchanged)."""
    scenario = farm()
    result = plan_mission(scenario, planner=planner, costs="paper", seed=4, simulate=False)
    legacy = solve(scenario.problem(), planner, seed=4)
    assert result.plan.routes == legacy.routes
    assert result.plan.makespan == legacy.makespan
    assert result.document["makespan_s"] == round(legacy.makespan, 3)
    assert [m.items for m in result.missions] == [m.items for m in build_missions(scenario, legacy)]
    assert "pattern" not in str(result.document["regions"])


@pytest.fixture(scope="module")
def planned():
    """plan_mission on the farm, by (planner, costs, objective), computed once."""
    scenario, cache = farm(), {}

    def get(planner, costs, objective):
        key = (planner, costs, objective)
        if key not in cache:
            cache[key] = plan_mission(scenario, planner=planner, costs=costs, objective=objective)
        return cache[key]

    return get


@pytest.mark.parametrize("planner, objective", [("exact", "scanned"), ("exact", "landed"), ("best", "landed")])
def test_flight_costs_predict_the_flight(planned, planner, objective):
    """With flight costs every UAV's predicted finish is its simulated finish (landing with ``landed``),
    to the millisecond, on fields with holes, turnarounds and several fields per UAV."""
    result = planned(planner, "flight", objective)
    sim = result.simulation
    for finish, flight in zip(result.plan.finish_times, sim.flights):
        flown = flight.landed_s if objective == "landed" else flight.finish_s
        assert finish == pytest.approx(flown if flight.regions else 0.0, abs=1e-3)
    expected = sim.landed_makespan_s if objective == "landed" else sim.makespan_s
    assert result.plan.makespan == pytest.approx(expected, abs=1e-3)
    assert result.document["sim"]["makespan_s"] == pytest.approx(expected, abs=1e-3)


def test_landed_counts_the_return(planned):
    """The landed objective's predicted makespan includes the way home and the landing: it is longer than the
    scanned one by at least the landing (descent from altitude at the landing speeds)."""
    landed, scanned = planned("exact", "flight", "landed"), planned("exact", "flight", "scanned")
    assert landed.plan.makespan > scanned.plan.makespan + 30


def test_flight_costs_fly_faster_than_the_paper_plan(planned):
    """Planning on flight costs gives a plan whose simulated makespan is shorter than the plan made on the
    paper's model, by the same exact planner (on this fixture the paper's model misjudges the L and the turns)."""
    flight, paper = planned("exact", "flight", "scanned"), planned("exact", "paper", "scanned")
    assert flight.simulation.makespan_s < paper.simulation.makespan_s


def test_bad_costs_and_objective_are_user_errors():
    """An unknown cost model or objective given to the library is a MissionError naming the option."""
    scenario = farm()
    with pytest.raises(MissionError, match="costs"):
        plan_mission(scenario, costs="ideal")
    with pytest.raises(MissionError, match="objective"):
        plan_mission(scenario, objective="soon")


def test_the_result_holds_the_typed_plan_file_and_its_document():
    """MissionResult.plan_file is the typed plan.json (the simulation included) and .document its JSON
    document, a new dict each time: changing one leaves the plan as it was."""
    result = plan_mission(farm(), planner="appa", costs="paper", seed=0)
    plan = result.plan_file
    assert plan.planner == "appa" and plan.costs == "paper" and plan.sim is not None
    assert result.document == plan.document()
    assert [u.order for u in plan.uavs] == [tuple(u["order"]) for u in result.document["uavs"]]
    result.document["uavs"].clear()
    assert len(result.document["uavs"]) == len(plan.uavs) == 2


def test_the_simulation_over_worker_processes_is_the_one_flown_here(monkeypatch):
    """``simulate_missions`` with the process pool as its mapper (what ``plan`` and ``simulate`` use) flies every
    mission to the same tracks and times, and finds the same coverage, as the loop in this process; multirotors,
    fixed wings and VTOLs alike."""
    from pathlib import Path

    import numpy as np

    from mission.inputs.scenario_file import load_scenario
    from mission.stages import workers
    from sim.run import simulate_missions

    scenario = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "mixed-fleet.yaml")
    result = plan_mission(scenario, simulate=False)
    monkeypatch.setattr(workers, "MIN_ITEMS", 1)
    monkeypatch.setenv(workers.WORKERS_ENV, "2")
    pooled = simulate_missions(scenario, result.missions, mapper=workers.parallel_map)
    here = simulate_missions(scenario, result.missions)
    assert pooled.coverage == here.coverage and pooled.makespan_s == here.makespan_s
    for a, b in zip(pooled.flights, here.flights, strict=True):
        assert a.uav == b.uav and a.finish_s == b.finish_s and np.array_equal(a.item_times, b.item_times)
        assert np.array_equal(a.track.x, b.track.x) and np.array_equal(a.track.state, b.track.state)


def test_a_time_limited_plan_accounts_for_its_costs_search_and_exact_timing():
    """With a time limit, the plan's rounds say where its planning time went: building the costs, the searches
    and the exact timing of their plans, each non-negative, the search given some of the limit, and together no
    more than the planning time reported (``runtime``, which counts from the costs' build)."""
    from pathlib import Path

    from mission.inputs.scenario_file import load_scenario

    scenario = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "mixed-fleet.yaml")
    result = plan_mission(scenario, time_limit=2.0, simulate=False)
    rounds = result.rounds
    assert rounds.costs_s > 0 and rounds.search_s > 0 and rounds.timing_s >= 0
    assert rounds.costs_s + rounds.search_s + rounds.timing_s <= result.plan.runtime + 1e-6


def test_the_exact_reserve_times_a_sample_and_scales_it_to_the_fields_without_exact_patterns():
    """Before a time-limited first round, ``exact_reserve`` makes a few regions exact (each for the UAV whose
    fastest estimate of it is the median among those that can scan it: a plan spreads the fields over the fleet)
    and estimates the rest from them; with every region exact it is 0."""
    import numpy as np

    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import RESERVE_SAMPLE, FlightCosts
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=30, uavs=3), FieldSpec(), 5)
    costs = FlightCosts(scenario)  # 90 pairs: estimates
    estimate = np.array([[p.time.min() for p in row] for row in costs.patterns])
    assert not any(p.exact for row in costs.patterns for p in row)
    reserve = costs.exact_reserve()
    exact = [(i, k) for i in range(costs.n) for k in range(costs.m) if costs.patterns[i][k].exact]
    assert reserve > 0 and 1 <= len(exact) <= RESERVE_SAMPLE
    for i, k in exact:
        can = np.flatnonzero(costs.scan_speed[:, k] > 0)
        faster, slower = (estimate[can, k] < estimate[i, k]).sum(), (estimate[can, k] > estimate[i, k]).sum()
        assert faster <= (len(can) - 1) // 2 and slower <= len(can) // 2
    costs.make_exact_all((0, k) for k in range(costs.m))
    assert costs.exact_reserve() == 0.0


def test_a_time_limit_without_room_for_the_full_direction_search_plans_with_a_coarser_one(monkeypatch):
    """When the exact timing of a plan's fields would leave the first search less than its share of the limit,
    the direction search is made cheaper (here down to the coarsest: none refined, eight candidates), plan.json
    says so, every field is flown in
    the direction that search finds for its UAV, and the flight is still the predicted one; without a limit the
    search is the full one and plan.json does not mention it."""
    import numpy as np

    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import FlightCosts
    from mission.stages.direction_search import COARSEST_CANDIDATES, COARSEST_ORDERS, FULL_SEARCH
    from mission.stages.missions import forget_sweeps
    from mission.stages.sweeps import CoverageTime, best_sweeps
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=24, uavs=3), FieldSpec(), 9)  # 72 pairs: estimated first
    forget_sweeps()
    full = plan_mission(scenario, time_limit=None)
    assert full.rounds.search == FULL_SEARCH and "refined_directions" not in full.document["cost_rounds"]
    monkeypatch.setattr(FlightCosts, "exact_reserve", lambda self, search=None: 1e6)  # the timing never fits
    forget_sweeps()
    coarse = plan_mission(scenario, time_limit=1.0)
    rounds = coarse.document["cost_rounds"]
    assert rounds["refined_directions"] == 0 and rounds["candidate_directions"] == COARSEST_CANDIDATES
    assert rounds["flying_orders"] == COARSEST_ORDERS
    uavs, differ = {u.id: u for u in scenario.uavs}, 0
    for record in coarse.document["regions"]:
        region, uav = next(r for r in scenario.regions if r.id == record["id"]), uavs[record["uav"]]
        objective = CoverageTime(float(region.scan_speed[uav.id]))
        found = best_sweeps(region.polygon, uav.scan_width, objective, refine=0, candidates=COARSEST_CANDIDATES)
        assert record["sweep_angle_deg"] == pytest.approx(found.angle_deg, abs=1e-9)
        differ += not np.isclose(found.angle_deg, best_sweeps(region.polygon, uav.scan_width, objective).angle_deg)
    assert differ > 0  # the coarse search flies other directions than the full one would
    assert coarse.document["sim"]["makespan_s"] == pytest.approx(coarse.plan.makespan, rel=1e-6)


def test_a_time_limit_reserves_the_flights_of_the_fixed_wings_routes_before_the_first_search(monkeypatch):
    """The time a first plan's fixed wings take to be flown in the simulator counts against the limit as the exact
    timing does: with a flying reserve that never fits, a time-limited plan goes to the coarsest direction search
    though its fields' exact timing alone would fit; with none it keeps the full search."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import FlightCosts
    from mission.stages.direction_search import FULL_SEARCH
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=24, uavs=3), FieldSpec(), 9)  # 72 pairs: estimated first
    monkeypatch.setattr(FlightCosts, "exact_reserve", lambda self, search=None: 1e-6)
    monkeypatch.setattr(FlightCosts, "flying_reserve", lambda self, problem: 0.0)
    # APPA (done at once, not anytime): the search is chosen before the first plan, whatever the planner
    assert plan_mission(scenario, planner="appa", time_limit=30.0, simulate=False).rounds.search == FULL_SEARCH
    monkeypatch.setattr(FlightCosts, "flying_reserve", lambda self, problem: 1e6)
    coarse = plan_mission(scenario, planner="appa", time_limit=30.0, simulate=False).rounds.search
    assert coarse == FlightCosts(scenario).coarsest()


def test_no_round_is_started_whose_costs_rebuild_cannot_fit_the_limit(monkeypatch):
    """After a round, another is prepared (its estimates calibrated, its costs rebuilt) only if the rebuild, as
    long as the last build took, and its exact timing fit in what is left of the limit: with costs that take
    two seconds to build, a four-second limit and a planner that is done at once (APPA: the limit is not reached
    after its first round), the plan is the first round's and nothing is rebuilt. (Whether the limit is kept is
    measured by ``bench limits``, not timed here: under load the first round alone may take a little over it.)"""
    import time

    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import FlightCosts
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=24, uavs=3), FieldSpec(), 9)
    build, calibrated = FlightCosts._build_matrices, []

    def slow(self, uavs=None, **options):
        time.sleep(2.0)
        return build(self, uavs, **options)

    monkeypatch.setattr(FlightCosts, "_build_matrices", slow)
    monkeypatch.setattr(FlightCosts, "calibrate", lambda self: calibrated.append(1) or 0)
    result = plan_mission(scenario, planner="appa", time_limit=4.0, simulate=False)
    assert result.document["cost_rounds"]["rounds"] == 1 and calibrated == []


def test_when_the_costs_and_the_timing_take_the_whole_limit_the_first_search_gets_its_least_share(monkeypatch):
    """With an exact timing expected to take far longer than the limit, the first search is given
    ``LEAST_SEARCH_SHARE`` of the limit, not the fifth that decides how coarse the direction search goes: the
    overrun is the work no search skips, not a search on top of it (a later round gets what the real timing left)."""
    import mission.pipeline as pipeline
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import FlightCosts
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=24, uavs=3), FieldSpec(), 9)
    monkeypatch.setattr(FlightCosts, "exact_reserve", lambda self, search=None: 1e6)  # the timing never fits
    limits, solve = [], pipeline.solve

    def recording(problem, planner, **kw):
        limits.append(kw["time_limit"])
        return solve(problem, planner, **kw)

    monkeypatch.setattr(pipeline, "solve", recording)
    plan_mission(scenario, time_limit=4.0, simulate=False)
    assert limits[0] == pytest.approx(pipeline.LEAST_SEARCH_SHARE * 4.0)
    assert pipeline.LEAST_SEARCH_SHARE < pipeline.MIN_SEARCH_SHARE


def test_in_a_wind_the_calm_candidates_exact_timing_is_kept_from_the_rounds(monkeypatch):
    """In a wind the plan made for calm air is timed exactly after the plan-and-correct rounds; under a time limit
    its timing at the cheapest direction search and its fixed wings' flights are kept from them: every round's exact
    timing must end that reserve before the candidate's. (Timed last with nothing kept for it, it once ended 5.6 s
    past a 40 s limit at 600 fields.)"""
    import dataclasses

    import mission.pipeline as pipeline
    import mission.stages.route_timing as route_timing
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.model.wind import Wind
    from mission.stages.costs import FlightCosts
    from planner.instances import InstanceSpec

    scenario = dataclasses.replace(field_scenario(InstanceSpec(regions=24, uavs=3), FieldSpec(), 9),
                                   wind=Wind.steady(6.0, 250.0))
    monkeypatch.setattr(FlightCosts, "exact_reserve", lambda self, search=None: 0.5)
    monkeypatch.setattr(FlightCosts, "flying_reserve", lambda self, problem: 0.25)
    deadlines, refine = [], route_timing.refine

    def recording(model, routes, objective, own, *, deadline=None, give_up=False):
        deadlines.append(deadline)
        return refine(model, routes, objective, own, deadline=deadline, give_up=give_up)

    monkeypatch.setattr(route_timing, "refine", recording)
    plan_mission(scenario, planner="appa", time_limit=20.0, simulate=False)  # APPA: done at once, not anytime
    reserve = 0.5 * pipeline.RESERVE_MARGIN + 0.25
    assert len(deadlines) >= 3  # the calm plan's round(s), the wind's, the calm plan in the wind
    assert deadlines[-2] == pytest.approx(deadlines[-1] - reserve)
    deadlines.clear()
    plan_mission(scenario, planner="appa", simulate=False)
    assert deadlines and all(d is None for d in deadlines)


def test_a_time_limited_plan_shapes_its_first_estimates_and_an_unlimited_one_does_not(monkeypatch):
    """Under a time limit (few rounds) the flight costs are built with the shaped estimates, without one (rounds
    that calibrate the estimates on exact patterns) with the rectangles' (``FlightCosts(shaped=...)``)."""
    from mission.stages.costs import FlightCosts

    asked, build = [], FlightCosts.__init__

    def recording(self, scenario, **kw):
        asked.append(kw.get("shaped", False))
        build(self, scenario, **kw)

    monkeypatch.setattr(FlightCosts, "__init__", recording)
    plan_mission(farm(), simulate=False)
    plan_mission(farm(), time_limit=1.0, simulate=False)
    assert asked == [False, True]


@pytest.mark.parametrize("planner, time_limit, params, workers", [
    ("best", 1.0, None, 3), ("best", 1.0, {"workers": 1}, 1), ("best", 1.0, {"patience": 5}, 3),
    ("best", None, None, None), ("appa", 1.0, None, None), ("best", 1.0, None, 64)])
def test_best_under_a_time_limit_runs_one_search_per_core_unless_told(monkeypatch, planner, time_limit, params,
                                                                      workers):
    """``plan --time-limit`` gives ``best`` one search per core (``workers``, here 3 cores; on 500 cores at most
    the 64 it takes), keeping the user's other parameters and a ``workers`` the user set; without a limit
    (deterministic, one search) or for another planner the parameters are passed as given."""
    import mission.pipeline as pipeline

    seen = []
    real = pipeline.solve

    def spy(problem, method, **kwargs):
        seen.append(kwargs["params"])
        return real(problem, method, **kwargs)

    monkeypatch.setattr(pipeline, "cores", lambda: 3 if workers != 64 else 500)  # 64: at most MAX_WORKERS
    monkeypatch.setattr(pipeline, "solve", spy)
    plan_mission(farm(), planner=planner, costs="paper", time_limit=time_limit, params=params, simulate=False)
    given = seen[0]
    assert (given or {}).get("workers") == workers
    assert {k: v for k, v in (given or {}).items() if k != "workers"} == {k: v for k, v in (params or {}).items()
                                                                          if k != "workers"}
