"""OR-Tools' routing solver as a peer of ``bench peers`` (the optional ``bench`` extra): open routes through a
dummy end depot, one transit matrix per vehicle (``TF_ijk + TS_ik`` in ms), a time dimension with a global span
cost, regions restricted to the vehicles that can scan them; its search options (:class:`OrtoolsParams`) are
``--param ortools.KEY=VALUE``."""

from __future__ import annotations

import dataclasses
import time
from typing import TYPE_CHECKING

import numpy as np

from planner.errors import ParamError
from planner.params import check_range

if TYPE_CHECKING:
    from planner import Problem


@dataclasses.dataclass(frozen=True)
class OrtoolsParams:
    """OR-Tools' search options in :func:`ortools_routes` (``--param ortools.KEY=VALUE``).

    Parameters
    ----------
    first_solution
        a ``routing_enums_pb2.FirstSolutionStrategy`` name, e.g. ``SAVINGS``.
    metaheuristic
        a ``routing_enums_pb2.LocalSearchMetaheuristic`` name, e.g. ``TABU_SEARCH``.
    span_coefficient
        the time dimension's global span cost coefficient (0: the sum of the routes alone).
    """

    first_solution: str = "PATH_CHEAPEST_ARC"
    metaheuristic: str = "GUIDED_LOCAL_SEARCH"
    span_coefficient: int = 100

    def __post_init__(self):
        check_range("span_coefficient", self.span_coefficient, 0, 1_000_000)
        if self.first_solution in UNSUPPORTED_FIRST_SOLUTIONS:
            raise ParamError("first_solution", f"{self.first_solution} needs "
                                               f"{UNSUPPORTED_FIRST_SOLUTIONS[self.first_solution]}, which this "
                                               "model does not set")
        for name, enum in (("first_solution", "FirstSolutionStrategy"), ("metaheuristic", "LocalSearchMetaheuristic")):
            valid = ortools_enum_names(enum)
            if valid is not None and getattr(self, name) not in valid:
                usable = [v for v in valid if v not in UNSUPPORTED_FIRST_SOLUTIONS]
                raise ParamError(name, f"not an OR-Tools {enum} name; valid: {', '.join(usable)}")


UNSUPPORTED_FIRST_SOLUTIONS = {"EVALUATOR_STRATEGY": "a first solution evaluator", "SWEEP": "a sweep arranger"}
"""First solution strategies OR-Tools refuses on :func:`ortools_routes`' model, and what each would need."""


def ortools_enum(enum: str):
    """OR-Tools' enum ``routing_enums_pb2.<enum>.Value`` (``.keys()``: its names, ``.Value(name)``: a number)."""
    from ortools.constraint_solver import routing_enums_pb2

    return getattr(routing_enums_pb2, enum).Value


def ortools_enum_names(enum: str) -> tuple[str, ...] | None:
    """The names of ``routing_enums_pb2.<enum>``; None without OR-Tools."""
    return tuple(ortools_enum(enum).keys()) if ortools_available() else None


def ortools_available() -> bool:
    try:
        import ortools.constraint_solver.pywrapcp  # noqa: F401
    except ImportError:
        return False
    return True


def ortools_routes(problem: Problem, time_limit: float,
                   options: OrtoolsParams | None = None) -> tuple[tuple[int, ...], ...] | None:
    """Routes from OR-Tools' routing solver with a global span cost, within ``time_limit`` wall seconds, searched
    with ``options`` (default :class:`OrtoolsParams`: path-cheapest-arc, guided local search, span cost 100).

    Returns None if OR-Tools found no solution in time.
    """
    from ortools.constraint_solver import pywrapcp

    options = OrtoolsParams() if options is None else options

    start = time.perf_counter()
    n, m = problem.num_uavs, problem.num_regions
    scale = 1000.0  # ms: the routing library works in integers
    end = m + 1
    manager = pywrapcp.RoutingIndexManager(m + 2, n, [0] * n, [end] * n)
    routing = pywrapcp.RoutingModel(manager)
    scan = np.where(problem.can_scan, problem.scan_time, 0.0)
    transits = []
    for v in range(n):
        arc = np.zeros((m + 2, m + 2))
        arc[: m + 1, 1: m + 1] = problem.flight_time[v][:, 1:] + scan[v][None, :]
        np.fill_diagonal(arc, 0.0)
        transit = routing.RegisterTransitMatrix(np.rint(arc * scale).astype(np.int64).tolist())
        routing.SetArcCostEvaluatorOfVehicle(transit, v)
        transits.append(transit)
    horizon = int(np.rint(scale * (problem.flight_time.max() * (m + 1) + scan.max(axis=0).sum()))) + 1
    routing.AddDimensionWithVehicleTransits(transits, 0, horizon, True, "time")
    routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(options.span_coefficient)
    for k in range(m):
        forbidden = [int(v) for v in np.flatnonzero(~problem.can_scan[:, k])]
        if forbidden:
            routing.VehicleVar(manager.NodeToIndex(k + 1)).RemoveValues(forbidden)
    search = pywrapcp.DefaultRoutingSearchParameters()
    search.first_solution_strategy = ortools_enum("FirstSolutionStrategy").Value(options.first_solution)
    search.local_search_metaheuristic = ortools_enum("LocalSearchMetaheuristic").Value(options.metaheuristic)
    left = max(0.01, time_limit - (time.perf_counter() - start))
    search.time_limit.FromMilliseconds(max(10, int(left * 1000)))
    solution = routing.SolveWithParameters(search)
    if solution is None:
        return None
    routes = []
    for v in range(n):
        index = solution.Value(routing.NextVar(routing.Start(v)))
        route = []
        while not routing.IsEnd(index):
            route.append(manager.IndexToNode(index) - 1)
            index = solution.Value(routing.NextVar(index))
        routes.append(tuple(route))
    return tuple(routes)
