"""Where a fixed wing's turns between its sweep lines end and begin, and the waypoints it flies them on.

A sweep line is flown level from a *run-in* after the turn onto it to a *run-out* before the next
(:meth:`sim.wing.Wing.run_in`). In a wind a turn drifts downwind, and the turn onto a downwind line overshoots it:
that line's run-in is made as long as the simulated aircraft needs to settle on it (:func:`extra_run`), and the
line before it gets as much more run-out; so is every line's of an airframe turning at less than a coordinated
turn's rate. The turns themselves are Dubins paths written as waypoints every
:data:`ARC_STEP_DEG` degrees of their arcs. Local metres, headings in radians counter-clockwise from east.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from sim.dubins import shortest_path
from sim.fixed_wing import DT, fly_wing
from sim.items import Command, MissionItem
from sim.wing import Wing

#: most degrees of arc between two waypoints of a turn
ARC_STEP_DEG = 30.0


@dataclass(frozen=True)
class Pose:
    """Where an aircraft is and where it heads: local m, altitude m above home, heading radians
    counter-clockwise from east."""

    x: float
    y: float
    z: float
    heading: float

    @property
    def plane(self) -> np.ndarray:
        """``[3]`` ``(x, y, heading)``, the Dubins pose."""
        return np.array([self.x, self.y, self.heading])


def dubins_waypoints(start: Pose, end: Pose, radius: float, *, kind: str, region: str | None = None,
                     include_end: bool = True) -> list[MissionItem]:
    """The waypoints of the shortest Dubins path ``start -> end`` of ``radius`` m: every :data:`ARC_STEP_DEG`
    along its arcs and at the end of its straight part; altitude from ``start.z`` to ``end.z`` in proportion
    to the distance flown."""
    path = shortest_path(start.plane, end.plane, radius)
    marks, at = [], 0.0
    for letter, length in zip(path.word, path.segments):
        if length <= 1e-6:
            continue
        if letter == "S":
            marks.append(at + length)
        else:
            steps = max(1, math.ceil(length / radius / math.radians(ARC_STEP_DEG) - 1e-9))
            marks.extend(at + length * np.arange(1, steps + 1) / steps)
        at += length
    if not include_end and marks:
        marks = marks[:-1]
    if not marks:
        return []
    poses = path.pose_at(np.array(marks))
    total = max(path.length, 1e-9)
    return [MissionItem(Command.NAV_WAYPOINT, float(p[0]), float(p[1]), float(start.z + (end.z - start.z) * d / total),
                        kind=kind, region=region) for p, d in zip(poses, marks)]


def line_poses(lines: np.ndarray, run, lead: float | None = None, out=None) -> tuple[np.ndarray, np.ndarray]:
    """``[k, 3]`` run-in poses (a ``run`` before each line's start, heading along it; ``lead`` before the first
    one's, if given) and ``[k, 3]`` run-out poses (``out`` past its end, default ``run``; each a number or ``[k]``)
    of lines ``[k, 2, 2]`` as flown."""
    d = lines[:, 1] - lines[:, 0]
    length = np.linalg.norm(d, axis=1)
    unit = np.divide(d, length[:, None], out=np.tile([1.0, 0.0], (len(d), 1)), where=length[:, None] > 0)
    heading = np.arctan2(unit[:, 1], unit[:, 0])
    back = np.full(len(lines), float(run)) if np.ndim(run) == 0 else np.array(run, float)
    if lead is not None and len(lines):
        back[0] = lead
    out = run if out is None else out
    entry = np.column_stack([lines[:, 0] - back[:, None] * unit, heading])
    ahead = out * unit if np.ndim(out) == 0 else np.asarray(out, float)[:, None] * unit
    leave = np.column_stack([lines[:, 1] + ahead, heading])
    return entry, leave


@dataclass(frozen=True)
class LineItems:
    """The waypoints of one sweep line of a fixed wing's pass: the Dubins turn onto it from the line before's
    run-out (empty for the first), its start, its end (the ``"sweep"`` leg) and its run-out."""

    turn: list[MissionItem]
    start: MissionItem
    end: MissionItem
    run_out: MissionItem


def line_items(lines: np.ndarray, entry: np.ndarray, leave: np.ndarray, k: int, z: float, radius: float,
               region: str | None = None) -> LineItems:
    """The waypoints of line ``k`` of ``lines`` ``[k, 2, 2]`` (flying order) at altitude ``z`` m, with the run-in
    and run-out poses ``entry``, ``leave`` ``[k, 3]`` (:func:`line_poses`) and turns of ``radius`` m."""
    turn = [] if k == 0 else dubins_waypoints(Pose(*leave[k - 1, :2], z, leave[k - 1, 2]),
                                              Pose(*entry[k, :2], z, entry[k, 2]), radius, kind="wing_turn",
                                              region=region)
    start, end = lines[k]
    return LineItems(turn, MissionItem(Command.NAV_WAYPOINT, *map(float, start), z, kind="wing_turn", region=region),
                     MissionItem(Command.NAV_WAYPOINT, *map(float, end), z, kind="sweep", region=region),
                     MissionItem(Command.NAV_WAYPOINT, *map(float, leave[k, :2]), z, kind="wing_turn", region=region))


#: how near a line, m, the aircraft must fly (level enough for the camera) for its run-in to end
SETTLED_M = 3.0
#: the steps the winds and spacings of :func:`extra_run` are rounded to (m/s, m): its results are cached
WIND_STEP, SPACING_STEP = 0.25, 1.0


def line_runs(wing: Wing, speed: float, lines: np.ndarray, wind=(0.0, 0.0)):
    """``(run-in, lead-in, run-out)`` m of ``lines`` ``[k, 2, 2]`` (flying order) at ``speed`` m/s: ``Wing.run_in``,
    ``Wing.lead_in`` for the first line, the run-out as the run-in (None), unless the turn onto a line needs more
    (:func:`extra_run`: a downwind line, or any line of an airframe turning less than a coordinated turn). A line
    flown the other way from the line before it gets that much more run-in and the line before as much more run-out,
    so that the U-turn between them stays square; any other line (the first, one after a turn between cells or
    passes) as much more run-in (lead-in) as after a U-turn from two turn radii beside it (``[k]`` runs; the last
    line keeps the plain run-out: no turn follows it)."""
    run, lead = wing.run_in(speed), wing.lead_in(speed)
    coordinated = wing.turn_efficiency >= 1.0
    if (coordinated and not any(wind)) or not len(lines):
        return run, lead, None
    d = lines[:, 1] - lines[:, 0]
    unit = d / np.maximum(np.linalg.norm(d, axis=1), 1e-9)[:, None]
    side = np.column_stack([-unit[:, 1], unit[:, 0]])  # left of each line
    tail, leftwards = unit @ np.asarray(wind, float), side @ np.asarray(wind, float)
    # a U-turn from the line before: flown the other way; its end to the left (positive) or right of this start
    u_turn = np.concatenate([[False], np.einsum("ij,ij->i", unit[:-1], unit[1:]) < -0.9])
    beside = np.concatenate([[0.0], np.einsum("ij,ij->i", lines[:-1, 1] - lines[1:, 0], side[1:])])
    beside = np.where(u_turn, beside, 2.0 * wing.radius(speed))
    extra = np.zeros(len(lines))
    for k in range(len(lines)):
        towards = -leftwards[k] if beside[k] >= 0 else leftwards[k]  # blowing from the line before towards it
        extra[k] = extra_run(wing, float(speed), _step(tail[k], WIND_STEP), _step(towards, WIND_STEP),
                             _step(abs(beside[k]), SPACING_STEP))
    out = run + np.where(u_turn[1:], extra[1:], 0.0)
    return run + extra, lead + float(extra[0]), np.append(out, run)


def _step(value: float, step: float) -> float:
    return round(float(value) / step) * step


@lru_cache(maxsize=4096)
def extra_run(wing: Wing, speed: float, tail: float, across: float, spacing: float) -> float:
    """The extra run-in, m, of a line flown at ``speed`` m/s with a tailwind ``tail`` m/s (negative: a headwind)
    after a U-turn from the line ``spacing`` m to its left (flown the other way), ``across`` m/s blowing from that
    line towards it: how far past the line's start the model's aircraft is last off it (further than
    :data:`SETTLED_M`, or banked for the camera) with the plain runs. The turn onto a downwind line drifts along it
    and overshoots it; an airframe that turns at less than a coordinated turn's rate (``turn_efficiency``)
    overshoots in calm air too. The settling is flown, not estimated (:func:`sim.fixed_wing.fly_wing`); a
    coordinated turn settles within the plain run-in onto a line that is not downwind (0)."""
    if wing.turn_efficiency >= 1.0 and tail <= 0.0:
        return 0.0
    return max(_settled(wing, speed, tail, across, spacing), 0.0)


def _settled(wing: Wing, speed: float, tail: float, across: float, spacing: float) -> float:
    """How far past a line's start, m, the aircraft is last off it (further than :data:`SETTLED_M`, or banked
    for the camera), after a turn from the line ``spacing`` m to its left, with the plain runs (-inf: never off it
    past the start). The line runs east from the origin, the line before it west ``spacing`` m north."""
    run = wing.run_in(speed)
    top = wing.speed(speed)
    if top + tail <= 0.0 or top - tail <= 0.0:
        raise ValueError(f"a wind of {abs(tail):g} m/s along the lines is as fast as the airspeed {top:g} m/s")
    ground = top + tail
    length = max(6.0 * wing.l1_distance(ground), 2.0 * run) + run
    lines = np.array([[[length, spacing], [0.0, spacing]], [[0.0, 0.0], [length, 0.0]]])
    entry, leave = line_poses(lines, run)
    z, radius = 100.0, wing.radius(speed)
    before, after = (line_items(lines, entry, leave, k, z, radius) for k in (0, 1))
    items = [before.end, before.run_out, *after.turn, after.start, after.end]  # flown from the line before's start
    wind = (tail, -across)
    crab = math.asin(max(-1.0, min(1.0, across / top)))  # the line before flown crabbed into the wind
    flight = fly_wing(items, wing, speed=speed, wind=wind, sample_dt=DT,
                      start=(length, spacing, z, math.pi - crab, top))
    track = flight.track
    on = track.t > flight.item_times[-2] + 1e-9
    off = on & ((track.state != "scanning") | (np.abs(track.y) > SETTLED_M))
    return float(track.x[off].max()) if off.any() else -math.inf
