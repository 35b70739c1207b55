"""fly --refly: the gaps' scenario is the flown one written back whole, planned by the library pipeline."""

import json
import warnings
from types import SimpleNamespace

from mission.fly.refly import write_refly
from mission.inputs.scenario_file import load_scenario, parse_scenario

BATTERY_FLEET = {
    "name": "batteries", "origin": {"lat": 46.2, "lon": 6.1, "alt": 400.0}, "base": [0.0, 0.0],
    "uavs": [
        {"id": "M3E", "max_speed": 12.0, "camera": "mavic3m-rgb", "survey": {"gsd": 2.0}, "format": "dji",
         "endurance": 300.0, "reserve": 45.0, "swap_time": 90.0, "batteries": 6, "sim": {"accel": 2.0}},
        {"id": "Quad", "max_speed": 14.0, "altitude": 60.0, "scan_width": 30.0, "trigger_spacing": 12.0,
         "turnaround": 5.0, "endurance": 400.0},
    ],
    "regions": [
        {"id": "F", "polygon": [[100, 100], [500, 100], [500, 400], [100, 400]],
         "scan_speed": {"M3E": 8.0, "Quad": 9.0}, "crosshatch": False},
        {"id": "G", "polygon": [[-300, 100], [-150, 100], [-150, 250], [-300, 250]], "scan_speed": {"Quad": 9.0}},
    ],
}


def test_a_refly_plan_of_battery_uavs_keeps_their_endurance_reserve_camera_and_sorties(tmp_path):
    """The refly scenario of a fleet on batteries keeps every UAV as flown (endurance, reserve, swap time,
    batteries, camera and survey, DJI format, sim:), so its gaps are planned in sorties: plan.json gives the
    battery UAVs ``sorties``, each within ``endurance - reserve``. (The re-fly once copied 7 of a UAV's 14
    fields and planned the gaps of a battery UAV as one unlimited flight.)"""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the camera's scan-speed cap is announced
        flown = parse_scenario(BATTERY_FLEET, tmp_path / "batteries.yaml")
    result = SimpleNamespace(tracks={}, document={"under_covered": ["F"]})
    written = write_refly(tmp_path / "refly", flown, result, SimpleNamespace(planner="best", seed=0),
                          pictures=False)
    assert [p.name for p in written] == ["refly.yaml", "plan.json"]
    gaps = load_scenario(tmp_path / "refly" / "refly.yaml")
    assert gaps.name == "batteries-refly" and gaps.origin == flown.origin
    assert gaps.uavs == flown.uavs
    for a, b in zip(gaps.uavs, flown.uavs):
        assert (a.endurance, a.reserve, a.swap_time, a.batteries) == (b.endurance, b.reserve, b.swap_time,
                                                                      b.batteries)
        assert (a.camera, a.survey, a.format, dict(a.sim)) == (b.camera, b.survey, b.format, dict(b.sim))
    assert [r.id for r in gaps.regions] == ["F~gap1"]
    plan = json.loads((tmp_path / "refly" / "plan.json").read_text())
    flying = [u for u in plan["uavs"] if u["order"]]
    assert flying and all(u["sorties"] for u in flying)
    budgets = {u.id: u.endurance - u.reserve for u in flown.uavs}
    assert all(s["flight_s"] <= budgets[u["id"]] + 1e-6 for u in flying for s in u["sorties"])


def test_a_large_refly_plan_gets_the_default_time_limit_plan_gives_it(tmp_path, plan_limits):
    """The gaps of a survey of ``LARGE_SURVEY_FIELDS`` fields or more (lowered here to one) are planned under the
    default limit ``plan`` gives it (the search without a clock takes minutes there); below it, with none."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        flown = parse_scenario(BATTERY_FLEET, tmp_path / "batteries.yaml")
    limits, large = plan_limits
    result = SimpleNamespace(tracks={}, document={"under_covered": ["F"]})
    options = SimpleNamespace(planner="best", seed=0)
    write_refly(tmp_path / "small", flown, result, options, pictures=False)
    large(1, 3.0)
    write_refly(tmp_path / "large", flown, result, options, pictures=False)
    assert limits == [None, 3.0]
    assert json.loads((tmp_path / "large" / "plan.json").read_text())["runtime_s"] <= 1.05 * 3.0 + 0.5
