"""The fixed-wing model in a steady wind (sim.fixed_wing with ``wind=``, sim.dubins.pair_times): it flies its
airspeed in the air mass, the guidance holds the ground track (crabbing), turns drift downwind, runway rolls are
over the ground, hovering does not drift, and a Dubins path's time in the wind is the integral of ds / ground speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.dubins import pair_lengths, pair_times, shortest_path
from sim.fixed_wing import _Aircraft, fly_wing
from sim.items import Command, MissionItem
from sim.wing import G, Wing

WING = Wing(min_speed=13.0, max_speed=24.0, max_bank=35.0)


def waypoint(x, y, z=60.0, kind="transit"):
    return MissionItem(Command.NAV_WAYPOINT, x, y, z, kind=kind)


def steady_part(flight, lo: float, hi: float):
    """The track samples with ``lo < x < hi`` (a leg due east, long settled)."""
    t = flight.track
    keep = (t.x > lo) & (t.x < hi)
    return t.t[keep], t.x[keep], t.y[keep]


def test_a_straight_leg_flies_at_the_ground_speed_of_the_wind_triangle():
    """A leg due east at 20 m/s airspeed in a wind blowing (3, 4) m/s (3 tailwind, 4 from the right): the
    ground speed along it is sqrt(20^2 - 4^2) + 3 = 22.60 m/s, by hand, not the airspeed."""
    flight = fly_wing([waypoint(6000, 0)], WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1,
                      wind=(3.0, 4.0))
    t, x, y = steady_part(flight, 2000, 5000)
    assert (x[-1] - x[0]) / (t[-1] - t[0]) == pytest.approx(math.sqrt(20 ** 2 - 4 ** 2) + 3, abs=0.02)
    assert np.abs(y).max() < 0.5                                  # on its line all the way


def test_a_crosswind_leg_is_flown_crabbed_into_the_wind():
    """A leg due east with 6 m/s blowing north: the aircraft holds the line by heading asin(6 / 20) = 17.5
    degrees right of it (its air velocity is the ground velocity less the wind), and crosses no further north."""
    wind = (0.0, 6.0)
    flight = fly_wing([waypoint(6000, 0)], WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1, wind=wind)
    t, x, y = steady_part(flight, 2000, 5000)
    air_east = np.diff(x) / np.diff(t) - wind[0]
    air_north = np.diff(y) / np.diff(t) - wind[1]
    heading = np.degrees(np.arctan2(air_north, air_east))
    assert heading == pytest.approx(np.full(len(heading), -math.degrees(math.asin(6 / 20))), abs=0.1)
    assert np.abs(y).max() < 0.5
    calm = fly_wing([waypoint(6000, 0)], WING, speed=20.0, start=(0, 0, 60, 0.0, 20.0), sample_dt=0.1)
    assert calm.item_times[0] < flight.item_times[0]             # the crab costs ground speed


@pytest.mark.parametrize("wind", [(0.0, 0.0), (8.0, 0.0), (-3.0, 6.0)])
def test_a_full_turn_at_a_steady_bank_drifts_downwind_by_the_wind_times_its_time(wind):
    """A full circle at the roll limit is a closed circle in the air mass: over the ground it ends the wind
    times the turn's time (2 pi v / (g tan(bank)), 12.8 s at 20 m/s and 45 degrees) downwind of its start,
    within one step of flight; in calm air back where it started."""
    craft = _Aircraft(WING, (0.0, 0.0), 0.0, 20.0, 0.1, wind)
    craft.v, craft.z = 20.0, 60.0
    craft.bank = math.radians(WING.roll_limit)
    turned = 0.0
    while turned < 2 * math.pi:
        before = craft.psi
        craft._advance(1e3, 0.0)
        turned += (craft.psi - before) % (2 * math.pi)
    step = 20.0 * 0.1
    seconds = 2 * math.pi * 20.0 / (G * math.tan(math.radians(WING.roll_limit)))
    assert craft.t == pytest.approx(seconds, abs=0.1)
    assert craft.x == pytest.approx(wind[0] * craft.t, abs=step)
    assert craft.y == pytest.approx(wind[1] * craft.t, abs=step)


def test_a_runway_take_off_rolls_shorter_into_a_headwind_and_longer_downwind():
    """The ground roll lifts off at an airspeed of min_speed: (13 - 5)^2 / (2 * 2) = 16 m into a 5 m/s
    headwind, 42 m in calm air, (13 + 5)^2 / 4 = 81 m with it behind (takeoff_accel 2 m/s^2)."""
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 40, params=(15, 0, 0, 0), kind="takeoff")]
    rolls = []
    for wind in ((-5.0, 0.0), (0.0, 0.0), (5.0, 0.0)):
        t = fly_wing(items, WING, speed=20.0, heading=0.0, sample_dt=0.1, wind=wind).track
        rolls.append(float(t.x[np.argmax(t.z > 0) - 1]))          # the last sample on the ground
    assert rolls == pytest.approx([8 ** 2 / 4, 13 ** 2 / 4, 18 ** 2 / 4], abs=1.0)


def test_a_landing_into_the_wind_rolls_out_shorter():
    """NAV_LAND touches down at min_speed airspeed; the roll-out starts from the ground speed, so a headwind
    shortens it and stops the aircraft sooner."""
    items = [waypoint(-1500, 0, 60, kind="return"), waypoint(-300, 0, 26, kind="return"),
             MissionItem(Command.NAV_LAND, 0, 0, 0, kind="land")]
    ends = {}
    for wind in ((-6.0, 0.0), (0.0, 0.0)):
        flight = fly_wing(items, WING, speed=20.0, start=(-3000, 0, 60, 0.0, 20.0), sample_dt=0.1, wind=wind)
        t = flight.track
        down = np.argmax((t.state == "landing") & (t.z <= 0))
        ends[wind] = float(t.x[-1] - t.x[down])
    assert 0 < ends[(-6.0, 0.0)] < ends[(0.0, 0.0)]


def test_a_vtol_hovers_without_drifting_and_lands_on_its_point_in_wind():
    """The vertical climb and the vertical landing hold their position in an 8 m/s wind; the transition sees it
    (the track leaves the pad sideways in the crosswind)."""
    items = [MissionItem(Command.NAV_VTOL_TAKEOFF, 0, 0, 50, kind="takeoff"), waypoint(1500, 0, 50),
             waypoint(1500, 1500, 50), waypoint(0, 400, 50, kind="return"),
             MissionItem(Command.NAV_VTOL_LAND, 0, 0, 0, kind="land")]
    flight = fly_wing(items, WING, speed=20.0, sample_dt=0.1, wind=(0.0, 8.0))
    t = flight.track
    rising = (t.state == "takeoff") & (t.z > 0)
    assert np.abs(t.x[rising]).max() < 1e-9 and np.abs(t.y[rising]).max() < 1e-9
    assert math.hypot(t.x[-1], t.y[-1]) < 2.0 and t.z[-1] == 0.0
    leaving = (t.state == "transit") & (t.x < 40)
    assert t.y[leaving].max() > 20.0                             # blown north while speeding up


def test_calm_wind_is_the_calm_flight():
    """``wind=(0, 0)`` flies exactly the flight without a wind (the calm model is unchanged)."""
    items = [MissionItem(Command.NAV_TAKEOFF, 0, 0, 60, params=(15, 0, 0, 0), kind="takeoff"),
             waypoint(1500, 1500), waypoint(2000, -300, kind="sweep"), waypoint(-600, 0, 30, kind="return"),
             MissionItem(Command.NAV_LAND, 0, 0, 0, kind="land")]
    a = fly_wing(items, WING, speed=20.0, heading=0.3, sample_dt=0.1)
    b = fly_wing(items, WING, speed=20.0, heading=0.3, sample_dt=0.1, wind=(0.0, 0.0))
    for name in ("t", "x", "y", "z", "speed"):
        assert np.array_equal(getattr(a.track, name), getattr(b.track, name))
    assert np.array_equal(a.item_times, b.item_times, equal_nan=True)


def test_a_dubins_path_s_time_in_wind_is_the_integral_of_ds_over_the_ground_speed():
    """pair_times (closed form, elliptic integrals) against a numerical integral of ds / (sqrt(V^2 - w_perp^2)
    + w_par) along the sampled shortest path, on random pose pairs; calm air gives the length over the speed."""
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(-600, 600, (20, 2)), rng.uniform(-4, 4, 20)])
    ends = np.column_stack([rng.uniform(-600, 600, (20, 2)), rng.uniform(-4, 4, 20)])
    radius, speed, wind = 70.0, 20.0, np.array([6.0, -5.0])
    seconds = pair_times(starts, ends, radius, speed, wind)
    for s, e, got in zip(starts, ends, seconds):
        path = shortest_path(s, e, radius)
        d = np.linspace(0.0, path.length, 20001)
        heading = path.pose_at(d)[:, 2]
        unit = np.column_stack([np.cos(heading), np.sin(heading)])
        along, across = unit @ wind, unit[:, 0] * wind[1] - unit[:, 1] * wind[0]
        ground = np.sqrt(speed ** 2 - across ** 2) + along
        assert got == pytest.approx(np.trapezoid(1.0 / ground, d), rel=1e-6)
    assert np.array_equal(pair_times(starts, ends, radius, speed, (0.0, 0.0)),
                          pair_lengths(starts, ends, radius) / speed)
    assert np.isinf(pair_times(starts, ends, radius, speed, (20.0, 0.0))).all()


def test_a_straight_dubins_path_along_the_wind_takes_its_length_over_airspeed_plus_wind():
    """Poses 1 km apart due east, heading east: 1000 / (20 + 5) s downwind, 1000 / (20 - 5) upwind."""
    start, end = [0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]
    assert float(pair_times(start, end, 50.0, 20.0, (5.0, 0.0))) == pytest.approx(1000 / 25)
    assert float(pair_times(start, end, 50.0, 20.0, (-5.0, 0.0))) == pytest.approx(1000 / 15)


def test_the_last_line_flown_into_the_wind_keeps_the_calm_run_out():
    """A pass's last line gets no longer run-out (issue 30): with the wind along the lines, the upwind line before a
    downwind one runs out as much further as the downwind one runs in (mission.stages.wing_turns.extra_run), but
    the last line, with no turn after it, keeps the plain run (ArduPlane SITL once flew a downwind extra there,
    into the wind, for nothing, and the model's finish, counted to the run-out's end, came later); a lone line
    keeps it too."""
    from mission.stages.wing_turns import line_runs

    speed, wind = 20.0, (-8.0, 0.0)  # the air moves west: the lines flown east are upwind
    lines = np.array([[[0.0, 0.0], [800.0, 0.0]], [[800.0, 150.0], [0.0, 150.0]], [[0.0, 300.0], [800.0, 300.0]]])
    run_in, lead, run_out = line_runs(WING, speed, lines, wind)
    calm = WING.run_in(speed)
    assert run_in[0] == pytest.approx(calm) and run_in[2] == pytest.approx(calm) and run_in[1] > calm + 10.0
    assert lead == pytest.approx(WING.lead_in(speed))
    assert run_out[0] == pytest.approx(run_in[1]) and run_out[1:] == pytest.approx([calm, calm])
    assert line_runs(WING, speed, lines[:1], wind)[2] == pytest.approx([calm])
