"""A route's exact timing: the pattern of each of its regions chosen by dynamic programming over the UAV's cost
model's steps (:mod:`mission.stages.multirotor_costs`, :mod:`mission.stages.wing_costs`), a fixed wing's or VTOL's
route then flown whole in the simulator, whose times its arcs take; and a plan's routes timed so (:func:`refine`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mission.model.scenario import UAV, Scenario
from mission.stages.missions import uav_mission
from sim.run import airframe_for, fly_mission

#: the track sampling, s, of a fixed wing's route flown to time it (only its item times are read: a sparse track
#: is smaller to hand back from a worker; the model still steps every 0.1 s)
ROUTE_SAMPLE_S = 60.0
#: wall seconds the simulator takes per second of a fixed wing's flight (measured: 3.6 s for a route of 28,000 s,
#: at 1000 fields, on two cores shared with nothing else; the model steps every 0.1 s)
FLOWN_S_PER_S = 1.5e-4
#: a plan's longest flight against the balanced load of its problem (the least scan time of every region shared
#: by the UAVs): 2.2 for a 1000-field, 50-UAV survey with a fixed wing (28,000 s against 12,649 s), 2.1 and 2.0 for
#: the shipped mixed fleets (1,541 s against 750, 1,698 against 844)
PLAN_TO_LOAD = 2.2


@dataclass
class RouteTiming:
    """A route flown with the best pattern per region: the chosen pattern indices, the arcs' exact costs
    ``{(j, k): s}`` (nodes, 0 = base; ``(k, 0)`` is the return), and the finish (scanned) and landed times, s."""

    patterns: list[int]
    arcs: dict[tuple[int, int], float]
    scanned: float
    landed: float


def route_timing(steps, returns, route: Sequence[int], objective: str) -> RouteTiming:
    """The best pattern per region of a route by dynamic programming over ``steps`` (``route_steps`` of the
    UAV's model)."""
    cost, back = steps[0][0], []
    for step in steps[1:]:
        total = cost[:, None] + step
        back.append(total.argmin(axis=0))
        cost = total.min(axis=0)
    chosen = [int(np.argmin(cost + returns if objective == "landed" else cost))]
    for pointers in reversed(back):
        chosen.append(int(pointers[chosen[-1]]))
    chosen.reverse()
    nodes = [0, *(k + 1 for k in route)]
    arcs = {(nodes[s], nodes[s + 1]): float(step[chosen[s - 1] if s else 0, chosen[s]])
            for s, step in enumerate(steps)}
    scanned = sum(arcs.values())
    arcs[(nodes[-1], 0)] = float(returns[chosen[-1]])
    return RouteTiming(chosen, arcs, scanned, scanned + arcs[(nodes[-1], 0)])


def flown_timing(scenario: Scenario, uav: UAV, route: Sequence[int], lines: Mapping[str, tuple[float, np.ndarray]],
                 timing: RouteTiming) -> RouteTiming:
    """A fixed wing's or VTOL's ``timing`` of ``route`` (its patterns chosen on Dubins transits, flying ``lines``:
    per region id the sweep angle and lines, as ``uav_mission``'s ``lines_for``) with its arcs, finish and landing
    as the simulator flies the route's mission: its passes are timed by the simulator from their ideal entry
    poses, but the guidance joins each pass from its transit a few seconds later than a Dubins path says (0.5-0.8 %
    of a shipped mixed fleet's flights), and the whole mission is what the simulation of the plan flies."""
    mission = uav_mission(scenario, uav, route, lines_for=lines)
    flight = fly_mission(mission.items, mission, airframe_for(scenario, uav), sample_dt=ROUTE_SAMPLE_S)
    ends = [visit.leave_s for visit in flight.regions]
    if [visit.region for visit in flight.regions] != [scenario.regions[k].id for k in route]:
        raise RuntimeError(f"{uav.id}: the simulated passes {[v.region for v in flight.regions]} are not the "
                           f"route's regions")
    nodes = [0, *(k + 1 for k in route)]
    arcs = {(a, b): end - start for a, b, start, end in zip(nodes[:-1], nodes[1:], [0.0, *ends[:-1]], ends)}
    arcs[(nodes[-1], 0)] = flight.landed_s - flight.finish_s
    return RouteTiming(timing.patterns, arcs, flight.finish_s, flight.landed_s)


def refine(costs, routes: Sequence[Sequence[int]], objective: str,
           overrides: dict[tuple[int, int, int], float], *, deadline: float | None = None,
           give_up: bool = False) -> np.ndarray | None:
    """Exact finish times ``[n]`` (in the sense of ``objective``) of ``routes`` by ``costs``
    (:class:`mission.stages.costs.FlightCosts`); records in ``overrides`` the exact cost of every arc they use
    (returns included). ``deadline``: as for ``costs.make_exact_all``, whose exact patterns end early enough for the
    fixed wings' routes to be flown after them (``costs.flying_time``), and the flights that would not end by it
    are left out (those routes keep their Dubins sums, ``costs.fly_routes``). With ``give_up``: None (``overrides``
    untouched) once the exact patterns would end past it even at the coarsest search."""
    finish = np.zeros(costs.n)
    done = costs.make_exact_all(((i, k) for i, route in enumerate(routes) for k in route),
                                deadline=None if deadline is None else deadline - costs.flying_time(routes),
                                give_up=give_up)
    if not done:
        return None
    flown = costs.fly_routes(routes, objective, deadline=deadline)
    for i, route in enumerate(routes):
        timing = costs.route(i, route, objective, fly=flown[i])
        finish[i] = timing.landed if objective == "landed" else timing.scanned
        for (j, k), value in timing.arcs.items():
            overrides[(i, j, k)] = value
    return finish
