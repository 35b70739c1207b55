"""Flight-time costs: the time each UAV takes to fly each region's sweeps and each transit, as the simulator flies.

The paper's model (Eq. 1-2) times a region as ``A / (V W)`` and a transit as centre-to-centre distance at
``Vmax``. The vehicles fly something else: a take-off climb, a stop-and-go or a rounded corner at every line
end, speed changes that take effect late, entries and exits at the corners of each field, a return and a
landing. This module times all of that with the simulator's own models, so the planner optimises what the
simulation, and the autopilot it is calibrated on, will fly: a multirotor's with the leg model
(:mod:`mission.stages.multirotor_costs`), a fixed wing's or VTOL's with the fixed-wing model
(:mod:`mission.stages.wing_costs`), both behind the same functions.

A region can be flown by several *patterns* (its lines from each corner, forwards or backwards); which one
flies depends on where the UAV comes from and goes next. Costs therefore come in two grades:

- an **estimate** for every UAV and region, from the region's minimum rotated rectangle (line count, line
  length, corners), vectorised, so costs for hundreds of regions build in a second or two;
- the **exact** patterns of the sweeps the mission layer exports, computed for the (UAV, region) pairs a plan
  uses; along a route, the pattern of every region is chosen by dynamic programming and the route's time is
  then what the simulator flies, to rounding.

A problem's ``flight_time[i, j, k]`` is the time of UAV ``i`` from the end of region ``j``'s last line (node 0:
the take-off command) to the start of region ``k``'s first line, corner blends included, minus nothing else;
``scan_time[i, k]`` is the fastest pattern of ``k``; ``flight_time[i, k, 0]`` is the return and landing. Where
the planner pairs patterns that cannot both fly, :func:`mission.stages.route_timing.refine` corrects the arcs it
used to their exact value, so re-planning on the corrected problem converges on a plan whose predicted times are
its flown times.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from mission.model.scenario import Scenario
from mission.stages import flight_table, multirotor_costs, wing_costs
from mission.stages.detours import check_reachable
from mission.stages.direction_search import FULL_SEARCH, DirectionSearch, relative_time
from mission.stages.missions import angle_for
from mission.stages.patterns import FAR_FROM, Patterns, Rectangles, near_pairs
from mission.stages.route_timing import FLOWN_S_PER_S, PLAN_TO_LOAD, RouteTiming, flown_timing, route_timing
from mission.stages.workers import (
    MIN_ITEMS,
    cores,
    is_shared,
    parallel_map,
    pool_speedup,
    shared_array,
    worker_pool,
)
from planner import Problem

#: up to this many (UAV, region) pairs that can scan, every pair is timed exactly from the start (the sweep
#: direction search takes a fraction of a second per pair); beyond, pairs are estimated until a plan uses them
EXACT_PAIRS = 40
#: from this many regions on, the UAVs' matrices are built over the cores (fewer build faster than a pool starts)
POOL_REGIONS = 100
#: regions made exact at most to estimate the exact timing of a first plan (:meth:`FlightCosts.exact_reserve`; one
#: per 40 regions: a field's direction search takes 6-70 ms by its shape, so eight of a thousand were 40 % off)
RESERVE_SAMPLE = 24
#: batches a plan's exact timing under a deadline goes in, the search made coarser between them if it would not
#: end in time (on workers forked once for all of them; each batch's last tasks leave a worker idle)
DEADLINE_BATCHES = 5


class FlightCosts:
    """Flight-time costs of a scenario for every UAV and region, refined to exact on the pairs plans use.

    ``sweep_angle`` fixes sweep directions as in :func:`mission.stages.missions.build_missions`. Up to
    ``exact_pairs`` scanning (UAV, region) pairs are all timed exactly at once; more are estimated first.
    ``search``: how much of the sweep direction search runs for the pairs made exact
    (:class:`mission.stages.direction_search.DirectionSearch`; less after :meth:`coarser`). ``shaped``: the
    multirotors' estimates scaled by each region's shape too (:meth:`_shape_estimates`; the fixed wings' always
    are), for plans that get few rounds.
    """

    def __init__(self, scenario: Scenario, *, sweep_angle: float | Mapping[str, float] | None = None,
                 exact_pairs: int = EXACT_PAIRS, search: DirectionSearch = FULL_SEARCH, shaped: bool = False):
        self.scenario = scenario
        self.sweep_angle = sweep_angle
        self.search = search
        self.n, self.m = len(scenario.uavs), len(scenario.regions)
        self.models = tuple(wing_costs if uav.fixed_wing else multirotor_costs for uav in scenario.uavs)
        self.vehicles = tuple(model.vehicle(scenario, uav) for model, uav in zip(self.models, scenario.uavs))
        self.scan_speed = np.array([[r.scan_speed.get(u.id, 0.0) for r in scenario.regions] for u in scenario.uavs])
        self._rect = Rectangles.of(scenario)
        # at a thousand fields the arcs between fields far apart are estimated on one pattern each (the matrices
        # build in a fifth of the time); every arc a plan flies is timed exactly all the same
        self._near = near_pairs(self._rect.corners.mean(axis=1)) if self.m >= FAR_FROM else None
        self.patterns: list[list[Patterns]] = [list(model.estimates(scenario, vehicle, self._rect))
                                               for model, vehicle in zip(self.models, self.vehicles)]
        pairs = np.argwhere(self.scan_speed > 0)
        if len(pairs) > exact_pairs:  # a fixed wing's always, a multirotor's when ``shaped``
            self._shape_estimates([model for model in dict.fromkeys(self.models)
                                   if shaped or model is wing_costs])
        self._estimated = [list(row) for row in self.patterns]  # the estimates, kept to calibrate the others
        self._matrices: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._changed: dict[int, set[int]] = {}  # per UAV, regions made exact since its matrix was built
        self._routes: dict[tuple[int, tuple[int, ...], str], RouteTiming] = {}
        # per direction search other than this one's, patterns a reserve sample timed with it (stored if it comes)
        self._probes: dict[DirectionSearch, dict[tuple[int, int], Patterns]] = {}
        if len(pairs) <= exact_pairs:
            self.make_exact_all((int(i), int(k)) for i, k in pairs)

    def _shape_estimates(self, models: Sequence) -> None:
        """Scale the estimates of ``models`` (cost modules) of each region by its shape (``shape_factor`` of
        :mod:`mission.stages.multirotor_costs` and of :mod:`mission.stages.wing_costs`, one layout, for the UAV of
        that model that scans it fastest on the estimates): a field's cells and extra turns cost every UAV alike.
        Over 572 multirotor pairs of a generated 1000-field survey, exact / estimated time 1.16 +- 0.16 before, 0.93
        +- 0.08 after; over 20 of its fields for a fixed wing 2.6 before, 1.10 +- 0.28 after. A multirotor's make a
        first round's plan better (a time-limited plan may get one round or two), but over four rounds without a
        limit the estimates calibrated on exact patterns (:meth:`calibrate`) did better without it (REPRODUCTION.md,
        *1000 fields x 50 UAVs, end to end*). A fixed wing's rectangles are too far off for the rounds to mend:
        without a limit, two generated 100-field, 10-UAV fleets with a fixed wing and a VTOL flew 6.5 and 4.2 %
        faster with theirs shaped."""
        for model in models:
            group = [i for i in range(self.n) if self.models[i] is model]
            tasks = self._fastest(group, range(self.m))
            for (_, k), factor in zip(tasks, parallel_map(self._shape_factor, tasks, min_items=POOL_REGIONS)):
                for i in group:
                    self.patterns[i][k] = dataclasses.replace(self.patterns[i][k],
                                                              time=self.patterns[i][k].time * factor)

    def _fastest(self, uavs: Sequence[int], regions: Iterable[int]) -> list[tuple[int, int]]:
        """``(uav, region)`` for each of ``regions`` that one of ``uavs`` can scan: the one of them whose patterns
        of it are fastest now (on the estimates: likely the one a plan gives it; the first on ties)."""
        fastest = np.array([[p.time.min() for p in self.patterns[i]] for i in uavs])
        out = []
        for k in regions:
            can = [j for j, i in enumerate(uavs) if self.scan_speed[i, k] > 0]
            if can:
                out.append((uavs[min(can, key=lambda j: fastest[j, k])], k))
        return out

    def _typical(self, regions: Iterable[int]) -> list[tuple[int, int]]:
        """``(uav, region)`` for each of ``regions``: of the UAVs that can scan it, the one whose fastest estimated
        pattern is the median (the lower one of an even count, ties in the UAVs' order). A plan spreads the fields over
        the fleet: over the 998 pairs of a 1000-field, 50-UAV plan, the exact patterns took 5.2 s to time, those of
        the fastest UAV of each field 4.4 s (fewer lines)."""
        out = []
        for k in regions:
            can = np.flatnonzero(self.scan_speed[:, k] > 0)
            if len(can):
                times = np.array([self.patterns[i][k].time.min() for i in can])
                out.append((int(can[np.argsort(times, kind="stable")[(len(can) - 1) // 2]]), k))
        return out

    def _shape_factor(self, pair: tuple[int, int]) -> float:
        """One region's shape factor for one UAV, by its model (a worker's task)."""
        uav, region = pair
        r = self.scenario.regions[region]
        return self.models[uav].shape_factor(r, self.scenario.uavs[uav], self._rect, region,
                                             angle_for(self.sweep_angle, r.id))

    # -- exact patterns ---------------------------------------------------------------------------------
    def make_exact(self, uav: int, region: int) -> Patterns:
        """The exact patterns of ``region`` for ``uav`` (computed once: the sweep direction search is slow)."""
        if not self.patterns[uav][region].exact:
            self._store(uav, region, self._exact((uav, region)))
        return self.patterns[uav][region]

    def make_exact_all(self, pairs: Iterable[tuple[int, int]], *, deadline: float | None = None,
                       give_up: bool = False) -> bool:
        """The exact patterns of every ``(uav, region)`` pair not yet exact, computed over this machine's cores
        when there are many (:func:`mission.stages.workers.parallel_map`; the same patterns as one by one).

        With a ``deadline`` (``time.perf_counter()`` s) many pairs go in :data:`DEADLINE_BATCHES` batches, and after
        each the direction search is made coarser (:meth:`coarser`) while the rest, at the pace measured so far,
        would end past it: the exact timing of a plan keeps its time limit when its estimate was short. With
        ``give_up``, the rest is left undone once even the coarsest search would end past it (what is not needed
        whole: a candidate plan). Returns whether every pair is exact."""
        todo = [pair for pair in dict.fromkeys(pairs) if not self.patterns[pair[0]][pair[1]].exact]
        size = max(1, len(todo) if deadline is None else max(MIN_ITEMS, -(-len(todo) // DEADLINE_BATCHES)))
        spent, done = 0.0, 0
        with worker_pool(self._exact_task, len(todo)) as map_items:
            for lo in range(0, len(todo), size):
                # not those a coarser search's reserve probe made exact since (stored by coarser())
                batch = [pair for pair in todo[lo:lo + size] if not self.patterns[pair[0]][pair[1]].exact]
                started = time.perf_counter()
                for (uav, region), patterns in zip(batch, map_items([(pair, self.search) for pair in batch])):
                    self._store(uav, region, patterns)
                spent, done = spent + time.perf_counter() - started, done + min(size, len(todo) - lo)
                rest = len(todo) - done
                if deadline is not None and rest:
                    pace = spent / done
                    while time.perf_counter() + pace * rest > deadline and (
                            ratio := self.coarser(past_deadline=True)):
                        spent *= ratio
                        pace *= ratio
                    if give_up and time.perf_counter() + pace * rest > deadline:
                        return False
        return True

    def coarser(self, *, past_deadline: bool = False) -> float:
        """A cheaper direction search for the pairs made exact from now on (:meth:`DirectionSearch.coarser`, with
        ``past_deadline`` one step further): how a plan fits the exact timing of a thousand fields into its time
        limit (the sweeps 0.14, 0.53, 0.68, 1.27 and 2.51 % slower than the full search's from one step to the
        coarsest). Returns the expected ratio of its time per field to the search's before
        (:data:`~mission.stages.direction_search.SEARCH_TIME`),
        0 if it is the last already; the pairs already exact are kept."""
        before, coarser = self.search, self.search.coarser(past_deadline=past_deadline)
        if coarser is None:
            return 0.0
        self.search = coarser
        for (uav, region), patterns in self._probes.pop(coarser, {}).items():
            if not self.patterns[uav][region].exact:
                self._store(uav, region, patterns)
        return relative_time(coarser, before)

    def coarsest(self) -> DirectionSearch:
        """The cheapest direction search :meth:`coarser` comes to from this one."""
        return self.search.coarsest()

    def calibrate(self) -> int:
        """Scale each estimated pattern time by how far the estimates of its region were off where it is exact:
        per region, the mean ratio of exact to estimated fastest pattern over the UAVs of the same cost model
        (multirotor, fixed wing) that have it exact (a field's cells, holes and extra turns cost every UAV alike).
        Returns how many estimates changed."""
        changed = 0
        groups = [[i for i in range(self.n) if self.models[i] is model] for model in set(self.models)]
        for k in range(self.m):
            for same in groups:
                ratios = [self.patterns[i][k].time.min() / self._estimated[i][k].time.min() for i in same
                          if self.patterns[i][k].exact and self._estimated[i][k].time.min() > 0]
                if not ratios:
                    continue
                ratio = float(np.mean(ratios))
                for i in same:
                    current, estimate = self.patterns[i][k], self._estimated[i][k]
                    if current.exact or self.scan_speed[i, k] <= 0:
                        continue
                    scaled = estimate.time * ratio
                    if not np.array_equal(scaled, current.time):
                        self._store(i, k, dataclasses.replace(estimate, time=scaled))
                        changed += 1
        return changed

    def exact_reserve(self, search: DirectionSearch | None = None) -> float:
        """Wall seconds a first plan's exact timing is expected to take: the exact patterns of every region that
        has none yet, for one UAV each, spread over the cores. Timed on a few of them, made exact now (each for
        a typical UAV of those that can scan it, :meth:`_typical`), and scaled by the
        regions' holes (a hole about doubles a region's direction search: the decomposition's cells) and passes.
        With a ``search`` other than this model's the sample is timed with it and kept aside, stored only if
        :meth:`coarser` comes to it (how a plan probes the cheapest search before it knows which it can afford)."""
        search = self.search if search is None else search
        todo = [k for k in range(self.m) if not any(self.patterns[i][k].exact for i in range(self.n))]
        if not todo:
            return 0.0
        share = cores()
        count = min(len(todo), RESERVE_SAMPLE, max(share, len(todo) // 40))
        sample = todo[::max(1, len(todo) // count)][:count]
        weight = {k: (1.0 + len(r.polygon.interiors)) * (2.0 if getattr(r, "crosshatch", False) else 1.0)
                  for k, r in ((k, self.scenario.regions[k]) for k in todo)}
        chosen = self._typical(sample)
        started = time.perf_counter()
        probes = self._probes.setdefault(search, {}) if search != self.search else None
        for uav, k in chosen:  # here, in turn: the time of one pattern
            if probes is None:
                self.make_exact(uav, k)
            elif (uav, k) not in probes:
                probes[(uav, k)] = self._exact((uav, k), search)
        each = (time.perf_counter() - started) / sum(weight[k] for k in sample)
        rest = len(todo) - len(sample)
        speedup = pool_speedup(rest) if rest >= MIN_ITEMS else 1.0
        return each * (sum(weight.values()) - sum(weight[k] for k in sample)) / speedup

    def _exact(self, pair: tuple[int, int], search: DirectionSearch | None = None) -> Patterns:
        """The exact patterns of one ``(uav, region)`` pair (a worker's task), by this model's direction search
        or ``search``."""
        uav, region = pair
        r = self.scenario.regions[region]
        return self.models[uav].exact_patterns(r, self.vehicles[uav], angle_for(self.sweep_angle, r.id),
                                               search=self.search if search is None else search)

    def _exact_task(self, task: tuple[tuple[int, int], DirectionSearch]) -> Patterns:
        """:meth:`_exact` of ``task`` ``(pair, search)`` (a worker's task: the search goes with it, as the workers
        of a plan's exact timing are forked once and the search may be made coarser between its batches)."""
        pair, search = task
        return self._exact(pair, search)

    def _store(self, uav: int, region: int, patterns: Patterns) -> None:
        """Keep ``patterns`` as ``uav``'s of ``region``; its matrix, if built, is to be updated there."""
        self.patterns[uav][region] = patterns
        if uav in self._matrices:
            self._changed.setdefault(uav, set()).add(region)

    def from_point(self, uav: int, region: int, point) -> float:
        """The time, s, ``uav`` takes from ``point`` (local m, already at its altitude) to the end of ``region``'s
        fastest exact pattern: the transit at ``Vmax_i`` and the pattern (how a re-plan in flight starts)."""
        return self.models[uav].from_point(self.vehicles[uav], self.make_exact(uav, region), point)

    # -- the planner's problem --------------------------------------------------------------------------
    def problem(self, objective: str = "scanned",
                overrides: Mapping[tuple[int, int, int], float] | None = None, *,
                donor: Problem | None = None) -> Problem:
        """The planner's problem on these costs; ``overrides`` maps ``(uav, j, k)`` nodes to exact arc costs
        (pattern of ``k`` included) that replace the estimates. ``donor``: a problem of this scenario the caller
        drops with this call, whose flight table is overwritten instead of a new one allocated
        (:func:`~mission.stages.flight_table.donated`); the workers that build whole matrices write their rows of a
        table in shared memory (as this one makes it), here those of any other."""
        if self.scenario.airspace is not None and donor is None:
            check_reachable(self.scenario, self.vehicles, self.scan_speed)
        scan = np.full((self.n, self.m), np.inf)
        flight = flight_table.donated(donor, (self.n, self.m + 1, self.m + 1))
        if flight is None:
            flight = shared_array((self.n, self.m + 1, self.m + 1))
        written = self._build_matrices(problem_rows=flight if is_shared(flight) else None)
        for i in range(self.n):
            arcs, fastest = self._matrix(i)
            can = self.scan_speed[i] > 0
            scan[i, can] = fastest[can]
            if i not in written:
                flight_table.problem_rows(flight[i], arcs, fastest)
        flight_table.override(flight, scan, overrides or {})
        nodes = np.arange(self.m + 1)
        flight[:, nodes, nodes] = 0.0
        flight.setflags(write=False)  # handed over as it is (a problem copies a table it could be changed under)
        return self.scenario.problem(scan_time=scan, flight_time=flight, objective=objective)

    def corrected(self, problem: Problem, overrides: Mapping[tuple[int, int, int], float], *,
                  donate: bool = False) -> Problem:
        """``problem`` (one :meth:`problem` made) with the scan times of the pairs made exact since and
        ``overrides``, as :meth:`problem` would set them, the other transits as they were: the arcs a plan flies
        exact without bringing every matrix up to date (at a thousand fields that takes seconds). ``donate``: the
        caller drops ``problem`` with this call, and its flight table is corrected in place instead of copied
        (:func:`~mission.stages.flight_table.donated`)."""
        scan = problem.scan_time.copy()
        for i, k in np.argwhere(self.scan_speed > 0):
            if self.patterns[i][k].exact:
                scan[i, k] = self.patterns[i][k].time.min()
        flight = flight_table.donated(problem, problem.flight_time.shape) if donate else None
        if flight is None:
            flight = problem.flight_time.copy()
        flight_table.override(flight, scan, overrides)
        flight.setflags(write=False)
        return problem.replace(scan_time=scan, flight_time=flight)

    def _matrix(self, uav: int) -> tuple[np.ndarray, np.ndarray]:
        """``([m + 1, m + 1] arc costs with the pattern of the target included, [m] fastest pattern)`` of one UAV
        over the nearest pattern ends (an optimistic estimate where two arcs would need different patterns)."""
        if uav not in self._matrices or self._changed.get(uav):
            self._build_matrices([uav])
        return self._matrices[uav]

    def _build_matrices(self, uavs: Iterable[int] | None = None, *,
                        problem_rows: np.ndarray | None = None) -> set[int]:
        """Bring the matrices of ``uavs`` (default all) up to date: a few changed regions update their rows and
        columns here (on a copy, kept once done); a missing matrix, or one with a third of its regions changed or
        more, is built whole, over the cores from :data:`POOL_REGIONS` regions on (the old one dropped first).
        ``problem_rows``: a :func:`~mission.stages.workers.shared_array` ``[n, m + 1, m + 1]`` in which the workers
        write the problem's rows (:func:`~mission.stages.flight_table.problem_rows`) of the matrices they build;
        returns the UAVs they wrote."""
        whole = []
        for i in range(self.n) if uavs is None else uavs:
            changed = self._changed.get(i)
            if i in self._matrices and changed and len(changed) * 3 < self.m:
                arcs, _ = self._matrices[i]
                self._matrices[i] = self.models[i].arc_matrix(self.vehicles[i], self.patterns[i],
                                                              self.scan_speed[i], arcs=arcs.copy(), changed=changed,
                                                              **self._matrix_options(i))
                del self._changed[i]
            elif i not in self._matrices or changed:
                self._matrices.pop(i, None)
                whole.append(i)
        if self.m >= POOL_REGIONS and len(whole) >= 2:
            # a matrix is a long task, handed out one at a time; the workers write it where this process reads it,
            # each in its own memory (freed with it: a matrix kept over rounds holds no other's)
            tables = [shared_array((self.m + 1, self.m + 1)) for _ in whole]
            fastest = parallel_map(functools.partial(self._arc_matrix_into, tables, problem_rows),
                                   enumerate(whole), min_items=2, chunk=1)
            matrices, written = list(zip(tables, fastest)), set(whole) if problem_rows is not None else set()
        else:
            matrices, written = [self._arc_matrix(i) for i in whole], set()
        for i, matrix in zip(whole, matrices):
            self._matrices[i] = matrix
            self._changed.pop(i, None)
        return written

    def _arc_matrix_into(self, tables: Sequence[np.ndarray], problem_rows: np.ndarray | None,
                         task: tuple[int, int]) -> np.ndarray:
        """One UAV's whole matrix written into ``tables[row]`` for ``task`` ``(row, uav)``, and its problem's rows
        into ``problem_rows[uav]`` (if given); returns its fastest pattern times (a worker's task)."""
        row, uav = task
        tables[row][...], fastest = self._arc_matrix(uav)
        if problem_rows is not None:
            flight_table.problem_rows(problem_rows[uav], tables[row], fastest)
        return fastest

    def _arc_matrix(self, uav: int) -> tuple[np.ndarray, np.ndarray]:
        """One UAV's whole matrix (a worker's task)."""
        return self.models[uav].arc_matrix(self.vehicles[uav], self.patterns[uav], self.scan_speed[uav],
                                           **self._matrix_options(uav))

    def _matrix_options(self, uav: int) -> dict:
        """What ``uav``'s model's ``arc_matrix`` takes besides its patterns: the near pairs, from
        :data:`~mission.stages.patterns.FAR_FROM` regions on (the far arcs estimated)."""
        return {} if self._near is None else {"near": self._near}

    # -- exact routes -----------------------------------------------------------------------------------
    def route(self, uav: int, route: Sequence[int], objective: str = "scanned", *, fly: bool = True) -> RouteTiming:
        """The exact timing of ``route`` (region indices) with the pattern of every region chosen (dynamic
        programming over the patterns) for the shortest finish in the sense of ``objective``; a fixed wing's or
        VTOL's then flown (:meth:`_flown`), unless not ``fly`` (its Dubins sums: how a time limit too short for
        the flights ends); computed once per route."""
        flown = fly and self._flies(uav, route)
        key = (uav, tuple(route), objective, flown)
        if key not in self._routes:
            timing = self._time_route(uav, route, objective)
            self._routes[key] = self._flown((uav, route, timing)) if flown else timing
        return self._routes[key]

    def fly_routes(self, routes: Sequence[Sequence[int]], objective: str, *,
                   deadline: float | None = None) -> list[bool]:
        """Time the fixed wings' ``routes`` (one per UAV) by flying them (:meth:`route`), over the cores; with a
        ``deadline`` (``time.perf_counter()`` s) only those whose flights, at :data:`FLOWN_S_PER_S` of their Dubins
        durations, fit before it, in turn. Returns per UAV whether its route is flown (True for the others)."""
        flying = [(i, tuple(route), self.route(i, route, objective, fly=False)) for i, route in enumerate(routes)
                  if self._flies(i, route) and (i, tuple(route), objective, True) not in self._routes]
        if deadline is not None:
            spare = (deadline - time.perf_counter()) * pool_speedup(len(flying))
            fits = []
            for task in flying:
                spare -= FLOWN_S_PER_S * task[2].landed
                if spare >= 0:
                    fits.append(task)
            flying = fits
        for (i, route, _), timing in zip(flying, parallel_map(self._flown, flying, min_items=2, chunk=1)):
            self._routes[(i, route, objective, True)] = timing
        return [not self._flies(i, route) or (i, tuple(route), objective, True) in self._routes
                for i, route in enumerate(routes)]

    def _flies(self, uav: int, route: Sequence[int]) -> bool:
        """Whether ``uav``'s ``route`` is timed by flying it (:meth:`_flown`): a fixed wing's or VTOL's, not empty."""
        return self.scenario.uavs[uav].fixed_wing and len(route) > 0

    def _time_route(self, uav: int, route: Sequence[int], objective: str) -> RouteTiming:
        vehicle = self.vehicles[uav]
        if len(route) == 0:
            return RouteTiming([], {}, 0.0, 0.0)
        patterns = [self.make_exact(uav, k) for k in route]
        speeds = [float(self.scan_speed[uav, k]) for k in route]
        steps, returns = self.models[uav].route_steps(vehicle, patterns, speeds)
        return route_timing(steps, returns, route, objective)

    def flying_time(self, routes: Sequence[Sequence[int]]) -> float:
        """Wall seconds expected for flying the fixed wings' ``routes`` (one per UAV) in the simulator to time them
        (:meth:`_flown`): each such route's flight as its matrix says it lasts (0 for a UAV without a matrix yet),
        at :data:`FLOWN_S_PER_S`, spread over the cores."""
        total, count = 0.0, 0
        for i, route in enumerate(routes):
            if self._flies(i, route) and i in self._matrices:
                arcs, _ = self._matrices[i]
                nodes = [0, *(k + 1 for k in route), 0]
                total, count = total + float(arcs[nodes[:-1], nodes[1:]].sum()), count + 1
        return FLOWN_S_PER_S * total / pool_speedup(count)

    def flying_reserve(self, problem: Problem) -> float:
        """Wall seconds a first plan's fixed wings are expected to take to be flown in the simulator
        (:meth:`_flown`), before any plan: each flying :data:`PLAN_TO_LOAD` times the balanced load (every region's
        least scan time in ``problem``, shared by all UAVs), at :data:`FLOWN_S_PER_S`, spread over the cores."""
        wings = sum(1 for u in self.scenario.uavs if u.fixed_wing)
        if not wings:
            return 0.0
        scan = np.where(np.isfinite(problem.scan_time), problem.scan_time, np.nan)
        load = float(np.nansum(np.nanmin(scan, axis=0))) / self.n
        return FLOWN_S_PER_S * wings * PLAN_TO_LOAD * load / pool_speedup(wings)

    def _flown(self, task: tuple[int, Sequence[int], RouteTiming]) -> RouteTiming:
        """:func:`~mission.stages.route_timing.flown_timing` of ``task`` ``(uav, route, timing)`` with the lines of
        the patterns ``timing`` chose (a worker's task)."""
        uav, route, timing = task
        lines = {}
        for k, w in zip(route, timing.patterns):
            p = self.patterns[uav][k]
            lines[self.scenario.regions[k].id] = (p.angle_deg, p.lines[w])
        return flown_timing(self.scenario, self.scenario.uavs[uav], route, lines, timing)

    def chosen_patterns(self, routes: Sequence[Sequence[int]],
                        objective: str) -> dict[str, tuple[float, np.ndarray, int]]:
        """Per region id, ``(sweep angle deg, lines [k, 2, 2] in flying order, pattern index)`` of the pattern
        each route flies (the index into the orders its model gives, e.g.
        :func:`mission.stages.multirotor_costs.pattern_lines`): those its exact timing chose (a fixed wing's
        route flown keeps them, so it is not flown for them)."""
        out = {}
        for i, route in enumerate(routes):
            for k, w in zip(route, self.route(i, route, objective, fly=False).patterns):
                p = self.patterns[i][k]
                out[self.scenario.regions[k].id] = (p.angle_deg, p.lines[w], p.index_of(w))
        return out
