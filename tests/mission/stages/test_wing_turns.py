"""A fixed wing's runs between its turns and its lines (mission.stages.wing_turns): the run-in of a line is as long as
the model needs to settle on it after the turn (issue 30): longer for a line flown downwind (the turn drifts along it
and overshoots it), in a stronger tailwind, and for an airframe that turns less for its bank, in calm air too."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mission.stages.wing_turns import SETTLED_M, extra_run, line_items, line_poses, line_runs
from sim.fixed_wing import DT, fly_wing
from sim.wing import Wing

#: ArduPlane SITL's plane as tests/data/fly_wing_wind.yaml has it
SITL_WING = Wing(min_speed=12.0, max_speed=22.0, max_bank=35.0, l1_period=15.0, wp_radius=50.0, roll_limit=65.0,
                 eas2tas=1.056, turn_efficiency=0.7)
COORDINATED = dataclasses.replace(SITL_WING, turn_efficiency=1.0)


def _lines(spacing: float) -> np.ndarray:
    """Three 800 m lines ``spacing`` m apart, flown east, west, east."""
    return np.array([[[0.0, 0.0], [800.0, 0.0]], [[800.0, spacing], [0.0, spacing]],
                     [[0.0, 2 * spacing], [800.0, 2 * spacing]]])


def _fly_pass(wing: Wing, speed: float, lines: np.ndarray, wind, runs):
    """The model flying ``lines`` with the given ``(run-in, lead-in, run-out)`` as wing_pass_items lays them out
    (line_items: Dubins turns, start, end and run-out waypoints), from the first run-in on, and when each line's
    start and end were reached."""
    entry, leave = line_poses(lines, *runs)
    z, items, starts, ends = 100.0, [], [], []
    for k in range(len(lines)):
        line = line_items(lines, entry, leave, k, z, wing.radius(speed))
        items += line.turn
        starts.append(len(items))
        items += [line.start, line.end, line.run_out]
        ends.append(len(items) - 2)
    flight = fly_wing(items, wing, speed=speed, wind=wind, sample_dt=DT,
                      start=(*entry[0, :2], z, entry[0, 2], wing.speed(speed)))
    return flight, flight.item_times[starts], flight.item_times[ends]


def _worst_off_line(flown, lines: np.ndarray, k: int) -> float:
    """The farthest, m, the track of ``flown`` (:func:`_fly_pass`) strays from ``lines[k]`` over its first half,
    from its start reached on (flown level; banked samples count as off by infinity)."""
    (flight, starts, ends), line = flown, lines[k]
    t = flight.track
    d = line[1] - line[0]
    unit = d / np.linalg.norm(d)
    rel = np.column_stack([t.x, t.y]) - line[0]
    along, beside = rel @ unit, rel @ np.array([-unit[1], unit[0]])
    on = (t.t > starts[k] + 1e-9) & (t.t <= ends[k]) & (along <= np.linalg.norm(d) / 2)
    return float(np.where(t.state[on] == "scanning", np.abs(beside[on]), np.inf).max())


@pytest.mark.parametrize("wing, wind, spacing", [
    pytest.param(SITL_WING, (-7.0, 0.0), 90.0, id="sitl-downwind-90m"),
    pytest.param(SITL_WING, (-7.0, 0.0), 165.0, id="sitl-downwind-165m"),
    pytest.param(SITL_WING, (-7.0, 0.0), 248.0, id="sitl-downwind-248m"),
    pytest.param(SITL_WING, (-7.0, 3.0), 130.0, id="sitl-downwind-crosswind-north"),
    pytest.param(SITL_WING, (-7.0, -3.0), 130.0, id="sitl-downwind-crosswind-south"),
    pytest.param(SITL_WING, (0.0, 0.0), 165.0, id="sitl-calm"),
    pytest.param(COORDINATED, (-8.0, 0.0), 90.0, id="coordinated-downwind"),
])
def test_the_turn_onto_a_line_is_flown_settled_from_its_start_and_not_without_its_longer_run_in(wing, wind, spacing):
    """The middle of three lines (flown west: downwind in an air moving west) after a U-turn from the first: with the
    calm runs the turn drifts along it and overshoots it, or (ArduPlane SITL's plane, turning at 0.7 of a
    coordinated turn's rate) overshoots in calm air too, so its start is flown banked or more than SETTLED_M off it;
    with the runs line_runs gives (its run-in and the first line's run-out made longer), it is flown level within
    SETTLED_M of it from its start on (and a metre: extra_run flies the turn from a line already settled, this pass
    from its own first turn), at each spacing and with the crosswind from either side."""
    speed, lines = 20.0, _lines(spacing)
    runs = line_runs(wing, speed, lines, wind)
    plain = (wing.run_in(speed), wing.lead_in(speed), None)
    assert runs[0][1] > plain[0] + 10.0 and runs[2][0] == pytest.approx(runs[0][1])
    assert _worst_off_line(_fly_pass(wing, speed, lines, wind, runs), lines, 1) <= SETTLED_M + 1.0
    assert _worst_off_line(_fly_pass(wing, speed, lines, wind, plain), lines, 1) > SETTLED_M


def test_the_extra_run_in_grows_with_the_tailwind_and_as_the_airframe_turns_less_for_its_bank():
    """extra_run: a coordinated wing needs none onto a line in calm air or into the wind; it needs more in a
    stronger tailwind, and an airframe turning at 0.7 of a coordinated turn's rate (ArduPlane SITL's plane) needs
    more than a coordinated one, and some in calm air."""
    assert extra_run(COORDINATED, 20.0, 0.0, 0.0, 90.0) == 0.0
    assert extra_run(COORDINATED, 20.0, -7.0, 0.0, 90.0) == 0.0
    runs = [extra_run(SITL_WING, 20.0, tail, 0.0, 90.0) for tail in (2.0, 5.0, 8.0)]
    assert 0.0 < runs[0] < runs[1] < runs[2]
    assert extra_run(COORDINATED, 20.0, 7.0, 0.0, 90.0) < 0.5 * extra_run(SITL_WING, 20.0, 7.0, 0.0, 90.0)
    assert extra_run(SITL_WING, 20.0, 0.0, 0.0, 165.0) > 10.0


def test_a_first_line_gets_a_longer_lead_in_and_a_coordinated_wing_in_calm_air_the_plain_runs():
    """The first line of a pass, flown downwind, gets as much more lead-in as a U-turn onto it from two turn radii
    beside it would need (its transit's last arc drifts too); a coordinated wing in calm air keeps the plain
    run-in, lead-in and run-out on every line."""
    speed, lines = 20.0, _lines(90.0)
    run_in, lead, run_out = line_runs(COORDINATED, speed, lines, (7.0, 0.0))  # the first and last lines downwind
    calm = COORDINATED.run_in(speed)
    first = extra_run(COORDINATED, speed, 7.0, 0.0, round(2 * COORDINATED.radius(speed)))
    assert first > 0.0 and lead == pytest.approx(COORDINATED.lead_in(speed) + first)
    assert run_in[1] == pytest.approx(calm) and run_in[2] > calm
    assert run_out == pytest.approx([calm, run_in[2], calm])
    assert line_runs(COORDINATED, speed, lines) == (calm, COORDINATED.lead_in(speed), None)


def test_a_line_after_a_turn_that_is_not_a_u_turn_gets_a_longer_run_in_only():
    """A line flown north after one flown east (where cells or a crosshatch's passes meet), in a wind from the
    south: the north line gets the extra run-in of a U-turn from two turn radii beside it, but the east line before
    it keeps its plain run-out (lengthening it would fly the wrong way, not square the turn)."""
    speed = 20.0
    lines = np.array([[[0.0, 0.0], [800.0, 0.0]], [[1000.0, 200.0], [1000.0, 1000.0]]])
    run_in, _, run_out = line_runs(COORDINATED, speed, lines, (0.0, 7.0))
    calm = COORDINATED.run_in(speed)
    assert run_in[1] == pytest.approx(calm + extra_run(COORDINATED, speed, 7.0, 0.0,
                                                       round(2 * COORDINATED.radius(speed))))
    assert run_in[1] > calm and run_out == pytest.approx([calm, calm])


def test_a_line_before_on_the_right_is_the_mirror_of_one_on_the_left():
    """The same pair of lines mirrored across the second line's axis, the crosswind mirrored too: the second line
    gets the same extra run-in whichever side the line before lies on."""
    speed = 20.0
    right = _lines(90.0)[1:]  # flown west at y 90, then east at y 180: the line before is on the second's right
    left = right * np.array([1.0, -1.0])  # mirrored: the line before (y -90) on the left of the second (y -180)
    a = line_runs(SITL_WING, speed, right, (5.0, -3.0))[0]
    b = line_runs(SITL_WING, speed, left, (5.0, 3.0))[0]
    assert a[1] > SITL_WING.run_in(speed) and a == pytest.approx(b)
