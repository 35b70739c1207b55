"""The one pipeline: scenario -> costs -> plan -> missions -> simulated flights -> the ``plan.json`` document
(:class:`mission.formats.plan_file.PlanFile`).

The command line, the benchmarks and the tests all call :func:`plan_mission`; it writes no files.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from mission.errors import MissionError
from mission.formats.plan_airspace import PlanAirspace
from mission.formats.plan_file import PlanFile
from mission.formats.plan_terrain import PlanTerrain
from mission.model.choices import COST_MODELS, LARGE_SURVEY_FIELDS, LARGE_SURVEY_LIMIT_S, OBJECTIVES
from mission.model.scenario import Scenario
from mission.stages.detours import clearances
from mission.stages.direction_search import FULL_SEARCH, DirectionSearch, relative_time
from mission.stages.flight_checks import check_separation, check_terrain, check_zones
from mission.stages.memory import check_tables
from mission.stages.missions import UAVMission, build_missions
from mission.stages.workers import cores, parallel_map
from planner import Plan, Problem, finish_times, makespan, solve
from planner.portfolio import MAX_WORKERS
from sim.run import SimResult, simulate_missions

#: cost models: ``flight`` times what the vehicles fly (:mod:`mission.stages.costs`), ``paper`` is Eq. 1-2
COSTS = COST_MODELS
#: plan-and-correct rounds of the flight-time costs at most
DEFAULT_ROUNDS = 4
#: with a time limit, the first round's share of it (later rounds split the rest)
FIRST_ROUND_SHARE = 0.5
#: with a time limit, rounds that end early leave the rest to one more plan if it is at least this share
REPLAN_SHARE = 0.1
#: with a time limit, the direction search is made coarser while its exact timing would leave the first search less
#: than this share of the limit
MIN_SEARCH_SHARE = 0.2
#: with a time limit, the first search's share of it at least, whatever came before (building the costs and timing
#: the plan exactly can take longer than the limit at a thousand fields; a search of no time gives a construction,
#: half a second of one at 1000 fields x 50 UAVs a plan 4.5 % longer than seven seconds do)
LEAST_SEARCH_SHARE = 0.05
#: with a time limit, a first plan's exact timing is expected to take this much longer than its sample says: over
#: eight plans of a 1000-field, 50-UAV survey under a 10 s limit it took 0.97-1.24 times the sample's estimate (the
#: sample is 24 fields; two cores shared with another machine's work run at speeds that vary as much)
RESERVE_MARGIN = 1.2
#: in a wind, with a time limit, the share of it the plan for calm air (a candidate too) gets
CALM_SHARE = 0.3
#: with a time limit, what is kept after a plan's exact timing per byte of the flight-time table, s: the corrected
#: problem corrects it in place and checks it (0.10 s for the 400 MB of 1000 fields x 50 UAVs, kept twice over;
#: a copy took 0.7-1.7 s)
AFTER_TIMING_S_PER_BYTE = 5e-10
#: and at least this long, s, even when building its costs took the share
MIN_CALM_S = 0.05


@dataclass(frozen=True)
class CostRounds:
    """How a flight-time plan converged: per round, the planner's predicted makespan and the exact (flown)
    makespan of its routes, s; ``chosen`` is the round whose plan was kept (0-based)."""

    predicted: tuple[float, ...]
    flown: tuple[float, ...]
    chosen: int
    #: wall seconds (not in plan.json: they vary from run to run): building the costs (in a wind, with the plan
    #: for calm air), the planner's searches, and the exact timing of their plans (their fields' exact sweeps)
    costs_s: float = 0.0
    search_s: float = 0.0
    timing_s: float = 0.0
    #: the sweep direction search of the last pairs made exact (coarser than the full one to fit a time limit:
    #: :meth:`mission.stages.costs.FlightCosts.coarser`)
    search: DirectionSearch = FULL_SEARCH
    #: in a wind, whether the plan for calm air was left out for want of time: its exact timing in the wind would
    #: have ended past the time limit (not in plan.json: it depends on the machine's speed)
    calm_untimed: bool = False

    def document(self) -> dict:
        doc = {"rounds": len(self.predicted), "chosen_round": self.chosen + 1,
               "predicted_s": [round(v, 3) for v in self.predicted], "flown_s": [round(v, 3) for v in self.flown]}
        if self.search != FULL_SEARCH:
            doc["refined_directions"] = self.search.refine
        if self.search.candidates is not None:
            doc["candidate_directions"] = self.search.candidates
        if self.search.orders is not None:
            doc["flying_orders"] = self.search.orders
        return doc


@dataclass(frozen=True)
class MissionResult:
    """Everything :func:`plan_mission` made.

    Attributes
    ----------
    scenario, problem, plan
        the scenario, the planner's problem (on the chosen costs) and its checked plan.
    missions
        per UAV the flyable mission (scenario order).
    simulation
        the simulated flights, or None when not simulated.
    costs, objective
        the cost model and the objective the plan was made for.
    rounds
        the plan-and-correct history of flight-time costs (None with ``paper`` costs).
    plan_file
        the ``plan.json`` it makes, typed; :attr:`document` is its JSON document.
    """

    scenario: Scenario
    problem: Problem
    plan: Plan
    missions: tuple[UAVMission, ...]
    simulation: SimResult | None
    costs: str
    objective: str
    rounds: CostRounds | None
    plan_file: PlanFile

    @property
    def document(self) -> dict:
        """The ``plan.json`` document (:meth:`PlanFile.document`, a new dict at every call)."""
        return self.plan_file.document()


def plan_mission(scenario: Scenario, *, planner: str = "best", costs: str = "flight", objective: str | None = None,
                 seed: int = 0, time_limit: float | None = None, params: Mapping | Any | None = None,
                 sweep_angle: float | None = None, simulate: bool = True,
                 rounds: int = DEFAULT_ROUNDS, terrain_frame: bool = False) -> MissionResult:
    """Plan ``scenario`` and build, and by default simulate, its missions.

    Parameters
    ----------
    planner
        a name of :data:`planner.PLANNERS`.
    costs
        ``"flight"`` (the times the airframes fly, the default) or ``"paper"`` (Eq. 1-2).
    objective
        ``"scanned"`` or ``"landed"``; None takes the scenario's ``objective`` (default ``scanned``).
    seed, time_limit, params
        as for :func:`planner.solve`; ``time_limit`` (wall s) covers every plan-and-correct round.
    sweep_angle
        fixes every region's sweep direction, degrees counter-clockwise from east.
    simulate
        fly the missions through the simulator and add the ``sim`` block to the document.
    rounds
        at most this many plan-and-correct rounds with flight-time costs.
    terrain_frame
        over a terrain, the mission files give altitudes above the ground (frame 10), not AMSL (recorded in
        ``plan.json``'s ``terrain`` block).
    """
    if terrain_frame and scenario.terrain is None:
        raise MissionError("--terrain-frame: the scenario has no terrain: (its altitudes are above the base)")
    if costs not in COSTS:
        raise MissionError(f"costs: expected one of {', '.join(COSTS)}, got {costs!r}")
    if scenario.sorties:
        if objective not in (None, "landed"):
            raise MissionError(f"objective: {objective!r}: a scenario with endurances is planned to the last "
                               f"landing (landed)")
        objective = "landed"
    objective = objective if objective is not None else getattr(scenario, "objective", None) or "scanned"
    if objective not in OBJECTIVES:
        raise MissionError(f"objective: expected one of {', '.join(OBJECTIVES)}, got {objective!r}")
    history = None
    lines_for = patterns = None
    params = _with_workers(planner, time_limit, params)
    if costs == "paper":
        check_tables(scenario, 1, "the paper's costs")
    else:
        # the problem's table and the UAVs' arc matrices (in a wind the calm plan's model is dropped before this
        # one's are built); with sorties a round's problem is built while the last one is held, and in a wind this
        # model's matrices are built (for the sorties' reach) before the calm plan's
        check_tables(scenario, 2 + int(scenario.sorties) + int(scenario.sorties and scenario.windy),
                     "the flight-time costs")
    if costs == "paper":
        problem = scenario.problem(objective=objective)
        problem = _within_reach(scenario, problem)
        plan = solve(problem, planner, seed=seed, time_limit=time_limit, params=params)
    else:
        from mission.stages.costs import FlightCosts

        started = time.perf_counter()  # the time limit covers the costs' build too
        # with a time limit the rounds are few: the estimates a first round plans on are shaped by each field
        model = FlightCosts(scenario, sweep_angle=sweep_angle, shaped=time_limit is not None)
        if scenario.sorties:  # fields beyond every sortie's reach are refused before any planning
            _within_reach(scenario, model.problem(objective))
        calm = None
        if scenario.windy:
            # the plan made for calm air is a candidate too (without a time limit, the very plan it would be): the
            # plan that knows the wind never flies slower than it does in this wind
            calm_model = FlightCosts(scenario.in_calm_air(), sweep_angle=sweep_angle, shaped=time_limit is not None)
            share = None if time_limit is None else \
                max(CALM_SHARE * time_limit - (time.perf_counter() - started), MIN_CALM_S)
            _, calm, _ = _plan_on_flight_costs(calm_model, planner, objective, seed=seed, time_limit=share,
                                               params=params, rounds=rounds, shares_of=share or 0.0)
            del calm_model  # its arc matrices (a table's worth) freed before this model's are built
        # what is left of the limit (the costs' build, and in a wind the calm plan, included)
        built = time.perf_counter() - started
        left = None if time_limit is None else max(time_limit - built, 0.0)
        problem, plan, history = _plan_on_flight_costs(model, planner, objective, seed=seed, time_limit=left,
                                                       params=params, rounds=rounds, candidate=calm,
                                                       shares_of=time_limit or 0.0)
        plan = dataclasses.replace(plan, runtime=time.perf_counter() - started)
        history = dataclasses.replace(history, costs_s=built + history.costs_s)
        chosen = model.chosen_patterns(plan.routes, objective)
        lines_for = {rid: (angle, lines) for rid, (angle, lines, _) in chosen.items()}
        patterns = {rid: index for rid, (_, _, index) in chosen.items()}
    missions = build_missions(scenario, plan, sweep_angle=sweep_angle, lines_for=lines_for)
    if scenario.sorties:
        missions = _cut_sorties(scenario, problem, plan, missions)
        # the sorties' exact times (cut at whole lines) are what the plan predicts from here on
        finish = np.array([m.sorties[-1].landed_s if m.sorties else 0.0 for m in missions])
        plan = dataclasses.replace(plan, finish_times=finish, makespan=float(finish.max()))
    plan_file = PlanFile.of_plan(scenario, plan, costs=costs, objective=objective,
                                 rounds=history.document() if history else None)
    plan_file = plan_file.with_missions(scenario, missions, patterns=patterns)
    heights = check_terrain(scenario, missions) if scenario.terrain is not None else None
    simulated = None
    approach = None
    if simulate:
        simulated = simulate_missions(scenario, missions, mapper=parallel_map)
        check_zones(scenario, simulated)
        if scenario.airspace is not None:
            approach, delays = check_separation(scenario, simulated)
            plan_file = plan_file.with_start_delays(delays)
        plan_file = plan_file.with_sim(simulated, objective=objective)
    if scenario.wind is not None:  # what the wind costs or saves: the same missions flown in calm air
        calm = simulate_missions(scenario.in_calm_air(), missions, mapper=parallel_map, coverage=False) \
            if simulate else None
        plan_file = plan_file.with_wind(scenario, simulated, calm)
    if heights is not None:
        plan_file = dataclasses.replace(plan_file, terrain=terrain_block(scenario, heights, simulated,
                                                                         terrain_frame=terrain_frame))
    if scenario.airspace is not None:
        plan_file = dataclasses.replace(plan_file, airspace=PlanAirspace.of(
            scenario.airspace, clearances(scenario, simulated.flights) if simulated is not None else None, approach))
    return MissionResult(scenario=scenario, problem=problem, plan=plan, missions=missions, simulation=simulated,
                         costs=costs, objective=objective, rounds=history, plan_file=plan_file)


def terrain_block(scenario: Scenario, heights, simulated: SimResult | None, *, terrain_frame: bool) -> PlanTerrain:
    """``plan.json``'s ``terrain`` block: the planned ``heights`` (:func:`~mission.stages.flight_checks.check_terrain`)
    with the lowest point of each simulated flight (None: not simulated)."""
    if simulated is not None:
        from mission.stages.heights import flown_lowest

        flights = {f.uav: f for f in simulated.flights}
        heights = [flown_lowest(h, flights[h.uav].track, scenario.terrain) if h.uav in flights else h
                   for h in heights]
    return PlanTerrain.of(scenario.terrain, heights, terrain_frame=terrain_frame)


def default_time_limit(scenario: Scenario, planner: str, costs: str = "flight") -> float | None:
    """The time limit, wall s, that ``plan`` gives ``planner`` on ``scenario`` with ``costs`` when the user gives
    none: :data:`LARGE_SURVEY_LIMIT_S` for ``best`` with the flight-time costs on :data:`LARGE_SURVEY_FIELDS` fields
    or more, else None (no clock: a seed reproduces its plan). On the paper's costs, which have no rounds to
    correct, the search without a clock is about as fast (41 s at 1000 x 50, 11 s at 500 x 10)."""
    large = len(scenario.regions) >= LARGE_SURVEY_FIELDS
    return LARGE_SURVEY_LIMIT_S if planner == "best" and costs == "flight" and large else None


def _with_workers(planner: str, time_limit: float | None, params: Mapping | Any | None) -> Mapping | Any | None:
    """``params`` with ``best``'s ``workers`` at this machine's cores (:func:`cores`) when it plans under a time
    limit and the caller set none: one search per core, as the cost stages use them."""
    if planner != "best" or time_limit is None or not (params is None or isinstance(params, Mapping)):
        return params
    if params is not None and "workers" in params:
        return params
    return {**(params or {}), "workers": min(cores(), MAX_WORKERS)}


def _plan_on_flight_costs(model, planner: str, objective: str, *, seed: int, time_limit: float | None, params,
                          rounds: int, candidate: Plan | None = None,
                          shares_of: float = 0.0) -> tuple[Problem, Plan, CostRounds]:
    """Plan, time the plan's routes exactly, correct the arcs it used, re-plan; keep the plan that flies
    fastest (``candidate``'s routes, timed the same way, are kept if they fly faster still: the plan made for calm
    air, in a wind). Stops when a plan's predicted makespan is its flown one, a plan comes back, a re-plan predicts
    no better than the best flown so far, or after ``rounds``; with a time limit, what is left of it then goes
    to one last plan on the corrected costs (anytime planners use it). The direction search is coarsened while its
    exact timing would leave the first search less than :data:`MIN_SEARCH_SHARE` of ``shares_of`` s (the whole
    limit, of which ``time_limit`` is what the caller left); the first search gets :data:`LEAST_SEARCH_SHARE` of it
    even when the costs and the timing take the whole limit."""
    from mission.stages.costs import DEADLINE_BATCHES
    from mission.stages.route_timing import refine

    started = time.perf_counter()
    overrides: dict[tuple[int, int, int], float] = {}
    problem = _problem(model, objective)
    # the exact timing of a round's plan (its fields' exact sweeps: most of a round at a thousand fields) is
    # kept out of the search's share: estimated before the first round, then the last round's
    probed = time.perf_counter()
    built = probed - started  # the UAVs' cost matrices, unless the caller's checks built them already
    rebuild = built  # what the next round's costs are expected to take: the last build's time
    timing = 0.0
    paced_s, paced_pairs = 0.0, 0  # the rounds' exact timing, wall s, and the pairs it made exact
    # the candidate's routes are timed exactly after the rounds: with a limit, kept from them at the cheapest search
    timed_last = candidate is not None and candidate.success and _scannable(problem, candidate.routes)
    reserve = 0.0
    if time_limit is not None:
        # the cheapest direction search timed first (a sample of it costs a quarter of the full one's); a coarser
        # search than this model's while its exact timing would leave the first search less than its share (each
        # step estimated from that sample), the one chosen timed on its own sample unless it is the cheapest
        coarsest = model.coarsest()
        probe = model.exact_reserve(coarsest) * RESERVE_MARGIN
        flying = model.flying_reserve(problem)  # the fixed wings' routes flown to time them, after their patterns
        timing = probe * relative_time(model.search, coarsest)
        reserve = probe + flying if timed_last else 0.0
        # (with no field left to time, a coarser search would change nothing)
        while probe > 0 and timing + flying + reserve > \
                time_limit - (time.perf_counter() - started) - MIN_SEARCH_SHARE * shares_of:
            ratio = model.coarser()
            if not ratio:
                break
            timing *= ratio
        # the chosen search timed on its own sample, unless it lays its sweeps out as the cheapest does (they are
        # kept from the probe: a sample of them would time only the patterns)
        resampled = model.search.directions != coarsest.directions
        timing = flying + (model.exact_reserve() * RESERVE_MARGIN if resampled else
                           probe * relative_time(model.search, coarsest))
    searched, timed_total = 0.0, time.perf_counter() - probed
    # a plan's exact timing ends in time for what follows it: the corrected problem's check of the flight table, or
    # with sorties (whose cuts read every return) the problem rebuilt, as long as its build took
    deadline = None if time_limit is None else started + time_limit - (
        built if problem.sorties else AFTER_TIMING_S_PER_BYTE * problem.flight_time.nbytes)
    timed_by = None if deadline is None else deadline - reserve  # a round's, before the candidate's
    best = None
    predicted, flown, seen = [], [], set()
    r, last = 0, False
    while True:
        limit = None
        if time_limit is not None:
            left = max(time_limit - (time.perf_counter() - started) - timing - reserve, 0.0)
            if r and left <= 0:  # a plan found in no time would only cost its own exact timing
                break
            if r == 0:  # the first search has a share even when what no search skips takes the whole limit
                left = max(left, LEAST_SEARCH_SHARE * shares_of)
            # the first round's share, unless a second round, its costs and its exact timing would not fit after it
            first = FIRST_ROUND_SHARE if rounds > 1 and left * (1 - FIRST_ROUND_SHARE) > timing + rebuild else 1.0
            limit = left if last else left * first if r == 0 else left / (rounds - r)
        searching = time.perf_counter()
        plan = solve(problem, planner, seed=seed, time_limit=limit, params=params)
        searched += time.perf_counter() - searching
        if not plan.success:
            if best is None:
                return problem, plan, CostRounds((), (), 0, costs_s=built, search_s=searched,
                                                 timing_s=timed_total, search=model.search)
            break
        own: dict[tuple[int, int, int], float] = {}
        timed = time.perf_counter()
        untimed_pairs = _untimed_pairs(model, plan.routes)
        exact = float(refine(model, plan.routes, objective, own, deadline=timed_by).max())
        timing = time.perf_counter() - timed
        paced_s, paced_pairs = paced_s + timing, paced_pairs + untimed_pairs
        timed_total += timing
        if problem.sorties:
            exact = makespan(_problem(model, objective, {**overrides, **own}), plan.routes)
        predicted.append(plan.makespan)
        flown.append(exact)
        converged = math.isclose(plan.makespan, exact, rel_tol=1e-9, abs_tol=1e-6)
        if best is None or exact < best[2] - 1e-9:
            best = (plan, own, exact, r, converged)
        overrides.update(own)
        r += 1
        # converged, a plan came back, or even the planner's (optimistic) prediction cannot beat the best flown
        done = converged or plan.routes in seen or (r > 1 and plan.makespan >= best[2] - 1e-9) or r >= rounds
        seen.add(plan.routes)
        if last or (time_limit is not None and time.perf_counter() - started >= time_limit):
            break
        # what a next round would have to search in, after its costs' build and its exact timing
        left = time_limit - (time.perf_counter() - started) - timing - rebuild - reserve \
            if time_limit is not None else 0.0
        if done:
            # with a time limit, what is left of it goes to one more plan on the corrected costs
            if left <= REPLAN_SHARE * (time_limit or 0.0):
                break
            last = True
        elif time_limit is not None and left <= 0:
            break
        rebuilding = time.perf_counter()
        model.calibrate()  # the next round's estimates scaled by how far this round's exact timing found them
        problem = _problem(model, objective, overrides, donor=problem)
        rebuild = time.perf_counter() - rebuilding
        built += rebuild
    # which UAV can scan what changes with the costs only through the sorties' reach
    untimed = False
    if candidate is not None and candidate.success and \
            _scannable(_problem(model, objective) if problem.sorties else problem, candidate.routes):
        own = {}
        timed = time.perf_counter()
        # only a plan timed whole can be kept: one whose timing at the rounds' pace per pair (its first batch at this
        # search, the rest at the cheapest it may come to), or past the deadline even at the coarsest search, would
        # end past the deadline is left out
        cheapest = model.search.coarsest(past_deadline=True)
        share = 1.0 / DEADLINE_BATCHES + (1.0 - 1.0 / DEADLINE_BATCHES) * relative_time(cheapest, model.search)
        expected = paced_s / max(paced_pairs, 1) * _untimed_pairs(model, candidate.routes) * share
        finish = None if deadline is not None and expected > 0 and timed + expected > deadline else \
            refine(model, candidate.routes, objective, own, deadline=deadline, give_up=True)
        timed_total += time.perf_counter() - timed
        untimed = finish is None
        if not untimed:
            exact = float(finish.max())
            if problem.sorties:
                exact = makespan(_problem(model, objective, {**overrides, **own}), candidate.routes)
            predicted.append(candidate.makespan)  # a round of its own in plan.json's cost_rounds (its calm prediction)
            flown.append(exact)
            if exact < best[2] - 1e-9:
                best = (candidate, own, exact, len(flown) - 1, False)
    plan, own, exact, chosen, converged = best
    # the last search's costs with every exact arc, the kept plan's own last (with sorties, whose cuts read every
    # return, the matrices brought up to date)
    problem = _problem(model, objective, {**overrides, **own}) if problem.sorties else \
        model.corrected(problem, {**overrides, **own}, donate=True)
    finish = finish_times(problem, plan.routes)
    status = "feasible" if plan.status == "optimal" and not converged else plan.status
    plan = dataclasses.replace(plan, finish_times=finish, makespan=float(finish.max()), status=status,
                               runtime=time.perf_counter() - started)
    return problem, plan, CostRounds(tuple(predicted), tuple(flown), chosen, costs_s=built, search_s=searched,
                                     timing_s=timed_total, search=model.search, calm_untimed=untimed)


def _untimed_pairs(model, routes) -> int:
    """How many of ``routes``' (UAV, region) pairs have no exact patterns yet in ``model``."""
    return sum(1 for i, route in enumerate(routes) for k in route if not model.patterns[i][k].exact)


def _scannable(problem: Problem, routes) -> bool:
    """Whether every UAV of ``routes`` can scan (and, with sorties, reach) every region its route holds."""
    return all(problem.can_scan[i, k] for i, route in enumerate(routes) for k in route)


def _problem(model, objective: str, overrides=None, donor: Problem | None = None) -> Problem:
    """The flight-cost problem with the pairs beyond one sortie's reach made unscannable (``donor``: as for
    :meth:`mission.stages.costs.FlightCosts.problem`)."""
    from planner.sorties import within_reach

    problem = model.problem(objective, overrides, donor=donor)
    return within_reach(problem) if problem.sorties else problem


def _within_reach(scenario: Scenario, problem: Problem) -> Problem:
    """``problem`` without the (UAV, region) pairs no sortie can fly; a UAV that reaches none of its regions,
    or a region no UAV reaches, is a :class:`ScenarioError`."""
    from mission.errors import ScenarioError
    from planner.sorties import out_of_reach, within_reach

    if not problem.sorties:
        return problem
    far = out_of_reach(problem)
    source = str(scenario.source or "<scenario>")
    for i, uav in enumerate(scenario.uavs):
        can = problem.can_scan[i]
        if can.any() and far[i, can].all():
            there_and_back = problem.flight_time[i, 0, 1:] + problem.flight_time[i, 1:, 0]
            k = int(np.flatnonzero(can)[np.argmin(there_and_back[can])])
            need = problem.flight_time[i, 0, k + 1] + problem.flight_time[i, k + 1, 0]
            raise ScenarioError(source, f"uavs[{i}].endurance",
                                f"{uav.id} cannot reach its nearest field {problem.region_ids[k]} and come back "
                                f"within endurance - reserve = {uav.budget:g} s (the flight there and back "
                                f"alone takes {need:.0f} s)")
    left = (problem.can_scan & ~far).any(axis=0)
    if not left.all():
        k = int(np.flatnonzero(~left)[0])
        raise ScenarioError(source, f"regions[{k}]", f"no UAV can reach {problem.region_ids[k]} and come back "
                                                     f"within its endurance - reserve")
    return within_reach(problem)


def _cut_sorties(scenario: Scenario, problem: Problem, plan: Plan, missions) -> tuple:
    """Every flying UAV's mission cut into its sorties (one for a UAV without an endurance)."""
    from mission.stages.sorties import sortie_mission
    from planner.sorties import split_route

    out = []
    for i, (route, mission) in enumerate(zip(plan.routes, missions)):
        if route:
            mission = sortie_mission(scenario, mission, route, split_route(problem, i, route), f"uavs[{i}]")
        out.append(mission)
    return tuple(out)
