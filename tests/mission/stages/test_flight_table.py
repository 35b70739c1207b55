"""The planner's flight table as the flight costs build it (mission.stages.flight_table): rows from an arc matrix,
a dropped problem's table reused, exact arcs set over it."""

import numpy as np
import pytest

from mission.stages.flight_table import donated, override, problem_rows
from mission.stages.workers import shared_array
from planner import Problem


def _problem(flight):
    n, size = flight.shape[0], flight.shape[1]
    m = size - 1
    return Problem(positions=np.zeros((m + 1, 2)), area=np.ones(m), max_speed=np.full(n, 10.0),
                   scan_width=np.ones(n), scan_speed=np.full((n, m), 5.0), flight_time=flight)


def test_a_uavs_rows_are_its_arcs_less_the_targets_fastest_pattern_never_negative_zero_on_the_diagonal():
    """Each entry, checked one by one: the return column as the arcs give it, an arc into region ``k`` less
    ``k``'s fastest pattern (0 where that would be negative), 0 from a node to itself."""
    rng = np.random.default_rng(1)
    arcs = rng.uniform(0, 50, size=(5, 5))
    fastest = rng.uniform(0, 30, size=4)
    out = np.full((5, 5), np.nan)
    problem_rows(out, arcs, fastest)
    for j in range(5):
        for k in range(5):
            expected = 0.0 if j == k else arcs[j, 0] if k == 0 else max(0.0, arcs[j, k] - fastest[k - 1])
            assert out[j, k] == expected


def test_a_problems_own_or_shared_table_is_donated_writable_and_never_the_callers_memory():
    """A problem's table in its own memory, or in shared memory, comes back writable (the same memory: a write
    shows in it); none from no problem or for another shape; a table handed in over another array's memory was
    copied by the problem, so what is donated is that copy, and writing it leaves the caller's array alone."""
    assert donated(None, (2, 4, 4)) is None
    own = np.ones((2, 4, 4))
    own.setflags(write=False)
    problem = _problem(own)
    table = donated(problem, (2, 4, 4))
    assert table is problem.flight_time and table.flags.writeable
    table[1, 2, 3] = 7.0
    assert problem.flight_time[1, 2, 3] == 7.0
    assert donated(_problem(np.ones((2, 4, 4))), (2, 5, 5)) is None
    shared = shared_array((2, 4, 4))
    shared.setflags(write=False)
    assert donated(_problem(shared), (2, 4, 4)) is shared
    whole = np.ones((3, 4, 4))
    view = whole[:2]
    view.setflags(write=False)
    copy = donated(_problem(view), (2, 4, 4))
    copy[0, 1, 1] = 5.0
    assert not np.shares_memory(copy, whole) and whole[0, 1, 1] == 1.0


def test_exact_arcs_are_set_less_the_targets_scan_time_and_never_negative():
    """An exact arc into region ``k`` (its pattern included) is stored less ``k``'s scan time, a return as it is,
    and one shorter than the scan time as 0; the other entries stay."""
    flight = np.full((2, 4, 4), 9.0)
    scan = np.array([[5.0, 6.0, 7.0], [1.0, 2.0, 3.0]])
    override(flight, scan, {(0, 0, 2): 20.0, (1, 3, 0): 4.5, (1, 1, 3): 2.0})
    assert flight[0, 0, 2] == pytest.approx(20.0 - 6.0)
    assert flight[1, 3, 0] == 4.5
    assert flight[1, 1, 3] == 0.0
    assert np.count_nonzero(flight != 9.0) == 3
