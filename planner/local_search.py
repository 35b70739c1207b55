"""``best``: APPA's plan improved by an anytime local search on the true min-max makespan.

This goes beyond the paper. APPA (``planner.appa``) never moves a region away from the UAV that finishes
last, which is what lowers a min-max makespan. This planner starts from APPA's plan and runs an iterated
local search:

- **Descent** (variable neighbourhood descent: the best move of the first of six neighbourhoods that has an
  improving one, cheapest first), each neighbourhood evaluated for all its candidates at once with numpy
  from per-region predecessor/successor arrays (``O(1)`` per candidate, no route is re-walked):
  *relocate* a region to any position of another UAV, *swap* two regions of different UAVs in place,
  *cross-exchange* the route tails of the critical (last-finishing) UAV and another, *2-opt* (segment
  reversal) and *or-opt* (move a chain of 1-3 regions, possibly reversed) inside the critical route, and
  last the same two inside the other routes, longest first (their sum tie-break shortens them).
  A move is improving when it lowers the makespan, or keeps it and lowers the sum of finish times (the
  tie-break lets the search shorten non-critical routes and leave plateaus).
- **Perturbation** by ruin and recreate: remove 2 to ``ruin_max`` regions (a spatial cluster around a
  region of the critical route, or random ones, half of them critical), reinsert them one by one in random
  order where the makespan grows least (cheapest insertion among ties), then descend again.
- **Acceptance** by threshold accepting: the new local optimum replaces the current one if its makespan is
  below ``(1 + threshold * (1 - progress))`` times the current one; ``progress`` runs from 0 to 1 over the
  budget (time or iterations). After ``restart`` perturbations without a new best the search goes back to
  the best plan. The best plan seen is returned, so the search is anytime.

- **Granular neighbourhoods** from :data:`GRANULAR_FROM` regions on (or ``neighbours=K``): relocate tries only
  the slots just before and after each region's ``K`` nearest regions (and empty routes), swap only pairs of
  near regions; relocate keeps those insertion costs between moves and recomputes only the ones next to a
  route that changed, so a move at 1000 regions x 50 UAVs costs a fraction of a second.

- **Settled routes**: an intra-route move (2-opt, or-opt) improves exactly when it shortens its route, so a
  route in which one found none is remembered (by UAV and order) and not searched again until it changes.
- **Recombination** (``recombine=K``, off by default, time limit only): every ``K`` perturbations a min-max
  set covering over the routes of every local optimum seen (:mod:`planner.route_pool`) may join routes of
  different local optima into a shorter plan, from which the search continues.

Scan times are infinite where ``V_ij = 0``, so no move ever gives a region to a UAV that cannot scan it.

Every time is read from the problem's ``flight_time`` and ``scan_time`` (per UAV, neither symmetric nor
metric: a reversed segment costs its backward arcs). With the ``"landed"`` objective every route ends with the
arc back to the base: the last region's successor is node 0 and the moves price that arc like any other (an
empty route still costs 0).

Budget: ``time_limit`` seconds of wall time (anytime). When it is None the run has no clock at all: it
stops after ``iterations`` perturbations, :attr:`LocalSearchParams.default_iterations` (300, 4-5 s of CPU
at 50 regions on the 2-core development machine) if that is 0, so the same seed gives the same plan on any
machine. The search also stops after ``patience`` perturbations without a new best (``200 + 50 m`` by default,
fewer when the instance has fewer plans: it ends early only on small instances, where it has long converged).
APPA gets ``appa_share`` of a time budget (its generations are cut when it runs out); with no clock it runs in
full with the same seed, so the result is never worse than ``appa``'s.

**Anytime to the end.** With a ``time_limit`` the search never stops early: when ``patience`` perturbations
(``diversify`` when it is given, else the same default) bring no new best, it *diversifies*: it ruins
``restart_share`` of the regions of the best plan (a random share, half of them a spatial cluster), or, every
other time, all of them (a random restart), recreates them by cheapest insertion in random order, descends
and continues the iterated local search from there (with a new patience count), and so on until the limit;
the best plan over all these runs is returned. (Ruining only a share kept one 9-region instance 0.06 % above
the optimum through 39 restarts; alternating with full rebuilds found it.) Without a limit
the run is unchanged (no clock, deterministic).

**Small instances are solved exactly.** Up to ``exact_max`` regions (at most ``exact``'s 14) and without
sorties, ``best`` first runs the subset dynamic programme of :mod:`planner.exact`, leaving out the sets no UAV
can fly within ``sdf``'s makespan, and returns its proved optimum (``status="optimal"``, ``extras["best"]
["method"] == "exact"``). With a time limit it runs only while its first layers forecast that it ends within
``exact_share`` of the budget (:class:`_Forecast`); otherwise the local search below gets the budget. The local
search itself stops once its plan meets :func:`planner.bounds.reach_lower_bound` (then also ``"optimal"``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from itertools import chain

import numpy as np

from planner.appa import appa
from planner.bounds import reach_lower_bound
from planner.evaluate import finish_times, route_time
from planner.exact import MAX_REGIONS, flyable_sets, optimal_plan, path_tables, read_path, route_costs
from planner.params import build_params, check_range
from planner.plan import Solution
from planner.problem import Problem
from planner.registry import register
from planner.route_pool import RoutePool, recombine
from planner.sdf import short_distance_first
from planner.stop import Deadline

log = logging.getLogger(__name__)

_TOL = 1e-9


#: most perturbations of the ``best`` planner (about five minutes at 50 regions)
MAX_ITERATIONS = 100_000
#: from this many regions on, relocate and swap use neighbour lists by default (``LocalSearchParams.neighbours``)
GRANULAR_FROM = 150
#: most regions ``best`` hands to the subset dynamic programme (``LocalSearchParams.exact_max``)
EXACT_MAX = MAX_REGIONS
#: pairs of routes whose re-split tables ``pair_exact`` keeps
PAIR_CACHE = 2000
#: up to this many regions ``best`` computes :func:`planner.bounds.reach_lower_bound` and stops when a plan
#: meets it
BOUND_UP_TO = 300


@dataclass(frozen=True)
class LocalSearchParams:
    """Parameters of the ``best`` planner (see the module docstring)."""

    iterations: int = 0
    """Stop after this many perturbations (0: none with a time limit, ``default_iterations`` without)."""
    default_iterations: int = 300
    """Perturbations when there is no time limit and ``iterations`` is 0."""
    appa_share: float = 0.05
    """Fraction of a time budget APPA may use for the starting plan."""
    neighbours: int = 0
    """Relocate and swap only towards each region's ``neighbours`` nearest regions (granular neighbourhoods,
    as in hybrid genetic search); 0: all candidates up to :data:`GRANULAR_FROM` regions, 30 nearest above."""
    ruin_max: int = 10
    """Most regions removed by one perturbation (at most half of the regions)."""
    patience: int = 0
    """Stop after this many perturbations without a new best, before the budget ends (0: ``200 + 50 m``, or
    ``n^m m!`` if smaller)."""
    restart: int = 50
    """Perturbations without a new best after which the search returns to the best plan."""
    threshold: float = 0.05
    """Initial relative acceptance threshold of a worse local optimum; falls linearly to 0."""
    diversify: int = 0
    """With a time limit: perturbations without a new best after which the search diversifies instead of
    stopping (0: the ``patience`` default)."""
    restart_share: float = 0.3
    """Share of the regions a diversification removes from the best plan and reinserts."""
    exact_max: int = EXACT_MAX
    """Up to this many regions (and without sorties) solve the instance by ``exact``'s subset dynamic
    programme first (0: never; at most :data:`planner.exact.MAX_REGIONS`)."""
    exact_share: float = 0.9
    """Share of a time budget the dynamic programme may use; past it the local search gets the rest."""
    pair_max: int = 0
    """Last neighbourhood of the descent: re-split the critical route and another, together at most this many
    regions, optimally between their UAVs (Held-Karp; 0: never)."""
    recombine: int = 0
    """With a time limit: every this many perturbations, recombine the routes of all local optima seen into the
    best plan they make up (min-max set partitioning, :mod:`planner.route_pool`; 0: never)."""
    recombine_share: float = 0.05
    """Most of the time left one recombination may take (and at most 2 s)."""

    def __post_init__(self):
        check_range("iterations", self.iterations, 0, MAX_ITERATIONS)
        check_range("default_iterations", self.default_iterations, 1, MAX_ITERATIONS)
        check_range("appa_share", self.appa_share, 0, 1, low_open=True, high_open=True)
        check_range("ruin_max", self.ruin_max, 1, 10_000)
        check_range("neighbours", self.neighbours, 0, 10_000)
        check_range("patience", self.patience, 0, 100 * MAX_ITERATIONS)
        check_range("restart", self.restart, 1, MAX_ITERATIONS)
        check_range("threshold", self.threshold, 0, 10)
        check_range("diversify", self.diversify, 0, 100 * MAX_ITERATIONS)
        check_range("restart_share", self.restart_share, 0, 1, low_open=True)
        check_range("exact_max", self.exact_max, 0, EXACT_MAX)
        check_range("exact_share", self.exact_share, 0, 1, low_open=True, high_open=True)
        check_range("pair_max", self.pair_max, 0, MAX_REGIONS)
        check_range("recombine", self.recombine, 0, MAX_ITERATIONS)
        check_range("recombine_share", self.recombine_share, 0, 1, low_open=True)


class _Routes:
    """Mutable routes with the arrays that make every move an ``O(1)`` numpy expression.

    Node ``0`` is the base and node ``k + 1`` region ``k``. For every region: ``owner``, ``prev`` (node before
    it), ``succ`` (node after it, 0 if last) and ``has_succ`` (1 if an arc leaves it: always for ``"landed"``,
    where the last region's arc goes home). For every insertion slot (after each node of each route, the base
    included): ``slot_uav``, ``slot_prev``, ``slot_succ``, ``slot_has_succ``. The arc ``prev -> succ`` is
    flown unless both are the base (an empty ``"landed"`` route flies nothing).
    """

    def __init__(self, problem: Problem, routes):
        self.problem = problem
        self.n, self.m = problem.num_uavs, problem.num_regions
        self.flight = np.ascontiguousarray(problem.flight_time)
        self.scan = np.ascontiguousarray(problem.scan_time)
        self.landed = problem.landed
        self.routes = [list(r) for r in routes]
        self.finish = finish_times(problem, self.routes)
        self.refresh()

    def set_route(self, uav: int, route) -> None:
        self.routes[uav] = list(route)
        self.finish[uav] = route_time(self.problem, uav, self.routes[uav])

    def refresh(self) -> None:
        keys = [tuple(route) for route in self.routes]
        if getattr(self, "_keys", None) is None:
            self.versions = np.zeros(self.n, dtype=np.int64)
        else:
            self.versions = self.versions + [new != old for new, old in zip(keys, self._keys)]
        self._keys = keys  # versions[i] changes whenever route i does: cached move tables follow it
        self._others = None
        lengths = np.fromiter(map(len, self.routes), dtype=np.intp, count=self.n)
        regions = np.fromiter(chain.from_iterable(self.routes), dtype=np.intp, count=int(lengths.sum()))
        base = np.concatenate(([0], np.cumsum(lengths + 1)[:-1]))  # each route's base slot
        last = base + lengths  # each route's last slot (after its last region, or the base if empty)
        total = regions.size + self.n
        at_region = np.ones(total, dtype=bool)
        at_region[base] = False
        after = np.flatnonzero(at_region)  # the slot just after each region of ``regions``
        self.slot_uav = np.repeat(np.arange(self.n), lengths + 1)
        self.slot_prev = np.zeros(total, dtype=np.intp)
        self.slot_prev[after] = regions + 1
        self.slot_succ = np.append(self.slot_prev[1:], 0)
        self.slot_succ[last] = 0
        self.slot_has_succ = np.ones(total)
        self.slot_has_succ[last] = float(self.landed)
        self.owner = np.empty(self.m, dtype=np.intp)
        self.prev = np.zeros(self.m, dtype=np.intp)
        self.succ = np.zeros(self.m, dtype=np.intp)
        self.has_succ = np.zeros(self.m)
        self.owner[regions] = self.slot_uav[after]
        self.prev[regions] = self.slot_prev[after - 1]
        self.succ[regions] = self.slot_succ[after]
        self.has_succ[regions] = self.slot_has_succ[after]
        self.present = np.zeros(self.m, dtype=bool)
        self.present[regions] = True
        self.slot_of_node = np.zeros(self.m + 1, dtype=np.intp)  # region node -> the slot just after it
        self.slot_of_node[regions + 1] = after
        self.base_slots = base  # one per UAV, in UAV order

    def others_max(self) -> np.ndarray:
        """``[n, n]`` largest finish time among the UAVs other than ``a`` and ``b``, s."""
        if self._others is None:
            c = np.arange(self.n)
            keep = (c[None, None, :] != c[:, None, None]) & (c[None, None, :] != c[None, :, None])
            self._others = np.where(keep, self.finish[None, None, :], 0.0).max(axis=2)
        return self._others

    def insertion_cost(self, regions: np.ndarray, slots: np.ndarray | None = None) -> np.ndarray:
        """``[len(regions), slots]`` added time of putting each region into each slot, s (inf if V = 0); with
        ``slots`` (``[len(regions), c]`` slot indices) only into those."""
        if slots is None:
            u, p, s, h = self.slot_uav, self.slot_prev, self.slot_succ, self.slot_has_succ
        else:
            u, p, s, h = self.slot_uav[slots], self.slot_prev[slots], self.slot_succ[slots], self.slot_has_succ[slots]
        k = regions[:, None] + 1
        return (self.flight[u, p, k] + self.scan[u, k - 1]
                + h * (self.flight[u, k, s] - _flown(p, s) * self.flight[u, p, s]))

    def removal_gain(self) -> np.ndarray:
        """``[m]`` time each region's UAV saves if the region is removed (its neighbours joined), s."""
        k = np.arange(self.m)
        u, p, s, h = self.owner, self.prev, self.succ, self.has_succ
        return (self.flight[u, p, k + 1] + self.scan[u, k]
                + h * (self.flight[u, k + 1, s] - _flown(p, s) * self.flight[u, p, s]))

    def insert(self, region: int, slot: int, refresh: bool = True) -> None:
        """Put ``region`` into ``slot`` (an index into the slot arrays); ``refresh=False`` updates only the
        slot arrays (enough for further insertions)."""
        uav = int(self.slot_uav[slot])
        position = slot - int(np.searchsorted(self.slot_uav, uav))
        route = self.routes[uav]
        self.set_route(uav, route[:position] + [region] + route[position:])
        if refresh:
            self.refresh()
            return
        node = region + 1
        succ, has = self.slot_succ[slot], self.slot_has_succ[slot]
        self.slot_succ[slot] = node
        self.slot_has_succ[slot] = 1.0
        cut = slot + 1
        for name, value in (("slot_uav", uav), ("slot_prev", node), ("slot_succ", succ), ("slot_has_succ", has)):
            array = getattr(self, name)
            setattr(self, name, np.concatenate((array[:cut], np.array([value], dtype=array.dtype), array[cut:])))


def _flown(prev: np.ndarray, succ: np.ndarray) -> np.ndarray:
    """1.0 where the arc ``prev -> succ`` between neighbours is flown, 0.0 for base -> base (an empty route)."""
    return ((prev != 0) | (succ != 0)).astype(float)


def _choose(new_max: np.ndarray, new_sum: np.ndarray, current_max: float, current_sum: float):
    """Index of the best improving candidate, lexicographic on (makespan, sum of finish times), or None."""
    if new_max.size == 0:
        return None
    flat_max, flat_sum = new_max.ravel(), new_sum.ravel()
    best = int(np.argmin(flat_max))
    if flat_max[best] < current_max - _TOL * max(1.0, current_max):
        ties = np.flatnonzero(flat_max <= flat_max[best] + _TOL * max(1.0, current_max))
        return int(ties[np.argmin(flat_sum[ties])])
    level = flat_max <= current_max + _TOL * max(1.0, current_max)
    if not level.any():
        return None
    candidates = np.flatnonzero(level)
    best = int(candidates[np.argmin(flat_sum[candidates])])
    if flat_sum[best] < current_sum - _TOL * max(1.0, current_sum):
        return best
    return None


class _Search:
    """The neighbourhoods; each returns ``(new_max, new_sum, apply)`` for its best improving move or None."""

    def __init__(self, state: _Routes, neighbours: int = 0, pair_max: int = 0):
        self.state = state
        self.pair_max = pair_max
        self._pairs: dict = {}  # (a, b, sorted regions) -> the pair's [2, 2^k] best route times
        self._cache: dict = {}
        self._settled: set = set()  # (kind, uav, route) with no improving intra-route move of that kind
        self._insertion = None  # the granular relocate's cached (after, before, route versions)
        self.near = None
        if 0 < neighbours < state.m - 1:
            distance = state.problem.distance[1:, 1:].copy()
            np.fill_diagonal(distance, np.inf)
            near = np.argpartition(distance, neighbours, axis=1)[:, :neighbours]
            self.near = np.take_along_axis(near, np.argsort(np.take_along_axis(distance, near, axis=1), axis=1,
                                                            kind="stable"), axis=1)

    def _candidate_slots(self) -> np.ndarray:
        """``[m, 2 K + e]`` slots a region may move to in the granular neighbourhood: just after and just
        before each of its ``K`` nearest regions, and into each of the ``e`` empty routes."""
        st = self.state
        after = st.slot_of_node[self.near + 1]
        before = st.slot_of_node[st.prev[self.near]]
        before = np.where(st.prev[self.near] == 0, st.base_slots[st.owner[self.near]], before)
        empty = st.base_slots[[i for i, route in enumerate(st.routes) if not route]]
        return np.concatenate((after, before, np.broadcast_to(empty, (st.m, empty.size))), axis=1)

    def _arc_insertion(self, k, u, p, q, h):
        """Added time of region ``k`` flown by ``u`` between nodes ``p`` and ``q`` (``h``: an arc leaves it)."""
        st = self.state
        return (st.flight[u, p, k + 1] + st.scan[u, k]
                + h * (st.flight[u, k + 1, q] - _flown(p, q) * st.flight[u, p, q]))

    def _granular_insertion(self, slots: np.ndarray) -> np.ndarray:
        """Insertion costs into :meth:`_candidate_slots` ``slots``, s: the after/before-neighbour columns are
        kept between calls and recomputed only where the neighbour's route changed (incremental moves)."""
        st = self.state
        near, k = self.near, np.arange(st.m)[:, None]
        cached = self._insertion
        if cached is None:
            rows, cols = np.nonzero(np.ones(near.shape, dtype=bool))
            after, before = np.empty(near.shape), np.empty(near.shape)
        else:
            after, before, versions = cached
            rows, cols = np.nonzero((st.versions != versions)[st.owner[near]])
        if rows.size:
            q, kk = near[rows, cols], k[rows, 0]
            u = st.owner[q]
            after[rows, cols] = self._arc_insertion(kk, u, q + 1, st.succ[q], st.has_succ[q])
            before[rows, cols] = self._arc_insertion(kk, u, st.prev[q], q + 1, 1.0)
        self._insertion = (after, before, st.versions.copy())
        width = near.shape[1]
        if slots.shape[1] == 2 * width:
            return np.concatenate((after, before), axis=1)
        empty = slots[:, 2 * width:]
        rest = self._arc_insertion(k, st.slot_uav[empty], st.slot_prev[empty], st.slot_succ[empty],
                                   st.slot_has_succ[empty])
        return np.concatenate((after, before, rest), axis=1)

    def relocate(self):
        """Move one region to any slot of another UAV (the slot is found again by its predecessor); with
        neighbour lists, only to the slots of :meth:`_candidate_slots`."""
        st = self.state
        if st.n < 2:
            return None
        regions = np.arange(st.m)
        gain = st.removal_gain()
        slots = None if self.near is None else self._candidate_slots()
        insert = st.insertion_cost(regions) if slots is None else self._granular_insertion(slots)
        slot_uav = st.slot_uav[None, :] if slots is None else st.slot_uav[slots]
        source_new = st.finish[st.owner] - gain
        target_new = st.finish[slot_uav] + insert
        others = st.others_max()[st.owner[:, None], slot_uav]
        new_max = np.maximum(np.maximum(source_new[:, None], target_new), others)
        new_max[st.owner[:, None] == slot_uav] = np.inf
        new_sum = st.finish.sum() - gain[:, None] + insert
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        region, column = divmod(pick, insert.shape[1])
        slot = column if slots is None else int(slots[region, column])
        source, target = int(st.owner[region]), int(st.slot_uav[slot])
        after = int(st.slot_prev[slot])

        def apply():
            route = [k for k in st.routes[source] if k != region]
            st.set_route(source, route)
            route = st.routes[target]
            position = 0 if after == 0 else route.index(after - 1) + 1
            st.set_route(target, route[:position] + [region] + route[position:])
            st.refresh()

        return float(new_max.ravel()[pick]), float(new_sum.ravel()[pick]), apply

    def swap(self):
        """Exchange two regions of different UAVs in place (with neighbour lists, a region and one of its
        ``K`` nearest)."""
        st = self.state
        if st.n < 2 or st.m < 2:
            return None
        if self.near is not None:
            return self._swap_near()
        k = np.arange(st.m)
        u, p, s, h = st.owner, st.prev, st.succ, st.has_succ
        # cost[a, b]: time region b takes in region a's place on a's UAV (arrival, scan, departure)
        b = k[None, :] + 1
        cost = (st.flight[u[:, None], p[:, None], b] + st.scan[u[:, None], b - 1]
                + h[:, None] * st.flight[u[:, None], b, s[:, None]])
        own = np.diag(cost)
        delta = cost - own[:, None]
        new_a = st.finish[u][:, None] + delta
        new_b = new_a.T
        others = st.others_max()[u[:, None], u[None, :]]
        new_max = np.maximum(np.maximum(new_a, new_b), others)
        upper = np.triu(np.ones((st.m, st.m), dtype=bool), 1)
        new_max[(u[:, None] == u[None, :]) | ~upper] = np.inf
        new_sum = st.finish.sum() + delta + delta.T
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        first, second = divmod(pick, st.m)
        return float(new_max.ravel()[pick]), float(new_sum.ravel()[pick]), lambda: _exchange(st, first, second)

    def _swap_near(self):
        st = self.state
        u, p, s, h = st.owner, st.prev, st.succ, st.has_succ
        a = np.arange(st.m)[:, None]
        b = self.near

        def cost(x, y):  # time region y takes in region x's place on x's UAV
            return st.flight[u[x], p[x], y + 1] + st.scan[u[x], y] + h[x] * st.flight[u[x], y + 1, s[x]]

        own = cost(np.arange(st.m), np.arange(st.m))
        adjacent = (s[a] == b + 1) | (s[b] == a + 1)  # neighbours in one route: never two UAVs, so excluded
        delta_a = cost(a, b) - own[a]
        delta_b = cost(b, a) - own[b]
        new_a = st.finish[u[a]] + delta_a
        new_b = st.finish[u[b]] + delta_b
        others = st.others_max()[u[a], u[b]]
        new_max = np.maximum(np.maximum(new_a, new_b), others)
        new_max[(u[a] == u[b]) | adjacent] = np.inf
        new_sum = st.finish.sum() + delta_a + delta_b
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        first, column = divmod(pick, b.shape[1])
        second = int(b[first, column])
        return float(new_max.ravel()[pick]), float(new_sum.ravel()[pick]), lambda: _exchange(st, first, second)

    def _cached(self, key, compute):
        """Per-route tables keyed by the route's content (most routes survive a move unchanged)."""
        value = self._cache.get(key)
        if value is None:
            if len(self._cache) > 4096:
                self._cache.clear()
            value = self._cache[key] = compute()
        return value

    def _prefix(self, uav: int, route) -> tuple[np.ndarray, np.ndarray]:
        """Time of the first ``x`` regions of ``route`` on ``uav`` for x = 0..len, and the node ending each."""
        return self._cached(("prefix", uav, tuple(route)), lambda: self._compute_prefix(uav, route))

    def _compute_prefix(self, uav: int, route) -> tuple[np.ndarray, np.ndarray]:
        st = self.state
        nodes = np.concatenate(([0], np.asarray(route, dtype=np.intp) + 1))
        steps = st.flight[uav, nodes[:-1], nodes[1:]] + st.scan[uav, nodes[1:] - 1]
        return np.concatenate(([0.0], np.cumsum(steps))), nodes

    def _tails(self, route):
        return self._cached(("tails", tuple(route)), lambda: self._compute_tails(route))

    def _compute_tails(self, route):
        """For a route, per start position y = 0..len: the tail's own flights and scans on every UAV.

        Returns ``(first_node [L+1], has_tail [L+1], flight [n, L+1], scan [n, L+1])``: ``flight[i, y]`` is
        UAV ``i``'s time along the tail's internal arcs (its return home included for ``"landed"``), ``scan``
        its scan time of the tail, inf where the UAV cannot scan some region of it; both 0 for the empty tail.
        """
        st = self.state
        nodes = np.asarray(route, dtype=np.intp) + 1
        length = nodes.size
        along = np.zeros((st.n, length + 1))
        if length:
            legs = st.flight[:, nodes[:-1], nodes[1:]]  # [n, L - 1]
            along[:, :length - 1] = np.cumsum(legs[:, ::-1], axis=1)[:, ::-1]
            if st.landed:
                along[:, :length] += st.flight[:, nodes[-1], 0][:, None]
        scan = st.scan[:, nodes - 1] if length else np.zeros((st.n, 0))
        finite = np.where(np.isfinite(scan), scan, 0.0)
        blocked = (~np.isfinite(scan)).astype(int)
        tail_scan = np.concatenate((np.cumsum(finite[:, ::-1], axis=1)[:, ::-1], np.zeros((st.n, 1))), axis=1)
        tail_blocked = np.concatenate((np.cumsum(blocked[:, ::-1], axis=1)[:, ::-1],
                                       np.zeros((st.n, 1), dtype=int)), axis=1)
        tail_scan = np.where(tail_blocked > 0, np.inf, tail_scan)
        first = np.concatenate((nodes, [0]))
        has_tail = np.arange(length + 1) < length
        return first, has_tail, along, tail_scan

    def _closing(self, uav: int, ends: np.ndarray) -> np.ndarray:
        """Time ``uav`` needs after a route cut that ends at node ``ends`` and keeps no tail: its return for
        ``"landed"`` (0 where the route is left empty, ``ends == 0``), else 0; s, shaped like ``ends``."""
        st = self.state
        if not st.landed:
            return np.zeros(np.shape(ends))
        return np.where(ends > 0, st.flight[uav, ends, 0], 0.0)

    def cross(self):
        """Exchange the route tails of the critical UAV ``a`` and any other UAV ``b``."""
        st = self.state
        if st.n < 2:
            return None
        a = int(np.argmax(st.finish))
        ra = st.routes[a]
        la = len(ra)
        pre_a, nodes_a = self._prefix(a, ra)
        first_a, has_a, along_a, scan_a = self._tails(ra)
        partners = [b for b in range(st.n) if b != a]
        width = max(len(st.routes[b]) for b in partners) + 1
        count = len(partners)
        pre_b = np.full((count, width), np.inf)
        nodes_b = np.zeros((count, width), dtype=np.intp)
        first_b = np.zeros((count, width), dtype=np.intp)
        has_b = np.zeros((count, width), dtype=bool)
        along_b = np.zeros((count, width))  # tail of b flown by a
        scan_b = np.full((count, width), np.inf)  # tail of b scanned by a
        close_b = np.zeros((count, width))  # b's return from its cut when it keeps no tail
        lengths = np.empty(count, dtype=np.intp)
        for row, b in enumerate(partners):
            rb = st.routes[b]
            size = len(rb) + 1
            lengths[row] = len(rb)
            pre, nodes = self._prefix(b, rb)
            first, has, along, scan = self._tails(rb)
            pre_b[row, :size], nodes_b[row, :size] = pre, nodes
            first_b[row, :size], has_b[row, :size] = first, has
            along_b[row, :size], scan_b[row, :size] = along[a], scan[a]
            close_b[row, :size] = self._closing(b, nodes)
        b_ids = np.array(partners, dtype=np.intp)
        close_a = self._closing(a, nodes_a)
        # new_a[b, x, y]: a keeps its first x regions, then flies b's tail from y; new_b the other way round
        tail_on_a = (st.flight[a, nodes_a[None, :, None], first_b[:, None, :]]
                     + along_b[:, None, :] + scan_b[:, None, :])
        new_a = pre_a[None, :, None] + np.where(has_b[:, None, :], tail_on_a, close_a[None, :, None])
        tail_on_b = (st.flight[b_ids[:, None, None], nodes_b[:, None, :], first_a[None, :, None]]
                     + along_a[b_ids][:, :, None] + scan_a[b_ids][:, :, None])
        new_b = pre_b[:, None, :] + np.where(has_a[None, :, None], tail_on_b, close_b[:, None, :])
        others = st.others_max()[a, b_ids]
        new_max = np.maximum(np.maximum(new_a, new_b), others[:, None, None])
        y = np.arange(width)
        invalid = (y[None, None, :] > lengths[:, None, None]) | (
            (np.arange(la + 1)[None, :, None] == la) & (y[None, None, :] == lengths[:, None, None]))
        new_max[invalid] = np.inf
        new_sum = st.finish.sum() - st.finish[a] - st.finish[b_ids][:, None, None] + new_a + new_b
        new_sum[invalid] = np.inf
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        row, x, y = (int(v) for v in np.unravel_index(pick, new_max.shape))
        b = partners[row]

        def apply():
            ra_, rb_ = st.routes[a], st.routes[b]
            st.set_route(a, ra_[:x] + rb_[y:])
            st.set_route(b, rb_[:y] + ra_[x:])
            st.refresh()

        return float(new_max[row, x, y]), float(new_sum[row, x, y]), apply

    def _settled_or(self, kind: str, neighbourhood, r: int | None):
        """``neighbourhood(r)`` unless route ``r`` (default the critical one) is known to have no improving
        move of ``kind``: an intra-route move improves exactly when it shortens its route, which depends on that
        route alone, so a route found settled stays settled until it changes."""
        st = self.state
        r = int(np.argmax(st.finish)) if r is None else r
        key = (kind, r, tuple(st.routes[r]))
        if key in self._settled:
            return None
        candidate = neighbourhood(r)
        if candidate is None:
            if len(self._settled) > 200_000:
                self._settled.clear()
            self._settled.add(key)
        return candidate

    def two_opt(self, r: int | None = None):
        """Reverse a segment of the critical route (or of route ``r``; its arcs then flown backwards)."""
        return self._settled_or("two_opt", self._two_opt, r)

    def or_opt(self, r: int | None = None):
        """Move a chain of 1-3 regions of the critical route (or of route ``r``) elsewhere in it, possibly
        reversed."""
        return self._settled_or("or_opt", self._or_opt, r)

    def _two_opt(self, r: int):
        st = self.state
        route = st.routes[r]
        length = len(route)
        if length < 2:
            return None
        flight = st.flight[r]
        nodes = np.concatenate(([0], np.asarray(route) + 1, [0]))  # the trailing 0 is the way home
        fwd = np.concatenate(([0.0], np.cumsum(flight[nodes[:-2], nodes[1:-1]])))
        bwd = np.concatenate(([0.0], np.cumsum(flight[nodes[1:-1], nodes[:-2]])))
        i = np.arange(1, length + 1)[:, None]
        j = np.arange(1, length + 1)[None, :]
        has = ((j < length) | st.landed).astype(float)  # an arc leaves the segment's end
        delta = (flight[nodes[i - 1], nodes[j]] - flight[nodes[i - 1], nodes[i]]
                 + has * (flight[nodes[i], nodes[j + 1]] - flight[nodes[j], nodes[j + 1]])
                 + (bwd[j] - bwd[i]) - (fwd[j] - fwd[i]))
        delta = np.where(j > i, delta, np.inf)
        new_r = st.finish[r] + delta
        other = st.others_max()[r, r]
        new_max = np.maximum(new_r, other)
        new_sum = st.finish.sum() + delta
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        a, b = divmod(pick, length)

        def apply():
            seq = st.routes[r]
            st.set_route(r, seq[:a] + seq[a:b + 1][::-1] + seq[b + 1:])
            st.refresh()

        return float(new_max.ravel()[pick]), float(new_sum.ravel()[pick]), apply

    def _or_opt(self, r: int):
        st = self.state
        route = st.routes[r]
        length = len(route)
        if length < 2:
            return None
        flight = st.flight[r]
        nodes = np.concatenate(([0], np.asarray(route) + 1, [0]))  # the trailing 0 is the way home
        arc = flight[nodes[:-1], nodes[1:]]  # arc[t]: node t -> t+1, t = 0..L (arc[L] home)
        fwd = np.concatenate(([0.0], np.cumsum(arc[:-1])))
        bwd = np.concatenate(([0.0], np.cumsum(flight[nodes[1:-1], nodes[:-2]])))
        # axes: [reverse 2, chain length 3, first node i = 1..L, insert after node p = 0..L]
        size = np.arange(1, 4)[None, :, None, None]
        i = np.arange(1, length + 1)[None, None, :, None]
        p = np.arange(length + 1)[None, None, None, :]
        reverse = np.array([False, True])[:, None, None, None]
        e = i + size - 1
        fits = (e <= length) & (size < length)
        e = np.minimum(e, length)
        has_e = (e < length) | st.landed  # an arc leaves the chain's end
        removal = -arc[i - 1] - np.where(has_e, arc[e] - flight[nodes[i - 1], nodes[e + 1]], 0.0)
        head = np.where(reverse, nodes[e], nodes[i])
        tail = np.where(reverse, nodes[i], nodes[e])
        has_p = (p < length) | st.landed  # an arc leaves the insertion point
        insertion = flight[nodes[p], head] + np.where(has_p, flight[tail, nodes[p + 1]] - arc[p], 0.0)
        flip = np.where(reverse, (bwd[e] - bwd[i]) - (fwd[e] - fwd[i]), 0.0)
        valid = fits & ((p < i - 1) | (p > e)) & (~reverse | (size > 1))
        delta = np.where(valid, removal + insertion + flip, np.inf)
        new_max = np.maximum(st.finish[r] + delta, st.others_max()[r, r])
        new_sum = st.finish.sum() + delta
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None
        flipped, chain, start, after = (int(v) for v in np.unravel_index(pick, new_max.shape))
        chain += 1

        def apply():
            seq = st.routes[r]
            segment = seq[start:start + chain]  # route position t - 1 holds node t
            if flipped:
                segment = segment[::-1]
            rest = seq[:start] + seq[start + chain:]
            anchor = 0 if after == 0 else rest.index(seq[after - 1]) + 1
            st.set_route(r, rest[:anchor] + segment + rest[anchor:])
            st.refresh()

        return float(new_max.ravel()[pick]), float(new_sum.ravel()[pick]), apply

    def intra_others(self):
        """2-opt, then or-opt, inside the other routes, longest first: shorter non-critical tours (the sum
        tie-break) leave room for the next move between UAVs."""
        st = self.state
        critical = int(np.argmax(st.finish))
        for r in np.argsort(-st.finish, kind="stable").tolist():
            if r == critical or len(st.routes[r]) < 2:
                continue
            for neighbourhood in (self.two_opt, self.or_opt):
                candidate = neighbourhood(r)
                if candidate is not None:
                    return candidate
        return None

    def pair_exact(self):
        """Re-split the regions of the critical route and of another (together at most ``pair_max``) optimally
        between their two UAVs, each in its optimal order (Held-Karp over the pair's regions); the first
        partner, nearest in finish time, whose re-split improves."""
        st = self.state
        if self.pair_max < 2 or st.problem.sorties:
            return None
        a = int(np.argmax(st.finish))
        for b in np.argsort(-st.finish, kind="stable").tolist():
            union = st.routes[a] + st.routes[b]
            if b == a or not 2 <= len(union) <= self.pair_max:
                continue
            candidate = self._pair_split(a, b, union)
            if candidate is not None:
                return candidate
        return None

    def _pair_split(self, a: int, b: int, union: list[int]):
        st = self.state
        union = sorted(union)
        key = (a, b, tuple(union))
        if key not in self._pairs:  # most pairs of routes come back unchanged after a perturbation
            if len(self._pairs) >= PAIR_CACHE:
                self._pairs.pop(next(iter(self._pairs)))
            pair = self._pair_problem(a, b, union)
            cost = route_costs(pair, path_tables(pair)).min(axis=2)
            cost[:, 0] = 0.0
            self._pairs[key] = cost
        cost = self._pairs[key]
        full = (1 << len(union)) - 1
        on_a = np.arange(full + 1)
        new_a, new_b = cost[0], cost[1][full ^ on_a]
        new_max = np.maximum(np.maximum(new_a, new_b), st.others_max()[a, b])
        new_sum = st.finish.sum() - st.finish[a] - st.finish[b] + new_a + new_b
        pick = _choose(new_max, new_sum, st.finish.max(), st.finish.sum())
        if pick is None:
            return None

        def apply():
            pair = self._pair_problem(a, b, union)
            path = path_tables(pair)
            finish = route_costs(pair, path)
            for row, (uav, chosen) in enumerate(((a, pick), (b, full ^ pick))):
                order = read_path(path[row], finish[row], pair.flight_time[row], chosen) if chosen else ()
                st.set_route(uav, [union[k] for k in order])
            st.refresh()

        return float(new_max[pick]), float(new_sum[pick]), apply

    def _pair_problem(self, a: int, b: int, union: list[int]) -> Problem:
        """The two-UAV problem of UAVs ``a`` and ``b`` over the regions ``union`` (their times, no geometry)."""
        st = self.state
        uavs, nodes = [a, b], [0] + [k + 1 for k in union]
        scan = st.scan[np.ix_(uavs, union)]
        return Problem(positions=np.zeros((len(nodes), 2)), area=np.zeros(len(union)), max_speed=np.ones(2),
                       scan_width=np.ones(2), scan_speed=np.isfinite(scan).astype(float), scan_time=scan,
                       flight_time=st.flight[np.ix_(uavs, nodes, nodes)], objective=st.problem.objective)

    def descend(self, stop) -> int:
        """Variable neighbourhood descent until no neighbourhood improves or ``stop()``; returns the moves made.

        The neighbourhoods are tried cheapest first; the best move of the first one that improves is made and
        the order starts again.
        """
        moves = 0
        neighbourhoods = (self.relocate, self.swap, self.two_opt, self.or_opt, self.cross, self.intra_others,
                          self.pair_exact)
        while not stop():
            for neighbourhood in neighbourhoods:
                if stop():  # a neighbourhood can take a second at 1000 regions on a busy machine
                    return moves
                candidate = neighbourhood()
                if candidate is not None and self._improved_by(candidate[2]):
                    moves += 1
                    break
            else:
                return moves
        return moves

    def _improved_by(self, apply) -> bool:
        """Make a move; with sorties (whose times the moves' additive deltas only estimate) undo it unless the
        evaluator's (makespan, sum of finish times) improved."""
        st = self.state
        if not st.problem.sorties:
            apply()
            return True
        routes, finish = [list(r) for r in st.routes], st.finish.copy()
        apply()
        if _choose(np.array([st.finish.max()]), np.array([st.finish.sum()]), finish.max(), finish.sum()) is not None:
            return True
        st.routes, st.finish = routes, finish
        st.refresh()
        return False


def _exchange(st: _Routes, first: int, second: int) -> None:
    """Swap regions ``first`` and ``second`` between their (different) UAVs' routes, each in the other's place."""
    a, b = int(st.owner[first]), int(st.owner[second])
    ra, rb = st.routes[a], st.routes[b]
    ra[ra.index(first)] = second
    rb[rb.index(second)] = first
    st.set_route(a, ra)
    st.set_route(b, rb)
    st.refresh()


def _ruin_recreate(state: _Routes, rng: np.random.Generator, ruin_max: int, count: int | None = None) -> None:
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
    for region in rng.permutation(removed):
        insert = state.insertion_cost(np.array([region]))[0]
        target = state.finish[state.slot_uav] + insert
        grown = np.maximum(target, state.finish.max())
        ties = np.flatnonzero(grown <= grown.min() * (1 + _TOL) + _TOL)
        slot = int(ties[np.argmin(insert[ties])])
        state.insert(int(region), slot, refresh=False)
    state.refresh()


class _Forecast:
    """Stop for :func:`planner.exact.optimal_plan` (called before each of its layers): true once the time of
    the layers done, scaled by the work left, says the whole programme would not end within ``seconds``."""

    def __init__(self, problem: Problem, seconds: float, bound: float):
        n, m = problem.num_uavs, problem.num_regions
        wanted = flyable_sets(problem, bound)  # path_tables' sets
        sizes = np.bincount(np.array([bin(s).count("1") for s in np.flatnonzero(wanted)]), minlength=m + 1)
        held_karp = [n * m * c * sizes[c] for c in range(2, m + 1)]
        partition = [0.25 * 3**m] * max(0, n - 2)  # measured: a pair costs ~0.25 of a path extension
        self.work = np.cumsum([0.0] + held_karp + partition)  # work done before each call
        self.seconds, self.calls, self.deadline = seconds, 0, Deadline(seconds)

    def __call__(self) -> bool:
        done = self.work[min(self.calls, len(self.work) - 1)] / max(self.work[-1], 1.0)
        self.calls += 1
        elapsed = self.deadline.elapsed()
        return elapsed >= self.seconds or (done >= 0.1 and elapsed / done > self.seconds)


def _proved(problem: Problem, params: LocalSearchParams, budget: float | None) -> Solution | None:
    """The subset dynamic programme's optimal plan when the problem is small enough (and, with a time budget,
    when the programme is forecast to end within its share), else None."""
    if problem.num_regions > params.exact_max or problem.sorties:
        return None
    bound = float(finish_times(problem, short_distance_first(problem)).max())
    stop = None if budget is None else _Forecast(problem, params.exact_share * budget, bound)
    return optimal_plan(problem, stop, bound)


@register("best", params=LocalSearchParams)
def best(problem: Problem, *, rng: np.random.Generator, time_limit: float | None = None,
         params: LocalSearchParams | dict | None = None) -> Solution:
    """APPA's plan improved by iterated local search on the makespan (see the module docstring)."""
    params = build_params(LocalSearchParams, params)
    budget = time_limit
    cap = params.iterations or (params.default_iterations if budget is None else 0)
    deadline = Deadline(budget)
    proved = _proved(problem, params, budget)
    if proved is not None:
        log.info("best: solved by the subset dynamic programme, makespan %.1f s", proved.objective)
        return Solution(routes=proved.routes, objective=proved.objective, status="optimal",
                        extras={"best": {"method": "exact", "iterations": 0, "moves": 0, "restarts": 0}})
    bound = reach_lower_bound(problem) if problem.num_regions <= BOUND_UP_TO else 0.0
    start = appa(problem, rng=rng, time_limit=None if budget is None else params.appa_share * budget, params=None)
    state = _Routes(problem, start.routes)
    start_makespan = float(state.finish.max())
    near = params.neighbours or (30 if problem.num_regions >= GRANULAR_FROM else 0)
    search = _Search(state, near, params.pair_max)
    moves = search.descend(deadline)
    best_routes = [list(r) for r in state.routes]
    best_finish = state.finish.copy()
    iteration = since_best = 0

    def progress() -> float:
        parts = [iteration / cap] if cap else []
        if budget:
            parts.append(deadline.elapsed() / budget)
        return min(1.0, max(parts)) if parts else 1.0

    m, n = problem.num_regions, problem.num_uavs
    plans = n**m * math.factorial(m)  # an upper bound on the distinct plans: more perturbations are pointless
    patience = params.patience or int(min(200 + 50 * m, max(20, plans)))
    if budget is not None:
        patience = params.diversify or patience
    stale = restarts = recombinations = recombined = 0
    pool = RoutePool(problem) if budget is not None and params.recombine and not problem.sorties else None

    def at_bound() -> bool:
        return bool(best_finish.max() <= bound * (1 + _TOL))

    while not at_bound() and not deadline() and (cap == 0 or iteration < cap):
        if stale >= patience:
            if budget is None:
                break
            restarts += 1
            state.routes = [list(r) for r in best_routes]
            state.finish = best_finish.copy()
            state.refresh()
            share = params.restart_share if restarts % 2 else 1.0  # every other one rebuilds the whole plan
            _ruin_recreate(state, rng, params.ruin_max, count=max(2, math.ceil(share * m)))
            moves += search.descend(deadline)
            stale = since_best = 0
            if state.finish.max() < best_finish.max() - _TOL * best_finish.max():
                best_routes = [list(r) for r in state.routes]
                best_finish = state.finish.copy()
            continue
        current_routes = [list(r) for r in state.routes]
        current_finish = state.finish.copy()
        _ruin_recreate(state, rng, params.ruin_max)
        moves += search.descend(deadline)
        iteration += 1
        since_best += 1
        stale += 1
        if pool is not None:
            pool.add(state.routes, state.finish)
            if iteration % params.recombine == 0:
                left = deadline.remaining()
                joined = recombine(pool, float(best_finish.max()) * (1 - 1e-7),
                                   min(2.0, params.recombine_share * max(0.0, left or 0.0)))
                recombinations += 1
                finish = finish_times(problem, joined) if joined is not None else None
                if finish is not None and finish.max() < state.finish.max():
                    recombined += 1
                    state.routes, state.finish = joined, finish
                    state.refresh()
                    moves += search.descend(deadline)
        if state.finish.max() < best_finish.max() - _TOL * best_finish.max():
            best_routes = [list(r) for r in state.routes]
            best_finish = state.finish.copy()
            since_best = stale = 0
            log.debug("best: iteration %d, makespan %.1f s", iteration, best_finish.max())
        threshold = params.threshold * (1.0 - progress())
        if since_best >= params.restart:
            current_routes, current_finish, since_best = best_routes, best_finish, 0
        elif state.finish.max() <= current_finish.max() * (1 + threshold):
            continue
        state.routes = [list(r) for r in current_routes]
        state.finish = current_finish.copy()
        state.refresh()
    makespan = float(best_finish.max())
    log.info("best: %d iterations, %d moves, %d restarts, makespan %.1f s (APPA %.1f s, bound %.1f s)", iteration,
             moves, restarts, makespan, start_makespan, bound)
    return Solution(routes=tuple(tuple(int(k) for k in r) for r in best_routes), objective=makespan,
                    status="optimal" if at_bound() else "feasible",
                    extras={"best": {"method": "local search", "iterations": iteration, "moves": moves,
                                     "restarts": restarts, "recombinations": recombinations,
                                     "recombined": recombined,
                                     "start_makespan_s": round(start_makespan, 3),
                                     "lower_bound_s": round(bound, 3)}})
