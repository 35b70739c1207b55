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
  set covering over the routes of every local optimum seen (:mod:`planner.search.route_pool`) may join routes of
  different local optima into a shorter plan, from which the search continues.

- **Population** (``population=K``; time limit, :data:`POPULATION_FROM` regions or more, no sorties): instead
  of one trajectory, a hybrid genetic search (:mod:`planner.search.population`) of ``K`` local optima, bred by
  order crossover and Split and educated by the descent (and ``polish`` perturbations). In paired runs it came
  far closer to mTSPLib's best-knowns than the iterated local search, and level with it or slightly behind on
  the paper's model: by default it runs only on instances with nothing to scan (:data:`ROUTING_POPULATION`).

- **Portfolio** (``workers=K``, time limit only): ``K`` independent searches at once, this process's on the run's
  generator and the others forked on generators spawned from it (:mod:`planner.portfolio`), the best plan kept.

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

Modules: the routes and their move arrays in :mod:`planner.search.route_state`, the moves between routes in
:mod:`planner.search.inter_route`, inside a route in :mod:`planner.search.intra_route`, the perturbation in
:mod:`planner.search.ruin_recreate`; the descent (:class:`Search`) and the driver (:func:`best`) here.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from planner.appa import appa
from planner.bounds import reach_lower_bound
from planner.errors import ParamError
from planner.evaluate import finish_times
from planner.exact import MAX_REGIONS, flyable_sets, optimal_plan
from planner.params import build_params, check_range
from planner.plan import Solution
from planner.portfolio import MAX_WORKERS, run_searches
from planner.problem import Problem
from planner.registry import register
from planner.sdf import short_distance_first
from planner.search.inter_route import InterRouteMoves
from planner.search.intra_route import IntraRouteMoves
from planner.search.population import CROSSOVERS, Population, capture
from planner.search.route_pool import RoutePool, recombine
from planner.search.route_state import TOL, RouteState, choose
from planner.search.ruin_recreate import ruin_recreate
from planner.stop import Deadline

log = logging.getLogger(__name__)

#: most perturbations of the ``best`` planner (about five minutes at 50 regions)
MAX_ITERATIONS = 100_000
#: from this many regions on, relocate and swap use neighbour lists by default (``LocalSearchParams.neighbours``)
GRANULAR_FROM = 150
#: most regions ``best`` hands to the subset dynamic programme (``LocalSearchParams.exact_max``)
EXACT_MAX = MAX_REGIONS
#: up to this many regions ``best`` computes :func:`planner.bounds.reach_lower_bound` and stops when a plan
#: meets it
BOUND_UP_TO = 300
#: fewest regions for which ``LocalSearchParams.population`` applies (below, the iterated local search runs)
POPULATION_FROM = 20
#: a forked search of ``workers`` may report this share of the time limit (+ 0.1 s) after the deadline
PORTFOLIO_GRACE = 0.02
#: ``population`` and ``polish`` by default on an instance with nothing to scan (every finite scan time 0: pure
#: routing, as mTSPLib), where paired runs put the population far ahead (mTSPLib's mean gap to the best-knowns at
#: 60 s: -0.04 % against +0.27 %; at 20 s 0.08 % against 0.54 %); elsewhere both default to off
ROUTING_POPULATION, ROUTING_POLISH = 8, 10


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
    stopping (0: the ``patience`` default); with ``population``, generations without a new best after which the
    population restarts (0: ``max(50, 10 population)``)."""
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
    best plan they make up (min-max set partitioning, :mod:`planner.search.route_pool`; 0: never)."""
    recombine_share: float = 0.05
    """Most of the time left one recombination may take (and at most 2 s)."""
    population: int = -1
    """With a time limit, from :data:`POPULATION_FROM` regions on and without sorties: run the hybrid genetic
    search of :mod:`planner.search.population` with this many individuals instead of the iterated local search
    (0: never; -1: :data:`ROUTING_POPULATION` on an instance with nothing to scan, else never);
    ``extras["best"]["iterations"]`` then counts its generations."""
    crossover: str = "ox"
    """The population's crossover: ``ox`` (order crossover and Split), ``lox`` (linear order crossover and Split),
    ``routes`` (keep routes, reinsert) or ``mixed`` (``lox`` or ``routes`` at random)."""
    polish: int = -1
    """The population polishes each child after its descent by perturbations until this many in a row fail to
    improve it (0: none; -1: :data:`ROUTING_POLISH` on an instance with nothing to scan, else none)."""
    workers: int = 1
    """With a time limit: run this many independent searches at once, this process's and the others' in forked
    processes (:mod:`planner.portfolio`, random generators spawned from the run's), and keep the best plan; 1: this
    process's only (also where it cannot fork)."""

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
        check_range("population", self.population, -1, 1000)
        check_range("polish", self.polish, -1, MAX_ITERATIONS)
        check_range("workers", self.workers, 1, MAX_WORKERS)
        if self.crossover not in CROSSOVERS:
            raise ParamError("crossover", f"must be one of {', '.join(CROSSOVERS)}, got {self.crossover!r}")


class Search:
    """The variable neighbourhood descent over ``state``: the moves of :class:`InterRouteMoves` and
    :class:`IntraRouteMoves`, each returning its best improving :data:`~planner.search.route_state.Move` or None."""

    def __init__(self, state: RouteState, neighbours: int = 0, pair_max: int = 0):
        self.state = state
        self.between = InterRouteMoves(state, neighbours, pair_max)
        self.within = IntraRouteMoves(state)
        self.relocate, self.swap = self.between.relocate, self.between.swap
        self.cross, self.pair_exact = self.between.cross, self.between.pair_exact
        self.two_opt, self.or_opt, self.intra_others = self.within.two_opt, self.within.or_opt, self.within.other_routes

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
        if choose(np.array([st.finish.max()]), np.array([st.finish.sum()]), finish.max(), finish.sum()) is not None:
            return True
        st.routes, st.finish = routes, finish
        st.refresh()
        return False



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
    deadline = Deadline(time_limit)
    proved = _proved(problem, params, time_limit)
    if proved is not None:
        log.info("best: solved by the subset dynamic programme, makespan %.1f s", proved.objective)
        return Solution(routes=proved.routes, objective=proved.objective, status="optimal",
                        extras={"best": {"method": "exact", "iterations": 0, "moves": 0, "restarts": 0}})
    bound = reach_lower_bound(problem) if problem.num_regions <= BOUND_UP_TO else 0.0
    if time_limit is None or params.workers == 1:
        return _improve(problem, rng, deadline, params, bound)
    # the forks' searches report nothing of their own: the portfolio's summary below says what each found
    found = run_searches(lambda r: _improve(problem, r, deadline, params, bound, report=r is rng), rng,
                         params.workers, deadline, grace=PORTFOLIO_GRACE * time_limit + 0.1,
                         enough=lambda s: s.status == "optimal")
    chosen = _best_of(found)
    info = chosen.extras["best"]
    log.info("best: %d searches (search 0 in this process), search %d's plan kept, makespans %s s", info["workers"],
             info["winner"], ", ".join("-" if v is None else f"{v:.1f}" for v in info["worker_makespans_s"]))
    return chosen


def _best_of(found: list[Solution | None]) -> Solution:
    """The plan of lowest makespan among the portfolio's (this process's first, None for a late fork; ties to the
    first), its extras telling how many searches ran, which won and what each found, and the anytime curve of the
    best plan any of them held at each moment."""
    done = [(k, s) for k, s in enumerate(found) if s is not None]
    winner, chosen = min(done, key=lambda item: (item[1].objective, item[0]))
    points = sorted(point for _, s in done for point in s.extras["best"]["anytime"])
    curve, low = [], math.inf
    for t, value in points:
        if value < low:
            curve.append([t, value])
            low = value
    info = {**chosen.extras["best"], "anytime": curve, "workers": len(found), "winner": winner,
            "worker_makespans_s": [None if s is None else round(s.objective, 3) for s in found]}
    return Solution(routes=chosen.routes, objective=chosen.objective, status=chosen.status, extras={"best": info})


def _improve(problem: Problem, rng: np.random.Generator, deadline: Deadline, params: LocalSearchParams,
             bound: float, *, report: bool = True) -> Solution:
    """APPA's plan improved by the iterated local search (or the population) until ``deadline`` (whose seconds
    are the budget) or the iteration cap; a plan that meets ``bound`` s is optimal. ``report``: log its summary."""
    budget = deadline.seconds
    cap = params.iterations or (params.default_iterations if budget is None else 0)
    start = appa(problem, rng=rng, time_limit=None if budget is None else params.appa_share * budget, params=None)
    state = RouteState(problem, start.routes)
    start_makespan = float(state.finish.max())
    near = params.neighbours or (30 if problem.num_regions >= GRANULAR_FROM else 0)
    search = Search(state, near, params.pair_max)
    moves = search.descend(deadline)
    best_routes = [list(r) for r in state.routes]
    best_finish = state.finish.copy()
    iteration = since_best = 0
    # with a time limit, the anytime curve: (s since the start, best makespan s) at APPA's plan, after the first
    # descent and at every improvement (none without one: a run without a clock stays the same on any machine)
    curve = [] if budget is None else [(deadline.elapsed(), start_makespan), (deadline.elapsed(),
                                                                               float(best_finish.max()))]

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
        return bool(best_finish.max() <= bound * (1 + TOL))

    evolved = None
    routing = not np.any(problem.scan_time[np.isfinite(problem.scan_time)])  # nothing to scan
    size = params.population if params.population >= 0 else (ROUTING_POPULATION if routing else 0)
    polish = params.polish if params.polish >= 0 else (ROUTING_POLISH if routing else 0)
    if budget is not None and size and m >= POPULATION_FROM and not problem.sorties:
        def on_best(person):  # the anytime curve, and the bound test reads best_finish
            nonlocal best_finish
            best_finish = person.finish
            curve.append((deadline.elapsed(), float(best_finish.max())))

        population = Population(search, rng, size, params.crossover, polish, params.ruin_max, params.diversify)
        evolved = population.run(capture(state), lambda: at_bound() or deadline(), on_best)
        best_routes, best_finish, moves = evolved.routes, evolved.finish, moves + evolved.moves
        iteration, restarts = evolved.generations, evolved.restarts
    while evolved is None and not at_bound() and not deadline() and (cap == 0 or iteration < cap):
        if stale >= patience:
            if budget is None:
                break
            restarts += 1
            state.routes = [list(r) for r in best_routes]
            state.finish = best_finish.copy()
            state.refresh()
            share = params.restart_share if restarts % 2 else 1.0  # every other one rebuilds the whole plan
            ruin_recreate(state, rng, params.ruin_max, count=max(2, math.ceil(share * m)))
            moves += search.descend(deadline)
            stale = since_best = 0
            if state.finish.max() < best_finish.max() - TOL * best_finish.max():
                best_routes = [list(r) for r in state.routes]
                best_finish = state.finish.copy()
                if budget is not None:
                    curve.append((deadline.elapsed(), float(best_finish.max())))
            continue
        current_routes = [list(r) for r in state.routes]
        current_finish = state.finish.copy()
        ruin_recreate(state, rng, params.ruin_max)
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
        if state.finish.max() < best_finish.max() - TOL * best_finish.max():
            best_routes = [list(r) for r in state.routes]
            best_finish = state.finish.copy()
            since_best = stale = 0
            if budget is not None:
                curve.append((deadline.elapsed(), float(best_finish.max())))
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
    if report:
        log.info("best: %d iterations, %d moves, %d restarts, makespan %.1f s (APPA %.1f s, bound %.1f s)", iteration,
                 moves, restarts, makespan, start_makespan, bound)
    return Solution(routes=tuple(tuple(int(k) for k in r) for r in best_routes), objective=makespan,
                    status="optimal" if at_bound() else "feasible",
                    extras={"best": {"method": "population" if evolved else "local search",
                                     "iterations": iteration, "moves": moves,
                                     "restarts": restarts, "recombinations": recombinations,
                                     "recombined": recombined,
                                     "start_makespan_s": round(start_makespan, 3),
                                     "lower_bound_s": round(bound, 3),
                                     **({"anytime": [[round(t, 3), round(v, 3)] for t, v in curve]}
                                        if budget is not None else {})}})
