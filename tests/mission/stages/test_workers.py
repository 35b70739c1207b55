"""The pool that splits the stages' work over the cores (mission.stages.workers): the results of the loop, in
order, computed in other processes, and the loop's errors."""

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mission.stages.workers import parallel_map

ROOT = Path(__file__).resolve().parents[3]


def _in_a_fresh_process(script: str):
    """What ``script`` prints (JSON), run by a new interpreter with two workers allowed: one thread, as ``plan``
    runs (a test suite's worker may have others, which keep the work in its process)."""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": str(ROOT), "MISSION_WORKERS": "2"})
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def _square_and_pid(x):
    return x * x, os.getpid()


@pytest.mark.parametrize("chunk", ["", ", chunk=1"])
def test_the_pool_gives_the_loops_results_in_order_from_worker_processes(chunk):
    """In a fresh process (one thread, as ``plan`` runs), 60 items give the loop's results in the loop's order;
    with two cores or more they were computed in forked workers, not in that process (on one core, there); the
    same handed out one at a time (``chunk=1``, how the UAVs' cost matrices go out)."""
    script = ("import os, json\n"
              "from mission.stages.workers import cores, parallel_map\n"
              "def f(x):\n    return x * x, os.getpid()\n"
              f"print(json.dumps([os.getpid(), cores(), parallel_map(f, range(60), min_items=1{chunk})]))\n")
    parent, count, out = _in_a_fresh_process(script)
    assert [value for value, _ in out] == [x * x for x in range(60)]
    pids = {pid for _, pid in out}
    if count >= 2:
        assert parent not in pids
    else:
        assert pids == {parent}


def test_with_another_thread_running_the_work_stays_in_this_process(monkeypatch):
    """While another Python thread runs (as in ``fly``), forking would be unsafe: every item is computed here,
    with workers allowed."""
    monkeypatch.setenv("MISSION_WORKERS", "2")
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        out = parallel_map(_square_and_pid, range(40), min_items=1)
    finally:
        stop.set()
        thread.join()
    assert out == [(x * x, os.getpid()) for x in range(40)]


def test_few_items_run_in_this_process(monkeypatch):
    """Below ``min_items`` no pool is started, workers or not: every item is computed here."""
    monkeypatch.setenv("MISSION_WORKERS", "2")
    out = parallel_map(_square_and_pid, range(5), min_items=6)
    assert out == [(x * x, os.getpid()) for x in range(5)]


def test_an_error_in_a_worker_is_raised_as_the_loop_would_raise_it():
    """In a fresh process (so the pool runs), a user-facing error raised in a worker reaches the caller with its
    type, file, field and message (the command line's one line and exit 2), not as a pool failure."""
    script = ("import json\n"
              "from mission.errors import ScenarioError\n"
              "from mission.stages.workers import parallel_map\n"
              "def f(x):\n"
              "    if x == 7:\n"
              "        raise ScenarioError('farm.yaml', 'regions[7]', 'no sweep line fits')\n"
              "    return x\n"
              "try:\n    parallel_map(f, range(40), min_items=1)\n"
              "except ScenarioError as e:\n    print(json.dumps([type(e).__name__, e.path, e.field, str(e)]))\n")
    assert _in_a_fresh_process(script) == ["ScenarioError", "farm.yaml", "regions[7]",
                                      "farm.yaml: regions[7]: no sweep line fits"]


def test_mission_workers_caps_the_pool_and_a_bad_value_is_one_line(monkeypatch):
    """``MISSION_WORKERS`` caps the worker processes (1: the work stays in this process); a value that is not a
    whole number of at least 1 is a user error naming the variable."""
    from mission.errors import MissionError
    from mission.stages.workers import _cpus, cores

    monkeypatch.setenv("MISSION_WORKERS", "1")
    assert cores() == 1
    assert parallel_map(_square_and_pid, range(40), min_items=1) == [(x * x, os.getpid()) for x in range(40)]
    monkeypatch.setenv("MISSION_WORKERS", "64")
    assert cores() == _cpus()
    for bad in ("0", "two", ""):
        monkeypatch.setenv("MISSION_WORKERS", bad)
        try:
            cores()
        except MissionError as error:
            assert str(error).startswith(f"MISSION_WORKERS={bad!r}: expected a whole number")
        else:
            raise AssertionError(f"MISSION_WORKERS={bad!r} accepted")


def test_what_a_worker_writes_into_a_shared_array_is_seen_by_the_process_that_made_it():
    """``shared_array`` (how a UAV's 8 MB cost matrix comes back from a worker without being pickled): zeros at
    first; in a fresh process, 40 tasks in forked workers each write their row, and the parent reads every row
    back as written, though the tasks return nothing (an ordinary array would keep the parent's zeros: a fork's
    writes are its own)."""
    script = ("import os, json\n"
              "from mission.stages.workers import cores, parallel_map, shared_array\n"
              "table = shared_array((40, 3))\n"
              "zeros = bool((table == 0).all())\n"
              "def f(row):\n    table[row] = (row, os.getpid(), 1.5)\n"
              "parallel_map(f, range(40), min_items=1, chunk=1)\n"
              "print(json.dumps([os.getpid(), cores(), zeros, table.tolist()]))\n")
    parent, count, zeros, table = _in_a_fresh_process(script)
    assert zeros
    assert [row[0] for row in table] == list(range(40)) and all(row[2] == 1.5 for row in table)
    if count >= 2:
        assert parent not in {row[1] for row in table}


def test_a_worker_pool_maps_several_batches_on_the_workers_it_forked_once():
    """``worker_pool`` (how a plan's exact timing goes in batches without forking a 1.5 GB process for each): in a
    fresh process, three batches give the loop's results in order, all computed by the same workers (forked once:
    with two cores or more, the same process ids in every batch, none of them this process's)."""
    script = ("import os, json\n"
              "from mission.stages.workers import cores, worker_pool\n"
              "def f(x):\n    return x * x, os.getpid()\n"
              "with worker_pool(f, 90) as map_items:\n"
              "    out = [map_items(range(lo, lo + 30)) for lo in (0, 30, 60)]\n"
              "print(json.dumps([os.getpid(), cores(), out]))\n")
    parent, count, out = _in_a_fresh_process(script)
    assert [value for batch in out for value, _ in batch] == [x * x for x in range(90)]
    pids = [{pid for _, pid in batch} for batch in out]
    if count >= 2:
        assert parent not in set().union(*pids) and len(set().union(*pids)) <= count
    else:
        assert set().union(*pids) == {parent}
