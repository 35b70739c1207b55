"""Independent searches at once: one in this process, the others in forked processes, each with its own random
generator and the same deadline (a portfolio, as parallel solvers run one on every core).

The searches are pure computation on an immutable problem, so a forked process inherits the problem's tables
(shared, never copied or pickled) and sends back only its result. Forking is safe only while this process runs
one Python thread, and needs ``fork``: otherwise (and for one search) only this process's search runs. An
interrupt is this process's to handle: the forks ignore it and are killed when it arrives.
"""

from __future__ import annotations

import gc
import logging
import multiprocessing
import os
import signal
import sys
import threading
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np

from planner.stop import Deadline, clock

log = logging.getLogger(__name__)

#: most searches run at once
MAX_WORKERS = 64


def can_fork() -> bool:
    """Whether searches may run in forked processes here: ``fork`` exists, this process runs one thread and is
    not itself a daemonic worker (which may not start processes)."""
    return (threading.active_count() == 1 and "fork" in multiprocessing.get_all_start_methods()
            and not multiprocessing.current_process().daemon)


def run_searches(search: Callable[[np.random.Generator], Any], rng: np.random.Generator, workers: int,
                 deadline: Deadline, grace: float, *, enough: Callable[[Any], bool] | None = None) -> list:
    """``[search(rng), search(r_1), ..., search(r_k)]``: ``search`` with ``rng`` here and with the ``k = workers -
    1`` generators spawned from it (which leaves ``rng``'s own draws unchanged) in forked processes.

    A fork's result that has not arrived ``grace`` s after ``deadline`` is None, and so is one whose fork died
    without it or ran out of memory; once this process's result is ``enough`` (say, proved optimal) none is waited
    for. Every fork is killed before this returns. One fork's exception is raised here as a ``RuntimeError`` with its
    traceback (a bug, as it would be here). With :func:`can_fork` false, or where the system refuses a fork, fewer
    results come back (only this process's, at the least)."""
    if workers < 2 or not can_fork():
        return [search(rng)]
    context = multiprocessing.get_context("fork")
    forks = []
    try:
        # a Ctrl-C or SIGTERM before a fork set its own handlers would run the parent's there: held back while
        # forking (and raised here right after, with the forks started already killed by the finally below)
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        frozen = gc.get_freeze_count() > 0  # the caller's own freeze is left as it was
        gc.freeze()  # the objects so far stay out of the forks' collections, which would copy every page they touch
        try:
            for child_rng in rng.spawn(workers - 1):
                try:
                    receive, send = context.Pipe(duplex=False)
                except OSError as exc:  # no file descriptors left: the searches started go on
                    log.warning("a search was not forked (%s): %d of %d run", exc, len(forks) + 1, workers)
                    break
                process = context.Process(target=_forked, args=(search, child_rng, send, os.getpid()), daemon=True)
                try:
                    process.start()
                except OSError as exc:  # no more processes or memory for one: the searches started go on
                    log.warning("a search was not forked (%s): %d of %d run", exc, len(forks) + 1, workers)
                    receive.close()
                    send.close()
                    break
                send.close()
                forks.append((process, receive))
        finally:
            if not frozen:
                gc.unfreeze()
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
        results = [search(rng)]
        if enough is not None and enough(results[0]):
            return results + [None] * len(forks)
        until = clock() + max(0.0, deadline.remaining() or 0.0) + grace  # one cut-off for every fork
        for process, receive in forks:
            results.append(_received(process, receive, max(0.0, until - clock())))
        return results
    finally:
        _kill(forks)


def _received(process, receive, wait: float):
    """A fork's result, or None if it is not there within ``wait`` s, or the fork died or ran out of memory."""
    try:
        if not receive.poll(wait):
            return None
        outcome, value = receive.recv()
    except EOFError:  # it ended without a word: killed from outside (out of memory)
        log.warning("a forked search ended without its result (exit code %s)", process.exitcode)
        return None
    if outcome == "memory":
        log.warning("a forked search ran out of memory")
        return None
    if outcome == "error":
        raise RuntimeError(f"a forked search failed:\n{value}")
    return value


def _forked(search: Callable[[np.random.Generator], Any], rng: np.random.Generator, send, parent: int) -> None:
    """A fork's work: ``search(rng)``, its result (or its exception's traceback) sent back. It dies with the
    parent (``parent``, its pid; gone already if it died before this fork asked), ignores a Ctrl-C (the parent's to
    handle) and ends at once on SIGTERM."""
    die_with_parent()
    if os.getppid() != parent:
        os._exit(0)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})  # no longer held back
    try:
        outcome = ("done", search(rng))
    except MemoryError:
        outcome = ("memory", None)
    except Exception:  # noqa: BLE001  (sent to the parent, which raises it)
        outcome = ("error", traceback.format_exc())
    try:
        send.send(outcome)
    except OSError:  # the parent stopped waiting (a broken pipe)
        pass
    except Exception:  # noqa: BLE001  (a result that cannot be pickled: a bug, sent as one)
        send.send(("error", traceback.format_exc()))


def die_with_parent() -> None:  # pragma: no cover (runs in a child)
    """In a child process: on Linux ask for SIGKILL when the parent dies (``PR_SET_PDEATHSIG``), so that no
    search (or solver) outlives the process that wanted it."""
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def _kill(forks: list) -> None:
    """End every fork (they hold nothing but their search: killing one loses no state)."""
    for process, receive in forks:
        if process.is_alive():
            process.kill()
        process.join()
        receive.close()
