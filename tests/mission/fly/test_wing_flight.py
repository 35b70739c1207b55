"""Flying fixed wings and VTOLs (mission.fly): the airframe checks before arming, ArduPlane's mode names, the
flown track's banked sweep samples, and the amended mission a fixed wing flies on with after a take-over."""

from __future__ import annotations

import dataclasses
import math

import pytest
from conftest import ROOT

from mission.fly import link as ml
from mission.fly.preflight import airframe_problems
from mission.fly.vehicle import track_of
from mission.inputs.scenario_file import load_scenario
from mission.pipeline import plan_mission
from mission.stages.missions import wing_passes
from mission.stages.wing_missions import Pose, landing_heading, wing_route_items
from sim.items import Command

#: a fixed wing and a VTOL (the ArduPlane SITL flights' survey), and three quadcopters
WINGS, COPTERS = ROOT / "tests" / "data" / "fly_wing.yaml", ROOT / "tests" / "data" / "fly_sitl.yaml"
#: the parameters of a plane that flies the fixed wing as planned (what the checks read, in ArduPlane's units)
GOOD = {"roll_limit": 45.0, "airspeed_min": 10.0, "airspeed_max": 30.0, "q_enable": 0.0, "rtl_autoland": 2.0,
        "l1_period": 15.0, "wp_radius": 50.0}


@pytest.fixture(scope="module")
def planned():
    return plan_mission(load_scenario(WINGS))


@pytest.fixture(scope="module")
def copters():
    return plan_mission(load_scenario(COPTERS))


def _mission(planned, uav: str):
    return next(m for m in planned.missions if m.uav.id == uav)


def test_a_plane_with_the_planned_parameters_passes_the_airframe_checks(planned, copters):
    """A fixed wing on ArduPlane (MAV_TYPE 1) whose parameters fit its mission: no refusal, no warning; a
    multirotor on ArduCopter (MAV_TYPE 2) neither."""
    wing, quad = _mission(planned, "Wing"), _mission(copters, "A")
    assert airframe_problems(wing.uav, 1, GOOD, wing.items) == ([], [])
    assert airframe_problems(quad.uav, 2, {}, quad.items) == ([], [])


@pytest.mark.parametrize("uav, vehicle_type, change, refusal", [
    ("Wing", 2, {}, "its autopilot flies a multirotor (MAV_TYPE 2)"),
    ("A", 1, {}, "planned as a multirotor but its autopilot flies ArduPlane"),
    ("Wing", 1, {"q_enable": 1.0}, "Q_ENABLE is 1"),
    ("VTOL", 1, {"q_enable": 0.0}, "Q_ENABLE is not 1"),
    ("Wing", 1, {"rtl_autoland": 0.0}, "RTL_AUTOLAND is 0"),
    ("Wing", 1, {"airspeed_min": 21.0}, "AIRSPEED_MIN 21 m/s is above the plan's slowest airspeed 20 m/s"),
    ("Wing", 1, {"airspeed_max": 21.0}, "AIRSPEED_MAX 21 m/s is below the plan's fastest airspeed 22 m/s"),
    ("Wing", 1, {"roll_limit": 30.0}, "roll limit 30 deg is below the plan's max_bank 35 deg"),
])
def test_an_autopilot_that_would_not_fly_the_airframe_as_planned_is_refused(planned, copters, uav, vehicle_type,
                                                                            change, refusal):
    """Each mismatch between the UAV planned and the autopilot (its firmware, Q_ENABLE, RTL_AUTOLAND with a
    DO_LAND_START, its airspeed range against the mission's DO_CHANGE_SPEED airspeeds, its roll limit against
    max_bank) is refused with a sentence naming it."""
    mission = _mission(copters if uav == "A" else planned, uav)
    params = {**GOOD, **({"q_enable": 1.0} if uav == "VTOL" else {}), **change}
    refusals, _ = airframe_problems(mission.uav, vehicle_type, params, mission.items)
    assert len(refusals) == 1 and refusal in refusals[0], refusals


def test_a_fixed_wing_not_lined_up_on_its_runway_is_refused(planned):
    """A fixed wing pointing 30 degrees off its planned take-off heading would roll and climb out that far off:
    refused; 10 degrees off passes; a VTOL (vertical take-off) may point anywhere."""
    wing, vtol = _mission(planned, "Wing"), _mission(planned, "VTOL")
    refusals, _ = airframe_problems(wing.uav, 1, GOOD, wing.items, pointing=120.0, runway=90.0)
    assert len(refusals) == 1 and "it points 120 deg, its take-off is planned along 90 deg" in refusals[0]
    assert airframe_problems(wing.uav, 1, GOOD, wing.items, pointing=80.0, runway=90.0) == ([], [])
    assert airframe_problems(wing.uav, 1, GOOD, wing.items, pointing=359.0, runway=5.0) == ([], [])
    assert airframe_problems(vtol.uav, 1, {**GOOD, "q_enable": 1.0, "l1_period": 14.0, "wp_radius": 90.0},
                             vtol.items, pointing=270.0, runway=90.0) == ([], [])


def test_a_plane_whose_guidance_differs_from_the_simulated_one_flies_with_a_warning(planned):
    """NAVL1_PERIOD and WP_RADIUS other than the simulator's (``sim: l1_period, wp_radius``) only warn: the plane
    flies, its times differ from the predicted ones."""
    mission = _mission(planned, "Wing")
    refusals, warnings = airframe_problems(mission.uav, 1, {**GOOD, "l1_period": 17.0, "wp_radius": 90.0},
                                           mission.items)
    assert refusals == []
    assert [w.split(" is ")[0] for w in warnings] == ["its NAVL1_PERIOD", "its WP_RADIUS"], warnings


def test_modes_are_named_by_the_firmware_the_heartbeat_says():
    """Custom mode 10 is AUTO on ArduPlane (MAV_TYPE 1, and a VTOL type) and AUTO is 3 on ArduCopter."""
    assert ml.modes_of(1)[10] == "AUTO" and ml.modes_of(20)[10] == "AUTO" and ml.modes_of(1)[15] == "GUIDED"
    assert ml.modes_of(2)[3] == "AUTO" and ml.modes_of(None)[3] == "AUTO"


def test_a_banked_sample_on_a_sweep_line_is_a_turn_for_a_wing_only(planned):
    """A fixed wing's telemetry sample on a sweep leg banked 5 degrees or more is ``turning`` (its camera off the
    strip) and not in the region; level, or a multirotor's, it is ``scanning``."""
    items = list(_mission(planned, "Wing").items)
    sweep = next(k + 1 for k, i in enumerate(items) if i.kind == "sweep")
    samples = [(0.0, 0.0, 0.0, 100.0, 20.0, sweep, 1.0), (1.0, 20.0, 0.0, 100.0, 20.0, sweep, 12.0),
               (2.0, 40.0, 0.0, 100.0, 20.0, sweep, -2.0)]
    wing = track_of(samples, items, 5.0)
    assert list(wing.state) == ["scanning", "turning", "scanning"]
    assert list(track_of(samples, items).state) == ["scanning"] * 3


def test_an_aircraft_amended_in_flight_flies_on_from_its_pose_to_its_planned_landing(planned):
    """The items a VTOL flies on with after a take-over (from the pose it is in, flying on): no take-off, a
    Dubins transit from that pose, the region's lines, and the landing it was planned with, even in a
    sub-scenario whose regions would give another default landing heading (its ``landing_heading`` unset)."""
    scenario = planned.scenario
    mission = _mission(planned, "VTOL")
    uav = mission.uav
    region = next(r for r in scenario.regions if r.id == "west")
    sub = dataclasses.replace(scenario, regions=(region,))
    assert uav.landing_heading is None
    assert not math.isclose(landing_heading(sub, uav), landing_heading(scenario, uav), abs_tol=1e-3)
    start = Pose(-300.0, 0.0, uav.altitude, math.pi)
    passes = wing_passes([region], uav, (start.x, start.y))
    items = wing_route_items(sub, uav, [(region, p.lines) for p in passes], start=start, heading=mission.heading)
    assert not any(i.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF) for i in items)
    assert items[0].kind == "transit" and math.hypot(items[0].x - start.x, items[0].y - start.y) < 4 * uav.max_speed
    assert [(round(i.x, 6), round(i.y, 6), i.command) for i in items[-3:]] == \
        [(round(i.x, 6), round(i.y, 6), i.command) for i in mission.items[-3:]]
    assert items[-1].command == Command.NAV_VTOL_LAND
    assert {i.region for i in items if i.kind == "sweep"} == {"west"}
    # from start with no pass: straight to the landing
    home = wing_route_items(sub, uav, [], start=start, heading=mission.heading)
    assert home[-1].command == Command.NAV_VTOL_LAND and not any(i.region for i in home)


def test_the_finish_fly_times_is_the_item_the_simulator_s_and_the_plan_s_finish_counts(planned, copters):
    """fly's finish of a UAV (Vehicle.last_scan_seq, the row whose MISSION_ITEM_REACHED ends its survey) is the item
    whose simulated time is the flight's finish_s, the time the plan predicts: for a fixed wing and a VTOL the
    run-out after their last line (a last line's end would count 7-13 s early, ArduPlane SITL's bias against the
    prediction), for a multirotor its last sweep point."""
    from types import SimpleNamespace

    from mission.fly.vehicle import Vehicle

    for result in (planned, copters):
        for mission, flight in zip(result.missions, result.simulation.flights):
            seq = Vehicle.last_scan_seq(SimpleNamespace(items=mission.items))
            assert flight.item_times[seq - 1] == pytest.approx(flight.finish_s), mission.uav.id
            if mission.uav.fixed_wing:
                assert mission.items[seq - 1].kind == "wing_turn"
