"""STCA_NA and STCA_NE: the spatial-temporal clustering baselines of the paper's ref. [27], as reconstructed here.

Ref. [27] (Chen, Du, Zhang, Han, Wei, IEEE T-ITS 2021) is described in the paper only as: regions are grouped
into clusters by "spatial-temporal densities computed via relative distances" (density-based clustering), the
clusters are then given to UAVs by a nearest-to-any (NA) or a nearest-to-end (NE) rule, and the visiting
orders are not optimised (docs/paper-reading.md, erratum 9). This module is a documented reconstruction, not
[27]'s code:

1. **Spatial-temporal density.** Region ``k`` carries the temporal weight ``w_k``: its mean scan time over the
   UAVs able to scan it (s). The density of region ``j`` is the Gaussian kernel sum
   ``rho_j = sum_k w_k exp(-(D_jk / d_c)^2)`` over all regions (``j`` included), with the cut-off distance
   ``d_c = bandwidth x`` the mean distance from a region to its nearest other region. Dense means: much scan
   work close by.
2. **Clustering** by density peaks (Rodriguez & Laio, Science 2014): ``delta_j`` is the distance to the nearest
   region of higher density (ties broken by index; the densest region gets its largest distance); the ``K``
   regions of largest ``rho_j delta_j`` are cluster centres (the densest region always is one), and every other
   region joins the cluster of its nearest denser region. ``K = min(m, max(n, round(m / cluster_size)))``, so
   there are never fewer clusters than UAVs.
3. **Assignment**, list scheduling over clusters: the UAV that would be free earliest takes a whole remaining
   cluster, namely every remaining region of it that the UAV can scan (``V_ij > 0``; regions it cannot scan stay
   for other UAVs). Which cluster: the one holding the region nearest to the UAV's route end (NE) or nearest to
   any node already on its route, the base included (NA). If the earliest-free UAV can scan nothing left, the
   next-earliest one is taken. Ties go to the lower index. "Free" is the finish time by ``flight_time`` and
   ``scan_time``, its return to the base included for the ``"landed"`` objective.
4. **Order**: a taken cluster is flown nearest-neighbour from where the UAV is, and clusters are flown in the
   order taken; nothing is reordered afterwards.

Both variants are deterministic. Parameters: ``cluster_size`` (2 regions per cluster on average) and
``bandwidth`` (1), chosen here because the paper gives none of [27]'s settings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.evaluate import Routes
from planner.params import build_params, check_range
from planner.plan import Solution
from planner.problem import Problem
from planner.registry import register


@dataclass(frozen=True)
class STCAParams:
    """Parameters of the STCA reconstruction."""

    cluster_size: float = 2.0
    bandwidth: float = 1.0

    def __post_init__(self):
        check_range("cluster_size", self.cluster_size, 0, 1e6, low_open=True)
        check_range("bandwidth", self.bandwidth, 0, 1e6, low_open=True)


def density(problem: Problem, bandwidth: float = 1.0) -> np.ndarray:
    """``[m]`` spatial-temporal density ``rho_j`` of every region, s (scan time within reach)."""
    m = problem.num_regions
    dist = problem.distance[1:, 1:]
    scan = problem.scan_time
    work = np.where(np.isfinite(scan), scan, 0.0).sum(axis=0) / problem.can_scan.sum(axis=0)
    if m == 1:
        return work.copy()
    nearest = np.where(np.eye(m, dtype=bool), np.inf, dist).min(axis=1)
    cutoff = bandwidth * nearest.mean()
    if cutoff <= 0:
        cutoff = bandwidth * dist.max() if dist.max() > 0 else 1.0
    return (work[None, :] * np.exp(-(dist / cutoff) ** 2)).sum(axis=1)


def density_peak_clusters(problem: Problem, clusters: int, bandwidth: float = 1.0) -> np.ndarray:
    """``[m]`` cluster label of every region (0..clusters-1) by density-peaks clustering of the centres."""
    m = problem.num_regions
    dist = problem.distance[1:, 1:]
    rho = density(problem, bandwidth)
    rank = np.argsort(-rho, kind="stable")
    delta = np.empty(m)
    parent = np.full(m, -1)
    for r, j in enumerate(rank):
        if r == 0:
            delta[j] = dist[j].max()
            continue
        denser = rank[:r]
        q = int(np.argmin(dist[j, denser]))
        delta[j], parent[j] = dist[j, denser[q]], denser[q]
    gamma = rho * delta
    gamma[rank[0]] = np.inf
    centres = np.argsort(-gamma, kind="stable")[:clusters]
    label = np.full(m, -1)
    label[centres] = np.arange(len(centres))
    for j in rank:
        if label[j] < 0:
            label[j] = label[parent[j]]
    return label


def stca(problem: Problem, rule: str, params: STCAParams) -> Routes:
    """Routes of STCA with the cluster-assignment ``rule`` ``"any"`` (NA) or ``"end"`` (NE)."""
    if rule not in ("any", "end"):
        raise ValueError(f"rule must be 'any' or 'end', got {rule!r}")
    n, m = problem.num_uavs, problem.num_regions
    count = int(min(m, max(n, round(m / params.cluster_size))))
    label = density_peak_clusters(problem, count, params.bandwidth)
    dist = problem.distance
    finish = np.zeros(n)
    left = np.ones(m, dtype=bool)
    routes: list[list[int]] = [[] for _ in range(n)]
    while left.any():
        free = finish
        if problem.landed:
            ends = np.array([_end(route) for route in routes])
            free = finish + np.where(ends > 0, problem.flight_time[np.arange(n), ends, 0], 0.0)
        for i in np.argsort(free, kind="stable"):
            takeable = left & problem.can_scan[i]
            if takeable.any():
                break
        nodes = np.array([0] + [k + 1 for k in routes[i]]) if rule == "any" else np.array([_end(routes[i])])
        candidates = np.flatnonzero(takeable)
        reach = dist[np.ix_(nodes, candidates + 1)].min(axis=0)
        cluster = label[candidates[np.argmin(reach)]]
        members = list(np.flatnonzero(takeable & (label == cluster)))
        here = _end(routes[i])
        while members:
            q = int(np.argmin(dist[here, np.array(members) + 1]))
            k = int(members.pop(q))
            finish[i] += problem.flight_time[i, here, k + 1] + problem.scan_time[i, k]
            routes[i].append(k)
            left[k] = False
            here = k + 1
    return tuple(tuple(r) for r in routes)


def _end(route: list[int]) -> int:
    """Node where a route ends (0, the base, for an empty route)."""
    return route[-1] + 1 if route else 0


@register("stca-na", params=STCAParams)
def stca_na(problem: Problem, *, rng: np.random.Generator, time_limit: float | None = None,
            params: STCAParams | dict | None = None) -> Solution:
    """STCA with the nearest-to-any cluster assignment (deterministic; ``rng``, ``time_limit`` unused)."""
    return Solution(routes=stca(problem, "any", build_params(STCAParams, params)))


@register("stca-ne", params=STCAParams)
def stca_ne(problem: Problem, *, rng: np.random.Generator, time_limit: float | None = None,
            params: STCAParams | dict | None = None) -> Solution:
    """STCA with the nearest-to-end cluster assignment (deterministic; ``rng``, ``time_limit`` unused)."""
    return Solution(routes=stca(problem, "end", build_params(STCAParams, params)))
