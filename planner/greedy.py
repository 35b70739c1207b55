"""List scheduling, the constructive rule APPA's Algorithm 1 and the SDF baseline share."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner.evaluate import Routes
from planner.problem import Problem

ChooseRegion = Callable[[int, int, np.ndarray], int]
"""``choose(uav, last_node, candidates) -> region``: pick one of ``candidates`` (region indices the UAV can
scan) for ``uav`` standing at node ``last_node`` (0 = base, ``k + 1`` = region ``k``)."""


def list_schedule(problem: Problem, choose: ChooseRegion) -> Routes:
    """Hand regions out one at a time until none is left.

    The UAV that would be free earliest (smallest finish time so far, corrected Eq. 7) takes the remaining
    region ``choose`` picks among those it can scan; if it can scan none, the next-earliest UAV is taken
    (docs/paper-reading.md, erratum 3). The paper does not say who goes first among UAVs free at the same
    time (all of them at take-off): here the one of largest scan capacity ``Vmax_i W_i`` (m^2/s), then the
    lower index, so the first, usually largest, regions go to the UAVs that scan fastest. With the
    ``"landed"`` objective the finish times compared include each UAV's return to the base (0 for a UAV with
    no region yet). Returns the regions per UAV in the order handed out.
    """
    n, m = problem.num_uavs, problem.num_regions
    capacity = problem.max_speed * problem.scan_width
    finish = np.zeros(n)
    last = np.zeros(n, dtype=int)
    left = np.ones(m, dtype=bool)
    routes: list[list[int]] = [[] for _ in range(n)]
    uavs = np.arange(n)
    while left.any():
        free = finish + np.where(last > 0, problem.flight_time[uavs, last, 0], 0.0) if problem.landed else finish
        for i in np.lexsort((uavs, -capacity, free)):
            candidates = np.flatnonzero(left & problem.can_scan[i])
            if candidates.size:
                break
        k = int(choose(int(i), int(last[i]), candidates))
        routes[i].append(k)
        finish[i] += problem.flight_time[i, last[i], k + 1] + problem.scan_time[i, k]
        last[i] = k + 1
        left[k] = False
    return tuple(tuple(r) for r in routes)
