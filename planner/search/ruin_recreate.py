"""Ruin and recreate, the ``best`` planner's perturbation (see :mod:`planner.search.local_search`)."""

from __future__ import annotations

import numpy as np

from planner.search.route_state import TOL, RouteState


def ruin_recreate(state: RouteState, rng: np.random.Generator, ruin_max: int, count: int | None = None) -> None:
    """Remove a few regions (a spatial cluster or random ones; ``count`` of them, else 2 to ``ruin_max``) and
    greedily reinsert them."""
    m = state.m
    if count is None:
        most = max(1, min(ruin_max, m // 2))
        count = int(rng.integers(1, most + 1)) if most > 1 else 1
        count = max(count, min(2, m))
    count = min(count, m)
    critical = state.routes[int(np.argmax(state.finish))]
    if rng.random() < 0.5 and critical:
        centre = critical[int(rng.integers(len(critical)))]
        removed = np.argsort(state.problem.distance[centre + 1, 1:], kind="stable")[:count]
    else:
        half = min(len(critical), count // 2)
        picked = list(rng.choice(critical, size=half, replace=False)) if half else []
        rest = np.ones(m, dtype=bool)
        rest[np.array(picked, dtype=np.intp)] = False
        rest = np.flatnonzero(rest)
        picked += list(rng.choice(rest, size=count - half, replace=False))
        removed = np.array(picked, dtype=np.intp)
    removed_set = set(int(k) for k in removed)
    for i, route in enumerate(state.routes):
        if any(k in removed_set for k in route):
            state.set_route(i, [k for k in route if k not in removed_set])
    state.refresh()
    insert_cheapest(state, removed, rng)


def insert_cheapest(state: RouteState, regions, rng: np.random.Generator) -> None:
    """Insert ``regions`` (absent from ``state``) one by one in random order where the makespan grows least,
    cheapest among ties."""
    for region in rng.permutation(np.asarray(regions, dtype=np.intp)):
        insert = state.insertion_cost(np.array([region]))[0]
        grown = np.maximum(state.finish[state.slot_uav] + insert, state.finish.max())
        ties = np.flatnonzero(grown <= grown.min() * (1 + TOL) + TOL)
        state.insert(int(region), int(ties[np.argmin(insert[ties])]), refresh=False)
    state.refresh()

