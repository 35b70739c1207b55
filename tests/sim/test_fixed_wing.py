"""The fixed-wing and VTOL model (sim.fixed_wing): it turns by banking, reaches waypoints as ArduPlane does,
captures lines, takes off and lands as its airframe does, and its camera only counts level."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.fixed_wing import fly_wing
from sim.items import Command, MissionItem
from sim.wing import G, Wing

WING = Wing(min_speed=13.0, max_speed=24.0, max_bank=35.0)


def waypoint(x, y, z=60.0, kind="transit", region=None):
    return MissionItem(Command.NAV_WAYPOINT, x, y, z, kind=kind, region=region)


def test_a_turn_is_flown_banked_on_a_radius_no_tighter_than_the_roll_limit_allows():
    """A right-angle corner at 20 m/s: the heading turns gradually, and the track's curvature never exceeds
    g tan(roll_limit) / v^2 (a multirotor would turn on the spot)."""
    items = [waypoint(600, 0), waypoint(600, 600)]
    flight = fly_wing(items, WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1)
    t = flight.track
    heading = np.unwrap(np.arctan2(np.diff(t.y), np.diff(t.x)))
    step = np.hypot(np.diff(t.x), np.diff(t.y))
    moving = step > 0.5
    curvature = np.abs(np.diff(heading)) / step[1:]
    tightest = G * math.tan(math.radians(WING.roll_limit)) / 20.0 ** 2
    assert curvature[moving[1:]].max() <= tightest * 1.05
    assert heading[-1] - heading[0] == pytest.approx(math.pi / 2, abs=0.15)


def test_a_collinear_waypoint_counts_when_passed_and_a_corner_one_early():
    """ArduPlane's rule: a waypoint on a straight line is reached at its finish line; one at a 90-degree corner
    up to min(wp_radius, L1 distance) before it."""
    straight = fly_wing([waypoint(500, 0), waypoint(1000, 0)], WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0),
                        sample_dt=0.1)
    corner = fly_wing([waypoint(500, 0), waypoint(500, 500)], WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0),
                      sample_dt=0.1)
    assert straight.item_times[0] == pytest.approx(500 / 20.0, abs=0.15)
    early = min(WING.wp_radius, WING.l1_distance(20.0))
    assert corner.item_times[0] == pytest.approx((500 - early) / 20.0, abs=0.3)


def test_a_line_is_captured_from_an_offset_with_an_overshoot_and_then_held():
    """Starting 40 m beside a line heading along it, the guidance crosses the line (overshoot) and then holds
    it within 0.5 m."""
    flight = fly_wing([waypoint(1, 0), waypoint(3000, 0)], WING, speed=20.0, start=(0, 40, 60, 0.0, 20.0),
                      sample_dt=0.1)
    t = flight.track
    assert t.y.min() < 0.0                       # it overshoots the line
    assert np.abs(t.y[t.x > 1500]).max() < 0.5   # and settles on it


def test_the_camera_counts_only_on_level_flight():
    """A sweep leg entered across its line is flown banked at first: those samples are 'turning', the level
    ones 'scanning'."""
    items = [waypoint(0, 300, kind="sweep", region="a")]
    flight = fly_wing(items, WING, speed=20.0, start=(-200, 0, 60, 0.0, 20.0), sample_dt=0.1)
    states = set(flight.track.state)
    assert {"scanning", "turning"} <= states


def test_a_runway_take_off_climbs_straight_ahead_and_a_landing_ends_on_the_ground_at_its_point():
    """NAV_TAKEOFF climbs along the standing heading without turning; NAV_LAND glides to its point, rolls out
    and disarms."""
    heading = math.radians(30.0)
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 60, params=(15, 0, 0, 0), kind="takeoff"),
             waypoint(1500, 1500), waypoint(-600 * math.cos(heading), -600 * math.sin(heading), 30, kind="return"),
             MissionItem(Command.NAV_LAND, 0, 0, 0, kind="land")]
    flight = fly_wing(items, WING, speed=20.0, heading=heading, sample_dt=0.1)
    t = flight.track
    climb = t.state == "takeoff"
    bearing = np.arctan2(t.y[climb][-1], t.x[climb][-1])
    assert bearing == pytest.approx(heading, abs=1e-6)
    assert t.z[climb].max() == pytest.approx(60.0, abs=0.5)
    assert math.isfinite(flight.landed_s) and t.z[-1] == 0.0
    assert math.hypot(t.x[-1], t.y[-1]) < 250.0   # touched down near its point and rolled out


def test_a_vtol_climbs_vertically_transitions_and_lands_vertically_on_its_point():
    """NAV_VTOL_TAKEOFF rises without moving sideways; the aircraft then flies as a wing; NAV_VTOL_LAND brakes to
    a hover over the point and descends onto it."""
    items = [MissionItem(Command.NAV_VTOL_TAKEOFF, 0, 0, 50, kind="takeoff"), waypoint(800, 0, 50),
             waypoint(800, 800, 50), waypoint(0, 300, 50, kind="return"),
             MissionItem(Command.NAV_VTOL_LAND, 0, 0, 0, kind="land")]
    flight = fly_wing(items, WING, speed=20.0, sample_dt=0.1)
    t = flight.track
    rising = (t.state == "takeoff") & (t.z > 0)
    assert np.abs(t.x[rising]).max() < 1e-9 and np.abs(t.y[rising]).max() < 1e-9
    assert flight.item_times[0] == pytest.approx(WING.takeoff_delay + 50 / WING.hover_climb, abs=0.2)
    assert math.hypot(t.x[-1], t.y[-1]) < 2.0 and t.z[-1] == 0.0
    assert math.isfinite(flight.landed_s)


def test_commanded_speeds_are_clipped_to_the_airspeed_range():
    """DO_CHANGE_SPEED below min_speed flies at min_speed (a wing cannot fly slower)."""
    items = [MissionItem(Command.DO_CHANGE_SPEED, params=(0, 5.0, -1, 0)), waypoint(3000, 0)]
    flight = fly_wing(items, WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1)
    assert flight.track.speed[-1] == pytest.approx(WING.min_speed, abs=1e-6)


@pytest.mark.parametrize("bank", [0.0, 75.0, -5.0])
def test_a_bank_outside_0_to_75_degrees_is_refused(bank):
    """max_bank must lie in (0, 75) degrees."""
    with pytest.raises(ValueError, match="max_bank"):
        Wing(min_speed=12.0, max_speed=20.0, max_bank=bank)


def test_the_turn_radius_follows_the_bank_or_is_given():
    """r = v^2 / (g tan(bank)); a given turn_radius replaces it."""
    assert Wing(max_bank=30.0).radius(20.0) == pytest.approx(400 / (G * math.tan(math.radians(30))))
    assert Wing(turn_radius=90.0).radius(20.0) == 90.0


def test_an_airframe_turning_at_half_a_coordinated_turn_s_rate_turns_no_tighter_than_half_its_curvature():
    """turn_efficiency 0.5 (the heading rate half of g tan(bank) / v): the same corner is flown with the track's
    curvature never above half of g tan(roll_limit) / v^2, and the guidance still turns it through the corner; the
    coordinated airframe turns that corner tighter than the half allows."""
    items = [waypoint(600, 0), waypoint(600, 600)]
    tightest = G * math.tan(math.radians(WING.roll_limit)) / 20.0 ** 2

    def curvatures(wing):
        t = fly_wing(items, wing, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1).track
        heading = np.unwrap(np.arctan2(np.diff(t.y), np.diff(t.x)))
        step = np.hypot(np.diff(t.x), np.diff(t.y))
        return np.abs(np.diff(heading)) / step[1:], heading

    half, heading = curvatures(dataclasses.replace(WING, turn_efficiency=0.5))
    assert half.max() <= 0.5 * tightest * 1.05
    assert heading[-1] - heading[0] == pytest.approx(math.pi / 2, abs=0.15)
    assert curvatures(WING)[0].max() > 0.5 * tightest * 1.05  # the coordinated one does turn tighter than that


@pytest.mark.parametrize("efficiency", [0.2, 1.1])
def test_a_turn_efficiency_outside_0_3_to_1_is_refused(efficiency):
    """The heading rate over a coordinated turn's lies in [0.3, 1]."""
    with pytest.raises(ValueError, match="turn_efficiency"):
        Wing(min_speed=13.0, max_speed=24.0, turn_efficiency=efficiency)


def test_a_climb_out_slower_than_the_stall_is_refused():
    """A take-off climb-out's airspeed below min_speed would fly below the stall: refused, naming both."""
    with pytest.raises(ValueError, match="takeoff_speed 11 is below min_speed 13"):
        Wing(min_speed=13.0, max_speed=24.0, takeoff_speed=11.0, takeoff_climb=9.0)


def test_a_runway_take_off_climbs_out_at_its_given_rate_and_speeds_up_to_its_given_airspeed():
    """takeoff_climb 9.5 m/s and takeoff_speed 25 m/s (ArduPlane's full-throttle climb-out): the climb to 80 m is
    flown at 9.5 m/s (80 / 9.5 s after lift-off, not the 5 m/s of climb_rate), its airspeed rising to 25 *
    eas2tas, and after it the airspeed comes back to the commanded 20 m/s; without them it climbs at
    v sin(takeoff_pitch), at most climb_rate."""
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 80, params=(15, 0, 0, 0), kind="takeoff"), waypoint(6000, 0, 80)]
    given = dataclasses.replace(WING, takeoff_climb=9.5, takeoff_speed=25.0, takeoff_accel=5.0, eas2tas=1.05)
    fast = fly_wing(items, given, speed=20.0, sample_dt=0.1)
    slow = fly_wing(items, WING, speed=20.0, sample_dt=0.1)
    t = fast.track
    airborne = (t.z > 0.0) & (t.state == "takeoff")
    climb = np.diff(t.z[airborne]) / np.diff(t.t[airborne])
    assert np.median(climb) == pytest.approx(9.5, abs=1e-6)
    assert t.speed[airborne].max() == pytest.approx(np.hypot(25.0 * 1.05, 9.5), abs=0.2)
    assert t.speed[-1] == pytest.approx(20.0 * 1.05, abs=0.1)
    lift = t.t[airborne][0]
    assert fast.item_times[0] - lift == pytest.approx(80 / 9.5, abs=0.3)
    s = slow.track
    up = (s.z > 0.0) & (s.state == "takeoff")
    assert np.diff(s.z[up]).max() / 0.1 <= WING.climb_rate + 1e-6
    assert slow.item_times[0] > fast.item_times[0] + 5.0
