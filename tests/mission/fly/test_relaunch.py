"""Re-launch (:mod:`mission.fly.relaunch`) against in-memory MAVLink vehicles: work a vehicle out left to nobody in
the air is flown by a vehicle landed from its mission, re-launched from its base, as the operator allows."""

from __future__ import annotations

from fake_copter import fleet, fly_fakes, victim_of


def _lost_on_batteries(planned_in_sorties, **options):
    """A vehicle of the fleet on batteries (every vehicle keeps its planned sorties, none takes more in the air)
    switches to RTL halfway through its first region: (the flight, what it printed, the victim, the fakes)."""
    _, _, missions = planned_in_sorties
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, rtl_after=halfway)
    result, said = fly_fakes(planned_in_sorties, fakes, **options)
    return result, said, victim, fakes


def test_work_left_to_nobody_in_the_air_is_flown_by_the_first_vehicle_to_land_re_launched(planned_in_sorties):
    """On batteries nobody in the air may take the lost vehicle's work, so it waits; the first vehicle to land
    from its last sortie is re-launched for it: its re-launch's sorties go up on the ground after its battery
    swap (30 s), it flies them and lands, flight.json records the take-over as ``relaunched`` and every sortie
    flown, and every region ends >= 99 % covered (before re-launches the lost vehicle's regions stayed open)."""
    result, said, victim, fakes = _lost_on_batteries(planned_in_sorties)
    assert "kept for a vehicle landed to be re-launched with" in said, said
    relaunched = [r for r in result.document["recovered"] if r.get("relaunched")]
    assert relaunched and all(r["from"] == victim.uav.id for r in relaunched), said
    taker = relaunched[0]["to"]
    assert f"RECOVERY: {taker} re-launched for" in said, said
    entry = next(u for u in result.document["uavs"] if u["id"] == taker)
    planned = next(m for m in planned_in_sorties[2] if m.uav.id == taker)
    assert entry["status"] == "landed" and len(entry["sorties"]) > len(planned.sorties), entry
    relaunch = entry["sorties"][len(planned.sorties)]
    assert relaunch["takeoff_s"] - entry["sorties"][len(planned.sorties) - 1]["landed_s"] >= 30.0 - 0.5  # its swap
    assert all(s["landed_s"] is not None for s in entry["sorties"]), entry
    assert len(fakes[taker].uploads) == len(entry["sorties"]) and not any(u.flying for u in fakes[taker].uploads)
    assert all(region in entry["regions_done"] for r in relaunched for region in r["regions"]), entry
    assert all(value >= 0.99 for value in result.coverage.values()), (result.coverage, said)
    assert result.document["complete"], said


def test_with_no_relaunch_the_work_left_to_nobody_stays_unflown(planned_in_sorties):
    """``--no-relaunch``: the same loss leaves the victim's work unflown, no landed vehicle gets another mission,
    and the survey ends incomplete."""
    result, said, victim, fakes = _lost_on_batteries(planned_in_sorties, relaunch=False)
    assert "nobody left to take" in said and "re-launched" not in said, said
    assert f"(left by {victim.uav.id}): landed vehicles kept down" in said, said
    assert not any(r.get("relaunched") for r in result.document["recovered"])
    for m in planned_in_sorties[2]:
        assert len(fakes[m.uav.id].uploads) <= max(len(m.sorties), 1)
    assert min(result.coverage[p.region] for p in victim.passes) < 0.99 and not result.document["complete"]


def test_the_operator_is_asked_before_a_re_launch_and_a_no_keeps_the_vehicle_landed(planned_in_sorties):
    """Without ``--yes`` the operator is asked before a landed vehicle is re-launched, naming the work and whose it
    was; a no leaves that vehicle landed (not out) and never asks it again, the next vehicle to land is asked in
    turn, and a yes re-launches it."""
    asked = []

    def ask(question):
        asked.append(question)
        return "n" if "re-launch" in question and len([q for q in asked if "re-launch" in q]) == 1 else "y"

    result, said, victim, fakes = _lost_on_batteries(planned_in_sorties, yes=False, ask=ask)
    questions = [q for q in asked if "re-launch" in q]
    assert len(questions) == 2 and f"(left by {victim.uav.id})" in questions[0], asked
    declined, accepted = (q.split(":")[0] for q in questions)
    assert declined != accepted and f"{declined}: not re-launched (the operator's no)" in said, said
    out = {u["id"]: u for u in result.document["uavs"]}
    assert out[declined]["status"] == "landed" and out[accepted]["status"] == "landed", said
    assert [r["to"] for r in result.document["recovered"] if r.get("relaunched")] == [accepted], said
    assert all(value >= 0.99 for value in result.coverage.values()), (result.coverage, said)


def _planned(changes, regions=None):
    """The tiny three-copter scenario with each UAV changed by ``changes[id]`` and regions by ``regions``
    (id: changed fields), planned by APPA: (scenario, plan document, missions)."""
    import dataclasses

    from fake_copter import SCENARIO

    from mission.inputs.scenario_file import load_scenario
    from mission.pipeline import plan_mission

    scenario = load_scenario(SCENARIO)
    scenario = dataclasses.replace(
        scenario, uavs=tuple(dataclasses.replace(u, **changes[u.id]) for u in scenario.uavs),
        regions=tuple(dataclasses.replace(r, **(regions or {}).get(r.id, {})) for r in scenario.regions))
    result = plan_mission(scenario, planner="appa")
    return result.scenario, result.document, result.missions


def test_a_re_launch_that_cannot_be_planned_is_said_and_the_flight_goes_on():
    """The lost vehicle's field lies beyond the landed vehicles' batteries: planning their re-launch fails, which
    is said naming why, those vehicles are not tried again, and ``fly`` goes on to its end (flight.json, the field
    said unflown). Before, the planning error escaped the monitor and ``fly`` ended mid-flight."""
    from shapely.geometry import Polygon

    battery = {"endurance": 150.0, "reserve": 10.0, "swap_time": 30.0}
    far = Polygon([(450, -40), (520, -40), (520, 30), (450, 30)])
    planned = _planned({"A": {**battery, "endurance": 600.0}, "B": battery, "C": battery}, {"F5": {"polygon": far}})
    victim = next(m for m in planned[2] if m.uav.id == "A")
    sweeps = [k + 1 for k, i in enumerate(victim.sorties[0].mission.items) if i.kind == "sweep"]
    result, said = fly_fakes(planned, fleet(planned[2], victim, rtl_after=sweeps[len(sweeps) // 2]))
    assert "not re-launched for F5" in said and "within endurance - reserve" in said, said
    assert "not flown: F5" in said and "(left by A): no vehicle could be re-launched for it" in said, said
    assert result.coverage["F5"] < 0.99 and not result.document["complete"]
    assert all(u["status"] == "landed" for u in result.document["uavs"] if u["id"] != "A"), said


def test_work_no_landed_vehicle_can_scan_waits_for_one_that_lands_later():
    """Only A and C can scan F1 and F5; A is lost, nobody in the air takes its work (batteries), B lands first:
    the work waits for C, which lands later and is re-launched for it (before, B's landing dropped it for good)."""
    battery = {"endurance": 150.0, "reserve": 10.0, "swap_time": 30.0}
    no_b = {"scan_speed": {"A": 8.0, "C": 8.0}}
    planned = _planned({"A": battery, "B": battery, "C": battery}, {"F1": no_b, "F5": no_b})
    victim, halfway = victim_of(planned[2])
    result, said = fly_fakes(planned, fleet(planned[2], victim, rtl_after=halfway))
    relaunched = [r for r in result.document["recovered"] if r.get("relaunched")]
    assert [r["to"] for r in relaunched] == ["C"], said
    assert all(value >= 0.99 for value in result.coverage.values()), (result.coverage, said)
