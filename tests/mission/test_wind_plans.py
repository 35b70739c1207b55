"""Plans in the wind: the prediction is the flight in that wind, the plan that knows it never flies slower than the
plan made for calm air flown in the same wind, and batteries keep their reserve on the headwind leg home."""

import dataclasses
import warnings

import pytest
from conftest import SCENARIOS

from mission.inputs.scenario_file import load_scenario
from mission.model.wind import Wind
from mission.pipeline import plan_mission
from sim.run import simulate_missions


def load(name: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the cameras' scan-speed caps are announced on the first read
        return load_scenario(SCENARIOS / name)


@pytest.mark.parametrize("name, speed, source", [("orchards.yaml", 8.0, 250.0), ("wetland.yaml", 9.0, 20.0)])
def test_a_plan_knowing_the_wind_is_its_flight_and_beats_the_calm_plan_in_that_wind(name, speed, source):
    """In a steady 8-9 m/s wind the predicted makespan is within 2 % of the simulated one, and the plan made knowing
    the wind, flown in it, ends no later than the plan made for calm air flown in the same wind (here sooner)."""
    scenario = dataclasses.replace(load(name), wind=Wind.steady(speed, source))
    knowing = plan_mission(scenario)
    document = knowing.document
    assert abs(document["sim"]["makespan_s"] / document["makespan_s"] - 1) <= 0.02
    calm = plan_mission(dataclasses.replace(scenario, wind=None), simulate=False)
    calm_in_wind = simulate_missions(scenario, calm.missions)
    assert knowing.simulation.makespan_s < calm_in_wind.makespan_s
    assert min(knowing.simulation.coverage.values()) >= 0.99


def test_batteries_keep_their_reserve_on_the_headwind_leg_home():
    """The wetland survey on batteries in a 9 m/s wind: its sorties are cut on the time in the wind, so no battery
    lands below its reserve in the simulated wind."""
    scenario = dataclasses.replace(load("wetland-sorties.yaml"), wind=Wind.steady(9.0, 200.0))
    knowing = plan_mission(scenario, time_limit=3.0)
    assert not knowing.simulation.below_reserve
    assert all(s.reserve_s >= u.reserve - 1e-6 for f, u in zip(knowing.simulation.flights, scenario.uavs)
               for s in f.sorties if s.reserve_s is not None)


def test_the_chosen_round_in_the_wind_is_the_plan_kept_and_the_calm_candidate_is_a_round():
    """In a wind, plan.json's cost_rounds holds one more round than the plan-and-correct loop ran (the calm
    plan timed in the wind), and its chosen round's flown makespan is the plan's makespan, whichever was kept."""
    scenario = dataclasses.replace(load("orchards.yaml"), wind=Wind.steady(8.0, 250.0))
    rounds = plan_mission(scenario, simulate=False)
    calm = plan_mission(dataclasses.replace(scenario, wind=None), simulate=False)
    document = rounds.document
    record = document["cost_rounds"]
    assert record["rounds"] == len(record["flown_s"]) == len(record["predicted_s"])
    assert record["predicted_s"][-1] == pytest.approx(calm.plan.makespan, abs=1e-3)
    assert record["flown_s"][record["chosen_round"] - 1] == pytest.approx(document["makespan_s"], rel=1e-6)


def test_a_calm_candidate_whose_timing_cannot_end_in_the_time_limit_is_left_out_and_said(monkeypatch):
    """Under a time limit, the plan for calm air is timed in the wind only if, at the rounds' pace per field of
    their exact timing, it would end by the deadline: made to look far too slow (every route's pairs counted
    untimed), it is left out untimed, cost_rounds has no round for it and the note says so; without a limit the
    same plan is timed and its round is the last one. (The limit is short enough that every plan of it is past its
    deadline then.)"""
    from mission import pipeline
    from mission.cli.plan import time_limit_note
    from mission.stages import route_timing
    from mission.stages.missions import forget_sweeps

    refine, candidates = route_timing.refine, []

    def spy(*args, give_up=False, **kwargs):
        candidates.append(give_up)  # only the candidate's timing may give up
        return refine(*args, give_up=give_up, **kwargs)

    monkeypatch.setattr(route_timing, "refine", spy)
    scenario = dataclasses.replace(load("orchards.yaml"), wind=Wind.steady(8.0, 250.0))
    monkeypatch.setattr(pipeline, "_untimed_pairs", lambda model, routes: 10 ** 9)
    forget_sweeps()  # the fields' direction searches alone take longer than the limit
    tight = plan_mission(scenario, simulate=False, time_limit=0.3)
    assert tight.rounds.calm_untimed and candidates.count(True) == 0
    record = tight.document["cost_rounds"]
    assert len(record["predicted_s"]) == record["rounds"] == len(record["flown_s"])
    assert "the plan for calm air was left out" in time_limit_note(tight, 0.3)
    candidates.clear()
    free = plan_mission(scenario, simulate=False)
    assert not free.rounds.calm_untimed and candidates.count(True) == 1
    calm = plan_mission(dataclasses.replace(scenario, wind=None), simulate=False)
    assert free.rounds.predicted[-1] == pytest.approx(calm.plan.makespan, abs=1e-3)
