"""Kinematics of the simulator: legs against closed-form profiles, corners, limits, return, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.airframe import Airframe
from sim.flight import fly
from sim.items import Command, MissionItem

TRAPEZOID = Airframe(jerk=math.inf)  # plain trapezoid speed profiles


def speed(v: float) -> MissionItem:
    return MissionItem(Command.DO_CHANGE_SPEED, params=(1.0, v, -1.0, 0.0))


def mission(points, z: float = 20.0, speeds=None, kind: str = "transit", rtl: bool = True) -> list[MissionItem]:
    """Take-off to ``z``, then waypoints ``points`` (a DO_CHANGE_SPEED before each one if ``speeds``), RTL."""
    items = [MissionItem(Command.NAV_TAKEOFF, 0.0, 0.0, z, kind="takeoff")]
    for k, (x, y) in enumerate(points):
        if speeds is not None:
            items.append(speed(speeds[k]))
        items.append(MissionItem(Command.NAV_WAYPOINT, x, y, z, kind=kind))
    if rtl:
        items.append(MissionItem(Command.NAV_RETURN_TO_LAUNCH, kind="return"))
    return items


def leg_time(flight, items, a: int, b: int) -> float:
    return float(flight.item_times[b] - flight.item_times[a])


@pytest.mark.parametrize("length, v", [(300.0, 8.0), (40.0, 12.0), (5.0, 10.0)])
def test_straight_leg_matches_analytic_trapezoid(length, v):
    """One leg from hover to hover lasts L/v + v/a, or 2 sqrt(L/a) when too short to reach v."""
    items = mission([(length, 0.0)], speeds=[v])
    flight = fly(items, TRAPEZOID, max_speed=v)
    a = TRAPEZOID.accel
    expected = length / v + v / a if length >= v * v / a else 2 * math.sqrt(length / a)
    assert leg_time(flight, items, 0, 2) == pytest.approx(expected, rel=1e-9)


def test_straight_leg_jerk_limited_adds_jerk_time():
    """With the jerk limit a leg lasts L/v + v/a + a/j (the S-curve with both phases at full acceleration)."""
    items = mission([(300.0, 0.0)], speeds=[8.0])
    airframe = Airframe()
    flight = fly(items, airframe, max_speed=8.0)
    expected = 300.0 / 8.0 + 8.0 / airframe.accel + airframe.accel / airframe.jerk
    assert leg_time(flight, items, 0, 2) == pytest.approx(expected, rel=1e-9)


def test_cruise_at_commanded_speed_and_never_above():
    """Mid-leg the track moves at the commanded speed, and no sample exceeds it."""
    items = mission([(400.0, 0.0)], speeds=[9.0])
    flight = fly(items, Airframe(), max_speed=12.0)
    track = flight.track
    outbound = track.state == "transit"
    middle = outbound & (track.x > 150) & (track.x < 250)
    assert middle.sum() > 10 and np.allclose(track.speed[middle], 9.0)
    assert track.speed[outbound].max() <= 9.0 + 1e-9


def test_take_off_time_is_delay_plus_vertical_profile():
    """Take-off: spool-up delay, then a climb at WPNAV_SPEED_UP with the vertical acceleration and jerk."""
    airframe = Airframe()
    flight = fly(mission([(50.0, 0.0)], z=40.0), airframe, max_speed=10.0)
    tjz = airframe.vertical_accel / airframe.vertical_jerk
    expected = (airframe.takeoff_delay + 40.0 / airframe.climb_rate + airframe.climb_rate / airframe.vertical_accel
                + tjz)
    assert flight.takeoff_s == pytest.approx(expected, rel=1e-9)
    assert flight.item_times[0] == flight.takeoff_s


def test_stop_and_turn_corner_without_blending():
    """With corner_blend = 0 the UAV stops at the corner: two legs take two rest-to-rest times, and the track
    passes through the corner at zero speed."""
    airframe = Airframe(jerk=math.inf, corner_blend=0.0)
    items = mission([(100.0, 0.0), (100.0, 100.0)], speeds=[8.0, 8.0])
    flight = fly(items, airframe, max_speed=8.0)
    one = 100.0 / 8.0 + 8.0 / airframe.accel
    assert leg_time(flight, items, 0, 4) == pytest.approx(2 * one, rel=1e-9)
    at_corner = np.hypot(flight.track.x - 100.0, flight.track.y) < 1e-6
    assert at_corner.any() and np.all(flight.track.speed[at_corner] < 1e-6)


def test_rounded_corner_is_faster_than_stop_and_turn_and_cuts_inside():
    """With the default blending the UAV turns without stopping: faster than stop-and-turn but slower than the
    polyline at full speed, and its track stays off the corner point, inside the turn."""
    items = mission([(100.0, 0.0), (100.0, 100.0)], speeds=[8.0, 8.0])
    blended = fly(items, Airframe(), max_speed=8.0)
    stopped = fly(items, Airframe(corner_blend=0.0), max_speed=8.0)
    assert 200.0 / 8.0 < leg_time(blended, items, 0, 4) < leg_time(stopped, items, 0, 4) - 1.0
    track = blended.track
    near = np.hypot(track.x - 100.0, track.y) < 15.0
    assert track.speed[near].min() > 1.0
    assert np.hypot(track.x - 100.0, track.y).min() > 0.5
    assert np.all(track.x <= 100.0 + 1e-9)


def test_speed_change_acts_immediately_after_a_stop():
    """A DO_CHANGE_SPEED right after take-off sets the speed of the very next leg."""
    items = mission([(300.0, 0.0)], speeds=[5.0])
    flight = fly(items, Airframe(), max_speed=15.0)
    assert flight.track.speed[flight.track.state == "transit"].max() == pytest.approx(5.0)


def test_return_to_launch_climbs_returns_and_lands():
    """RTL from below RTL_ALT climbs to it, flies home at RTL speed, lands there and ends the mission."""
    airframe = Airframe()
    items = mission([(200.0, 0.0)], z=8.0) + [MissionItem(Command.NAV_WAYPOINT, 50.0, 50.0, 8.0)]
    flight = fly(items, airframe, max_speed=12.0)
    track = flight.track
    assert track.z.max() == pytest.approx(airframe.rtl_alt)
    assert (track.x[-1], track.y[-1], track.z[-1]) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert flight.landed_s == pytest.approx(track.t[-1]) and flight.landed_s == flight.item_times[2]
    assert np.isnan(flight.item_times[3])
    returning = track.state == "returning"
    assert track.speed[returning].max() == pytest.approx(min(airframe.rtl_speed, 12.0))
    assert set(track.state) == {"takeoff", "transit", "returning", "landing"}


def test_headwind_slows_a_leg_flown_at_top_speed():
    """Against a 4 m/s headwind (air moving east, UAV flying west) a UAV commanded at its top speed makes
    4 m/s less ground speed, and its leg lasts what the trapezoid gives at that ground speed."""
    items = mission([(-400.0, 0.0)], speeds=[10.0])
    calm = fly(items, Airframe(), max_speed=10.0)
    windy = fly(items, Airframe(wind=(4.0, 0.0)), max_speed=10.0)
    assert windy.track.speed[windy.track.state == "transit"].max() == pytest.approx(6.0)
    airframe = Airframe()
    for flight, ground in ((calm, 10.0), (windy, 6.0)):
        expected = 400.0 / ground + ground / airframe.accel + airframe.accel / airframe.jerk
        assert leg_time(flight, items, 0, 2) == pytest.approx(expected, rel=1e-9)


@settings(max_examples=300, deadline=None)
@given(st.floats(-5e3, 5e3), st.floats(-5e3, 5e3), st.floats(-9.0, 9.0), st.floats(-9.0, 9.0), st.floats(3.0, 25.0))
def test_the_wind_cap_of_one_leg_is_ground_speed_caps_to_the_last_bit(x, y, east, north, top):
    """The simulator caps each leg with float arithmetic, not numpy's: it gives ground_speed_cap's value exactly
    (the costs are built on the simulator's times, which must not move by a bit), NaN where it does (no way)."""
    from sim.flight import _ground_speed_cap, ground_speed_cap

    wind = np.array([east, north])
    expected = float(ground_speed_cap(np.array([x, y]), wind, top))
    got = _ground_speed_cap(x, y, east, north, float(wind @ wind), top)
    assert got == expected or (math.isnan(got) and math.isnan(expected))


def test_wind_stronger_than_the_uav_is_an_error():
    """A wind the UAV cannot fly against is rejected, not simulated."""
    with pytest.raises(ValueError, match="wind"):
        fly(mission([(-100.0, 0.0)]), Airframe(wind=(12.0, 0.0)), max_speed=10.0)


points = st.lists(st.tuples(st.floats(-300, 300), st.floats(-300, 300)), min_size=1, max_size=8)
speeds = st.lists(st.floats(1.0, 15.0), min_size=8, max_size=8)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(points, speeds, st.floats(5.0, 100.0))
def test_never_faster_than_the_speed_limits_allow(path, limits, z):
    """The time to the last waypoint is never below the take-off at the climb rate plus every leg at the highest
    speed in force on it (its own, or that of the leg before when it starts at a rounded corner), and no track sample
    is faster than the fastest commanded speed. (The same 60 drawn missions every run: derandomized.)"""
    airframe = Airframe()
    items = mission(path, z=z, speeds=limits[:len(path)])
    flight = fly(items, airframe, max_speed=15.0)
    bound, here, before = airframe.takeoff_delay + z / airframe.climb_rate, np.zeros(2), 0.0
    for k, point in enumerate(path):
        length = float(np.linalg.norm(np.asarray(point) - here))
        if length > 1e-6:
            bound += length / max(limits[k], before)
            here, before = np.asarray(point), limits[k]
    last = max(k for k, item in enumerate(items) if item.command == Command.NAV_WAYPOINT)
    assert flight.item_times[last] >= bound - 1e-9
    assert flight.track.speed.max() <= max(limits[:len(path)] + [airframe.rtl_speed]) + 1e-6


def test_deterministic():
    """The same mission flies the same way twice, sample for sample."""
    items = mission([(100.0, 20.0), (150.0, -40.0), (10.0, 80.0)], speeds=[6.0, 11.0, 3.0])
    a, b = (fly(items, Airframe(), max_speed=12.0) for _ in range(2))
    assert np.array_equal(a.item_times, b.item_times, equal_nan=True)
    for name in ("t", "x", "y", "z", "speed", "state", "region"):
        assert np.array_equal(getattr(a.track, name), getattr(b.track, name))


def test_empty_mission_stays_on_the_ground():
    """A UAV with no items never leaves home."""
    flight = fly((), Airframe(), max_speed=10.0, home=(5.0, 6.0))
    assert (flight.finish_s, flight.distance_m, len(flight.item_times)) == (0.0, 0.0, 0)
    assert (flight.track.x[0], flight.track.y[0], flight.track.z[0]) == (5.0, 6.0, 0.0)


@pytest.mark.parametrize("length, v, first", [(300.0, 8.0, None), (12.0, 14.0, None), (200.0, 4.0, 8.0)])
def test_leg_profile_is_jerk_limited(length, v, first):
    """A leg's profile starts and ends at rest, covers exactly its length, its speed is the derivative of its
    distance, acceleration stays within the airframe's limit and jerk within it (twice it where the leg turns
    acceleration straight into braking: too short to cruise, or a speed change)."""
    from sim.profile import leg_profiles

    a, jerk = 2.5, 1.0
    profiles = leg_profiles([length], [v], [a], [a / jerk], first_speed=[first if first else np.nan],
                            switch=[5.5])
    t = np.linspace(0.0, profiles.duration[0], 200001)
    s, u = profiles.state(np.zeros(len(t), int), t)
    dt = t[1] - t[0]
    assert (s[0], u[0], u[-1]) == (0.0, 0.0, pytest.approx(0.0, abs=1e-9)) and s[-1] == pytest.approx(length)
    assert np.allclose(np.gradient(s, t), u, atol=1e-3)
    acceleration = np.diff(u) / dt
    assert np.abs(acceleration).max() <= a + 1e-6
    reversal = 2 if first or length < v * v / a else 1  # accelerating straight into braking doubles the jerk
    assert np.abs(np.diff(acceleration) / dt)[1:-1].max() <= reversal * jerk + 1e-3
    assert u.max() <= max(v, first or 0.0) + 1e-9


def test_leg_durations_equal_the_profiles_durations():
    """profile.leg_durations (what the flight-time costs use for many legs at once) gives exactly the
    durations of the full profiles, with and without a speed change part-way (on some legs, on every leg), on
    random legs."""
    from sim import profile

    rng = np.random.default_rng(3)
    k = 400
    length, speed = rng.uniform(0, 400, k), rng.uniform(1, 20, k)
    accel, jerk_time = rng.uniform(0.5, 4, k), rng.uniform(0, 4, k)
    first = np.where(rng.random(k) < 0.7, rng.uniform(1, 20, k), np.nan)
    switch = rng.uniform(0, 8, k)
    full = profile.leg_profiles(length, speed, accel, jerk_time, first_speed=first, switch=switch).duration
    fast = profile.leg_durations(length, speed, accel, jerk_time, first_speed=first, switch=switch)
    np.testing.assert_allclose(fast, full, rtol=0, atol=1e-12)
    assert np.isfinite(first).sum() > 200 and np.any(full != profile.leg_durations(length, speed, accel, jerk_time))
    # every leg changing speed (a cost matrix's transits from a field: no legs to pick out), some too short to
    # finish the change
    every = rng.uniform(1, 20, k)
    full = profile.leg_profiles(length, speed, accel, jerk_time, first_speed=every, switch=switch).duration
    fast = profile.leg_durations(length, speed, accel, jerk_time, first_speed=every, switch=switch)
    np.testing.assert_array_equal(fast, full)
    plain = profile.leg_durations(length, speed, accel, jerk_time)
    assert np.sum(fast != plain) > k / 2 and np.sum(fast == plain) > 0
