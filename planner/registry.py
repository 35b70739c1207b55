"""The registry of planners and the one entry point, :func:`solve`."""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from planner.errors import ParamError, PlannerLimit
from planner.evaluate import finish_times, normalise_routes
from planner.params import build_params, param_names
from planner.plan import Plan, Solution
from planner.problem import Problem

log = logging.getLogger(__name__)


class PlannerFn(Protocol):
    """Every planner: ``fn(problem, *, rng, time_limit, params) -> Solution``.

    ``rng`` is the run's one random generator; ``time_limit`` is wall seconds or None; ``params`` is None,
    the planner's parameter dataclass, or a mapping of overrides.
    """

    def __call__(self, problem: Problem, *, rng: np.random.Generator, time_limit: float | None,
                 params: Any) -> Solution: ...


PLANNERS: dict[str, PlannerFn] = {}
#: the planner :func:`solve` (and the command line's ``--planner``) uses when none is named
DEFAULT_PLANNER = "best"
#: planners that optimise the sorties of battery-limited UAVs (assignment, order and cut points); the others
#: plan one flight per UAV, which :func:`solve` then splits into sorties (:mod:`planner.sorties`)
SORTIE_PLANNERS = frozenset({"best", "exact"})
#: planners that draw no random number, so a seed changes nothing (``exact`` falls back on ``sdf``'s plan)
SEEDLESS_PLANNERS = frozenset({"exact", "sdf", "stca-na", "stca-ne"})
#: planners that keep no clock, so a time limit changes nothing they do (they take milliseconds)
UNTIMED_PLANNERS = frozenset({"sdf", "stca-na", "stca-ne"})


@dataclass(frozen=True)
class PlannerInfo:
    """What a planner takes: its parameter dataclass (None: no parameters) and the most regions it solves."""

    params: type | None = None
    max_regions: int | None = None

    @property
    def param_names(self) -> tuple[str, ...]:
        return param_names(self.params)


#: a wall time ``t`` keeps a time limit ``T`` when ``t <= 1.05 T + 0.5`` s (every planner's promise)
TIME_LIMIT_TOLERANCE = (1.05, 0.5)


def kept_limit(seconds: float, limit: float) -> bool:
    """Whether ``seconds`` of wall time keep the time limit ``limit`` s (:data:`TIME_LIMIT_TOLERANCE`)."""
    scale, extra = TIME_LIMIT_TOLERANCE
    return seconds <= scale * limit + extra


#: per planner name, what it takes (filled by :func:`register`)
PLANNER_INFO: dict[str, PlannerInfo] = {}


def register(name: str, *, params: type | None = None,
             max_regions: int | None = None) -> Callable[[PlannerFn], PlannerFn]:
    """Decorator adding a planner to :data:`PLANNERS` under ``name``, with its parameter dataclass ``params``
    and its region limit ``max_regions`` (see :func:`check_input`)."""

    def add(fn: PlannerFn) -> PlannerFn:
        if name in PLANNERS:
            raise ValueError(f"planner {name!r} registered twice")
        PLANNERS[name] = fn
        PLANNER_INFO[name] = PlannerInfo(params, max_regions)
        return fn

    return add


def check_input(method: str, *, num_regions: int | None = None, params: Mapping | Any | None = None) -> None:
    """Refuse what the planner ``method`` cannot take, before any work: more regions than it solves
    (:class:`PlannerLimit`), a parameter it does not have (:class:`ParamError`, listing those it has) or a
    parameter value out of its range (:class:`ParamError` from its dataclass).

    Raises ``ValueError`` for an unknown ``method``."""
    if method not in PLANNERS:
        raise ValueError(f"unknown planner {method!r}; choose one of: {', '.join(sorted(PLANNERS))}")
    info = PLANNER_INFO.get(method)
    if info is None:  # added to PLANNERS by hand: nothing known to check
        return
    if num_regions is not None and info.max_regions is not None and num_regions > info.max_regions:
        raise PlannerLimit(method, f"solves at most {info.max_regions} regions, this problem has {num_regions}")
    if isinstance(params, Mapping):
        names = info.param_names
        unknown = sorted(set(params) - set(names))
        if unknown:
            have = f"its parameters: {', '.join(names)}" if names else "it takes no parameters"
            raise ParamError(unknown[0], f"planner {method!r} has no parameter {unknown[0]!r}; {have}")
        if info.params is not None:
            build_params(info.params, params)


def unused_inputs(method: str, params: Mapping | Any | None = None) -> frozenset[str]:
    """Which of ``seed`` and ``time_limit`` the planner ``method`` ignores with ``params``: those of
    :data:`SEEDLESS_PLANNERS` and :data:`UNTIMED_PLANNERS`, and the seed of ``milp`` without a warm start (its
    only random draws)."""
    warm = params.get("warm_start") if isinstance(params, Mapping) else getattr(params, "warm_start", None)
    unused = set()
    if method in SEEDLESS_PLANNERS or (method == "milp" and warm == "none"):
        unused.add("seed")
    if method in UNTIMED_PLANNERS:
        unused.add("time_limit")
    return frozenset(unused)


def solve(problem: Problem, method: str = DEFAULT_PLANNER, *, seed: int = 0, time_limit: float | None = None,
          params: Mapping | Any | None = None) -> Plan:
    """Plan ``problem`` with the planner named ``method`` (default :data:`DEFAULT_PLANNER`); the result is
    checked by the evaluator.

    Raises
    ------
    PlannerLimit, ParamError
        (:mod:`planner.errors`) for a problem or a parameter the planner refuses: input errors.
    ValueError
        for an unknown ``method`` (the message lists the valid ones), or if the planner returns an
        invalid plan or misreports its makespan (a bug in the planner).
    """
    check_input(method, num_regions=problem.num_regions, params=params)
    planner = PLANNERS[method]
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    splitting = problem.sorties and method not in SORTIE_PLANNERS
    # the others plan one flight per UAV, as the paper defines them; the evaluator then splits it (a pass after)
    solution = planner(problem.replace(endurance=None) if splitting else problem, rng=rng, time_limit=time_limit,
                       params=params)
    runtime = time.perf_counter() - start
    if splitting:
        status = "feasible" if solution.status == "optimal" else solution.status
        solution = dataclasses.replace(solution, objective=None, status=status)
    if solution.status == "no solution":
        n = problem.num_uavs
        return Plan(routes=((),) * n, finish_times=np.full(n, np.nan), makespan=float("nan"), planner=method,
                    seed=seed, runtime=runtime, status=solution.status, message="no solution found",
                    extras=solution.extras)
    routes = normalise_routes(problem, solution.routes)
    finish = finish_times(problem, routes)
    makespan = float(finish.max())
    if solution.objective is not None and not np.isclose(solution.objective, makespan, rtol=1e-6, atol=1e-6):
        raise ValueError(f"planner {method!r} reported makespan {solution.objective} but its routes take "
                         f"{makespan}")
    log.info("%s: makespan %.1f s in %.3f s (%s)", method, makespan, runtime, solution.status)
    return Plan(routes=routes, finish_times=finish, makespan=makespan, planner=method, seed=seed,
                runtime=runtime, status=solution.status, message=solution.status, extras=solution.extras)
