"""The evaluator (corrected Eq. 7) against numbers computed by hand."""

import math

import numpy as np
import pytest

from planner import finish_times, makespan, normalise_routes, route_time


def test_example1_route_times_by_hand(example1):
    """Example 1: base at R1, TS = 10, 20, 10 s, TF(R1,R2) = 50/5 = 10 s, TF(R1,R3) = 70.7/5 = 14.14 s."""
    assert example1.scan_time[0].tolist() == pytest.approx([10.0, 20.0, 10.0])
    assert example1.flight_time[0, 1, 2] == pytest.approx(10.0)
    assert example1.flight_time[0, 1, 3] == pytest.approx(math.hypot(50, 50) / 5)
    assert route_time(example1, 0, (0, 1, 2)) == pytest.approx(0 + 10 + 10 + 20 + 10 + 10)
    assert route_time(example1, 0, (0, 2, 1)) == pytest.approx(0 + 10 + math.hypot(50, 50) / 5 + 10 + 10 + 20)


def test_last_region_scan_is_counted_and_no_return_leg(example1):
    """A one-region route costs its flight plus its scan (the printed Eq. 7 would drop the scan)."""
    assert route_time(example1, 0, (2,)) == pytest.approx(math.hypot(50, 50) / 5 + 10)


def test_empty_route_finishes_at_zero(example1):
    """A UAV that flies nothing finishes at 0."""
    assert route_time(example1, 0, ()) == 0.0


def test_makespan_is_the_later_finish_by_hand():
    """Two UAVs on a line: F_1 = 100/10 + 1000/(5*2) = 110 s, F_2 = 300/20 + 20 + 200/20 + 10 = 55 s."""
    from planner import Problem

    problem = Problem(positions=[[0, 0], [100, 0], [300, 0], [500, 0]], area=[1000.0, 400.0, 200.0],
                      max_speed=[10.0, 20.0], scan_width=[2.0, 4.0],
                      scan_speed=[[5.0, 5.0, 5.0], [5.0, 5.0, 5.0]])
    routes = ((0,), (1, 2))
    assert finish_times(problem, routes).tolist() == pytest.approx([110.0, 55.0])
    assert makespan(problem, routes) == pytest.approx(110.0)


@pytest.mark.parametrize("routes, message", [
    (((0, 1), (1, 2)), "exactly once"),
    (((0,), (1,)), "exactly once"),
    (((0, 1, 2),), "expected 2 routes"),
    (((0, 1, 9), ()), "outside"),
])
def test_invalid_routes_are_rejected(routes, message):
    """Duplicated, missing or unknown regions and a wrong route count are errors."""
    from conftest import small_problem

    with pytest.raises(ValueError, match=message):
        normalise_routes(small_problem(0, regions=3, uavs=2), routes)


def test_unscannable_assignment_is_rejected():
    """Assigning a region to a UAV with V_ij = 0 is an error."""
    from conftest import small_problem

    problem = small_problem(0, regions=3, uavs=2)
    speed = problem.scan_speed.copy()
    speed[1, 0] = 0.0
    blocked = problem.replace(scan_speed=speed)
    with pytest.raises(ValueError, match="cannot scan"):
        normalise_routes(blocked, ((1, 2), (0,)))
    assert np.isinf(blocked.scan_time[1, 0])


def test_landed_adds_the_return_leg_by_hand():
    """With objective 'landed' a route also pays TF(last, base): U1 flies base -> R1 -> R2 in 10 + 100 + 20 + 40 s
    and returns 300 m at 10 m/s (30 s); U2 scans R2 and returns (15 + 20 + 15 s); an empty route finishes at 0."""
    from planner import Problem

    problem = Problem(positions=[[0, 0], [100, 0], [300, 0]], area=[1000.0, 400.0], max_speed=[10.0, 20.0],
                      scan_width=[2.0, 4.0], scan_speed=[[5.0, 5.0], [5.0, 5.0]], objective="landed")
    assert route_time(problem, 0, (0, 1)) == pytest.approx(10 + 100 + 20 + 40 + 30)
    assert route_time(problem, 1, (1,)) == pytest.approx(15 + 20 + 15)
    assert route_time(problem, 1, ()) == 0.0
    assert makespan(problem, ((0, 1), ())) == pytest.approx(200.0)
    assert route_time(problem.replace(objective="scanned"), 0, (0, 1)) == pytest.approx(170.0)
