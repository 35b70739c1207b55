"""SDF, "short distance first": the paper's baseline [33] (Chen, Du, Lu, Chen, SOSE 2019), as reconstructed here.

The paper gives SDF one sentence: it allocates regions by distance and, like STCA, "ignores the optimisation of
visiting orders" (docs/paper-reading.md, erratum 9). The reconstruction is list scheduling with a distance rule:

- the UAV that would be free earliest (smallest current finish time, corrected Eq. 7) takes, among the remaining
  regions it can scan (``V_ij > 0``), the one whose centre is nearest to where it is (the base, then its last
  region); it flies there, scans it, and the loop repeats until no region is left;
- if the earliest-free UAV can scan none of the remaining regions, the next-earliest UAV is taken (the same
  rule APPA's Algorithm 1 uses, erratum 3); among UAVs free at the same time the one of largest scan
  capacity ``Vmax_i W_i`` goes first, then the lower index (:func:`planner.greedy.list_schedule`);
- the visiting order is the order of allocation: nothing is reordered afterwards.

It differs from APPA's Algorithm 1 only in the choice rule (shortest distance instead of the largest effective
time ratio, Eq. 9) and in having no order optimisation. Deterministic; it has no parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.evaluate import Routes
from planner.greedy import list_schedule
from planner.params import build_params
from planner.plan import Solution
from planner.problem import Problem
from planner.registry import register


def short_distance_first(problem: Problem) -> Routes:
    """Per UAV, the regions in the order the short-distance-first rule hands them out."""

    def nearest(uav: int, last: int, candidates: np.ndarray) -> int:
        return candidates[np.argmin(problem.distance[last, candidates + 1])]

    return list_schedule(problem, nearest)


@dataclass(frozen=True)
class SDFParams:
    """SDF has no parameters; any given one is refused (:func:`planner.params.build_params`)."""


@register("sdf", params=SDFParams)
def sdf(problem: Problem, *, rng: np.random.Generator, time_limit: float | None = None,
        params: SDFParams | dict | None = None) -> Solution:
    """Short distance first (no parameters; ``rng`` and ``time_limit`` are unused)."""
    build_params(SDFParams, params)
    return Solution(routes=short_distance_first(problem))
