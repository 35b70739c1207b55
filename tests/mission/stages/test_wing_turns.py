"""A fixed wing's runs between its turns and its lines (mission.stages.wing_turns): in a wind, the run-in of a line
flown downwind is as long as the model needs to settle on it after the turn (issue 30), which is how far the turn
overshoots the line: longer in a stronger tailwind and for an airframe that turns less for its bank."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mission.stages.wing_turns import SETTLED_M, Pose, downwind_run, dubins_waypoints, line_poses, line_runs
from sim.fixed_wing import DT, fly_wing
from sim.items import Command, MissionItem
from sim.wing import Wing

#: ArduPlane SITL's plane as tests/data/fly_wing_wind.yaml has it
SITL_WING = Wing(min_speed=12.0, max_speed=22.0, max_bank=35.0, l1_period=15.0, wp_radius=50.0, roll_limit=65.0,
                 eas2tas=1.056, turn_efficiency=0.7)
LINES = np.array([[[0.0, 0.0], [800.0, 0.0]], [[800.0, 90.0], [0.0, 90.0]], [[0.0, 180.0], [800.0, 180.0]]])


def _fly_pass(wing: Wing, speed: float, lines: np.ndarray, wind, runs):
    """The model flying ``lines`` with the given ``(run-in, lead-in, run-out)``, from the first run-in on, and the
    times each line's start was reached."""
    entry, leave = line_poses(lines, *runs)
    z, items, starts = 100.0, [], []
    for k, (start, end) in enumerate(lines):
        if k:
            items += dubins_waypoints(Pose(*leave[k - 1, :2], z, leave[k - 1, 2]), Pose(*entry[k, :2], z, entry[k, 2]),
                                      wing.radius(speed), kind="wing_turn")
        starts.append(len(items))
        items += [MissionItem(Command.NAV_WAYPOINT, *map(float, start), z, kind="wing_turn"),
                  MissionItem(Command.NAV_WAYPOINT, *map(float, end), z, kind="sweep")]
    flight = fly_wing(items, wing, speed=speed, wind=wind, sample_dt=DT,
                      start=(*entry[0, :2], z, entry[0, 2], wing.speed(speed)))
    return flight, flight.item_times[starts]


def _worst_off_line(flown, k: int) -> float:
    """The farthest, m, the track of ``flown`` (:func:`_fly_pass`) strays from ``LINES[k]`` over its first half,
    from its start reached on (flown level; banked samples count as off by infinity)."""
    (flight, starts), line = flown, LINES[k]
    t = flight.track
    d = line[1] - line[0]
    unit = d / np.linalg.norm(d)
    rel = np.column_stack([t.x, t.y]) - line[0]
    along, beside = rel @ unit, rel @ np.array([-unit[1], unit[0]])
    on = (t.t > starts[k] + 1e-9) & (t.t < starts[k + 1]) & (along <= np.linalg.norm(d) / 2)
    return float(np.where(t.state[on] == "scanning", np.abs(beside[on]), np.inf).max())


def test_a_downwind_line_is_flown_level_on_it_from_its_start_and_not_without_its_longer_run_in():
    """ArduPlane SITL's wing in 7 m/s along its lines: the turn onto the downwind line drifts along it and overshoots
    it, so with the calm runs the middle line's start is flown banked or more than SETTLED_M off it; with the runs
    line_runs gives (the downwind line's run-in and the line before's run-out made longer), it is flown level
    within SETTLED_M of it from its start on (and a metre: downwind_run flies the turn from a line already
    settled, this pass from its first line's own turn)."""
    speed, wind = 20.0, (-7.0, 0.0)  # the air moves west: the middle line, flown west, is downwind
    runs = line_runs(SITL_WING, speed, LINES, wind)
    calm = SITL_WING.run_in(speed)
    assert runs[0][1] > calm + 50.0 and runs[2][0] == pytest.approx(runs[0][1])
    flown = _fly_pass(SITL_WING, speed, LINES, wind, runs)
    assert _worst_off_line(flown, 1) <= SETTLED_M + 1.0
    plain = _fly_pass(SITL_WING, speed, LINES, wind, (calm, SITL_WING.lead_in(speed), None))
    assert _worst_off_line(plain, 1) > SETTLED_M + 1.0


def test_the_extra_run_in_grows_with_the_tailwind_and_as_the_airframe_turns_less_for_its_bank():
    """downwind_run: none into the wind or in calm air, more in a stronger tailwind, and more for an airframe
    turning at 0.7 of a coordinated turn's rate (ArduPlane SITL's plane) than for a coordinated one."""
    coordinated = dataclasses.replace(SITL_WING, turn_efficiency=1.0)
    assert downwind_run(SITL_WING, 20.0, 0.0, 0.0, 90.0) == 0.0
    assert downwind_run(SITL_WING, 20.0, -7.0, 0.0, 90.0) == 0.0
    runs = [downwind_run(SITL_WING, 20.0, tail, 0.0, 90.0) for tail in (2.0, 5.0, 8.0)]
    assert 0.0 < runs[0] < runs[1] < runs[2]
    assert downwind_run(coordinated, 20.0, 7.0, 0.0, 90.0) < 0.5 * downwind_run(SITL_WING, 20.0, 7.0, 0.0, 90.0)


def test_a_line_flown_downwind_first_gets_a_longer_lead_in_and_calm_air_keeps_the_plain_runs():
    """The first line of a pass, flown downwind, gets as much more lead-in as a U-turn onto it would need (its
    transit's last arc drifts too); in calm air every line keeps the plain run-in, lead-in and run-out."""
    speed = 20.0
    run_in, lead, run_out = line_runs(SITL_WING, speed, LINES, (7.0, 0.0))  # the first and last lines downwind
    calm = SITL_WING.run_in(speed)
    assert lead - SITL_WING.lead_in(speed) == pytest.approx(run_in[0] - calm) and run_in[0] > calm
    assert run_in[1] == pytest.approx(calm) and run_in[2] > calm
    assert run_out == pytest.approx([calm, run_in[2], calm])
    assert line_runs(SITL_WING, speed, LINES) == (calm, SITL_WING.lead_in(speed), None)


def test_a_line_before_on_the_right_is_the_mirror_of_one_on_the_left():
    """The same pair of lines mirrored across the downwind line (the line before on its right, the crosswind
    mirrored too) gets the same extra run-in."""
    speed = 20.0
    left = LINES[1:]  # flown west, then east: the line before (y 90) is left of the second, flown east
    right = left * np.array([1.0, -1.0])
    a = line_runs(SITL_WING, speed, left, (5.0, -3.0))[0]
    b = line_runs(SITL_WING, speed, right, (5.0, 3.0))[0]
    assert a[1] > SITL_WING.run_in(speed) and a == pytest.approx(b)
