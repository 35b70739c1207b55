"""Sorties: a UAV's route split into flights that each fit one battery, with swaps at the base between them.

Given a UAV's ordered route, its costs (``flight_time[i]`` with row 0 the take-off and column 0 the return and
landing, ``scan_time[i]``) and its budget ``B_i`` (s of flight per battery: endurance minus reserve), the split
cuts the route into sorties ``take-off -> regions ... -> return``, each within ``B_i`` from the take-off
command to disarm, and minimises the last landing ``sum(sortie times) + (sorties - 1) * swap_i`` (Prins'
split, extended to cuts inside a region). A region whose sweeps do not fit is cut inside: its scan time is
taken as divisible (the mission layer cuts at the last whole sweep line that fits), a sortie that stops inside
a region returns from there and the next sortie takes off to where it stopped. The costs of such a cut are
the region's own return ``TF_ij0`` and take-off ``TF_i0j`` (an approximation the mission layer corrects with
the exact items).

The split is a label-setting dynamic programme over positions ``(route index, fraction of that region done)``:
from every position it tries every sortie ending at a region boundary, and the one ending inside the first
region that no longer fits completely (as late as the budget allows: within a region a later cut costs the
same return and take-off and leaves less to fly). Labels of one region are pruned by dominance (further along
at no greater time and no more sorties). Pure computation: numpy and the problem's arrays.
"""

from __future__ import annotations

import heapq
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: smallest share of a region a sortie that stops inside it must scan there
MIN_PART = 1e-3
#: added per sortie beyond a UAV's batteries, s, so that searches prefer plans within them
OVER_BATTERIES_PENALTY = 1e7


def _frozen(value, dtype=float) -> np.ndarray:
    out = np.array(value, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Endurance:
    """The fleet's batteries, per UAV (all ``[n]``).

    Parameters
    ----------
    budget
        flight time a sortie may take, take-off command to disarm, s (endurance minus reserve); ``inf`` for a
        UAV without an endurance (one flight, however long).
    swap
        time on the ground between two sorties (landed to the next take-off command), s.
    batteries
        most sorties the UAV may fly; 0 for unlimited.
    """

    budget: np.ndarray
    swap: np.ndarray
    batteries: np.ndarray

    def __post_init__(self):
        budget, swap = _frozen(self.budget), _frozen(self.swap)
        batteries = _frozen(self.batteries, dtype=np.int64)
        if budget.ndim != 1 or swap.shape != budget.shape or batteries.shape != budget.shape:
            raise ValueError("budget, swap and batteries must be 1-D arrays of one length")
        if np.isnan(budget).any() or np.any(budget <= 0):
            raise ValueError("budget must be > 0 (inf: no endurance)")
        if not np.all(np.isfinite(swap)) or np.any(swap < 0):
            raise ValueError("swap must be finite and >= 0")
        if np.any(batteries < 0):
            raise ValueError("batteries must be >= 0 (0: unlimited)")
        object.__setattr__(self, "budget", budget)
        object.__setattr__(self, "swap", swap)
        object.__setattr__(self, "batteries", batteries)

    @property
    def limited(self) -> np.ndarray:
        """``[n]`` True for the UAVs whose flights are limited by a battery."""
        return np.isfinite(self.budget)


@dataclass(frozen=True)
class Part:
    """The share ``[start, end]`` (fractions of its scan time, 0..1) of route region ``region`` (0-based
    region index) flown in one sortie."""

    region: int
    start: float
    end: float

    @property
    def whole(self) -> bool:
        return self.start <= 0.0 and self.end >= 1.0


@dataclass(frozen=True)
class Sortie:
    """One flight: its parts in flying order and its time, take-off command to disarm, s (the model's)."""

    parts: tuple[Part, ...]
    time: float


@dataclass(frozen=True)
class Split:
    """A route split into sorties; ``finish`` is the last landing, s after the first take-off command
    (``sum(time) + (len - 1) * swap``, plus :data:`OVER_BATTERIES_PENALTY` per sortie beyond the batteries);
    ``feasible`` is False when the UAV would need more batteries than it has."""

    sorties: tuple[Sortie, ...]
    finish: float
    feasible: bool = True


def split_route(problem, uav: int, route: Sequence[int]) -> Split:
    """The best split of ``route`` (region indices) flown by ``uav`` into sorties within its budget.

    Without an endurance (no ``problem.endurance``, or an infinite budget) the route is one sortie, timed
    from the take-off to the landing. Raises ``ValueError`` if some region of the route cannot be reached
    and left within one sortie (take-off to it plus its return exceeding the budget).
    """
    endurance = getattr(problem, "endurance", None)
    flight, scan = problem.flight_time[uav], problem.scan_time[uav]
    nodes = [k + 1 for k in route]
    if not nodes:
        return Split((), 0.0)
    single = float(flight[0, nodes[0]] + sum(scan[k] for k in route)
                   + sum(flight[a, b] for a, b in zip(nodes[:-1], nodes[1:])) + flight[nodes[-1], 0])
    budget = math.inf if endurance is None else float(endurance.budget[uav])
    if single <= budget:
        return Split((Sortie(tuple(Part(k, 0.0, 1.0) for k in route), single),), single)
    swap, batteries = float(endurance.swap[uav]), int(endurance.batteries[uav])
    return _split(flight, scan, list(route), budget, swap, batteries)


def _split(flight: np.ndarray, scan: np.ndarray, route: list[int], budget: float, swap: float,
           batteries: int) -> Split:
    """The label-setting split (module docstring) of a route that does not fit one sortie."""
    r = len(route)
    up = [float(flight[0, k + 1]) for k in route]          # take-off command to the start of each region
    back = [float(flight[k + 1, 0]) for k in route]        # from each region's end to disarmed
    work = [float(scan[k]) for k in route]
    between = [float(flight[a + 1, b + 1]) for a, b in zip(route[:-1], route[1:])]
    for q in range(r):
        if up[q] + back[q] + MIN_PART * work[q] > budget:
            raise ValueError(f"region index {route[q]} cannot be reached and left within one sortie "
                             f"({up[q] + back[q]:.1f} s of {budget:.1f} s)")
    # a label: (cost so far, sorties so far, parent label id, the sortie that led here)
    labels: list[tuple[float, int, int, Sortie | None]] = [(0.0, 0, -1, None)]
    where: list[tuple[int, float]] = [(0, 0.0)]
    by_region: dict[int, list[int]] = {0: [0]}
    heap = [(0, 0.0, 0)]
    best_final: int | None = None

    def add(s: int, f: float, cost: float, count: int, parent: int, sortie: Sortie) -> None:
        nonlocal best_final
        over = batteries and count > batteries
        if s == r:
            total = cost + (OVER_BATTERIES_PENALTY * (count - batteries) if over else 0.0)
            if best_final is None or (total, count) < (_final_cost(best_final), labels[best_final][1]):
                labels.append((cost, count, parent, sortie))
                where.append((s, f))
                best_final = len(labels) - 1
            return
        for other in by_region.get(s, ()):
            f2, (c2, n2) = where[other][1], labels[other][:2]
            if f2 >= f - 1e-12 and c2 <= cost + 1e-9 and n2 <= count:
                return  # dominated
        labels.append((cost, count, parent, sortie))
        where.append((s, f))
        by_region.setdefault(s, []).append(len(labels) - 1)
        heapq.heappush(heap, (s, f, len(labels) - 1))

    def _final_cost(label: int) -> float:
        cost, count = labels[label][:2]
        return cost + (OVER_BATTERIES_PENALTY * (count - batteries) if batteries and count > batteries else 0.0)

    while heap:
        s, f, label = heapq.heappop(heap)
        cost, count = labels[label][:2]
        if any(o != label and where[o][1] >= f - 1e-12 and labels[o][0] <= cost + 1e-9 and labels[o][1] <= count
               and where[o] != (s, f) for o in by_region.get(s, ())):
            continue  # a label further along in this region at no greater cost came later
        gap = swap if count else 0.0
        t = up[s]
        parts: list[Part] = []
        for q in range(s, r):
            start = f if q == s else 0.0
            full = t + (1.0 - start) * work[q]
            if full + back[q] <= budget + 1e-9:
                parts.append(Part(route[q], start, 1.0))
                sortie = Sortie(tuple(parts), full + back[q])
                add(q + 1, 0.0, cost + gap + sortie.time, count + 1, label, sortie)
                if q + 1 < r:
                    t = full + between[q]
                continue
            room = budget - back[q] - t
            if work[q] > 0 and room >= MIN_PART * work[q]:
                end = start + room / work[q]
                sortie = Sortie((*parts, Part(route[q], start, end)), budget)
                add(q, end, cost + gap + budget, count + 1, label, sortie)
            break
    if best_final is None:  # cannot happen: every region start leaves room for progress
        raise AssertionError("split found no sorties")
    sorties = []
    label = best_final
    while labels[label][3] is not None:
        sorties.append(labels[label][3])
        label = labels[label][2]
    sorties.reverse()
    feasible = not batteries or len(sorties) <= batteries
    return Split(tuple(sorties), _final_cost(best_final), feasible)


def route_finish(problem, uav: int, route: Sequence[int]) -> float:
    """The last landing of ``uav`` flying ``route`` in sorties, s after the first take-off command (0 for an
    empty route); remembered per problem (searches time the same routes again and again)."""
    cache = _CACHE.setdefault(problem, {})
    key = (uav, tuple(route))
    value = cache.get(key)
    if value is None:
        if len(cache) > _CACHE_SIZE:
            cache.clear()
        value = cache[key] = split_route(problem, uav, route).finish
    return value


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_CACHE_SIZE = 200_000


def lower_bound(area: np.ndarray, scan_time: np.ndarray, flight_time: np.ndarray, endurance: Endurance) -> float:
    """A lower bound on the last landing, s: the least ``T`` by which the fleet's sorties could scan the whole
    area at each UAV's best scan rate (m^2/s over its regions), every sortie paying at least the UAV's
    cheapest take-off plus return and every swap its swap time; transits between regions are not counted.

    ``area [m]`` m^2, ``scan_time [n, m]`` s, ``flight_time [n, m + 1, m + 1]`` s.
    """
    total = float(np.sum(area))
    n = scan_time.shape[0]
    with np.errstate(divide="ignore"):
        rate = np.where(np.isfinite(scan_time), area[None, :] / np.maximum(scan_time, 1e-12), 0.0).max(axis=1)
    ends = np.where(np.isfinite(scan_time), flight_time[:, 0, 1:] + flight_time[:, 1:, 0], np.inf)
    overhead = ends.min(axis=1)

    def capacity(t: float) -> float:
        out = 0.0
        for i in range(n):
            if not np.isfinite(overhead[i]) or t <= overhead[i]:
                continue
            budget, swap = float(endurance.budget[i]), float(endurance.swap[i])
            if not math.isfinite(budget):
                out += rate[i] * (t - overhead[i])
                continue
            per = budget - overhead[i]
            most = int(endurance.batteries[i]) or int(t // (budget + swap)) + 2
            seconds = max(min(k * per, t - k * overhead[i] - (k - 1) * swap) for k in range(1, most + 1))
            out += rate[i] * max(seconds, 0.0)
        return out

    low, high = 0.0, 1.0
    while capacity(high) < total:
        high *= 2
        if high > 1e12:
            return math.inf
    for _ in range(60):
        mid = (low + high) / 2
        low, high = (mid, high) if capacity(mid) < total else (low, mid)
    return high


def out_of_reach(problem) -> np.ndarray:
    """``[n, m]`` True where a battery-limited UAV that may scan a region cannot fly to it, scan a little of it
    (:data:`MIN_PART`) and come back within one sortie's budget."""
    endurance = getattr(problem, "endurance", None)
    n, m = problem.num_uavs, problem.num_regions
    if endurance is None:
        return np.zeros((n, m), dtype=bool)
    need = problem.flight_time[:, 0, 1:] + problem.flight_time[:, 1:, 0] + MIN_PART * problem.scan_time
    return problem.can_scan & (need > endurance.budget[:, None])


def within_reach(problem):
    """``problem`` with the (UAV, region) pairs :func:`out_of_reach` made unscannable (``V_ij = 0``); raises
    ``ValueError`` if a region is then left without a UAV (check :func:`out_of_reach` first)."""
    far = out_of_reach(problem)
    if not far.any():
        return problem
    # the flight table handed over (shared, read-only) instead of derived again by Eq. 2 while this one is held
    return problem.replace(scan_speed=np.where(far, 0.0, problem.scan_speed),
                           scan_time=np.where(far, np.inf, problem.scan_time), flight_time=problem.flight_time)
