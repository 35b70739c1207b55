"""The pool that splits the stages' work over the cores (mission.stages.workers): the results of the loop, in
order, computed in other processes, and the loop's errors."""

import os

import pytest

from mission.errors import ScenarioError
from mission.stages.workers import cores, parallel_map


def _square_and_pid(x):
    return x * x, os.getpid()


def test_the_pool_gives_the_loops_results_in_order_from_worker_processes():
    """60 items give the loop's results in the loop's order; with two cores or more they were computed in
    forked workers, not in this process (on one core, here)."""
    out = parallel_map(_square_and_pid, range(60), min_items=1)
    assert [value for value, _ in out] == [x * x for x in range(60)]
    pids = {pid for _, pid in out}
    if cores() >= 2:
        assert os.getpid() not in pids
    else:
        assert pids == {os.getpid()}


def test_few_items_run_in_this_process():
    """Below ``min_items`` no pool is started: every item is computed here."""
    out = parallel_map(_square_and_pid, range(5), min_items=6)
    assert out == [(x * x, os.getpid()) for x in range(5)]


def _refuse_seven(x):
    if x == 7:
        raise ScenarioError("farm.yaml", "regions[7]", "no sweep line fits")
    return x


def test_an_error_in_a_worker_is_raised_as_the_loop_would_raise_it():
    """A user-facing error raised in a worker reaches the caller with its type, file, field and message (the
    command line's one line and exit 2), not as a pool failure."""
    with pytest.raises(ScenarioError) as caught:
        parallel_map(_refuse_seven, range(40), min_items=1)
    assert (caught.value.path, caught.value.field, str(caught.value)) == \
        ("farm.yaml", "regions[7]", "farm.yaml: regions[7]: no sweep line fits")
