"""The scenario's ``wind:``: the meteorological convention, layers by altitude, the checks against the fleet, the
deprecated ``sim.wind`` read as the same wind, and the round trip."""

import math

import pytest

from mission.errors import ScenarioError
from mission.inputs.scenario_file import parse_scenario, scenario_document
from mission.inputs.wind import deprecation_note
from sim.run import airframe_for

QUAD = {"id": "Q", "max_speed": 12, "altitude": 40, "scan_width": 20}
HIGH = {"id": "H", "max_speed": 15, "altitude": 100, "scan_width": 30}
WING = {"id": "W", "airframe": "fixed_wing", "max_speed": 18, "min_speed": 12, "altitude": 100, "scan_width": 60}
FIELD = {"id": "F", "polygon": [[0, 0], [200, 0], [200, 100], [0, 100]], "scan_speed": {"Q": 6}}


def scenario(wind=None, uavs=(QUAD,), sim=None, regions=(FIELD,)):
    document = {"uavs": list(uavs), "regions": list(regions)}
    if wind is not None:
        document["wind"] = wind
    if sim is not None:
        document["sim"] = sim
    return parse_scenario(document)


def test_a_wind_from_the_west_moves_the_air_east():
    """``from`` is where the wind comes from (degrees clockwise from north): 8 m/s from 270 moves the air east at
    8 m/s, from 0 south; each UAV's simulator airframe carries it."""
    s = scenario({"speed": 8, "from": 270})
    east, north = s.wind.at(40.0)
    assert east == pytest.approx(8.0) and north == pytest.approx(0.0, abs=1e-12)
    assert airframe_for(s, s.uavs[0]).wind == pytest.approx((8.0, 0.0), abs=1e-12)
    assert scenario({"speed": 5, "from": 0}).wind.at(0.0) == pytest.approx((0.0, -5.0), abs=1e-12)


def test_layers_give_each_uav_the_wind_at_its_altitude():
    """With layers, a UAV at 40 m flies in the layer up to 50 m, one at 100 m in the wind above the layers."""
    s = scenario({"speed": 10, "from": 180, "layers": [{"up_to": 50, "speed": 4, "from": 90}]},
                 uavs=(QUAD, HIGH), regions=({**FIELD, "scan_speed": {"Q": 6, "H": 8}},))
    assert airframe_for(s, s.uavs[0]).wind == pytest.approx((-4.0, 0.0), abs=1e-12)
    assert airframe_for(s, s.uavs[1]).wind == pytest.approx((0.0, 10.0), abs=1e-12)


@pytest.mark.parametrize("wind, uavs, field, message", [
    ({"speed": 12, "from": 90}, (QUAD,), "wind", "as strong as or stronger than Q's (uavs[0]) max_speed 12"),
    ({"speed": 11.9999, "from": 90}, (QUAD,), "wind",
     "leaves Q (uavs[0]) at its max_speed 12 m/s 0.0001 m/s over the ground into it (the floor is 1 m/s)"),
    ({"speed": 14, "from": 90}, (WING,), "wind", "W (uavs[0]) at its top airspeed 18.0 m/s would make 4.0 m/s"),
    ({"speed": 10, "from": 90}, (WING,), "wind", "W (uavs[0]) scanning 'F' at 14.0 m/s airspeed would make 4.0 m/s"),
    ({"speed": 5}, (QUAD,), "wind.from", "missing"),
    ({"speed": -1, "from": 0}, (QUAD,), "wind.speed", ">= 0"),
    ({"speed": 5, "from": 400}, (QUAD,), "wind.from", "<= 360"),
    ({"speed": 5, "from": 0, "layers": [{"up_to": 50, "speed": 1, "from": 0}, {"up_to": 20, "speed": 1, "from": 0}]},
     (QUAD,), "wind.layers[1].up_to", "the layers go up"),
    ({"speed": 5, "from": 0, "gusts": 3}, (QUAD,), "wind.gusts", "unknown field"),
])
def test_a_wind_a_uav_cannot_fly_in_or_a_malformed_one_is_refused_naming_the_field(wind, uavs, field, message):
    """A multirotor that cannot make way against the wind, or only under 1 m/s (a wind 0.1 mm/s under max_speed
    was accepted and planned a 58-day survey), a wing whose ground speed into it would fall under the
    floor at its top airspeed or on a line it scans into the wind, and malformed values are refused in one line
    naming the field."""
    regions = ({**FIELD, "scan_speed": {u["id"]: 14 if u is WING else 6 for u in uavs}},)
    with pytest.raises(ScenarioError) as caught:
        scenario(wind, uavs=uavs, regions=regions)
    text = str(caught.value)
    assert f": {field}: " in text and message in text and "\n" not in text


def test_the_older_sim_wind_is_the_same_wind_and_says_it_is_deprecated():
    """``sim: {wind: [east, north]}`` is read as the same steady wind (the airframe's vector to the bit), its
    deprecation note names the ``wind:`` to give instead, and giving both is refused."""
    s = scenario(sim={"wind": [3.0, -2.0]})
    assert airframe_for(s, s.uavs[0]).wind == (3.0, -2.0)
    assert "wind" not in s.sim
    note = deprecation_note(s.wind)
    assert note.startswith("note: sim.wind is deprecated: give wind: {speed: 3.606, from: 303.7}")
    assert deprecation_note(scenario({"speed": 3, "from": 10}).wind) == ""
    with pytest.raises(ScenarioError, match="sim.wind: give the wind once"):
        scenario({"speed": 3, "from": 10}, sim={"wind": [1.0, 0.0]})


def test_the_wind_writes_back_to_an_equal_scenario():
    """A scenario with a layered wind written back and read again has the same wind."""
    wind = {"speed": 9, "from": 225, "layers": [{"up_to": 60, "speed": 5, "from": 200}]}
    s = scenario(wind)
    again = parse_scenario(scenario_document(s))
    assert again.wind == s.wind
    assert math.isinf(again.wind.layers[-1].up_to)
