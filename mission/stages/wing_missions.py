"""Missions a turn-limited aircraft can fly: the fixed wing's and the VTOL's take-off, passes, transits, landing.

Stage 3 of ``polygon -> cells -> sweeps -> route -> items`` for a UAV whose ``airframe`` is ``fixed_wing`` or
``vtol``, local metres and altitudes above home. Such an aircraft neither stops nor turns on the spot: every sweep
line is flown level and at speed, from a *run-in* after its turn to a *run-out* before the next
(:meth:`sim.wing.Wing.run_in`); between lines it turns on Dubins paths of its bank's radius (a U-turn, a bulb
turn, or every ``k``-th line first: :func:`line_orders`); transits are Dubins paths at ``Vmax_i``, written as
waypoints every :data:`ARC_STEP_DEG` degrees of their arcs. A fixed wing takes off along its runway heading
(NAV_TAKEOFF) and lands straight in on ``landing_heading`` (by default into the wind): DO_LAND_START, a waypoint
where the glide starts, another ``approach_distance`` out and NAV_LAND at the base; a VTOL takes off and lands
vertically (NAV_VTOL_TAKEOFF, NAV_VTOL_LAND after a straight braking leg).

The camera runs on the lines only; speed changes are airspeeds. In a wind (:func:`wind_of`) everything is flown in
it and the lines are timed at their ground speeds (:class:`WingCoverageTime`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import special

from mission.model.scenario import UAV, Region, Scenario
from mission.stages.terrain import follow_pass, lift_transits, target_height
from mission.stages.wind_lines import wing_line_speeds
from mission.stages.wing_turns import Pose, dubins_waypoints, line_items, line_poses, line_runs
from sim.dubins import pair_lengths
from sim.fixed_wing import fly_wing
from sim.items import SPEED_TYPE_AIRSPEED, Command, MissionItem, speed_item, trigger_item
from sim.run import airframe_for
from sim.wing import Wing

#: most lines skipped between two flown one after the other (alternate transects)
MAX_SKIP = 8
#: the VTOL's braking leg before its vertical landing, s of flight beyond the braking distance
BRAKE_MARGIN_S = 3.0


def wind_of(scenario: Scenario, uav: UAV) -> tuple[float, float]:
    """The steady wind ``uav`` flies in, (east, north) m/s, as the simulator flies it (calm: ``(0, 0)``)."""
    return tuple(float(v) for v in airframe_for(scenario, uav).wind)


def landing_heading(scenario: Scenario, uav: UAV) -> float:
    """The heading ``uav`` lands (and takes off) along, radians counter-clockwise from east: its ``landing_heading``
    (degrees clockwise from north), else into the surface wind (the lowest layer), else towards the fields' middle."""
    if uav.landing_heading is not None:
        return math.radians(90.0 - uav.landing_heading)
    east, north = scenario.wind.at(0.0) if getattr(scenario, "wind", None) is not None else (0.0, 0.0)
    if east or north:
        return float(math.atan2(-north, -east))
    base = np.asarray(scenario.base, float)
    towards = (np.array([r.center for r in scenario.regions]) if scenario.regions else base[None, :]).mean(axis=0) \
        - base
    return float(math.atan2(towards[1], towards[0])) if np.hypot(*towards) > 1.0 else 0.0


@dataclass(frozen=True)
class WingCoverageTime:
    """Objective: seconds a fixed wing takes over a region's sweeps at ``speed`` m/s, turning on ``radius`` m
    with ``run`` m of run-in and run-out per line: the lines, their runs and per turn a U-turn (spacing at
    least two radii), else the shorter of a bulb turn and a turn over every ``k``-th line.

    In a ``wind`` (east, north m/s) the lines and their runs are flown half each way at the ground speed along
    them (a pair of lines ``L`` long along the wind takes ``L / (V - w) + L / (V + w)``, across it
    ``2 L / sqrt(V^2 - w^2)``) and the turns at the mean of ``1 / ground speed`` over every heading; calm air
    gives the metres over ``speed``."""

    speed: float
    radius: float
    run: float
    wind: tuple[float, float] = (0.0, 0.0)

    def __call__(self, sweeps) -> float:
        total = 0.0
        calm = not any(self.wind)
        for lines in sweeps.cells:
            if len(lines):
                d = lines[:, 1] - lines[:, 0]
                length = float(np.linalg.norm(d, axis=1).sum())
                if calm:
                    total += self.flown(len(lines), length, _spacing(lines))
                else:
                    total += self.seconds(len(lines), length, _spacing(lines), math.atan2(d[0, 1], d[0, 0]))
        return total / self.speed if calm else total

    def seconds(self, count: int, length: float, spacing: float, heading: float) -> float:
        """Seconds over one cell of ``count`` lines ``length`` m long together, ``spacing`` m apart, along
        ``heading`` (radians counter-clockwise from east) one way and back the other, in the wind."""
        v, (east, north) = self.speed, self.wind
        w = math.hypot(east, north)
        if w == 0.0:
            return self.flown(count, length, spacing) / v
        if w >= v:
            return math.inf
        a = heading - math.atan2(north, east)
        cross = math.sqrt(v * v - w * w * math.sin(a) ** 2)
        # 1/g(a) + 1/g(a + pi), halved, with 1/g = (sqrt(V^2 - w^2 sin^2 a) - w cos a) / (V^2 - w^2)
        along = cross / (v * v - w * w)
        turns = (count - 1) * self.turn(spacing) if count > 1 else 0.0
        circle = 2 * v * float(special.ellipe((w / v) ** 2)) / (math.pi * (v * v - w * w))
        return (length + 2 * self.run * count) * along + turns * circle

    def flown(self, count: int, length: float, spacing: float) -> float:
        """Metres flown over one cell of ``count`` lines ``length`` m long together, ``spacing`` m apart: the
        lines, their runs and the turns between them."""
        flown = length + 2 * self.run * count
        return flown + (count - 1) * self.turn(spacing) if count > 1 else flown

    def turn(self, spacing: float) -> float:
        """Length m of one turn between lines ``spacing`` m apart."""
        r = self.radius
        if not math.isfinite(spacing):
            return 0.0
        if spacing >= 2 * r:
            return math.pi * r + spacing - 2 * r
        bulb = float(pair_lengths([0.0, 0.0, 0.0], [0.0, spacing, math.pi], r))
        skip = math.ceil(2 * r / max(spacing, 1e-9))
        return min(bulb, math.pi * r + skip * spacing - 2 * r)


# -- the lines ----------------------------------------------------------------------------------------------

def line_orders(count: int, skip: int) -> list[list[int]]:
    """Orders that fly each of ``count`` parallel lines once, consecutive lines ``skip`` apart where they can:
    for ``skip = 1`` the plain serpentine; else every ``skip``-th line first, then the next phase, phases
    alternately back and forth (``0, 2, 4, 5, 3, 1``) or all forwards (``0, 2, 4, 1, 3, 5``)."""
    if skip <= 1 or count <= 2:
        return [list(range(count))]
    phases = [list(range(p, count, skip)) for p in range(skip)]
    zigzag = [line for p, phase in enumerate(phases) for line in (phase if p % 2 == 0 else phase[::-1])]
    forwards = [line for phase in phases for line in phase]
    return [zigzag, forwards] if zigzag != forwards else [zigzag]


def turn_length(lines: np.ndarray, radius: float, run: float) -> float:
    """Length m of the turns between consecutive ``lines`` ``[k, 2, 2]`` (flying order): Dubins paths from
    each run-out to the next run-in."""
    if len(lines) < 2:
        return 0.0
    entry, leave = line_poses(lines, run)
    return float(pair_lengths(leave[:-1], entry[1:], radius).sum())


def cell_order(lines: np.ndarray, radius: float, run: float) -> np.ndarray:
    """One cell's lines ``[k, 2, 2]`` (across the sweep direction, each along it) in the flying order with the
    shortest turns: of :func:`line_orders` for every skip up to :data:`MAX_SKIP`, each line flown the other
    way from the one before. Ties go to the smaller skip."""
    best, best_length = None, math.inf
    for skip in range(1, min(MAX_SKIP, max(len(lines) - 1, 1)) + 1):
        for order in line_orders(len(lines), skip):
            flown = lines[order].copy()
            flown[1::2] = flown[1::2, ::-1]
            length = turn_length(flown, radius, run)
            if length < best_length - 1e-6:
                best, best_length = flown, length
        if skip > 1 and skip * _spacing(lines) > 2 * radius + 1e-6:
            break
    return best if best is not None else lines.copy()


def _spacing(lines: np.ndarray) -> float:
    if len(lines) < 2:
        return math.inf
    return float(np.linalg.norm(np.mean(lines[1:, 0] - lines[:-1, 0], axis=0)))


def wing_patterns(cells: Sequence[np.ndarray], radius: float, run: float) -> tuple[np.ndarray, ...]:
    """The flying orders ``[k, 2, 2]`` a fixed wing's pass over a region may take: each cell in its fastest
    turn order (:func:`cell_order`), the cells one after another, and that whole order backwards, from
    each end and each way (up to four, duplicates dropped)."""
    ordered = [cell_order(c, radius, run) for c in cells if len(c)]
    if not ordered:
        return ()
    variants = []
    for cells_order in (ordered, [c[::-1, ::-1] for c in ordered[::-1]]):
        for flip in (False, True):
            chain = [c[:, ::-1] if flip else c for c in cells_order]
            variants.append(np.concatenate(chain))
    out, seen = [], set()
    for v in variants:
        key = v.round(6).tobytes()
        if key not in seen:
            seen.add(key)
            out.append(np.ascontiguousarray(v))
    return tuple(out)


# -- the items ----------------------------------------------------------------------------------------------

def wing_pass_items(region: Region, uav: UAV, lines: np.ndarray, terrain=None, wind=(0.0, 0.0)
                    ) -> tuple[list[MissionItem], Pose, Pose]:
    """The items of one region's pass flying ``lines`` ``[k, 2, 2]`` (flying order), from its first run-in
    point (the transit's end, not among the items) to its last run-out point, and the poses there; a downwind
    line slowed where it would outrun the camera (:func:`mission.stages.wind_lines.wing_line_speeds`); over a
    ``terrain`` it follows, at its altitude above the ground (:func:`mission.stages.terrain.follow_pass`)."""
    wing: Wing = uav.wing
    speed = float(region.scan_speed[uav.id])
    z, rid, radius = uav.altitude, region.id, wing.radius(speed)
    entry, leave = line_poses(lines, *line_runs(wing, speed, lines, wind))
    items = [speed_item(speed, entry[0, :2], z, rid, speed_type=SPEED_TYPE_AIRSPEED)]
    slowed = wing_line_speeds(uav, lines, speed, wind)
    for k, (start, end) in enumerate(lines):
        line = line_items(lines, entry, leave, k, z, radius, rid)
        items += line.turn
        line_speed = speed if slowed is None else float(slowed.speeds[k])
        if line_speed != speed:  # from its run-in on, back to the scan speed after its run-out
            items.append(speed_item(line_speed, entry[k, :2], z, rid, speed_type=SPEED_TYPE_AIRSPEED))
        items.append(line.start)
        if uav.trigger_spacing:
            items.append(trigger_item(uav.trigger_spacing, start, z, rid))
        items.append(line.end)
        if uav.trigger_spacing:
            items.append(trigger_item(0.0, end, z, rid))
        items.append(line.run_out)
        if line_speed != speed and k + 1 < len(lines):
            items.append(speed_item(speed, leave[k, :2], z, rid, speed_type=SPEED_TYPE_AIRSPEED))
    items.append(speed_item(uav.max_speed, leave[-1, :2], z, rid, speed_type=SPEED_TYPE_AIRSPEED))
    first, last = z, z
    if terrain is not None and terrain.follow:
        air = wing.speed(speed)
        items = follow_pass(items, terrain, z, gradient=(wing.climb_rate / air, wing.sink_rate / air),
                            start=tuple(map(float, entry[0, :2])), uav=uav.id)
        first = float(target_height(terrain, z, *entry[0, :2]))
        last = next(i.z for i in reversed(items) if i.is_nav)
    return items, Pose(*map(float, entry[0, :2]), first, float(entry[0, 2])), Pose(*map(float, leave[-1, :2]), last,
                                                                                   float(leave[-1, 2]))


@dataclass(frozen=True)
class Ends:
    """How one aircraft leaves the ground and comes back to it.

    Attributes
    ----------
    takeoff
        the items up to the end of the climb (and the speed change to ``Vmax_i``).
    climbed
        the pose the climb ends in (a VTOL's heading is free: the heading of its first transit).
    takeoff_s
        the climb's duration from the take-off command, s.
    climbed_speed
        the airspeed at the climb's end, m/s (0 for a VTOL's hover).
    approach
        the pose the landing sequence starts from (DO_LAND_START's first waypoint).
    landing
        the landing items from that pose on (DO_LAND_START first).
    landing_s
        their duration from the approach pose to disarmed, s.
    """

    takeoff: tuple[MissionItem, ...]
    climbed: Pose
    takeoff_s: float
    climbed_speed: float
    approach: Pose
    landing: tuple[MissionItem, ...]
    landing_s: float


def mission_ends(scenario: Scenario, uav: UAV) -> Ends:
    """The take-off and landing of ``uav`` at the scenario's base (computed once per aircraft), in its wind."""
    return _ends(uav, tuple(float(v) for v in scenario.base), landing_heading(scenario, uav), wind_of(scenario, uav))


@lru_cache(maxsize=64)
def _ends(uav: UAV, home: tuple[float, float], heading: float, wind: tuple[float, float] = (0.0, 0.0)) -> Ends:
    wing: Wing = uav.wing
    z, vmax = uav.altitude, uav.max_speed
    unit = np.array([math.cos(heading), math.sin(heading)])
    if uav.airframe == "vtol":
        takeoff = (MissionItem(Command.NAV_VTOL_TAKEOFF, *home, z, kind="takeoff"),)
        flight = fly_wing(takeoff, wing, speed=vmax, home=home, heading=heading, wind=wind)
        climbed = Pose(*home, z, heading)
        brake = wing.speed(vmax) ** 2 / (2 * wing.transition_decel) + BRAKE_MARGIN_S * wing.speed(vmax)
        start = np.asarray(home) - unit * brake
        approach = Pose(*map(float, start), z, heading)
        landing = (MissionItem(Command.DO_LAND_START, *home, 0.0),
                   MissionItem(Command.NAV_WAYPOINT, *approach.plane[:2], z, kind="return"),
                   MissionItem(Command.NAV_VTOL_LAND, *home, 0.0, kind="land"))
    else:
        takeoff = (MissionItem(Command.NAV_TAKEOFF, *home, z, params=(wing.takeoff_pitch, 0.0, 0.0, 0.0),
                               kind="takeoff"),)
        flight = fly_wing(takeoff, wing, speed=vmax, home=home, heading=heading, wind=wind)
        end = flight.track
        course = heading
        if any(wind):  # it climbs out holding the runway heading: its track over the ground drifts
            course = math.atan2(math.sin(heading) * wing.speed(vmax) + wind[1],
                                math.cos(heading) * wing.speed(vmax) + wind[0])
        climbed = Pose(float(end.x[-1]), float(end.y[-1]), z, course)
        slope = math.tan(math.radians(wing.glide_slope))
        glide = max(uav.approach_distance, z / slope)
        start = np.asarray(home) - unit * glide
        final = np.asarray(home) - unit * uav.approach_distance
        approach = Pose(*map(float, start), z, heading)
        landing = (MissionItem(Command.DO_LAND_START, *home, 0.0),
                   MissionItem(Command.NAV_WAYPOINT, *approach.plane[:2], z, kind="return"),
                   MissionItem(Command.NAV_WAYPOINT, *map(float, final), z * uav.approach_distance / glide,
                               kind="return"),
                   MissionItem(Command.NAV_LAND, *home, 0.0, kind="land"))
    takeoff = (*takeoff, speed_item(vmax, home, z, speed_type=SPEED_TYPE_AIRSPEED))
    top = wing.speed(vmax)
    down = fly_wing(landing, wing, speed=vmax, home=home, wind=wind,
                    start=(approach.x, approach.y, z, crabbed_heading(heading, top, wind), top))
    climbed_speed = 0.0 if uav.airframe == "vtol" else float(flight.track.speed[-1])
    if any(wind) and uav.airframe != "vtol":  # the track's speed is over the ground: the airspeed it climbed to
        t = flight.track
        dt = max(float(t.t[-1] - t.t[-2]), 1e-9)
        climbed_speed = math.hypot((t.x[-1] - t.x[-2]) / dt - wind[0], (t.y[-1] - t.y[-2]) / dt - wind[1],
                                   (t.z[-1] - t.z[-2]) / dt)
    return Ends(takeoff=takeoff, climbed=climbed, takeoff_s=float(flight.item_times[0]), climbed_speed=climbed_speed,
                approach=approach, landing=landing, landing_s=float(down.landed_s))


def crabbed_heading(track: float, airspeed: float, wind) -> float:
    """The heading, radians, that holds the ground ``track`` (radians) at ``airspeed`` m/s in ``wind`` (east,
    north m/s): turned into the crosswind by its crab angle (``track`` itself in calm air)."""
    across = math.cos(track) * wind[1] - math.sin(track) * wind[0]   # the wind's component to the track's left
    return track - math.asin(max(-1.0, min(1.0, across / airspeed))) if any(wind) else track


def first_poses(ends: Ends, uav: UAV, targets: np.ndarray, wind=(0.0, 0.0)) -> np.ndarray:
    """``[P, 3]`` Dubins poses where the first transit towards each of ``targets`` ``[P, 3]`` starts: a fixed
    wing's climb-out end; a VTOL faces the target (its own heading when over it) and starts where its
    transition reaches ``min_speed`` (in a ``wind``, east and north m/s, on ahead: :func:`_windy_transition`)."""
    c = ends.climbed
    targets = np.asarray(targets, float).reshape(-1, 3)
    if uav.airframe != "vtol":
        return np.tile(c.plane, (len(targets), 1))
    heading = _transition_heading(c, targets)
    if any(wind):
        return np.column_stack([_windy_transition(uav, c, heading, wind)[0], heading])
    run = uav.wing.min_speed ** 2 / (2 * uav.wing.transition_accel)
    return np.column_stack([c.x + run * np.cos(heading), c.y + run * np.sin(heading), heading])


def transition_times(uav: UAV, ends: Ends, targets: np.ndarray, wind=(0.0, 0.0)) -> np.ndarray:
    """``[P]`` seconds of a VTOL's transition towards each of ``targets`` ``[P, 3]`` to :func:`first_poses`."""
    targets = np.asarray(targets, float).reshape(-1, 3)
    if any(wind):
        return _windy_transition(uav, ends.climbed, _transition_heading(ends.climbed, targets), wind)[1]
    return np.full(len(targets), uav.wing.min_speed / uav.wing.transition_accel)


def _transition_heading(c: Pose, targets: np.ndarray) -> np.ndarray:
    dx, dy = targets[:, 0] - c.x, targets[:, 1] - c.y
    return np.where(np.hypot(dx, dy) > 1, np.arctan2(dy, dx), c.heading)


def _windy_transition(uav: UAV, c: Pose, heading: np.ndarray, wind) -> tuple[np.ndarray, np.ndarray]:
    """A VTOL's transition from its hover at ``c`` along ``heading`` ``[P]`` in a ``wind``: from the headwind's
    airspeed (it held its position in) to ``min_speed``, drifting with the wind. Its waypoint is on the heading's
    ray past where it ends (three times its sideways drift, at least an L1 distance: the aircraft faces it and
    flies on to it, not back). ``([P, 2]`` that waypoint, ``[P]`` seconds to it, the last part at ``Vmax``)."""
    wing = uav.wing
    ux, uy = np.cos(heading), np.sin(heading)
    start = np.clip(-(wind[0] * ux + wind[1] * uy), 0.0, wing.min_speed)
    seconds = (wing.min_speed - start) / wing.transition_accel
    run = (wing.min_speed ** 2 - start ** 2) / (2 * wing.transition_accel)
    ex, ey = run * ux + wind[0] * seconds, run * uy + wind[1] * seconds        # where it ends, from c
    ahead = ex * ux + ey * uy + np.maximum(wing.l1_distance(wing.min_speed), 3 * np.abs(ux * ey - uy * ex))
    dx, dy = ahead * ux - ex, ahead * uy - ey
    gap = np.maximum(np.hypot(dx, dy), 1e-9)
    top = wing.speed(uav.max_speed)
    ground = np.sqrt(top ** 2 - ((wind[1] * dx - wind[0] * dy) / gap) ** 2) + (wind[0] * dx + wind[1] * dy) / gap
    return np.column_stack([c.x + ahead * ux, c.y + ahead * uy]), seconds + gap / ground


def wing_route_items(scenario: Scenario, uav: UAV, passes: Sequence[tuple[Region, np.ndarray]], *,
                     start: Pose | None = None, heading: float | None = None) -> list[MissionItem]:
    """The whole mission of a fixed wing or VTOL flying ``passes`` (region, lines in flying order) in order:
    take-off, per pass a Dubins transit to its first run-in and the pass, a Dubins transit to the landing's
    approach, the landing (nothing without a pass). From ``start`` (an amendment in flight: the pose it flies on
    from) there is no take-off, and the landing comes even without a pass; ``heading``: the landing heading,
    radians (default :func:`landing_heading`: the one its mission was planned with must be kept, since the
    default depends on the scenario's regions)."""
    home, wind = tuple(float(v) for v in scenario.base), wind_of(scenario, uav)
    ends = _ends(uav, home, landing_heading(scenario, uav) if heading is None else float(heading), wind)
    wing: Wing = uav.wing
    radius = wing.radius(uav.max_speed)
    items = [] if start is not None else list(ends.takeoff)
    here: Pose | None = start
    terrain = scenario.terrain if scenario.terrain is not None and scenario.terrain.follow else None
    for region, lines in passes:
        flown, entry, leave = wing_pass_items(region, uav, lines, terrain, wind)
        if here is None:
            x, y, course = first_poses(ends, uav, entry.plane, wind)[0]
            here = Pose(float(x), float(y), ends.climbed.z, float(course))
            if uav.airframe == "vtol":
                items.append(MissionItem(Command.NAV_WAYPOINT, here.x, here.y, here.z, kind="transit"))
        items += dubins_waypoints(here, entry, radius, kind="transit")
        items += flown
        here = leave
    if here is None:
        return []
    items += dubins_waypoints(here, ends.approach, radius, kind="return", include_end=False)
    items += ends.landing
    if terrain is not None:  # transits over the ground, climbing no steeper than the wing does at Vmax
        items = lift_transits(items, home, terrain, uav.altitude, gradient=wing.climb_rate / wing.speed(uav.max_speed),
                              start=None if start is None else (start.x, start.y, start.z), uav=uav.id)
    return items


def pattern_pose_arrays(lines_list: Sequence[np.ndarray], wing: Wing, speed: float,
                        wind=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """``[P, 3]`` entry (the first line's lead-in) and ``[P, 3]`` exit (last run-out) Dubins poses of patterns
    flown at ``speed`` m/s (in the steady ``wind``, :func:`line_runs`)."""
    entries, exits = [], []
    for lines in lines_list:
        entry, leave = line_poses(lines, *line_runs(wing, speed, lines, wind))
        entries.append(entry[0])
        exits.append(leave[-1])
    return np.array(entries).reshape(-1, 3), np.array(exits).reshape(-1, 3)
