"""The planner's flight-time table ``[n, m + 1, m + 1]`` as the flight costs build it: one UAV's rows from its arc
matrix, exact arcs set over them, and a table a dropped problem gives up reused (at a thousand fields x 50 UAVs it
is 400 MB)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from mission.stages.workers import is_shared
from planner import Problem


def problem_rows(out: np.ndarray, arcs: np.ndarray, fastest: np.ndarray) -> None:
    """One UAV's flight times of the planner's problem into ``out`` ``[m + 1, m + 1]``: its ``arcs`` (pattern of
    the target included) less the target's fastest pattern ``fastest`` ``[m]``, at least 0 (a transit's two corner
    blends never exceed it; guards rounding), 0 from a node to itself."""
    out[:, 0] = arcs[:, 0]
    np.subtract(arcs[:, 1:], fastest[None, :], out=out[:, 1:])
    np.maximum(out, 0.0, out=out)
    np.fill_diagonal(out, 0.0)


def donated(problem: Problem | None, shape: tuple[int, ...]) -> np.ndarray | None:
    """``problem``'s flight table made writable again, to be overwritten by the next problem's (a thousand fields'
    is 400 MB: a new one, written once, took 0.05-1.5 s on a virtual machine whose memory was fresh), or None if
    there is no such table to reuse. The caller gives ``problem`` up: it must not be read again, as its table
    changes under it."""
    if problem is None:
        return None
    flight = problem.flight_time
    if flight.shape != shape or flight.dtype != float or not (flight.flags.owndata or is_shared(flight)):
        return None
    try:
        flight.setflags(write=True)
    except ValueError:  # memory that cannot be written (a read-only mapping)
        return None
    return flight


def override(flight: np.ndarray, scan: np.ndarray, overrides: Mapping[tuple[int, int, int], float]) -> None:
    """Set ``overrides`` (``(uav, j, k)`` nodes to exact arc costs, the pattern of ``k`` included) in ``flight``
    ``[n, m + 1, m + 1]``, less the target's scan time ``scan`` ``[n, m]``, at least 0 (as :func:`problem_rows`)."""
    for (i, j, k), value in overrides.items():
        flight[i, j, k] = value - scan[i, k - 1] if k else value
    i, j, k = np.array(list(overrides), dtype=int).reshape(-1, 3).T
    flight[i, j, k] = np.maximum(flight[i, j, k], 0.0)
