"""The exact method: a complete mixed-integer model of the paper's Sect. 3.2, solved with PuLP (CBC or HiGHS).

The printed model (Eq. 3-8) lacks flow conservation and subtour elimination and asks the last region of a route
to be left (docs/paper-reading.md, erratum 2). This module solves the model below, whose optimum is exactly the makespan
the evaluator computes (corrected Eq. 7: take-off to the end of the last scan, no return leg; with the
``"landed"`` objective the return ``TF_ik0`` from the last region ``k`` is added).

The times are the problem's ``flight_time`` and ``scan_time``, which need be neither symmetric nor metric:
every bound below is a shortest path over the UAV's own directed flight times, so each stays valid for
given (asymmetric, non-metric) times.

Model
-----
``c_ijk = TF_ijk + TS_ik`` (s) is what UAV ``i`` spends flying from node ``j`` (0 = base) to region ``k`` and
scanning it. Binary ``x_ijk`` exists only where ``V_ik > 0`` and, for ``j`` a region, ``V_ij > 0``; binary
``y_ik = sum_j x_ijk`` (UAV ``i`` scans region ``k``) is a variable of its own so that the solver branches on
the assignment, where the model's difficulty lies.

- every region is entered exactly once: ``sum_i y_ik = 1``;
- every UAV leaves the base at most once: ``sum_k x_i0k <= 1``;
- flow conservation: UAV ``i`` leaves region ``j`` at most as often as it enters it (the last region of a route
  is left by nobody; no return leg), ``sum_k x_ijk <= y_ij``; a UAV serves a region only if it takes off,
  ``y_ij <= sum_k x_i0k``;
- subtour elimination by time propagation over the finish time ``t_k`` of region ``k``,
  ``t_k >= t_j + sum_i (c_ijk + M_jk) x_ijk - M_jk``, aggregated over UAVs (only one UAV enters ``k``, so this
  dominates the per-UAV constraints) with the tightest valid ``M_jk = ub_j - lb_k`` (``ub_j = UB``,
  ``lb_k = min_i lb_ik``, ``lb_ik = TF_i0k + TS_ik``); from the base ``t_k >= sum_i c_i0k x_i0k``, and
  ``t_k >= sum_i lb_ik y_ik``;
- makespan ``C >= t_k`` for every region and ``C >= sum_jk c_ijk x_ijk`` for every UAV (its route time, exact
  once subtours are gone: this row, not ``t``, carries the LP bound); minimise ``C``. For ``"landed"``, with
  ``last_ik = y_ik - sum_l x_ikl`` (1 exactly for the last region of a route), the route rows add
  ``sum_k TF_ik0 last_ik`` and the region rows read ``C >= t_k + sum_i TF_ik0 last_ik``.

Time propagation was chosen over a single-commodity flow because its ``t_k`` are the finish times themselves:
the same variables carry the bounds ``lb_k <= t_k <= C <= UB`` that tighten every ``M_jk``, where a flow's
big-M is the region count. Subtours are not what makes the model hard: with every subtour elimination
constraint (GSEC) separated exactly at the root, the LP bound rose by under 0.01 % on 12 regions. The gap is
the fractional assignment, which the rows below attack.

Cuts and speed-ups, each valid for at least one optimal plan:

- warm start (``warm_start``): by default APPA improved by the ``best`` planner's local search, else APPA
  alone; its makespan ``UB`` bounds ``C`` and every ``t_k`` from above. With no warm start
  ``UB`` is the time of the slowest UAV flying every region it can by its costliest arcs;
- static lower bounds on ``C``: ``max_k min_i (lb_ik + home_ik)`` (some UAV must reach and scan every region;
  ``home_ik``, the shortest flight from ``k`` back to the base, counts only for ``"landed"``) and the load
  bound ``sum_k min_i w_ik / n``, ``w_ik`` the cheapest kept arc of UAV ``i`` into ``k``;
- load rows ``C >= sum_k w_ik y_ik`` and knapsack rows ``sum_k w_ik y_ik <= UB`` (from which the solvers
  derive cover cuts): on 15 regions they cut the time to optimality several-fold;
- 2-cycle cuts (the size-2 GSECs) ``x_ijk + x_ikj <= y_ij`` and ``<= y_ik``: they forbid a fractional
  pair of regions entering each other cheaply and lift the root bound by about 1 %;
- arc elimination: ``x_ijk`` is dropped when ``lb_ij + c_ijk + home_ik > UB`` (UAV ``i`` could not finish
  before the warm start's makespan even reaching ``j`` by its shortest flight), so no plan better than the
  warm start uses it;
- symmetry breaking for identical UAVs (same speed, swath, scan speeds and times): of two identical UAVs ``a < b``,
  ``b`` may serve region ``k`` only if ``a`` serves a region of lower index, ``y_bk <= sum_{k' < k} y_ak'``.
  The warm start is permuted among identical UAVs to satisfy it.

``status`` is ``"optimal"`` when the solver proved it (within the relative gap ``gap``, default ``1e-6``);
when the time limit stops it, the best plan found (the warm start if the solver found none better) is returned
as ``"feasible"`` with the solver's lower bound. ``extras["milp"]`` holds ``status``, ``bound_s`` (lower bound
on the makespan, s), ``gap`` (relative), ``solver``, the solver's own status, ``objective_s`` (the solver's
``C``), the warm start and the model size. The reported objective is the route-time rows' value at the
returned arcs, which :func:`planner.solve` checks against the evaluator.

``time_limit`` is wall-clock seconds for the whole call (how CBC and HiGHS are run and stopped in it:
:mod:`planner.milp_solver`). If the solver stops before finding a better plan, fails or is killed, the warm
start is returned as ``"feasible"`` (a warning logged on failure).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.appa import appa
from planner.errors import ParamError
from planner.evaluate import Routes, makespan, normalise_routes
from planner.milp_solver import SOLVERS, run_solver, translate_status
from planner.params import build_params, check_range
from planner.plan import Solution
from planner.problem import Problem
from planner.registry import PLANNERS, register
from planner.search.local_search import MAX_ITERATIONS
from planner.stop import Deadline

if TYPE_CHECKING:  # PuLP (and HiGHS) are imported only when a model is built, so registering stays cheap
    import pulp

log = logging.getLogger(__name__)

#: the warm starts, and the rounds of local search of the default one
WARM_STARTS, WARM_ITERATIONS = ("best", "appa", "none"), 1000


@dataclass(frozen=True)
class MILPParams:
    """Options of the MILP planner.

    Attributes
    ----------
    solver, gap
        ``"cbc"`` (bundled with PuLP) or ``"highs"`` (highspy); the relative optimality gap at which it stops and
        reports ``"optimal"``.
    warm_start
        the plan the solver starts from, whose makespan bounds ``C`` and eliminates arcs: ``"best"`` (APPA
        improved by ``warm_iterations`` rounds of the ``best`` planner's local search: 3-8 s of CPU at 10-20
        regions on the development machine, where 300 rounds take 1-2.5 s), ``"appa"`` or ``"none"``. It gets
        at most a fifth of ``time_limit`` (``warm_iterations`` with another warm start is refused).
    symmetry, threads
        add the symmetry-breaking constraints for identical UAVs; the solver's threads.
    """

    solver: str = "cbc"
    gap: float = 1e-6
    warm_start: str = "best"
    warm_iterations: int = WARM_ITERATIONS
    symmetry: bool = True
    threads: int = 1

    def __post_init__(self):
        if self.solver not in SOLVERS:
            raise ParamError("solver", f"must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        if self.warm_start not in WARM_STARTS:
            raise ParamError("warm_start", f"must be one of {', '.join(WARM_STARTS)}, got {self.warm_start!r}")
        check_range("warm_iterations", self.warm_iterations, 1, MAX_ITERATIONS)
        if self.warm_start != "best" and self.warm_iterations != WARM_ITERATIONS:
            raise ParamError("warm_iterations", f"counts the rounds of warm_start=best, not of {self.warm_start}")
        check_range("gap", self.gap, 0, 1, high_open=True)
        check_range("threads", self.threads, 1, 1024)


def identical_uavs(problem: Problem) -> list[list[int]]:
    """Groups (of two or more) of UAVs with equal speed, swath, scan speeds, scan and flight times, each in
    index order."""
    groups: list[list[int]] = []
    for i in range(problem.num_uavs):
        for group in groups:
            a = group[0]
            if (problem.max_speed[a] == problem.max_speed[i] and problem.scan_width[a] == problem.scan_width[i]
                    and np.array_equal(problem.scan_speed[a], problem.scan_speed[i])
                    and np.array_equal(problem.scan_time[a], problem.scan_time[i])
                    and np.array_equal(problem.flight_time[a], problem.flight_time[i])):
                group.append(i)
                break
        else:
            groups.append([i])
    return [g for g in groups if len(g) > 1]


def order_identical(routes: Routes, groups: list[list[int]]) -> Routes:
    """``routes`` with the routes of every group of identical UAVs sorted by lowest region index, empty last.

    Identical UAVs are interchangeable, so the plan's makespan is unchanged; the result satisfies the
    symmetry-breaking constraints of :func:`build_model`.
    """
    out = list(routes)
    for group in groups:
        ordered = sorted((routes[i] for i in group), key=lambda r: min(r) if r else math.inf)
        for i, route in zip(group, ordered):
            out[i] = route
    return tuple(out)


@dataclass
class Model:
    """The PuLP problem and its variables.

    ``arcs[(i, j, k)]`` is ``x_ijk`` (``j`` a node: 0 = base, ``j + 1`` region ``j``; ``k`` a 0-based region) and
    ``cost`` its ``c_ijk`` (s); ``assign[(i, k)]`` is ``y_ik``; ``finish[k]`` is ``t_k`` (s); ``span`` is ``C`` (s);
    ``lower_bound`` the static bound on ``C`` (s); ``returns`` is ``[n, m]`` ``TF_ik0``, the return after region
    ``k`` counted by the objective (zeros for ``"scanned"``), s.
    """

    lp: pulp.LpProblem
    arcs: dict[tuple[int, int, int], pulp.LpVariable]
    cost: dict[tuple[int, int, int], float]
    assign: dict[tuple[int, int], pulp.LpVariable]
    finish: list[pulp.LpVariable]
    span: pulp.LpVariable
    lower_bound: float
    returns: np.ndarray


class BuildStopped(Exception):
    """The time limit passed while the model was being built."""


def shortest_flights(problem: Problem, stop=None) -> np.ndarray:
    """``[n, m + 1, m + 1]`` shortest flight time of each UAV from node to node through any nodes, s.

    The flight times need not obey the triangle inequality nor be symmetric (Floyd-Warshall on each UAV's
    directed times); for times derived from Euclidean distances it is the direct flight. ``stop`` as in
    :func:`build_model`.
    """
    reach = np.array(problem.flight_time)
    for via in range(reach.shape[1]):
        if stop is not None and via % 16 == 0 and stop():
            raise BuildStopped
        np.minimum(reach, reach[:, :, via, None] + reach[:, None, via, :], out=reach)
    return reach


def earliest_finish(problem: Problem, reach: np.ndarray | None = None) -> np.ndarray:
    """``[n, m]`` lower bound on when UAV ``i`` can finish scanning region ``k``, s (inf where ``V_ik = 0``).

    The shortest flight from the base to ``k`` (``reach``, from :func:`shortest_flights` if not given) plus
    ``TS_ik``.
    """
    reach = shortest_flights(problem) if reach is None else reach
    return np.where(problem.can_scan, reach[:, 0, 1:] + problem.scan_time, np.inf)


def least_return(problem: Problem, reach: np.ndarray | None = None) -> np.ndarray:
    """``[n, m]`` lower bound on the time from the end of region ``k``'s scan to the end of UAV ``i``'s route in
    the objective's sense: the shortest flight home for ``"landed"``, 0 for ``"scanned"``, s."""
    if not problem.landed:
        return np.zeros((problem.num_uavs, problem.num_regions))
    reach = shortest_flights(problem) if reach is None else reach
    return reach[:, 1:, 0].copy()


def arc_costs(problem: Problem, upper_bound: float, reach: np.ndarray | None = None,
              stop=None) -> dict[tuple[int, int, int], float]:
    """``c_ijk = TF_ijk + TS_ik`` (s) of every arc kept in the model (the module docstring says which)."""
    ts, tf, can = problem.scan_time, problem.flight_time, problem.can_scan
    reach = shortest_flights(problem) if reach is None else reach
    earliest = earliest_finish(problem, reach)
    home = least_return(problem, reach)
    slack = 1e-9 * upper_bound + 1e-6
    cost: dict[tuple[int, int, int], float] = {}
    for i in range(problem.num_uavs):
        if stop is not None and stop():
            raise BuildStopped
        scannable = np.flatnonzero(can[i])
        # into[j, k]: c_i,j+1,k between scannable regions, and whether the arc can lie on a plan within the bound
        into = tf[i][np.ix_(scannable + 1, scannable + 1)] + ts[i, scannable][None, :]
        keep = earliest[i, scannable][:, None] + into + home[i, scannable][None, :] <= upper_bound + slack
        np.fill_diagonal(keep, False)
        for column, k in enumerate(scannable.tolist()):
            cost[i, 0, k] = float(tf[i, 0, k + 1] + ts[i, k])
            for row in np.flatnonzero(keep[:, column]).tolist():
                cost[i, int(scannable[row]) + 1, k] = float(into[row, column])
    return cost


def _variable(lp: pulp.LpProblem, name: str, low: float | None = None, up: float | None = None,
              cat: str = "Continuous") -> pulp.LpVariable:
    import pulp

    add = getattr(lp, "add_variable", None)  # PuLP >= 3.3; direct construction is deprecated there
    return add(name, low, up, cat=cat) if add is not None else pulp.LpVariable(name, low, up, cat=cat)


def build_model(problem: Problem, upper_bound: float, groups: list[list[int]], stop=None) -> Model:
    """The MILP of the module docstring; ``upper_bound`` (s) is a makespan some plan achieves.

    ``stop`` (a callable, e.g. a :class:`Deadline`) is polled every few hundred rows; when it says so the build
    raises :class:`BuildStopped` (a large model takes seconds to build).
    """
    import pulp

    polls = [0]

    def poll():
        polls[0] += 1
        if stop is not None and polls[0] % 64 == 0 and stop():
            raise BuildStopped

    n, m = problem.num_uavs, problem.num_regions
    reach = shortest_flights(problem, stop)
    earliest = earliest_finish(problem, reach)  # lb_ik
    first = earliest.min(axis=0)  # lb_k
    home = least_return(problem, reach)
    cost = arc_costs(problem, upper_bound, reach, stop)
    weight = np.full((n, m), np.inf)  # w_ik: cheapest arc of UAV i into k
    for (i, _, k), c in cost.items():
        weight[i, k] = min(weight[i, k], c)
    load_bound = float(weight.min(axis=0).sum()) / n
    lower_bound = min(max(float((earliest + home).min(axis=0).max()), load_bound), upper_bound)
    returns = np.where(problem.can_scan, problem.flight_time[:, 1:, 0], 0.0) if problem.landed else np.zeros((n, m))

    lp = pulp.LpProblem("makespan", pulp.LpMinimize)
    x = {}
    for a in cost:
        poll()
        x[a] = _variable(lp, "x_{}_{}_{}".format(*a), cat=pulp.LpBinary)
    y = {(i, k): _variable(lp, f"y_{i}_{k}", cat=pulp.LpBinary)
         for i in range(n) for k in range(m) if problem.can_scan[i, k]}
    t = [_variable(lp, f"t_{k}", float(first[k]), upper_bound) for k in range(m)]
    span = _variable(lp, "C", lower_bound, upper_bound)
    lp += span

    into = {key: [] for key in y}
    out_of = {(i, j): [] for i in range(n) for j in range(m + 1)}
    by_pair: dict[tuple[int, int], list[tuple[int, pulp.LpVariable]]] = {}
    for (i, j, k), var in x.items():
        into[i, k].append(var)
        out_of[i, j].append(var)
        by_pair.setdefault((j, k), []).append((i, var))
    for (i, k), var in y.items():
        poll()
        lp += var == pulp.lpSum(into[i, k]), f"assign_{i}_{k}"

    def home_after(i: int, k: int):
        """``TF_ik0 last_ik``: the return counted if region ``k`` ends UAV ``i``'s route (0 for scanned)."""
        return float(returns[i, k]) * (y[i, k] - pulp.lpSum(out_of[i, k + 1]))

    for k in range(m):
        poll()
        lp += pulp.lpSum(y[i, k] for i in range(n) if (i, k) in y) == 1, f"enter_{k}"
        if problem.landed:
            lp += span >= t[k] + pulp.lpSum(home_after(i, k) for i in range(n) if (i, k) in y), f"span_{k}"
        else:
            lp += span >= t[k], f"span_{k}"
        lp += t[k] >= pulp.lpSum(float(earliest[i, k]) * y[i, k] for i in range(n) if (i, k) in y), f"first_{k}"
    for i in range(n):
        take_off = pulp.lpSum(out_of[i, 0])
        mine = [k for k in range(m) if (i, k) in y]
        lp += take_off <= 1, f"base_{i}"
        poll()
        route = pulp.lpSum(c * x[a] for a, c in cost.items() if a[0] == i)
        if problem.landed:
            route += pulp.lpSum(home_after(i, k) for k in mine)
        lp += span >= route, f"route_{i}"
        load = pulp.lpSum(float(weight[i, k]) * y[i, k] for k in mine)
        lp += span >= load, f"load_{i}"
        lp += load <= upper_bound, f"knapsack_{i}"
        for j in mine:
            poll()
            lp += pulp.lpSum(out_of[i, j + 1]) <= y[i, j], f"flow_{i}_{j}"
            lp += y[i, j] <= take_off, f"takeoff_{i}_{j}"
    for (j, k), arcs in by_pair.items():
        poll()
        if j == 0:
            lp += t[k] >= pulp.lpSum(cost[i, 0, k] * var for i, var in arcs), f"time_0_{k}"
            continue
        big = upper_bound - float(first[k])  # M_jk = ub_j - lb_k
        lp += t[k] - t[j - 1] >= pulp.lpSum((cost[i, j, k] + big) * var for i, var in arcs) - big, f"time_{j}_{k}"
    for (i, j, k), var in x.items():
        poll()
        back = x.get((i, k + 1, j - 1))
        if j > 0 and j - 1 < k and back is not None:
            lp += var + back <= y[i, j - 1], f"pair_{i}_{j - 1}_{k}_a"
            lp += var + back <= y[i, k], f"pair_{i}_{j - 1}_{k}_b"
    for group in groups:
        for a, b in zip(group, group[1:]):
            for k in range(m):
                poll()
                if (b, k) in y:
                    lp += y[b, k] <= pulp.lpSum(y[a, q] for q in range(k) if (a, q) in y), f"symmetry_{b}_{k}"
    return Model(lp=lp, arcs=x, cost=cost, assign=y, finish=t, span=span, lower_bound=lower_bound,
                 returns=returns)


def set_start(model: Model, problem: Problem, routes: Routes) -> None:
    """Give every variable of ``model`` its value in the plan ``routes`` (the MIP start)."""
    for var in (*model.arcs.values(), *model.assign.values()):
        var.setInitialValue(0)
    upper = model.span.upBound
    for i, route in enumerate(routes):
        clock, prev = 0.0, 0
        for k in route:
            model.arcs[i, prev, k].setInitialValue(1)
            model.assign[i, k].setInitialValue(1)
            clock += model.cost[i, prev, k]
            model.finish[k].setInitialValue(min(clock, upper))
            prev = k + 1
    model.span.setInitialValue(min(makespan(problem, routes), upper))


def extract_routes(model: Model, problem: Problem) -> Routes | None:
    """The routes encoded by the solver's ``x`` values, or None if they do not form a plan."""
    chosen = {a for a, var in model.arcs.items() if var.value() is not None and var.value() > 0.5}
    routes = []
    for i in range(problem.num_uavs):
        route, node = [], 0
        while True:
            nxt = [k for (u, j, k) in chosen if u == i and j == node]
            if len(nxt) != 1 or len(route) > problem.num_regions:
                break
            route.append(nxt[0])
            node = nxt[0] + 1
        routes.append(tuple(route))
    try:
        return normalise_routes(problem, routes)
    except ValueError:
        return None


def model_makespan(model: Model, routes: Routes) -> float:
    """``max_i sum c_ijk`` over the arcs of ``routes`` (plus the return after the last region for
    ``"landed"``), the makespan as the MILP's coefficients state it, s."""
    spans = []
    for i, route in enumerate(routes):
        nodes = [0, *(k + 1 for k in route)]
        span = sum(model.cost[i, j, k] for j, k in zip(nodes, route))
        spans.append(span + float(model.returns[i, route[-1]]) if route else span)
    return max(spans)


def warm_start(problem: Problem, params: MILPParams, rng: np.random.Generator,
               time_limit: float | None) -> Routes | None:
    """The starting plan named by ``params.warm_start`` (None for ``"none"``)."""
    if params.warm_start == "none":
        return None
    if params.warm_start == "best":
        found = PLANNERS["best"](problem, rng=rng, time_limit=time_limit,
                                 params={"iterations": params.warm_iterations, "exact_max": 0})
    else:
        found = appa(problem, rng=rng, time_limit=time_limit)
    return normalise_routes(problem, found.routes)


def _unsolved(problem: Problem, start: Routes, bound: float, params: MILPParams, why: str) -> Solution:
    """``start`` as a ``"feasible"`` plan when the solver never ran (``why``); ``bound``: a lower bound, s."""
    objective = makespan(problem, start)
    bound = min(bound, objective)
    info = {"status": "feasible", "bound_s": round(bound, 3),
            "gap": round((objective - bound) / objective, 6) if objective > 0 else 0.0, "solver": params.solver,
            "solver_status": f"not started: {why}", "warm_start": params.warm_start, "objective_s": round(objective, 3)}
    return Solution(routes=start, objective=objective, status="feasible", extras={"milp": info})


@register("milp", params=MILPParams)
def milp(problem: Problem, *, rng: np.random.Generator, time_limit: float | None = None,
         params: MILPParams | dict | None = None) -> Solution:
    """Minimum-makespan plan by the MILP of the module docstring.

    ``time_limit`` (wall s) covers the warm start (at most a fifth of it), the model build and the solver.
    ``rng`` drives only the warm start.
    """
    import pulp

    params = build_params(MILPParams, params)
    stop = Deadline(time_limit)
    groups = identical_uavs(problem) if params.symmetry else []
    start = warm_start(problem, params, rng, None if time_limit is None else 0.2 * time_limit)
    if start is not None:
        start = order_identical(start, groups)
        upper_bound = makespan(problem, start)
    else:  # every UAV flying every region it can, each entered by its costliest arc: no plan takes longer
        cost = problem.flight_time[:, :, 1:] + problem.scan_time[:, None, :]
        spans = np.where(problem.can_scan[:, None, :], cost, 0.0).max(axis=1).sum(axis=1)
        if problem.landed:  # and home by the costliest return
            spans = spans + np.where(problem.can_scan, problem.flight_time[:, 1:, 0], 0.0).max(axis=1)
        upper_bound = float(spans.max())
    if start is not None and stop.remaining() is not None and stop.remaining() <= 0:
        log.info("milp: no time left after the warm start; returning it")
        bound = float(earliest_finish(problem).min(axis=0).max())  # some UAV must reach and scan each region
        return _unsolved(problem, start, bound, params, "no time left")
    try:
        model = build_model(problem, upper_bound, groups, stop)
    except BuildStopped:
        model = None
    if model is None or (stop.remaining() is not None and stop.remaining() <= 0):
        if start is None:
            info = {"status": "no solution", "solver": params.solver, "warm_start": params.warm_start,
                    "solver_status": "not started: the time limit passed while building the model"}
            return Solution(routes=((),) * problem.num_uavs, status="no solution", extras={"milp": info})
        log.info("milp: the time limit passed while building the model; returning the warm start")
        bound = float(problem.scan_time.min(axis=0).max())  # some UAV scans each region
        return _unsolved(problem, start, bound, params, "the time limit passed while building the model")
    size = {"binaries": len(model.arcs) + len(model.assign), "constraints": model.lp.numConstraints()}
    if start is not None:
        set_start(model, problem, start)
    remaining = stop.remaining()
    if remaining is not None and remaining <= 0:
        raw, bound, routes = "not started: no time left", -math.inf, None
        status = "feasible" if start is not None else "no solution"
    else:
        try:
            raw, bound = run_solver(model.lp, params.solver, params.gap, params.threads, remaining)
            routes = extract_routes(model, problem)
            status = translate_status(params.solver, raw, routes is not None or start is not None)
        except pulp.PulpSolverError as exc:
            log.warning("milp: %s failed (%s); returning the warm start", params.solver, exc)
            raw, bound, routes = f"solver error: {exc}", -math.inf, None
            status = "feasible" if start is not None else "no solution"
    solver_span = float(model.span.value()) if routes is not None and model.span.value() is not None else None
    if start is not None and (routes is None or model_makespan(model, routes) > model_makespan(model, start)):
        routes, solver_span = start, None
    bound = max(bound, model.lower_bound)
    info = {"status": status, "bound_s": round(bound, 3), "gap": None, "solver": params.solver,
            "solver_status": raw, "warm_start": params.warm_start, **size}
    if routes is None:
        return Solution(routes=((),) * problem.num_uavs, status="no solution", extras={"milp": info})
    objective = model_makespan(model, routes)
    bound = min(bound, objective)
    info["bound_s"] = round(bound, 3)
    info["gap"] = round((objective - bound) / objective, 6) if objective > 0 else 0.0
    info["objective_s"] = round(solver_span if solver_span is not None else objective, 3)
    log.info("milp (%s): %s, makespan %.1f s, bound %.1f s, gap %.2g", params.solver, status, objective, bound,
             info["gap"])
    return Solution(routes=routes, objective=objective, status=status, extras={"milp": info})
