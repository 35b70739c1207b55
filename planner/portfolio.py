"""Independent searches at once: one in this process, the others in forked processes, each with its own random
generator and the same deadline (a portfolio, as parallel solvers run one on every core).

The searches are pure computation on an immutable problem, so a forked process inherits the problem's tables
(shared, never copied or pickled) and sends back only its result. Forking is safe only while this process runs
one Python thread, and needs ``fork``: otherwise (and for one search) only this process's search runs. An
interrupt is this process's to handle: the forks ignore it and are killed when it arrives.
"""

from __future__ import annotations

import logging
import multiprocessing
import signal
import threading
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np

from planner.stop import Deadline

log = logging.getLogger(__name__)

#: most searches run at once
MAX_WORKERS = 64


def can_fork() -> bool:
    """Whether searches may run in forked processes here (``fork`` exists and this process runs one thread)."""
    return threading.active_count() == 1 and "fork" in multiprocessing.get_all_start_methods()


def run_searches(search: Callable[[np.random.Generator], Any], rng: np.random.Generator, workers: int,
                 deadline: Deadline, grace: float) -> list:
    """``[search(rng), search(r_1), ..., search(r_k)]``: ``search`` with ``rng`` here and with the ``k = workers -
    1`` generators spawned from it (which leaves ``rng``'s own draws unchanged) in forked processes.

    A fork's result that has not arrived ``grace`` s after ``deadline`` is None (the fork is killed); one fork's
    exception is raised here as a ``RuntimeError`` with its traceback (a bug, as it would be here). With
    :func:`can_fork` false the list holds only this process's result."""
    if workers < 2 or not can_fork():
        return [search(rng)]
    context = multiprocessing.get_context("fork")
    forks = []
    # a Ctrl-C before a fork ignores it would raise there: held back while forking, the forks start ignoring it
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        for child_rng in rng.spawn(workers - 1):
            receive, send = context.Pipe(duplex=False)
            process = context.Process(target=_forked, args=(search, child_rng, send), daemon=True)
            process.start()
            send.close()
            forks.append((process, receive))
    except BaseException:
        _kill(forks)
        raise
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
    try:
        results = [search(rng)]
        for process, receive in forks:
            wait = max(0.0, (deadline.remaining() or 0.0) + grace)
            try:
                outcome = receive.recv() if receive.poll(wait) else ("late", None)
            except EOFError:  # it ended without a word: killed from outside (out of memory)
                log.warning("a forked search ended without its result (exit code %s)", process.exitcode)
                outcome = ("lost", None)
            if outcome[0] == "error":
                raise RuntimeError(f"a forked search failed:\n{outcome[1]}")
            results.append(outcome[1])
        return results
    finally:
        _kill(forks)


def _forked(search: Callable[[np.random.Generator], Any], rng: np.random.Generator, send) -> None:
    """A fork's work: ``search(rng)``, its result (or its exception's traceback) sent back."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # ignored now, no longer held back
    try:
        outcome = ("done", search(rng))
    except BaseException:  # noqa: BLE001  (sent to the parent, which raises it)
        outcome = ("error", traceback.format_exc())
    try:
        send.send(outcome)
    except (BrokenPipeError, OSError):  # the parent stopped waiting
        pass


def _kill(forks: list) -> None:
    """End every fork (they hold nothing but their search: killing one loses no state)."""
    for process, receive in forks:
        if process.is_alive():
            process.kill()
        process.join()
        receive.close()
