"""Tiny values that would mean unbounded work are refused on load, naming the field, before any work starts
(``sim: {climb_rate: 1.0e-6}`` once made the simulator allocate 3.7 GB and die with a MemoryError)."""

import re

import pytest

from mission.errors import ScenarioError
from mission.inputs.scenario_file import parse_scenario
from mission.model.limits import MIN_ACCEL, MIN_JERK, MIN_SPEED


def _scenario(sim=None, speed=5.0, max_speed=10.0, drag=None):
    region = {"id": "R", "center": [100.0, 100.0], "area": 10_000.0}
    region.update({"drag": {"U": drag}} if drag is not None else {"scan_speed": {"U": speed}})
    document = {"uavs": [{"id": "U", "max_speed": max_speed, "altitude": 50.0, "scan_width": 20.0}],
                "regions": [region]}
    if sim is not None:
        document["sim"] = sim
    return parse_scenario(document, "tiny.yaml")


@pytest.mark.parametrize("key, floor", [("climb_rate", MIN_SPEED), ("descent_rate", MIN_SPEED),
                                        ("land_speed", MIN_SPEED), ("rtl_speed", MIN_SPEED), ("accel", MIN_ACCEL),
                                        ("vertical_accel", MIN_ACCEL), ("jerk", MIN_JERK),
                                        ("vertical_jerk", MIN_JERK)])
def test_sim_rates_below_their_floor_are_refused_naming_the_field(key, floor):
    """Each simulator rate below its floor (1e-6 and 1e-9 as the probe gave them) is one error naming
    ``sim.KEY``; the floor itself is accepted."""
    for tiny in (1e-6, 1e-9, floor * 0.99):
        with pytest.raises(ScenarioError, match=rf"tiny.yaml: sim\.{key}: must be >= {floor:g}"):
            _scenario(sim={key: tiny})
    assert _scenario(sim={key: floor}).sim[key] == floor


@pytest.mark.parametrize("kwargs, field", [
    ({"speed": 0.01}, "regions[0].scan_speed.U"), ({"drag": 1e-9}, "regions[0].drag.U"),
    ({"max_speed": 0.05, "speed": 0.0}, "uavs[0].max_speed"),
])
def test_speeds_below_the_floor_are_refused_but_zero_still_means_cannot_scan(kwargs, field):
    """A scan speed (given or from a drag factor) in (0, MIN_SPEED) or a max_speed below it is refused; a
    scan speed of 0 keeps its meaning (this UAV cannot scan the region)."""
    with pytest.raises(ScenarioError, match=re.escape(f"tiny.yaml: {field}: ")):
        _scenario(**kwargs)
    scenario = parse_scenario({"uavs": [{"id": "U", "max_speed": 10.0, "altitude": 50.0, "scan_width": 20.0},
                                        {"id": "V", "max_speed": 10.0, "altitude": 50.0, "scan_width": 20.0}],
                               "regions": [{"id": "R", "center": [0, 0], "area": 100.0,
                                            "scan_speed": {"U": 0.0, "V": MIN_SPEED}}]}, "ok.yaml")
    assert dict(scenario.regions[0].scan_speed) == {"V": MIN_SPEED}


def _wing_scenario(sim):
    return parse_scenario({"uavs": [{"id": "W", "airframe": "vtol", "max_speed": 22.0, "min_speed": 14.0,
                                     "altitude": 100.0, "scan_width": 90.0, "sim": sim}],
                           "regions": [{"id": "R", "center": [500.0, 500.0], "area": 40_000.0,
                                        "scan_speed": {"W": 18.0}}]}, "wing.yaml")


@pytest.mark.parametrize("key, value, words", [
    ("hover_climb", 1e-6, "must be >= 0.1"), ("hover_land_speed", 1e-9, "must be >= 0.1"),
    ("takeoff_accel", 1e-9, "must be >= 0.1"), ("transition_decel", 1e-9, "must be >= 0.1"),
    ("takeoff_pitch", 1e-9, "must be >= 1"), ("roll_limit", 1e-3, "must be >= 5"),
    ("l1_period", 1e4, "must be <= 60"), ("roll_tau", 1e4, "must be <= 10"),
    ("disarm_delay", 1e9, "must be <= 10000"), ("edge_margin", 5000, "must be <= 200"),
])
def test_a_wings_sim_values_that_mean_days_of_flight_are_refused_naming_the_field(key, value, words):
    """A fixed wing's or VTOL's ``sim:`` rate, bank or pitch too small, or period or delay too long, for its step
    model to end in bounded time and memory (``hover_climb: 1e-6`` once grew to 3.7 GB and a MemoryError) is one
    error naming ``uavs[0].sim.KEY``; the shipped SITL values stay accepted."""
    with pytest.raises(ScenarioError, match=re.escape(f"wing.yaml: uavs[0].sim.{key}: {words}")):
        _wing_scenario({key: value})
    sitl = {"l1_period": 14, "wp_radius": 90, "roll_limit": 65, "eas2tas": 1.056, "turn_efficiency": 0.7,
            "takeoff_climb": 9.5, "takeoff_speed": 25.7, "takeoff_accel": 5}
    assert _wing_scenario(sitl).uavs[0].wing.roll_limit == 65
