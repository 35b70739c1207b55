"""wind_lines: the wind the sweep direction search needs, the camera's ground speed cap, and the commanded speed
of every line in the wind (lowered where a downwind ground speed would outrun the camera)."""

import dataclasses
import math

import numpy as np
import pytest

from mission.inputs.scenario_file import parse_scenario
from mission.model.wind import Wind
from mission.stages.missions import build_missions
from mission.stages.wind_lines import camera_ground_cap, describe_lowered, line_speeds, sweep_wind
from planner import Plan
from sim.flight import ground_speed_cap
from sim.items import Command
from sim.run import simulate_missions

#: east, west, east, north, south (flying order), 200 m each
LINES = np.array([[[0, 0], [200, 0]], [[200, 30], [0, 30]], [[0, 60], [200, 60]],
                  [[300, 0], [300, 200]], [[330, 200], [330, 0]]], float)


def flown_ground_speed(lines, wind, airspeed):
    """Oracle: the ground speed along each line at ``airspeed`` [k] in ``wind``, from the simulator's wind
    triangle (the highest ground speed whose airspeed is ``airspeed``)."""
    return np.array([float(ground_speed_cap(line[1] - line[0], wind, a)) for line, a in zip(lines, airspeed)])


def test_line_speeds_lowers_exactly_the_lines_whose_ground_speed_would_outrun_the_cap():
    """A fixed wing at 17 m/s airspeed in a 4 m/s wind towards the east, camera cap 14 m/s over the ground: the
    two eastbound (downwind, 21 m/s) lines are commanded 10 m/s, the northbound and southbound ones (crabbing,
    16.5 m/s) the airspeed whose ground speed is 14; the westbound (13 m/s) line keeps 17. Every lowered line's
    ground speed, by the simulator's wind triangle, is the cap."""
    result = line_speeds(LINES, 17.0, (4.0, 0.0), cap_ground=14.0, airspeed=True, min_airspeed=9.0)
    assert result.lowered.tolist() == [True, False, True, True, True]
    np.testing.assert_allclose(result.speeds, [10.0, 17.0, 10.0, math.sqrt(14 ** 2 + 16), math.sqrt(14 ** 2 + 16)])
    ground = flown_ground_speed(LINES, (4.0, 0.0), result.speeds)
    np.testing.assert_allclose(ground, [14.0, 13.0, 14.0, 14.0, 14.0])
    np.testing.assert_allclose(result.ground, ground)
    assert not result.over.any()


def test_line_speeds_never_commands_below_the_minimum_airspeed_and_reports_what_stays_over():
    """In an 8 m/s tailwind a 10 m/s cap would need 2 m/s of airspeed: the line is commanded the 12 m/s minimum
    instead, and reported as still over the cap (20 m/s over the ground); the upwind lines keep their speed."""
    result = line_speeds(LINES[:3], 17.0, (8.0, 0.0), cap_ground=10.0, airspeed=True, min_airspeed=12.0)
    np.testing.assert_allclose(result.speeds, [12.0, 17.0, 12.0])
    assert result.lowered.tolist() == [True, False, True] and result.over.tolist() == [True, False, True]
    np.testing.assert_allclose(result.ground, [20.0, 9.0, 20.0])
    assert (result.speeds >= 12.0).all()


def test_line_speeds_of_a_multirotor_within_the_camera_cap_lowers_nothing_in_any_wind():
    """A multirotor commands its ground speed: at a scan speed within the camera cap (what the scenario reader
    makes it) no line is lowered, whatever the wind; its ground speed is the scan speed or, into the wind, less
    (its airspeed capped at max_speed)."""
    for wind in ((0.0, 0.0), (6.0, 0.0), (-6.0, 3.0)):
        result = line_speeds(LINES, 9.0, wind, cap_ground=9.0, airspeed=False, max_speed=12.0)
        assert not result.lowered.any() and not result.over.any()
        np.testing.assert_allclose(result.speeds, 9.0)
        cap = ground_speed_cap(LINES[:, 1] - LINES[:, 0], wind, 12.0)
        np.testing.assert_allclose(result.ground, np.minimum(9.0, cap))
    above = line_speeds(LINES, 11.0, (6.0, 0.0), cap_ground=9.0, airspeed=False, max_speed=12.0)
    np.testing.assert_allclose(above.speeds, 9.0)  # a ground speed asked above the cap is the cap itself
    assert line_speeds(LINES, 17.0, (9.0, 0.0), cap_ground=None, airspeed=True).lowered.sum() == 0


def test_describe_lowered_names_the_uav_the_region_the_lines_and_the_speed():
    """The console line counts the lowered lines, gives the slowest command and the speed asked for, and the
    reason; nothing lowered, no line."""
    result = line_speeds(LINES[:3], 17.0, (4.0, 0.0), cap_ground=14.0, airspeed=True, min_airspeed=9.0)
    assert describe_lowered("U1", "F2", result, "the camera's 1.2 s interval") == (
        "U1 over F2: 2 downwind lines at 10.0 m/s instead of 17.0 (the camera's 1.2 s interval)")
    calm = line_speeds(LINES[:3], 17.0, (0.0, 0.0), cap_ground=18.0, airspeed=True)
    assert describe_lowered("U1", "F2", calm, "x") is None
    stuck = line_speeds(LINES[:1], 17.0, (8.0, 0.0), cap_ground=10.0, airspeed=True, min_airspeed=12.0)
    assert "1 still faster over the ground than 10.0 m/s" in describe_lowered("U1", "F2", stuck, "x")


def test_sweep_wind_is_none_where_the_wind_cannot_cap_the_scan_speed():
    """The direction search only needs the wind where it can slow a leg: calm, or a scan speed at most
    max_speed - |wind| (even straight into it the UAV makes its scan speed), gives None (the calm search)."""
    assert sweep_wind(11.0, 12.0, None) is None
    assert sweep_wind(11.0, 12.0, (0.0, 0.0)) is None
    assert sweep_wind(7.0, 12.0, (-3.0, 4.0)) is None            # 12 - 5 = 7: makes 7 m/s into it
    assert sweep_wind(8.0, 12.0, (-3.0, 4.0)) == (-3.0, 4.0)     # 8 > 7: caps
    assert sweep_wind(8.0, 12.0, [-3.0, 4.5]) == (-3.0, 4.5)


CAMERA_SCENARIO = {
    "base": [-50, -50],
    "survey": {"gsd": 1.5, "side_overlap": 0.7, "front_overlap": 0.85},
    "uavs": [{"id": "M", "max_speed": 15.0, "camera": "mavic3m-rgb"}],
    "regions": [{"id": "F", "polygon": [[0, 0], [400, 0], [400, 120], [0, 120]], "scan_speed": {"M": 14.0},
                 "sweep_angle": 0}]}


def test_camera_ground_cap_is_the_readers_scan_speed_cap():
    """A camera UAV's ground speed cap is its trigger distance over the camera's interval, the survey's
    speed_cap_ms (to which the reader lowered the 14 m/s scan speed); none without a camera."""
    with pytest.warns(UserWarning, match="scan_speed lowered to 12.72"):
        scenario = parse_scenario(CAMERA_SCENARIO)
    uav = scenario.uavs[0]
    assert camera_ground_cap(uav) == pytest.approx(uav.survey.speed_cap_ms)
    assert scenario.regions[0].scan_speed["M"] == pytest.approx(uav.survey.speed_cap_ms)
    plain = parse_scenario({"uavs": [{"id": "U", "max_speed": 12, "altitude": 40, "scan_width": 20,
                                      "trigger_spacing": 10}], "regions": [{"id": "R", "center": [0, 0],
                                                                            "area": 1e4, "drag": 0.5}]})
    assert camera_ground_cap(plain.uavs[0]) is None


def test_a_multirotor_with_a_camera_never_outruns_it_downwind():
    """Flown by the simulator in a 7 m/s wind along its lines, a multirotor's scan (DO_CHANGE_SPEED: a ground
    speed) is never faster than in calm air, and once the speed change has taken effect (the first line starts
    at the transit speed in calm air too) never above its camera's ground speed cap: the wind only slows it
    upwind (its airspeed capped at max_speed), so its pass needs no lowered lines."""
    plan = Plan(routes=((0,),), finish_times=np.zeros(1), makespan=0.0, planner="test", seed=0, runtime=0.0)
    tracks = {}
    for name, wind in (("calm", None), ("wind", Wind.steady(7.0, 270.0))):
        with pytest.warns(UserWarning, match="scan_speed lowered"):
            scenario = dataclasses.replace(parse_scenario(CAMERA_SCENARIO), wind=wind)
        tracks[name] = simulate_missions(scenario, build_missions(scenario, plan)).flights[0].track
    cap = camera_ground_cap(scenario.uavs[0])
    calm, track = tracks["calm"], tracks["wind"]
    scanning = track.state == "scanning"
    settled = scanning & (track.t > track.t[scanning].min() + 10.0)
    assert settled.sum() > 50
    assert track.speed[scanning].max() <= calm.speed[calm.state == "scanning"].max() + 1e-6
    assert track.speed[settled].max() <= cap + 1e-6
    vx = np.gradient(track.x, track.t)
    assert np.median(np.abs(vx[settled & (vx < 0)])) < np.median(vx[settled & (vx > 0)]) - 1.0


def test_a_wings_downwind_lines_are_slowed_where_they_would_outrun_its_camera_and_flown_so():
    """A fixed wing with a camera that takes a photo at most every 2 s, 40 m apart (20 m/s over the ground), sweeps
    at 18 m/s airspeed in an 8 m/s wind along its lines: its downwind lines are commanded slower (DO_CHANGE_SPEED
    before their run-in, back after their run-out), its upwind lines are not, and the simulated ground speed along
    every downwind line stays within the camera's 20 m/s (to 0.5 m/s of the autopilot's speed settling); plan says so
    in one line."""
    import dataclasses

    from mission.model.camera import Camera
    from mission.model.wind import Wind
    from mission.pipeline import plan_mission

    document = {"uavs": [{"id": "W", "airframe": "fixed_wing", "max_speed": 22, "min_speed": 11, "max_bank": 35,
                          "altitude": 100, "scan_width": 80, "trigger_spacing": 40}],
                "regions": [{"id": "F", "polygon": [[0, 0], [1200, 0], [1200, 400], [0, 400]], "scan_speed": {"W": 18},
                             "sweep_angle": 0}]}
    scenario = parse_scenario(document)
    camera = Camera(13.2, 8.8, 8.8, 5472, 3648, 2.0, name="test-2s")
    uav = dataclasses.replace(scenario.uavs[0], camera=camera)
    scenario = dataclasses.replace(scenario, uavs=(uav,), wind=Wind.steady(8.0, 270.0))  # the air moves east
    result = plan_mission(scenario)
    items = result.missions[0].items
    sweeps = [k for k, i in enumerate(items) if i.kind == "sweep"]
    slowed = 0
    for k in sweeps:
        start = next(j for j in range(k - 1, -1, -1) if items[j].command == Command.NAV_WAYPOINT)
        downwind = items[k].x > items[start].x
        before = [i for i in items[:start] if i.command == Command.DO_CHANGE_SPEED][-1].params[1]
        if downwind:
            assert before < 18.0 - 1e-6
            slowed += 1
        else:
            assert before == 18.0
    assert slowed >= 2
    flight = result.simulation.flights[0]
    track = flight.track
    on = (track.state == "scanning") & (np.gradient(track.x) > 0)
    assert on.any() and float(np.percentile(track.speed[on], 95)) <= 20.0 + 0.5
    from mission.cli.plan import camera_in_wind

    said = camera_in_wind(result)  # what plan prints
    assert len(said) == 1 and said[0].startswith(f"W over F: {slowed} downwind lines at ")
    assert said[0].endswith("instead of 18.0 (the camera's 2 s interval at 40 m)")
