"""Work split over this machine's cores: ``[function(x) for x in items]`` in a pool of forked processes.

The stages' heavy, independent work (the exact sweep patterns of a thousand (UAV, region) pairs, about 0.1 s
each) is pure: the same inputs give the same outputs in any process, so the pool changes how long it takes and
nothing else. The pool forks the planning process (its cost tables are shared, not copied or pickled), which is
safe only while it runs one thread: with more (``fly``'s links, a viewer), or on a platform without ``fork``, or
for a few items, the work runs here, in order. Only Python's threads are seen: a native library's own (BLAS, a
MILP solver) are not, which is safe as long as the work forked runs numpy, scipy and shapely only.
"""

from __future__ import annotations

import contextlib
import mmap
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from mission.errors import MissionError

#: fewer items than this run here: a pool's start (tens of ms) would cost more than it saves
MIN_ITEMS = 16
#: the environment variable that caps the worker processes (``1``: the work stays in the planning process)
WORKERS_ENV = "MISSION_WORKERS"
#: items per task handed to a worker at once, at most (small: an interrupt waits for at most one task)
MAX_CHUNK = 8
#: the pool's speed-up per core on long tasks (measured 0.78 on two cores: the exact patterns of 300 fields, 20 UAVs)
POOL_EFFICIENCY = 0.75

_function: Callable[[Any], Any] | None = None


def cores() -> int:
    """The worker processes to use: the CPU cores this process may run on (those it is pinned to, at most its
    cgroup's CPU quota: a container's ``--cpus``, cgroup v2 ``cpu.max``), at most :data:`WORKERS_ENV` when set."""
    count = _cpus()
    value = os.environ.get(WORKERS_ENV)
    if value is None:
        return count
    try:
        asked = int(value)
    except ValueError:
        asked = 0
    if asked < 1:
        raise MissionError(f"{WORKERS_ENV}={value!r}: expected a whole number of worker processes, at least 1 "
                           "(1: none, all work in this process)")
    return min(count, asked)


def _cpus() -> int:
    """The CPU cores this process may run on."""
    try:
        count = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        count = os.cpu_count() or 1
    try:
        quota, period = Path("/sys/fs/cgroup/cpu.max").read_text().split()[:2]
        if quota != "max":
            count = min(count, max(1, int(float(quota) / float(period))))
    except (OSError, ValueError):  # no cgroup v2 quota to read: the pinned cores
        pass
    return count


def pool_speedup(tasks: int) -> float:
    """How many times faster than one by one :func:`parallel_map` is expected to end ``tasks`` long tasks, over
    at most as many workers as there are tasks (:data:`POOL_EFFICIENCY`)."""
    return max(1.0, POOL_EFFICIENCY * min(cores(), tasks))


def parallel_map(function: Callable[[Any], Any], items: Iterable, *, min_items: int | None = None,
                 chunk: int | None = None) -> list:
    """``[function(x) for x in items]``, in order; over a pool of forked workers (one per core) when there are
    at least ``min_items`` items (default :data:`MIN_ITEMS`), more than one core, ``fork`` and a single running
    Python thread. Items go out ``chunk`` at a time (default: a quarter of a worker's share, at most
    :data:`MAX_CHUNK`; 1 for long tasks, whose last chunk would keep one worker busy alone). An exception in
    ``function`` is raised here, as it would be in the loop."""
    items = list(items)
    with worker_pool(function, len(items), min_items=min_items) as map_items:
        return map_items(items, chunk=chunk)


@contextlib.contextmanager
def worker_pool(function: Callable[[Any], Any], count: int, *,
                min_items: int | None = None) -> Iterator[Callable[..., list]]:
    """``map_items(items, chunk=None)``, :func:`parallel_map` of ``function`` for several batches of ``count``
    items in all, over workers forked once for all of them (a fork of a planning process of a thousand fields costs
    tens of ms; a plan's exact timing goes in batches, between which it chooses what the next computes); in this
    process, in order, where :func:`parallel_map` of ``count`` items would run here."""
    min_items = MIN_ITEMS if min_items is None else min_items
    workers = min(cores(), count)
    if (count < min_items or workers < 2 or threading.active_count() > 1
            or "fork" not in multiprocessing.get_all_start_methods()):
        yield lambda items, chunk=None: [function(x) for x in items]
        return
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"), initializer=_start,
                             initargs=(function,)) as pool:

        def map_items(items: Iterable, chunk: int | None = None) -> list:
            items = list(items)
            chunk = chunk or max(1, min(MAX_CHUNK, len(items) // (4 * workers)))
            # the workers are forked as the first task goes out: a Ctrl-C then would land in the fork's own
            # handlers, which print it and go on; held back, it is raised right after
            held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            try:
                results = pool.map(_call, items, chunksize=chunk)
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
            try:
                return list(results)
            except BaseException:  # an interrupt, a task's error: the queued tasks are dropped, the running ones end
                pool.shutdown(wait=True, cancel_futures=True)
                raise

        yield map_items


def shared_array(shape: tuple[int, ...]) -> np.ndarray:
    """A new float array of ``shape``, zeros, in memory shared with the workers that :func:`parallel_map` and
    :func:`worker_pool` fork after it is made (not those forked before): what a worker writes into it is seen here,
    so a task can hand back a large result without pickling it (a thousand fields' cost matrix is 8 MB)."""
    size = int(np.prod(shape)) * np.dtype(float).itemsize
    buffer = mmap.mmap(-1, max(size, 1))  # anonymous, MAP_SHARED: zeros, kept across a fork
    return np.ndarray(shape, dtype=float, buffer=buffer)  # the mmap its base: no other array over it


def is_shared(array: np.ndarray) -> bool:
    """Whether ``array`` is a :func:`shared_array` (or another array over an mmap of its own)."""
    return isinstance(array.base, mmap.mmap)


def _start(function: Callable[[Any], Any]) -> None:
    """A worker's start: the function to call (inherited through the fork, never pickled); an interrupt is the
    parent's to handle (it stops handing out work, and a worker ends its task)."""
    global _function
    _function = function
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # ignored now, no longer held back


def _call(item):
    """A worker's task: the inherited function on one item."""
    return _function(item)
