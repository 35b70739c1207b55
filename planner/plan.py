"""The result types every planner shares."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from planner.evaluate import Routes

STATUSES = ("optimal", "feasible", "no solution")


@dataclass(frozen=True)
class Solution:
    """What a planner function returns: routes and what the planner knows about them.

    Parameters
    ----------
    routes
        per UAV, region indices in visiting order.
    objective
        the makespan the planner believes its routes have, s (checked against the evaluator), or None.
    status
        ``"optimal"`` (proved), ``"feasible"`` or ``"no solution"``.
    extras
        planner-specific facts for ``plan.json`` (a MILP's bound and gap, iterations, ...).
    """

    routes: Routes
    objective: float | None = None
    status: str = "feasible"
    extras: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")
        object.__setattr__(self, "extras", MappingProxyType(dict(self.extras)))

    def __reduce__(self):  # pickled as its fields (a mapping proxy is not picklable), e.g. from a forked search
        return Solution, (self.routes, self.objective, self.status, dict(self.extras))


@dataclass(frozen=True)
class Plan:
    """A checked plan: routes with the evaluator's times.

    Attributes
    ----------
    routes
        per UAV, region indices in visiting order.
    finish_times
        ``[n]`` model finish time of each UAV (corrected Eq. 7), s.
    makespan
        ``max(finish_times)``, s.
    planner, seed
        how it was made.
    runtime
        wall time of the planner, s.
    status, message, extras
        as in :class:`Solution`; ``success`` is True unless no solution was found.
    """

    routes: Routes
    finish_times: np.ndarray
    makespan: float
    planner: str
    seed: int
    runtime: float
    status: str = "feasible"
    message: str = ""
    extras: Mapping = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status != "no solution"
