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

``time_limit`` is wall-clock seconds for the whole call. CBC runs as a subprocess in a process group of its
own, with its model, start and solution files (``.mps``, ``.mst``, ``.sol``) in a private temporary folder: a
little before the deadline it is told to stop (``-sec`` in CPU seconds, as the bundled CBC 2.10.3 can crash
counting wall seconds under short limits, and SIGINT on the wall clock, on which CBC stops and writes its
best solution) and at the deadline it is killed if it has not stopped; it is killed,
and its folder removed, whenever the call ends (solved, stopped, an exception, Ctrl-C, SIGTERM, interpreter
exit), and it dies with the process on Linux (``PR_SET_PDEATHSIG``) even when that is SIGKILLed. HiGHS runs in
process with its own wall-clock ``time_limit`` and stops on Ctrl-C. If the solver stops before finding a
better plan, fails or is killed, the warm start is returned as ``"feasible"`` (a warning logged on failure).
"""

from __future__ import annotations

import atexit
import logging
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.appa import appa
from planner.errors import ParamError
from planner.evaluate import Routes, makespan, normalise_routes
from planner.local_search import MAX_ITERATIONS
from planner.params import build_params, check_range
from planner.plan import Solution
from planner.problem import Problem
from planner.registry import register
from planner.stop import Deadline

if TYPE_CHECKING:  # PuLP (and HiGHS) are imported only when a model is built, so registering stays cheap
    import pulp

log = logging.getLogger(__name__)

SOLVERS = ("cbc", "highs")
WARM_STARTS = ("best", "appa", "none")


@dataclass(frozen=True)
class MILPParams:
    """Options of the MILP planner.

    Attributes
    ----------
    solver
        ``"cbc"`` (bundled with PuLP) or ``"highs"`` (highspy).
    gap
        relative optimality gap at which the solver stops and reports ``"optimal"``.
    warm_start
        the plan the solver starts from, whose makespan bounds ``C`` and eliminates arcs: ``"best"`` (APPA
        improved by ``warm_iterations`` rounds of the ``best`` planner's local search: 3-8 s of CPU at 10-20
        regions on the development machine, where 300 rounds take 1-2.5 s), ``"appa"`` or ``"none"``. It gets
        at most a fifth of ``time_limit``.
    symmetry
        add the symmetry-breaking constraints for identical UAVs.
    threads
        solver threads.
    """

    solver: str = "cbc"
    gap: float = 1e-6
    warm_start: str = "best"
    warm_iterations: int = 1000
    symmetry: bool = True
    threads: int = 1

    def __post_init__(self):
        if self.solver not in SOLVERS:
            raise ParamError("solver", f"must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        if self.warm_start not in WARM_STARTS:
            raise ParamError("warm_start", f"must be one of {', '.join(WARM_STARTS)}, got {self.warm_start!r}")
        check_range("warm_iterations", self.warm_iterations, 1, MAX_ITERATIONS)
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


@contextmanager
def _silent_stdout():
    """Discard what C code writes to file descriptor 1 (HiGHS prints a banner when first constructed)."""
    sys.stdout.flush()
    saved, sink = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(sink, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(sink)


def _highs_warm(**options):
    """PuLP's HiGHS interface, silent, plus a MIP start taken from the variables' initial values."""
    import pulp

    class _HiGHSWarm(pulp.HiGHS):
        def createAndConfigureSolver(self, lp):  # noqa: N802 (PuLP's name)
            with _silent_stdout():
                super().createAndConfigureSolver(lp)

        def callSolver(self, lp):  # noqa: N802 (PuLP's name)
            import highspy

            start = highspy.HighsSolution()
            start.col_value = [float(v.varValue) if v.varValue is not None else 0.0 for v in lp.variables()]
            start.value_valid = True
            lp.solverModel.setSolution(start)
            lp.solverModel.HandleKeyboardInterrupt = True  # solve() (not run()) then stops on Ctrl-C
            lp.solverModel.solve()

    return _HiGHSWarm(**options)


def translate_status(solver: str, raw: str, has_incumbent: bool) -> str:
    """The planner's status (``"optimal" | "feasible" | "no solution"``) for a backend's status string.

    ``raw`` is CBC's ``Result - ...`` log line text or HiGHS's model status name. Raises ``RuntimeError`` for a
    status that contradicts the model (which always contains a feasible plan) or that is unknown.
    """
    if solver == "cbc":
        proved = raw.startswith("Optimal solution found")
        stopped = raw.startswith(("Stopped on", "User ctrl-c", "Problem is stopped"))
    else:
        proved = raw == "kOptimal"
        stopped = raw in ("kTimeLimit", "kInterrupt", "kIterationLimit", "kSolutionLimit")
    if proved and has_incumbent:
        return "optimal"
    if stopped:
        return "feasible" if has_incumbent else "no solution"
    raise RuntimeError(f"{solver} ended with status {raw!r}, which a plan-containing model cannot have")


_CBC_RESULT = re.compile(r"^Result - (.*)$", re.M)
_CBC_BOUND = re.compile(r"^(?:Lower bound|Objective value):\s*(\S+)", re.M)


#: CBC is asked to stop (``-sec`` CPU s, SIGINT on the wall clock) this share of its time (+ 0.5 s, at most
#: half its time or 5 s) before the deadline, so that it writes its best solution (it can take a second to
#: react on a loaded machine); it is killed at the deadline
CBC_MARGIN = 0.1
#: process groups of the CBC subprocesses running now, killed at interpreter exit
_RUNNING: set[int] = set()


def run_solver(model: Model, params: MILPParams, time_limit: float | None) -> tuple[str, float]:
    """Solve ``model`` in place within ``time_limit`` wall s; returns the backend's raw status and its lower
    bound on ``C``, s."""
    if params.solver == "highs":
        solver = _highs_warm(msg=False, timeLimit=time_limit, gapRel=params.gap, gapAbs=1e-6,
                             threads=params.threads, mip_feasibility_tolerance=1e-9)
        model.lp.solve(solver)
        highs = model.lp.solverModel
        raw = str(highs.getModelStatus()).rsplit(".", 1)[-1]
        bound = highs.getInfo().mip_dual_bound
        return raw, float(bound)
    return run_cbc(model, params, time_limit)


def run_cbc(model: Model, params: MILPParams, time_limit: float | None) -> tuple[str, float]:
    """Solve ``model`` with PuLP's bundled CBC in a subprocess stopped at ``time_limit`` wall s (module
    docstring); returns CBC's status line text and its lower bound on ``C``, s.

    Raises ``pulp.PulpSolverError`` if CBC fails without a status.
    """
    import pulp

    deadline = None if time_limit is None else time.monotonic() + time_limit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # PuLP 3.3 deprecates its bundled CBC
        cbc = pulp.PULP_CBC_CMD(msg=False, gapRel=params.gap, gapAbs=1e-6, threads=params.threads, warmStart=True,
                                timeMode="cpu", options=["integerT 1e-9"])
    folder = Path(tempfile.mkdtemp(prefix="milp-cbc-"))
    try:
        with _terminate_as_exit():
            mps, start, solution, log_path = (folder / name for name in ("model.mps", "start.mst", "model.sol",
                                                                         "cbc.log"))
            columns, column_names, row_names, _ = model.lp.writeMPS(str(mps), rename=1)
            cbc.writesol(str(start), model.lp, columns, column_names, row_names)
            args = [cbc.path, str(mps), "-mips", str(start)]
            margin = 0.0
            if deadline is not None:
                budget = max(deadline - time.monotonic(), 0.0)
                margin = min(CBC_MARGIN * budget + 0.5, 0.5 * budget, 5.0)
                args += ["-sec", f"{max(budget - margin, 0.01):.3f}"]
            for option in cbc.options + cbc.getOptions():
                args += ["-" + option.split()[0], *option.split()[1:]]
            args += ["-solve", "-printingOptions", "all", "-solution", str(solution)]
            with open(log_path, "w") as log_file:
                finished = _run_group(args, log_file, folder, deadline, margin)
            text = log_path.read_text(errors="replace")
            if not finished:
                log.info("milp: cbc killed at the wall-clock deadline")
                return "Stopped on wall-clock deadline (cbc killed)", -math.inf
            raw = _cbc_status(text)
            if solution.exists():
                _, values, *_ = cbc.readsol_MPS(str(solution), model.lp, columns, column_names, row_names)
                if values:
                    model.lp.assignVarsVals(values)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    values = {}
    for match in _CBC_BOUND.finditer(text):
        values[match.group(0).split(":")[0]] = match.group(1)
    bound = values.get("Lower bound", values.get("Objective value") if raw.startswith("Optimal") else None)
    try:
        bound = float(bound) if bound is not None else -math.inf
    except ValueError:
        bound = -math.inf
    log.debug("cbc: %s, bound %s", raw, bound)
    return raw, bound


def _cbc_status(text: str) -> str:
    """CBC's ``Result - ...`` text, or ``Problem is stopped`` (a time limit hit before branch and bound).

    Raises ``pulp.PulpSolverError`` if the log has neither (CBC failed).
    """
    import pulp

    result = _CBC_RESULT.search(text)
    if result:
        return result.group(1).strip()
    if re.search(r"^Problem is stopped", text, re.M):
        return "Problem is stopped (time limit before branch and bound)"
    last = text.strip().splitlines()[-1:] or ["no output"]
    raise pulp.PulpSolverError(f"cbc ended without a result ({last[0][:200]})")


def _run_group(args: list[str], out, folder: Path, deadline: float | None, margin: float) -> bool:
    """Run ``args`` in a new process group (output to ``out``, working folder ``folder``) until it exits or
    the ``deadline`` (``time.monotonic()`` s) passes: SIGINT (CBC then stops and writes its best solution)
    ``margin`` s before, SIGKILL at it. True if it exited before the SIGKILL. The group is killed whenever
    this returns or raises."""
    process = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=folder,
                               start_new_session=True, preexec_fn=_die_with_parent)
    _RUNNING.add(process.pid)
    try:
        if deadline is None:
            process.wait()
            return True
        try:
            process.wait(timeout=max(deadline - margin - time.monotonic(), 0.0))
            return True
        except subprocess.TimeoutExpired:
            _signal_group(process.pid, signal.SIGINT)
        try:
            process.wait(timeout=max(deadline - time.monotonic(), 0.0))
            return True
        except subprocess.TimeoutExpired:
            return False
    finally:
        _signal_group(process.pid, signal.SIGKILL)
        process.wait()
        _RUNNING.discard(process.pid)


def _signal_group(pgid: int, signum: int) -> None:
    try:
        os.killpg(pgid, signum)
    except (ProcessLookupError, PermissionError):
        pass


@atexit.register
def _kill_running() -> None:
    """Kill every CBC process group still running (interpreter exit)."""
    for pgid in list(_RUNNING):
        _signal_group(pgid, signal.SIGKILL)


def _die_with_parent() -> None:  # pragma: no cover (runs in the child)
    """In the child before exec: on Linux ask for SIGKILL when the parent dies (``PR_SET_PDEATHSIG``)."""
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


@contextmanager
def _terminate_as_exit():
    """While inside, SIGTERM (if its action is the default, in the main thread) raises ``SystemExit(143)``,
    so ``finally`` blocks kill the solver and remove its files before the process ends."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def terminate(signum, frame):
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def warm_start(problem: Problem, params: MILPParams, rng: np.random.Generator,
               time_limit: float | None) -> Routes | None:
    """The starting plan named by ``params.warm_start`` (None for ``"none"``)."""
    if params.warm_start == "none":
        return None
    if params.warm_start == "best":
        from planner.registry import PLANNERS

        found = PLANNERS["best"](problem, rng=rng, time_limit=time_limit,
                                 params={"iterations": params.warm_iterations, "exact_max": 0})
    else:
        found = appa(problem, rng=rng, time_limit=time_limit)
    return normalise_routes(problem, found.routes)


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
        objective = makespan(problem, start)
        bound = min(float(earliest_finish(problem).min(axis=0).max()), objective)  # some UAV must do each
        info = {"status": "feasible", "bound_s": round(bound, 3),
                "gap": round((objective - bound) / objective, 6) if objective > 0 else 0.0, "solver": params.solver,
                "solver_status": "not started: no time left", "warm_start": params.warm_start,
                "objective_s": round(objective, 3)}
        log.info("milp: no time left after the warm start; returning it")
        return Solution(routes=start, objective=objective, status="feasible", extras={"milp": info})
    try:
        model = build_model(problem, upper_bound, groups, stop)
    except BuildStopped:
        model = None
    if model is None or (stop.remaining() is not None and stop.remaining() <= 0):
        if start is None:
            info = {"status": "no solution", "solver": params.solver, "warm_start": params.warm_start,
                    "solver_status": "not started: the time limit passed while building the model"}
            return Solution(routes=((),) * problem.num_uavs, status="no solution", extras={"milp": info})
        objective = makespan(problem, start)
        bound = min(float(problem.scan_time.min(axis=0).max()), objective)  # some UAV scans each region
        info = {"status": "feasible", "bound_s": round(bound, 3),
                "gap": round((objective - bound) / objective, 6) if objective > 0 else 0.0, "solver": params.solver,
                "solver_status": "not started: the time limit passed while building the model",
                "warm_start": params.warm_start, "objective_s": round(objective, 3)}
        log.info("milp: the time limit passed while building the model; returning the warm start")
        return Solution(routes=start, objective=objective, status="feasible", extras={"milp": info})
    size = {"binaries": len(model.arcs) + len(model.assign), "constraints": model.lp.numConstraints()}
    if start is not None:
        set_start(model, problem, start)
    remaining = stop.remaining()
    if remaining is not None and remaining <= 0:
        raw, bound, routes = "not started: no time left", -math.inf, None
        status = "feasible" if start is not None else "no solution"
    else:
        try:
            raw, bound = run_solver(model, params, remaining)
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
