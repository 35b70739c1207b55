"""Split: cut a giant tour into one route per UAV, the best min-max way (the population search's decoder).

A giant tour is an order of all ``m`` regions. :func:`split` gives UAV 0 its first segment, UAV 1 the next one
and so on (any of them may be empty) and picks the cut points that make the largest finish time least, then,
among those, the sum of finish times least, by a dynamic programme over ``(UAV, cut point)`` in ``O(n m^2)``
time and ``O(m^2)`` memory (one UAV's segment times at a time). A segment holding a region its UAV cannot scan
(``scan_time`` inf) is never used; when no split avoids all of them, those regions are left out for the caller
to reinsert (:func:`split_with_leftovers`).
"""

from __future__ import annotations

import numpy as np

from planner.problem import Problem

#: scan time standing in for an inf one when no split avoids it, s (the regions it marks are left out)
PENALTY = 1e12


def segment_times(problem: Problem, uav: int, tour: np.ndarray, scan: np.ndarray | None = None) -> np.ndarray:
    """``[m + 1, m + 1]`` finish time of ``uav`` flying ``tour[a:b]`` at ``[a, b]``, s (0 if ``a == b``, inf if
    ``a > b`` or the segment holds a region ``uav`` cannot scan); ``scan`` overrides ``problem.scan_time[uav]``."""
    m = tour.size
    nodes = tour + 1
    flight = problem.flight_time[uav]
    scan = problem.scan_time[uav] if scan is None else scan
    cost = scan[tour]
    bad = np.concatenate(([0], np.cumsum(~np.isfinite(cost))))
    scanned = np.concatenate(([0.0], np.cumsum(np.where(np.isfinite(cost), cost, 0.0))))
    arcs = np.concatenate(([0.0], np.cumsum(flight[nodes[:-1], nodes[1:]])))  # arcs[j]: tour[0] .. tour[j]
    a, b = np.arange(m + 1)[:, None], np.arange(m + 1)[None, :]
    first = flight[0, nodes][np.minimum(a, m - 1)]
    last = np.maximum(b - 1, 0)
    times = first + arcs[last] - arcs[np.minimum(a, m - 1)] + scanned[b] - scanned[a]
    if problem.landed:
        times = times + flight[nodes[last], 0]
    times = np.where(bad[b] - bad[a] > 0, np.inf, times)
    times = np.where(b > a, times, np.where(b == a, 0.0, np.inf))
    return times


def _best_cuts(tables: list[np.ndarray]) -> tuple[float, list[int]]:
    """Least makespan over the cut points of the ``[m + 1, m + 1]`` segment ``tables`` (one per UAV, in order),
    then least sum among the splits reaching it; returns ``(makespan, cuts)`` with ``cuts`` the ``n + 1`` cut
    indices (``0 .. m``), or ``(inf, [])``."""
    n, size = len(tables), tables[0].shape[0]
    level = np.full(size, np.inf)
    level[0] = 0.0
    for table in tables:
        level = np.maximum(level[:, None], table).min(axis=0)
    makespan = float(level[-1])
    if not np.isfinite(makespan):
        return makespan, []
    limit = makespan * (1 + 1e-12) + 1e-12
    total = np.full(size, np.inf)
    total[0] = 0.0
    back = np.zeros((n, size), dtype=np.intp)
    for i, table in enumerate(tables):
        candidates = total[:, None] + np.where(table <= limit, table, np.inf)
        back[i] = np.argmin(candidates, axis=0)
        total = candidates[back[i], np.arange(size)]
    cuts = [size - 1]
    for i in range(n - 1, -1, -1):
        cuts.append(int(back[i, cuts[-1]]))
    return makespan, cuts[::-1]


def split(problem: Problem, tour) -> tuple[list[list[int]], float]:
    """The min-max (then min-sum) split of ``tour`` (``[m]`` region indices) into routes for UAVs ``0 .. n-1``
    in that order and its makespan, s; ``([], inf)`` when every split gives some UAV a region it cannot scan."""
    tour = np.asarray(tour, dtype=np.intp)
    makespan, cuts = _best_cuts([segment_times(problem, i, tour) for i in range(problem.num_uavs)])
    if not cuts:
        return [], makespan
    return [tour[cuts[i]:cuts[i + 1]].tolist() for i in range(problem.num_uavs)], makespan


def split_with_leftovers(problem: Problem, tour) -> tuple[list[list[int]], list[int]]:
    """:func:`split`, or when it finds no split, the split with every inf scan time replaced by
    :data:`PENALTY` with the regions so priced taken out; returns ``(routes, regions left out)``."""
    routes, makespan = split(problem, tour)
    if np.isfinite(makespan):
        return routes, []
    tour = np.asarray(tour, dtype=np.intp)
    scan = np.where(np.isfinite(problem.scan_time), problem.scan_time, PENALTY)
    _, cuts = _best_cuts([segment_times(problem, i, tour, scan[i]) for i in range(problem.num_uavs)])
    routes = [tour[cuts[i]:cuts[i + 1]].tolist() for i in range(problem.num_uavs)]
    can = problem.can_scan
    left = [k for i, route in enumerate(routes) for k in route if not can[i, k]]
    return [[k for k in route if can[i, k]] for i, route in enumerate(routes)], left
