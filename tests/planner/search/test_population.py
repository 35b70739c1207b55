"""The population search of ``best``: an optimal Split, crossovers that keep every region once, valid plans."""

import itertools

import numpy as np
import pytest
from brute import brute_route_time, explicit_problem
from conftest import small_problem

from planner import Problem, solve
from planner.evaluate import finish_times, normalise_routes
from planner.search.local_search import LocalSearchParams, Search
from planner.search.population import Population, capture, order_crossover, route_crossover
from planner.search.route_state import RouteState
from planner.search.split import split, split_with_leftovers
from planner.sorties import Endurance


def _brute_split(problem, tour):
    """Least makespan over every placement of the ``n - 1`` cut points (segments may be empty), s."""
    n, m = problem.num_uavs, len(tour)
    best = np.inf
    for cuts in itertools.combinations_with_replacement(range(m + 1), n - 1):
        bounds = (0, *cuts, m)
        times = [brute_route_time(problem, i, list(tour[bounds[i]:bounds[i + 1]])) for i in range(n)]
        best = min(best, max(times))
    return best


@pytest.mark.parametrize("seed, regions, uavs, unscannable, objective", [
    (0, 7, 2, 0.0, "scanned"), (1, 8, 3, 0.0, "landed"), (2, 7, 3, 0.3, "scanned"), (3, 8, 3, 0.3, "landed"),
    (4, 6, 4, 0.2, "scanned"),
])
def test_split_finds_the_min_max_cut_of_a_giant_tour(seed, regions, uavs, unscannable, objective):
    """On explicit asymmetric times, Split's makespan equals brute force over all cut points, its routes are
    the tour's consecutive segments in UAV order, and it never cuts a segment a UAV cannot scan."""
    rng = np.random.default_rng(seed)
    problem = explicit_problem(seed, regions=regions, uavs=uavs, unscannable=unscannable, objective=objective)
    for _ in range(4):
        tour = rng.permutation(regions)
        routes, makespan = split(problem, tour)
        expected = _brute_split(problem, tour)
        if not np.isfinite(expected):
            assert routes == [] and makespan == np.inf
            continue
        assert makespan == pytest.approx(expected, rel=1e-12)
        assert [k for route in routes for k in route] == tour.tolist()
        assert finish_times(problem, routes).max() == pytest.approx(makespan, rel=1e-12)
        normalise_routes(problem, routes)  # raises on a region given to a UAV that cannot scan it


def test_split_leaves_out_only_the_regions_no_split_can_place():
    """A tour whose only scannable order is the reverse of the UAV order has no split; the fallback places
    every region it can on a UAV able to scan it and hands the others back, so nothing is lost."""
    speed = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])  # region 0 only UAV 0, region 1 only UAV 1
    problem = Problem(positions=np.array([[0, 0], [1, 0], [2, 0], [3, 0]], float), area=np.ones(3),
                      max_speed=np.ones(2), scan_width=np.ones(2), scan_speed=speed)
    tour = [1, 2, 0]  # UAV 0 flies a prefix and UAV 1 the rest: region 1 before region 0 cannot be split
    assert split(problem, tour)[1] == np.inf
    routes, left = split_with_leftovers(problem, tour)
    assert left
    assert sorted([k for route in routes for k in route] + left) == [0, 1, 2]
    assert all(problem.can_scan[i, k] for i, route in enumerate(routes) for k in route)


def test_order_crossover_keeps_a_slice_of_the_first_parent_and_every_region_once():
    """The OX child is a permutation that holds a contiguous slice of the first parent in place and the other
    regions in the second parent's relative order."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        first, second = rng.permutation(12), rng.permutation(12)
        child = order_crossover(first, second, rng)
        assert sorted(child.tolist()) == list(range(12))
        assert any(_ox_of(child, first, second, i, j) for i in range(13) for j in range(i + 1, 13))


def _ox_of(child, first, second, i, j):
    """True when ``child`` is ``first[i:j]`` in place and the rest in ``second``'s order read from ``j`` on."""
    if not np.array_equal(child[i:j], first[i:j]):
        return False
    kept = set(first[i:j].tolist())
    rest = [k for k in np.roll(second, -j) if k not in kept]
    return np.roll(child, -j)[: len(rest)].tolist() == rest


@pytest.mark.parametrize("unscannable", [0.0, 0.4])
def test_route_crossover_keeps_parent_routes_and_flies_every_region_once(unscannable):
    """The route-based child keeps half of the UAVs' routes of parent A (in order, the reinserted regions
    aside), flies every region once and never on a UAV that cannot scan it."""
    problem = small_problem(3, regions=24, uavs=4, unscannable=unscannable)
    rng = np.random.default_rng(1)
    state = RouteState(problem, [[] for _ in range(4)])
    search = Search(state)
    population = Population(search, rng, mu=4)
    a, b = population.random_individual(lambda: False), population.random_individual(lambda: False)
    for _ in range(10):
        route_crossover(state, a, b, rng)
        normalise_routes(problem, state.routes)
        assert sum(_within(a.routes[i], route) for i, route in enumerate(state.routes)) >= 2


def _within(part, route):
    """True when ``part`` is a subsequence of ``route``."""
    rest = iter(route)
    return all(k in rest for k in part)


def test_survivors_drop_clones_and_keep_the_best():
    """Past 2 mu individuals the population is cut back to mu, without clones, and the best plan stays."""
    problem = small_problem(5, regions=20, uavs=3)
    rng = np.random.default_rng(2)
    state = RouteState(problem, [[] for _ in range(3)])
    population = Population(Search(state), rng, mu=3)
    people = [population.random_individual(lambda: False) for _ in range(4)]
    for person in people + people[:3]:
        population.add(person)
    keys = [x.key for x in population.people]
    assert len(keys) == 3 and len(set(keys)) == 3
    best = min(people, key=lambda x: x.rank_key)
    assert best.key in keys


def _closed_tours(seed, regions=24, salesmen=3):
    coords = np.random.default_rng(seed).uniform(0, 100, size=(regions + 1, 2))
    ones = np.ones(salesmen)
    return Problem(positions=coords, area=np.zeros(regions), max_speed=ones, scan_width=ones,
                   scan_speed=np.ones((salesmen, regions)), objective="landed")


@pytest.mark.parametrize("crossover", ["ox", "routes"])
@pytest.mark.parametrize("kind", ["paper", "paper unscannable", "explicit landed", "closed tours"])
def test_population_search_returns_a_valid_plan_no_worse_than_its_start(kind, crossover, fake_clock):
    """With a (fake-clock) time limit at 24 regions ``best`` runs the population, whose plan flies each region
    once on a UAV that can scan it, has the evaluator's makespan, is no worse than APPA's start and keeps an
    anytime curve that only falls."""
    if kind == "closed tours":
        problem = _closed_tours(4)
    elif kind == "explicit landed":
        problem = explicit_problem(4, regions=24, uavs=4, unscannable=0.3, objective="landed")
    else:
        problem = small_problem(4, regions=24, uavs=4, unscannable=0.4 if "unscannable" in kind else 0.0)
    plan = solve(problem, "best", seed=1, time_limit=3.0,
                 params={"population": 4, "crossover": crossover, "polish": 1})
    extras = plan.extras["best"]
    assert extras["method"] == "population" and extras["iterations"] > 0
    normalise_routes(problem, plan.routes)
    assert plan.makespan == pytest.approx(float(finish_times(problem, plan.routes).max()), rel=1e-12)
    assert plan.makespan <= extras["start_makespan_s"] + 1e-9
    values = [v for _, v in extras["anytime"]]
    assert values == sorted(values, reverse=True) and values[-1] == pytest.approx(plan.makespan, abs=1e-3)


def test_population_is_skipped_for_sorties_small_instances_and_without_a_limit(fake_clock):
    """Battery sorties, fewer than 20 regions and runs without a time limit keep the iterated local search."""
    problem = small_problem(6, regions=24, uavs=3).replace(objective="landed")
    trip = problem.flight_time[:, 0, 1:] + problem.scan_time + problem.flight_time[:, 1:, 0]
    sorties = problem.replace(endurance=Endurance(budget=np.full(3, 1.5 * float(trip.min(axis=0).max())),
                                                  swap=np.full(3, 60.0), batteries=np.zeros(3, dtype=int)))
    params = {"population": 4, "exact_max": 0}
    for case, limit in ((sorties, 1.0), (small_problem(6, regions=16, uavs=3), 1.0), (problem, None)):
        plan = solve(case, "best", seed=0, time_limit=limit, params={**params, "iterations": 5})
        assert plan.extras["best"]["method"] == "local search"
        normalise_routes(case, plan.routes)


def test_population_education_never_makes_a_plan_worse():
    """Education (descent and polishing perturbations) returns a plan no worse than the one it was given."""
    problem = small_problem(7, regions=22, uavs=4)
    rng = np.random.default_rng(3)
    state = RouteState(problem, [[] for _ in range(4)])
    population = Population(Search(state), rng, mu=2, polish=3)
    for _ in range(5):
        start = population.random_individual(lambda: False)
        route_crossover(state, start, start, rng)
        before = capture(state).rank_key
        after = population.educate(lambda: False)
        assert after.rank_key <= before
        assert finish_times(problem, after.routes) == pytest.approx(after.finish, rel=1e-12)


def test_bad_population_parameters_are_refused():
    """An unknown crossover or a population size or polish below -1 (the default's "by the instance") is refused."""
    with pytest.raises(ValueError):
        LocalSearchParams(crossover="edge")
    with pytest.raises(ValueError):
        LocalSearchParams(population=-2)
    with pytest.raises(ValueError):
        LocalSearchParams(polish=-2)


def test_by_default_the_population_runs_on_pure_routing_and_the_local_search_on_surveys(fake_clock):
    """With a time limit and no population asked for, ``best`` breeds a population on closed tours with nothing
    to scan (mTSPLib's kind, where it measured far ahead) and keeps the iterated local search on a survey with
    scan times (where it did not); ``population=0`` turns it off on routing too."""
    routing, survey = _closed_tours(5), small_problem(5, regions=24, uavs=3)
    method = {name: solve(problem, "best", seed=0, time_limit=1.0, params=params).extras["best"]["method"]
              for name, problem, params in (("routing", routing, None), ("survey", survey, None),
                                            ("routing, off", routing, {"population": 0}))}
    assert method == {"routing": "population", "survey": "local search", "routing, off": "local search"}
