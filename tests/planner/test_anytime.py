"""The anytime budget: ``best`` diversifies until its wall-clock limit, ``exact`` keeps a limit, closed tours of
points (zero scan times) are plannable, and the granular neighbourhoods price their moves exactly."""

import numpy as np
import pytest
from brute import explicit_problem
from conftest import StepClock, small_problem
from moves import apply_and_check_moves, random_routes

import planner.stop
from planner import Problem, finish_times, solve
from planner.exact import min_max_split
from planner.search.local_search import Search
from planner.search.route_state import RouteState


def test_best_diversifies_after_convergence_and_uses_its_whole_limit(fake_clock):
    """With a time limit, converging (``diversify`` perturbations without a new best) restarts the search from a
    ruined best plan instead of returning: the run makes restarts and ends only when the clock passes the limit."""
    problem = small_problem(3, regions=10, uavs=3)
    plan = solve(problem, "best", seed=0, time_limit=0.5, params={"diversify": 3, "exact_max": 0})
    info = plan.extras["best"]
    assert info["restarts"] >= 2
    assert info["iterations"] >= 3 * info["restarts"]
    assert fake_clock.now >= 0.5


def test_best_without_a_limit_stops_by_patience_deterministically():
    """Without a time limit nothing restarts: the run stops at its patience and repeats itself exactly."""
    problem = small_problem(3, regions=10, uavs=3)
    params = {"patience": 7, "default_iterations": 1000, "exact_max": 0}
    first = solve(problem, "best", seed=4, params=params)
    second = solve(problem, "best", seed=4, params=params)
    assert first.extras["best"]["restarts"] == 0
    assert first.extras["best"]["iterations"] < 1000
    assert first.routes == second.routes


def test_best_with_restarts_reaches_the_optimum_on_small_instances(fake_clock):
    """Given a (fake) budget far beyond its patience, best finds the exact optimum on instances where one
    converged run may not."""
    for seed in range(2):
        problem = small_problem(seed, regions=9, uavs=3)
        optimum = solve(problem, "exact").makespan
        plan = solve(problem, "best", seed=seed, time_limit=2.0, params={"diversify": 10, "exact_max": 0})
        assert plan.makespan == pytest.approx(optimum, rel=1e-9)


def test_exact_past_its_time_limit_returns_a_feasible_plan(monkeypatch):
    """A limit that passes during the dynamic programme gives sdf's valid plan, status feasible, not a hang."""
    monkeypatch.setattr(planner.stop, "clock", StepClock(10.0))
    problem = small_problem(1, regions=9, uavs=3)
    plan = solve(problem, "exact", time_limit=1.0)
    assert plan.status == "feasible"
    assert "stopped" in plan.extras
    assert plan.makespan == pytest.approx(solve(problem, "sdf").makespan)
    assert solve(problem, "exact").status == "optimal"


def test_best_leaves_out_the_dynamic_programme_its_budget_cannot_afford(fake_clock):
    """With a (fake) budget too short for the subset DP, best forecasts that from its first layers, gives it up
    and runs the local search to the limit; with a long budget the same instance is solved by the DP."""
    problem = small_problem(4, regions=12, uavs=4)
    short = solve(problem, "best", seed=0, time_limit=0.01)
    assert short.extras["best"]["method"] == "local search" and short.status == "feasible"
    assert 0.01 <= fake_clock.now <= 0.06
    long = solve(problem, "best", seed=0, time_limit=1000.0)
    assert long.extras["best"]["method"] == "exact" and long.status == "optimal"
    assert long.makespan == pytest.approx(solve(problem, "exact").makespan)


@pytest.mark.parametrize("objective", ["scanned", "landed"])
def test_exact_with_a_plan_bound_leaves_out_sets_but_keeps_the_optimum(objective):
    """Given any plan's makespan as a bound, the dynamic programme skips the sets no UAV can fly within it (their
    paths stay infinite) and still returns the same optimum, on explicit non-metric times with V = 0."""
    from planner.exact import optimal_plan, path_tables
    from planner.sdf import short_distance_first

    for seed in range(4):
        problem = explicit_problem(seed, regions=9, uavs=3, unscannable=0.2 * (seed % 2), objective=objective)
        bound = float(finish_times(problem, short_distance_first(problem)).max())
        full, pruned = optimal_plan(problem), optimal_plan(problem, bound=bound)
        assert pruned.objective == pytest.approx(full.objective, rel=1e-12)
        assert np.isinf(path_tables(problem, bound=bound)).sum() > np.isinf(path_tables(problem)).sum()


def test_exact_min_max_split_equals_the_min_over_every_listed_pair():
    """The partition step that takes every subset of a low half-set at once equals the plain minimum over all
    3^m (S, T) pairs, for odd and even m (random values, some infinite)."""
    rng = np.random.default_rng(0)
    for m in range(0, 8):
        rest, part = rng.random(1 << m), rng.random(1 << m)
        part[rng.random(1 << m) < 0.2] = np.inf
        expected = [min(max(rest[s ^ t], part[t]) for t in range(s + 1) if t & s == t) for s in range(1 << m)]
        assert np.array_equal(min_max_split(rest, part), expected)


def _points(seed: int, cities: int, salesmen: int) -> Problem:
    """A min-max mTSP: cities as zero-area regions, closed tours (``landed``), unit speeds."""
    coords = np.random.default_rng(seed).uniform(0, 100, (cities + 1, 2))
    ones = np.ones(salesmen)
    return Problem(positions=coords, area=np.zeros(cities), max_speed=ones, scan_width=ones,
                   scan_speed=np.ones((salesmen, cities)), objective="landed")


def test_zero_area_regions_are_points_with_zero_scan_time():
    """A region of area 0 is a point: its derived scan time is 0 and a route's time is its closed tour length."""
    problem = _points(0, cities=6, salesmen=2)
    assert np.all(problem.scan_time == 0)
    tour = [0, 1, 2]
    nodes = [0, 1, 2, 3, 0]
    length = sum(np.linalg.norm(problem.positions[a] - problem.positions[b]) for a, b in zip(nodes, nodes[1:]))
    assert finish_times(problem, [tour, [3, 4, 5]])[0] == pytest.approx(length)
    with pytest.raises(ValueError, match="area"):
        Problem(positions=np.zeros((2, 2)), area=[-1.0], max_speed=[1.0], scan_width=[1.0], scan_speed=[[1.0]])


@pytest.mark.parametrize("seed", range(3))
def test_best_solves_closed_tours_of_points_optimally(seed):
    """On small mTSPs (closed tours, no scan time) best's local search under an iteration limit matches the
    exact optimum."""
    problem = _points(seed, cities=10, salesmen=3)
    optimum = solve(problem, "exact").makespan
    plan = solve(problem, "best", seed=seed, params={"default_iterations": 150, "exact_max": 0})
    assert plan.makespan == pytest.approx(optimum, rel=1e-9)
    farthest = 2 * np.linalg.norm(problem.positions[1:] - problem.positions[0], axis=1).max()
    assert plan.makespan >= farthest - 1e-9


@pytest.mark.parametrize("objective", ["scanned", "landed"])
@pytest.mark.parametrize("neighbourhood", ["relocate", "swap"])
def test_granular_moves_predict_the_evaluator(neighbourhood, objective):
    """With neighbour lists, relocate and swap still predict the evaluator's makespan and sum exactly, on
    asymmetric non-metric explicit times, and keep every region exactly once."""
    checked = 0
    for seed in range(4):
        problem = explicit_problem(seed, regions=20, uavs=4, unscannable=0.2 * (seed % 2), objective=objective)
        state = RouteState(problem, random_routes(problem, np.random.default_rng(seed)))
        checked += apply_and_check_moves(Search(state, neighbours=5), neighbourhood, 4)
    assert checked >= 8


def test_milp_stops_building_its_model_at_the_limit_and_returns_the_warm_start(monkeypatch, fake_clock):
    """The model build polls its stop callable (raising BuildStopped), and milp then returns its warm start as
    feasible instead of overrunning the limit while building (a 50x8 model took 20 s): APPA's plan under a fifth
    of the limit (on the fake clock, so that both APPA runs do the same generations on any machine)."""
    import planner.milp as milp_module

    problem = small_problem(2, regions=8, uavs=3)
    with pytest.raises(milp_module.BuildStopped):
        milp_module.build_model(problem, 1e9, [], stop=lambda: True)

    def stopped(*args, **kwargs):
        raise milp_module.BuildStopped

    monkeypatch.setattr(milp_module, "build_model", stopped)
    plan = solve(problem, "milp", seed=0, time_limit=30.0, params={"warm_start": "appa"})
    assert plan.status == "feasible"
    assert "building the model" in plan.extras["milp"]["solver_status"]
    assert plan.makespan == pytest.approx(solve(problem, "appa", seed=0, time_limit=6.0).makespan)


def test_best_recombines_the_routes_seen_when_asked(fake_clock):
    """With ``recombine=K`` and a time limit, best solves the set-covering recombination every K perturbations
    (``recombinations``; ``recombined`` those that gave a plan better than the current one) and still returns
    a valid plan no worse than its start (APPA's plan). The run ends at its 20 perturbations, long before its
    (fake) limit, so every recombination has HiGHS's most time (2 s of wall; it takes milliseconds) and the run
    is the same on any machine."""
    problem = small_problem(6, regions=18, uavs=3)
    plan = solve(problem, "best", seed=1, time_limit=1000.0,
                 params={"recombine": 5, "exact_max": 0, "iterations": 20})
    info = plan.extras["best"]
    assert info["iterations"] == 20 and fake_clock.now < 1000.0
    assert info["recombinations"] == 20 // 5
    assert 0 <= info["recombined"] <= info["recombinations"]
    assert plan.makespan <= info["start_makespan_s"] + 1e-6


def test_best_records_its_anytime_curve_with_a_limit_and_none_without(fake_clock):
    """With a time limit, ``extras["best"]["anytime"]`` is the best makespan over time: from APPA's plan, times
    not decreasing and within the limit, makespans strictly falling after the first descent, the last one the plan's
    makespan; without a limit there is none (a run without a clock is the same on any machine)."""
    problem = small_problem(5, regions=14, uavs=3)
    plan = solve(problem, "best", seed=0, time_limit=0.5, params={"exact_max": 0})
    curve = np.array(plan.extras["best"]["anytime"])
    assert len(curve) >= 2
    assert curve[0, 1] == pytest.approx(plan.extras["best"]["start_makespan_s"], abs=1e-3)
    assert np.all(np.diff(curve[:, 0]) >= 0) and curve[-1, 0] <= 0.5 + 1e-9
    assert np.all(np.diff(curve[1:, 1]) < 0)
    assert curve[-1, 1] == pytest.approx(plan.makespan, abs=1e-3)
    assert "anytime" not in solve(problem, "best", seed=0, params={"exact_max": 0, "patience": 5}).extras["best"]
