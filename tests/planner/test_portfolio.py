"""Independent searches at once (planner.portfolio) and ``best``'s ``workers``: one search here, the others forked."""

import json
import os
import pickle
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
import pytest

from planner import solve
from planner.instances import InstanceSpec, random_instance
from planner.plan import Solution
from planner.portfolio import can_fork, run_searches
from planner.stop import Deadline

ROOT = Path(__file__).resolve().parents[2]


def _in_a_fresh_process(script: str):
    """What ``script`` prints last (JSON), run by a new interpreter: one thread, as ``plan`` runs (a test suite's
    worker may have others, which keep every search in its process)."""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.splitlines()[-1]), run.stderr


_DRAWS = ("import json, os, time\n"
          "import numpy as np\n"
          "from planner.portfolio import run_searches\n"
          "from planner.stop import Deadline\n"
          "def search(rng):\n"
          "    return os.getpid(), float(rng.random())\n")


def test_the_searches_run_in_forks_with_spawned_generators_and_this_ones_draws_unchanged():
    """Three searches: the first runs in this process on the run's generator, drawing what it would draw alone;
    the other two in two other processes, each on its own generator spawned from the run's, as ``spawn`` gives."""
    script = _DRAWS + ("rng = np.random.default_rng(7)\n"
                       "out = run_searches(search, rng, 3, Deadline(30), grace=1.0)\n"
                       "spawned = [float(r.random()) for r in np.random.default_rng(7).spawn(2)]\n"
                       "print(json.dumps([os.getpid(), out, float(np.random.default_rng(7).random()), spawned]))\n")
    (parent, out, alone, spawned), _ = _in_a_fresh_process(script)
    pids = [pid for pid, _ in out]
    assert pids[0] == parent and len(set(pids)) == 3
    assert [draw for _, draw in out] == [alone, *spawned]


def test_forks_late_past_the_deadline_and_its_grace_give_none_and_are_waited_for_once_not_each():
    """Three forks whose searches outlast the deadline are dropped (None) and killed: the call returns within the
    deadline plus one grace (not a grace per fork), and no fork is left running."""
    script = _DRAWS + ("import multiprocessing\n"
                       "def slow(rng):\n"
                       "    if os.getpid() != parent:\n"
                       "        time.sleep(60)\n"
                       "    return search(rng)\n"
                       "parent = os.getpid()\n"
                       "start = time.perf_counter()\n"
                       "out = run_searches(slow, np.random.default_rng(0), 4, Deadline(0.5), grace=0.5)\n"
                       "print(json.dumps([out[1:], time.perf_counter() - start, "
                       "len(multiprocessing.active_children())]))\n")
    (late, seconds, alive), _ = _in_a_fresh_process(script)
    assert late == [None, None, None]
    assert seconds < 0.5 + 0.5 + 0.8  # a grace per late fork: 0.5 + 3 x 0.5 = 2 s
    assert alive == 0


def test_once_this_processs_result_is_enough_no_fork_is_waited_for():
    """This process's search proving its plan (``enough``) returns at once: a fork still searching is not waited
    for (None) and is killed."""
    script = _DRAWS + ("import multiprocessing\n"
                       "parent = os.getpid()\n"
                       "def slow(rng):\n"
                       "    if os.getpid() != parent:\n"
                       "        time.sleep(60)\n"
                       "    return 'proved'\n"
                       "start = time.perf_counter()\n"
                       "out = run_searches(slow, np.random.default_rng(0), 2, Deadline(30), grace=1.0,\n"
                       "                   enough=lambda r: r == 'proved')\n"
                       "alive = len(multiprocessing.active_children())\n"
                       "print(json.dumps([out, time.perf_counter() - start, alive]))\n")
    (out, seconds, alive), _ = _in_a_fresh_process(script)
    assert out == ["proved", None] and seconds < 5 and alive == 0


def test_a_fork_that_dies_or_runs_out_of_memory_gives_none_with_a_warning():
    """A fork killed without sending its result (here it exits at once) and one whose search raises MemoryError give
    None, each with a warning; this process's result stands."""
    script = _DRAWS + ("import logging\n"
                       "logging.basicConfig(level=logging.WARNING)\n"
                       "parent = os.getpid()\n"
                       "def failing(rng):\n"
                       "    if os.getpid() != parent:\n"
                       "        if failing.kind == 'exit':\n"
                       "            os._exit(3)\n"
                       "        raise MemoryError\n"
                       "    return 'here'\n"
                       "failing.kind = 'exit'\n"
                       "first = run_searches(failing, np.random.default_rng(0), 2, Deadline(30), grace=1.0)\n"
                       "failing.kind = 'memory'\n"
                       "second = run_searches(failing, np.random.default_rng(0), 2, Deadline(30), grace=1.0)\n"
                       "print(json.dumps([first, second]))\n")
    (first, second), stderr = _in_a_fresh_process(script)
    assert first == ["here", None] and second == ["here", None]
    assert "ended without its result" in stderr and "ran out of memory" in stderr


def test_a_fork_the_system_refuses_leaves_the_searches_already_started():
    """Where the system refuses the second of three forks (no more processes), the first fork's search and this
    process's go on: two results, and a warning says so."""
    script = _DRAWS + ("import logging, multiprocessing.context as context\n"
                       "logging.basicConfig(level=logging.WARNING)\n"
                       "real, calls = context.ForkProcess.start, []\n"
                       "def start(self):\n"
                       "    calls.append(1)\n"
                       "    if len(calls) == 2:\n"
                       "        raise BlockingIOError(11, 'Resource temporarily unavailable')\n"
                       "    return real(self)\n"
                       "context.ForkProcess.start = start\n"
                       "out = run_searches(search, np.random.default_rng(0), 3, Deadline(30), grace=1.0)\n"
                       "print(json.dumps([os.getpid(), out]))\n")
    (parent, out), stderr = _in_a_fresh_process(script)
    assert len(out) == 2 and out[0][0] == parent and out[1][0] != parent
    assert "2 of 3 run" in stderr


def test_the_portfolio_keeps_the_lowest_makespan_and_merges_the_anytime_curves():
    """Of three searches (one late: None) the plan of lowest makespan is kept, ties to the first; the curve is the
    best any of them held at each moment (their points in time order, kept where they lower it); the extras name
    the searches, the winner and each one's makespan."""
    from planner.search.local_search import _best_of

    def found(makespan, curve):
        return Solution(routes=((0,),), objective=makespan, status="feasible",
                        extras={"best": {"iterations": 5, "anytime": curve}})

    a = found(90.0, [[0.1, 120.0], [0.5, 100.0], [1.5, 90.0]])
    b = found(85.0, [[0.2, 110.0], [0.7, 95.0], [1.9, 85.0]])
    merged = _best_of([a, None, b])
    assert merged.objective == 85.0 and merged.extras["best"]["winner"] == 2
    assert merged.extras["best"]["anytime"] == [[0.1, 120.0], [0.2, 110.0], [0.5, 100.0], [0.7, 95.0], [1.5, 90.0],
                                                [1.9, 85.0]]
    assert merged.extras["best"]["workers"] == 3
    assert merged.extras["best"]["worker_makespans_s"] == [90.0, None, 85.0]
    assert _best_of([found(85.0, [[0.3, 85.0]]), b]).extras["best"]["winner"] == 0


def test_a_forks_exception_is_raised_here_with_its_traceback():
    """A search that fails in a fork is a bug as it would be here: a RuntimeError naming the fork's exception."""
    script = _DRAWS + ("parent = os.getpid()\n"
                       "def broken(rng):\n"
                       "    if os.getpid() != parent:\n"
                       "        raise ZeroDivisionError('in the fork')\n"
                       "    return 1\n"
                       "try:\n"
                       "    run_searches(broken, np.random.default_rng(0), 2, Deadline(30), grace=1.0)\n"
                       "except RuntimeError as exc:\n"
                       "    print(json.dumps(str(exc)))\n")
    message, _ = _in_a_fresh_process(script)
    assert "forked search failed" in message and "ZeroDivisionError: in the fork" in message


def test_with_another_thread_running_only_this_process_searches():
    """While another Python thread runs (as in ``fly``), forking is unsafe: one search, here, on the run's
    generator."""
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        assert not can_fork()
        out = run_searches(lambda rng: (os.getpid(), float(rng.random())), np.random.default_rng(3), 4,
                           Deadline(30), grace=1.0)
    finally:
        stop.set()
        thread.join()
    assert out == [(os.getpid(), float(np.random.default_rng(3).random()))]


def test_a_solution_pickles_with_its_extras():
    """A forked search sends its Solution back pickled: routes, objective, status and extras survive (a mapping
    proxy alone is not picklable)."""
    solution = Solution(routes=((0, 2), (1,)), objective=12.5, status="optimal", extras={"best": {"moves": 3}})
    back = pickle.loads(pickle.dumps(solution))
    assert back == solution and dict(back.extras) == {"best": {"moves": 3}}


def test_best_with_two_workers_keeps_the_better_of_two_searches_the_first_the_single_search():
    """In a fresh process, ``best`` with ``workers=2`` (a time limit, a cap of 20 perturbations) returns the
    lower of its two searches' makespans; the first search is the one ``workers=1`` runs (the same makespan), the
    second another; the merged anytime curve only falls and ends at the plan's makespan."""
    script = ("import json\n"
              "import numpy as np\n"
              "from planner import solve\n"
              "from planner.instances import InstanceSpec, random_instance\n"
              "problem = random_instance(InstanceSpec(regions=30, uavs=4), np.random.default_rng(5)).problem()\n"
              "args = dict(seed=1, time_limit=1e5)\n"
              "one = solve(problem, 'best', params={'iterations': 20}, **args)\n"
              "two = solve(problem, 'best', params={'iterations': 20, 'workers': 2}, **args)\n"
              "print(json.dumps([one.makespan, two.makespan, dict(two.extras['best'])]))\n")
    (one, two, info), _ = _in_a_fresh_process(script)
    assert info["workers"] == 2 and len(info["worker_makespans_s"]) == 2
    assert info["worker_makespans_s"][0] == pytest.approx(one, abs=1e-3)
    assert two == pytest.approx(min(info["worker_makespans_s"]), abs=1e-3)
    assert info["winner"] == int(np.argmin(info["worker_makespans_s"]))
    values = [value for _, value in info["anytime"]]
    assert values == sorted(values, reverse=True) and values[-1] == pytest.approx(two, abs=1e-3)


def test_best_without_a_time_limit_runs_one_search_whatever_its_workers():
    """Without a clock the run stays deterministic: ``workers`` changes nothing, the plan is ``workers=1``'s."""
    problem = random_instance(InstanceSpec(regions=25, uavs=3), np.random.default_rng(2)).problem()
    one = solve(problem, "best", seed=4, params={"default_iterations": 15})
    four = solve(problem, "best", seed=4, params={"default_iterations": 15, "workers": 4})
    assert four.routes == one.routes and "workers" not in four.extras["best"]


def test_a_forks_result_that_cannot_be_sent_back_is_a_bug_raised_here():
    """A search whose result cannot be pickled fails in its fork as a bug would: a RuntimeError here naming the
    pickling error, not a silently lost search."""
    script = _DRAWS + ("parent = os.getpid()\n"
                       "def unsendable(rng):\n"
                       "    return (lambda: 1) if os.getpid() != parent else 1\n"
                       "try:\n"
                       "    run_searches(unsendable, np.random.default_rng(0), 2, Deadline(30), grace=1.0)\n"
                       "except RuntimeError as exc:\n"
                       "    print(json.dumps(str(exc)))\n")
    message, _ = _in_a_fresh_process(script)
    assert "forked search failed" in message and "pickle" in message.lower()


def test_the_forks_die_with_the_planning_process():
    """A planning process killed outright (as by the OOM killer) while its forks search leaves none of them
    running: each is killed with it (``PR_SET_PDEATHSIG``), long before its 60 s search would end."""
    import time

    script = _DRAWS + ("import multiprocessing, sys\n"
                       "parent = os.getpid()\n"
                       "def slow(rng):\n"
                       "    if os.getpid() == parent:\n"
                       "        time.sleep(0.5)\n"
                       "        print(json.dumps([p.pid for p in multiprocessing.active_children()]), flush=True)\n"
                       "        os._exit(0)\n"
                       "    time.sleep(60)\n"
                       "run_searches(slow, np.random.default_rng(0), 3, Deadline(60), grace=1.0)\n")
    # the forks inherit the output: read from a file once the planning process ends, not from a pipe they hold
    with tempfile.TemporaryFile("w+") as out:
        process = subprocess.Popen([sys.executable, "-c", script], stdout=out, stderr=subprocess.DEVNULL,
                                   env={**os.environ, "PYTHONPATH": str(ROOT)})
        assert process.wait(timeout=60) == 0
        out.seek(0)
        forks = json.loads(out.read().splitlines()[-1])
    assert len(forks) == 2
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_running(pid) for pid in forks):
        time.sleep(0.1)
    assert not any(_running(pid) for pid in forks)


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in state
