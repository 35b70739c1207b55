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
