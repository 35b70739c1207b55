"""The scenario model's UAV: what it can fly."""

import pytest

from mission.export import dji_reason
from mission.model.camera import CAMERAS, MAX_WAYLINE_SPEED
from mission.model.scenario import UAV


@pytest.mark.parametrize("changes, field, why", [
    ({}, None, None),
    ({"airframe": "fixed_wing"}, "format", "a fixed wing, not a multirotor"),
    ({"airframe": "vtol"}, "format", "a VTOL, not a multirotor"),
    ({"camera": CAMERAS["sony-a6000-16mm"]}, "camera", "no DJI camera preset"),
    ({"camera": None}, "camera", "no DJI camera preset"),
    ({"max_speed": MAX_WAYLINE_SPEED + 1}, "max_speed", "above DJI's"),
])
def test_dji_problem_names_the_field_that_keeps_a_uav_off_dji_waylines(changes, field, why):
    """A multirotor with a DJI camera within DJI's wayline speed has no problem; a wing, a camera without a DJI
    preset (or none) and a speed above the wayline limit each name their field, and ``--dji``'s reason is the
    same text (one check for both the scenario's ``format: dji`` and the export's skip)."""
    uav = UAV(**{"id": "D", "max_speed": 10.0, "altitude": 50.0, "scan_width": 30.0,
                 "camera": CAMERAS["mavic3e"], **changes})
    problem = uav.dji_problem()
    if field is None:
        assert problem is None and dji_reason(uav) is None
    else:
        assert problem[0] == field and why in problem[1] and dji_reason(uav) == problem[1]


def test_a_scenarios_problem_takes_given_times_instead_of_eq_1_2():
    """``Scenario.problem(scan_time=, flight_time=, objective=)`` is the scenario's problem (its positions, areas,
    speeds and ids) with those times and that objective: how the flight-time costs build theirs without Eq. 1-2's
    table first (400 MB at a thousand fields); a frozen table is taken as it is."""
    import numpy as np

    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=5, uavs=2), FieldSpec(), 3)
    paper = scenario.problem()
    scan = np.where(paper.can_scan, paper.scan_time * 2.0, np.inf)
    flight = paper.flight_time * 3.0
    flight.setflags(write=False)
    given = scenario.problem(scan_time=scan, flight_time=flight, objective="landed")
    assert given.flight_time is flight and np.array_equal(given.scan_time, scan) and given.landed
    assert not paper.landed
    for name in ("positions", "area", "max_speed", "scan_width", "scan_speed", "distance"):
        assert np.array_equal(getattr(given, name), getattr(paper, name)), name
    assert given.uav_ids == paper.uav_ids and given.region_ids == paper.region_ids
