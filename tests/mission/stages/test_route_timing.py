"""A route's exact timing (mission.stages.route_timing): the pattern programme against brute force, and a wing's
route flown whole. ``refine`` and the flying reserve are tested with ``FlightCosts`` in test_costs.py."""

import itertools
from pathlib import Path

import numpy as np
import pytest

from mission.inputs.scenario_file import load_scenario
from mission.stages.costs import FlightCosts
from mission.stages.route_timing import RouteTiming, flown_timing, route_timing

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"


def _steps(rng, patterns):
    """Random step costs of a route over regions with ``patterns`` patterns each: from the base's one pattern to
    the first region's, then region to region, and the returns from the last region's."""
    sizes = [1, *patterns]
    steps = [rng.uniform(10, 100, size=(a, b)) for a, b in zip(sizes[:-1], sizes[1:])]
    return steps, rng.uniform(10, 100, size=patterns[-1])


@pytest.mark.parametrize("objective", ["scanned", "landed"])
@pytest.mark.parametrize("seed", range(5))
def test_the_programme_chooses_the_cheapest_patterns_of_all_combinations(objective, seed):
    """On random step costs (3-5 regions, 1-4 patterns each) the programme's patterns are the cheapest of every
    combination (the return counted for ``landed``), its finish and landing their sums, and its arcs the steps
    they take, node to node (the base 0, region ``k`` node ``k + 1``), the return last."""
    rng = np.random.default_rng(seed)
    route = list(rng.permutation(8)[:rng.integers(3, 6)])
    patterns = list(rng.integers(1, 5, size=len(route)))
    steps, returns = _steps(rng, patterns)

    def total(combo):
        scanned = steps[0][0, combo[0]] + sum(steps[s][combo[s - 1], combo[s]] for s in range(1, len(combo)))
        return scanned + returns[combo[-1]] if objective == "landed" else scanned

    best = min(itertools.product(*(range(p) for p in patterns)), key=total)
    timing = route_timing(steps, returns, route, objective)
    assert total(timing.patterns) == pytest.approx(total(best), rel=1e-12)
    nodes = [0, *(k + 1 for k in route), 0]
    assert list(timing.arcs) == list(zip(nodes[:-1], nodes[1:]))
    assert timing.scanned == pytest.approx(sum(list(timing.arcs.values())[:-1]))
    assert timing.landed == pytest.approx(timing.scanned + returns[timing.patterns[-1]])


def test_a_wings_route_flown_whole_keeps_its_patterns_and_its_arcs_add_up_to_the_flight():
    """The mixed fleet's fixed wing flying two of its fields: the flown timing keeps the programme's patterns, its
    arcs add up to its finish and (with the return) its landing, and the flight takes longer than the Dubins sums
    (the guidance joins each pass a little after its ideal entry)."""
    scenario = load_scenario(SCENARIOS / "mixed-fleet.yaml")
    costs = FlightCosts(scenario)
    wing = next(i for i, u in enumerate(scenario.uavs) if u.fixed_wing)
    uav = scenario.uavs[wing]
    route = [k for k, region in enumerate(scenario.regions) if region.scan_speed.get(uav.id, 0) > 0][:2]
    dubins = costs.route(wing, route, "scanned", fly=False)
    lines = {scenario.regions[k].id: (costs.patterns[wing][k].angle_deg, costs.patterns[wing][k].lines[p])
             for k, p in zip(route, dubins.patterns)}
    flown = flown_timing(scenario, uav, route, lines, dubins)
    assert isinstance(flown, RouteTiming) and flown.patterns == dubins.patterns
    arcs = list(flown.arcs.values())
    assert sum(arcs[:-1]) == pytest.approx(flown.scanned) and sum(arcs) == pytest.approx(flown.landed)
    assert list(flown.arcs) == list(dubins.arcs)
    assert flown.scanned > dubins.scanned
