"""The immutable problem: validation in the constructor, read-only arrays, derived times."""

import mmap

import numpy as np
import pytest
from conftest import small_problem

from planner import Problem


def test_arrays_are_read_only():
    """Problem data cannot be changed in place."""
    problem = small_problem(0, regions=3, uavs=2)
    for array in (problem.scan_time, problem.flight_time, problem.distance, problem.scan_speed):
        with pytest.raises(ValueError):
            array[0] = 1.0
    with pytest.raises(AttributeError):
        problem.area = np.ones(3)


def test_replace_recomputes_derived_times():
    """replace() builds a new problem whose TS, TF and Euclidean D follow the new data."""
    problem = small_problem(0, regions=3, uavs=2)
    moved = problem.positions.copy()
    moved[1] += 1000.0
    faster = problem.replace(max_speed=problem.max_speed * 2, positions=moved)
    assert np.allclose(faster.flight_time * 2, faster.distance[None] / problem.max_speed[:, None, None])
    assert not np.allclose(faster.distance, problem.distance)
    assert np.allclose(problem.flight_time, problem.distance[None] / problem.max_speed[:, None, None])


def test_explicit_distances_are_used():
    """A given distance matrix overrides the Euclidean one."""
    d = np.array([[0, 7.0], [7.0, 0]])
    problem = Problem(positions=[[0, 0], [1, 0]], area=[10.0], max_speed=[7.0], scan_width=[1.0],
                      scan_speed=[[1.0]], distance=d)
    assert problem.flight_time[0, 0, 1] == pytest.approx(1.0)


@pytest.mark.parametrize("change, message", [
    ({"area": [-1.0]}, "area must be >= 0"),
    ({"scan_speed": [[9.0]]}, "max_speed"),
    ({"scan_speed": [[0.0]]}, "at least one UAV"),
    ({"positions": [[0, 0]]}, "positions"),
    ({"max_speed": [np.nan]}, "finite"),
])
def test_constructor_validates(change, message):
    """Bad arrays are rejected when the problem is built, naming what is wrong."""
    data = dict(positions=[[0, 0], [1, 0]], area=[10.0], max_speed=[7.0], scan_width=[1.0], scan_speed=[[1.0]])
    with pytest.raises(ValueError, match=message):
        Problem(**{**data, **change})


def _explicit_times(problem):
    """Writable copies of a problem's scan and flight times."""
    return np.array(problem.scan_time), np.array(problem.flight_time)


def test_explicit_times_are_kept_copied_and_read_only():
    """Given scan and flight times replace Eq. 1-2; they are copied and frozen, the caller's arrays untouched."""
    problem = small_problem(0, regions=3, uavs=2)
    scan, flight = _explicit_times(problem)
    scan[0, 0] = 1234.0
    flight[1, 0, 2] = 77.0
    given = problem.replace(scan_time=scan, flight_time=flight)
    assert given.scan_time[0, 0] == 1234.0 and given.flight_time[1, 0, 2] == 77.0
    scan[0, 0] = flight[1, 0, 2] = 0.0
    assert given.scan_time[0, 0] == 1234.0 and given.flight_time[1, 0, 2] == 77.0
    for array in (given.scan_time, given.flight_time):
        with pytest.raises(ValueError):
            array[0, 0] = 1.0
    assert problem.objective == "scanned" and not problem.landed


def test_a_frozen_flight_table_is_shared_and_a_writable_one_copied():
    """A read-only flight-time table (another problem's, or one its builder froze, in its own memory or in an mmap
    of its own) is taken without a copy (at a thousand fields each copy is 400 MB); a writable one, or a read-only
    view of one or of its buffer, is copied; both checked."""
    problem = small_problem(0, regions=3, uavs=2)
    _, flight = _explicit_times(problem)
    flight.setflags(write=False)
    given = problem.replace(flight_time=flight)
    assert given.flight_time is flight and given.replace(objective="landed").flight_time is flight
    writable = np.array(flight)
    assert not np.shares_memory(problem.replace(flight_time=writable).flight_time, writable)
    view = writable.view()
    view.setflags(write=False)
    assert not np.shares_memory(problem.replace(flight_time=view).flight_time, writable)
    buffer = mmap.mmap(-1, flight.nbytes)  # shared memory a builder's workers wrote, no other array over it
    shared = np.ndarray(flight.shape, dtype=float, buffer=buffer)
    shared[...] = flight
    shared.setflags(write=False)
    assert problem.replace(flight_time=shared).flight_time is shared
    view = shared.view()
    view.setflags(write=False)
    assert not np.shares_memory(problem.replace(flight_time=view).flight_time, shared)
    over = np.asarray(memoryview(writable))  # another array's memory under a buffer: it could change
    over.setflags(write=False)
    assert not np.shares_memory(problem.replace(flight_time=over).flight_time, writable)
    bad = np.array(flight)
    bad[0, 1, 2] = np.nan
    bad.setflags(write=False)
    with pytest.raises(ValueError, match="flight_time must be finite"):
        problem.replace(flight_time=bad)


def test_replace_keeps_explicit_times_unless_overridden():
    """replace() keeps given times when other fields change; None derives them again; derived ones follow."""
    problem = small_problem(0, regions=3, uavs=2)
    scan, flight = _explicit_times(problem)
    flight *= 3.0
    given = problem.replace(scan_time=scan, flight_time=flight)
    faster = given.replace(max_speed=problem.max_speed * 2, objective="landed")
    assert np.array_equal(faster.flight_time, flight) and faster.landed
    rederived = given.replace(flight_time=None)
    assert np.array_equal(rederived.flight_time, problem.flight_time)
    assert np.array_equal(problem.replace(max_speed=problem.max_speed * 2).flight_time * 2, problem.flight_time)


def _bad_scan(scan, can):
    nan, negative, unscannable_finite, scannable_inf = (scan.copy() for _ in range(4))
    nan[0, 0] = np.nan
    negative[0, 0] = -1.0
    i, k = map(int, np.argwhere(~can)[0])
    unscannable_finite[i, k] = 10.0
    i, k = map(int, np.argwhere(can)[0])
    scannable_inf[i, k] = np.inf
    return {"shape": scan[:, :-1], "NaN": nan, "negative": negative, "exactly where": unscannable_finite,
            "finite": scannable_inf}


@pytest.mark.parametrize("case, message", [
    ("shape", "shape"), ("NaN", "NaN"), ("negative", ">= 0"), ("exactly where", "exactly where"),
    ("finite", "finite"),
])
def test_bad_scan_time_is_rejected(case, message):
    """A scan-time table of the wrong shape, with NaN or negative values, or whose inf entries are not
    exactly the V_ij = 0 pairs, is refused with a ValueError naming scan_time."""
    problem = small_problem(3, regions=6, uavs=3, unscannable=0.4)
    bad = _bad_scan(np.array(problem.scan_time), problem.can_scan)[case]
    with pytest.raises(ValueError, match=f"scan_time.*{message}|{message}.*scan_time"):
        problem.replace(scan_time=bad)


@pytest.mark.parametrize("value, message", [
    (np.nan, "finite"), (np.inf, "finite"), (-0.5, ">= 0"), (None, "shape"),
])
def test_bad_flight_time_is_rejected(value, message):
    """A flight-time table with NaN, inf or negative entries, or of the wrong shape, is refused naming
    flight_time."""
    problem = small_problem(3, regions=4, uavs=2)
    flight = np.array(problem.flight_time)
    if value is None:
        flight = flight[:, :, 1:]
    else:
        flight[1, 2, 3] = value
    with pytest.raises(ValueError, match=f"flight_time.*{message}"):
        problem.replace(flight_time=flight)


def test_unknown_objective_is_rejected():
    """The objective is 'scanned' or 'landed'; anything else is a ValueError listing both."""
    with pytest.raises(ValueError, match="scanned, landed"):
        small_problem(0, regions=3, uavs=2).replace(objective="returned")
