"""The lower bounds of planner.bounds: never above a proved optimum, and the load bound beats the shared work."""

import pytest
from brute import explicit_problem
from conftest import small_problem

from planner import solve
from planner.bounds import lower_bound, reach_lower_bound, region_work


@pytest.mark.parametrize("seed, regions, uavs, unscannable, objective", [
    (0, 7, 2, 0.0, "scanned"), (1, 8, 3, 0.3, "scanned"), (2, 8, 3, 0.0, "landed"), (3, 9, 4, 0.4, "landed"),
])
def test_bounds_never_exceed_the_optimum(seed, regions, uavs, unscannable, objective):
    """On paper-style and explicit asymmetric instances, both bounds lie at or below exact's proved optimum."""
    for problem in (small_problem(seed, regions=regions, uavs=uavs, unscannable=unscannable).replace(
                        objective=objective),
                    explicit_problem(seed, regions=regions, uavs=uavs, unscannable=unscannable, objective=objective)):
        optimum = solve(problem, "exact", seed=0).makespan
        assert reach_lower_bound(problem) <= optimum * (1 + 1e-9)
        assert lower_bound(problem) <= optimum * (1 + 1e-9)


def test_load_bound_is_at_least_the_shared_work_and_the_reach():
    """The assignment relaxation is never weaker than the fleet's cheapest work shared perfectly or the reach
    bound, and on a 20-region instance it is strictly stronger than the reach bound."""
    problem = small_problem(5, regions=20, uavs=4)
    shared = region_work(problem).min(axis=0).sum() / problem.num_uavs
    bound = lower_bound(problem)
    assert bound >= shared * (1 - 1e-4)
    assert bound > reach_lower_bound(problem) * 1.05


def test_region_work_takes_the_cheapest_arc_from_another_node():
    """A region's least added time is its scan plus the cheapest arc into it from the base or another region,
    never from itself."""
    problem = small_problem(2, regions=5, uavs=2)
    work = region_work(problem)
    i, k = 1, 3
    arcs = [problem.flight_time[i, j, k + 1] for j in range(problem.num_regions + 1) if j != k + 1]
    assert work[i, k] == pytest.approx(min(arcs) + problem.scan_time[i, k])

