"""Fly one UAV's mission items with the kinematic multirotor model: item times, events and a sampled track.

The mission becomes a chain of straight legs (take-off climb, waypoint legs, return, descent) and waits
(spool-up, loiter, disarm). Each leg has an analytic jerk-limited rest-to-rest profile (:mod:`sim.profile`)
at its speed limit: the commanded speed on waypoint legs (DO_CHANGE_SPEED takes effect at once), the climb and
descent rates on vertical legs. Corners between consecutive waypoints are rounded the way ArduCopter's
S-curve navigation does it: the next leg starts ``corner_blend`` seconds before the current one would stop,
and the vehicle flies the vector sum of both, so it slows but does not stop; a waypoint counts as reached in
the middle of that blend. Take-off ends at altitude, and the last waypoint before a return or a landing is a
full stop. Times count from the take-off command, as in the calibration flights.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim import profile
from sim.airframe import Airframe
from sim.items import Command, MissionItem

log = logging.getLogger(__name__)

#: leg kinds of the items (MissionItem.kind) -> state of the track while flying that leg
STATE_OF_KIND = {"takeoff": "takeoff", "transit": "transit", "sweep": "scanning", "turn": "turn",
                 "return": "returning", "": "transit"}
STATES = ("takeoff", "transit", "scanning", "turn", "returning", "landing")
#: default spacing of track samples, s (leg ends, reach times and corner blends are sampled too)
SAMPLE_DT = 0.5
#: most regular track samples of one flight (about 50 MB of track): a longer flight is sampled more coarsely
MAX_SAMPLES = 1_000_000
_BLEND_SAMPLES = 9


@dataclass(frozen=True)
class Track:
    """A sampled flight, every array ``[k]``: time s since the take-off command, local position m (``z``
    above home), speed m/s (3-D), ``state`` (one of :data:`STATES`) and ``region`` (id while scanning or
    turning inside a region, else ``""``)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    speed: np.ndarray
    state: np.ndarray
    region: np.ndarray


@dataclass(frozen=True)
class RegionVisit:
    """A region's pass: ``enter_s`` when its entry waypoint was reached, ``leave_s`` its last item (the last sweep
    point; a fixed wing's run-out after its last line), s."""

    region: str
    enter_s: float
    leave_s: float


@dataclass(frozen=True)
class Flight:
    """One UAV's simulated flight.

    Attributes
    ----------
    uav
        UAV id.
    item_times
        ``[len(items)]`` time each item was reached, s since the take-off command (a command without motion
        is reached with the item before it; NaN for items after the landing that ends the mission).
    takeoff_s
        take-off altitude reached, s.
    finish_s
        last region's last item reached (what the paper's makespan models: the last sweep point, for a fixed
        wing or VTOL the run-out after its last line, for a multirotor with a turnaround the run-out waypoint
        after its last line), s; without regions the last waypoint.
    landed_s
        disarmed after landing, s (NaN if the mission does not land).
    distance_m
        horizontal distance flown, m.
    regions
        the region passes in flying order.
    track
        the sampled track.
    sorties
        a mission flown in sorties (:func:`sim.run.fly_sorties`): per sortie its
        :class:`sim.run.SortieFlight`; empty for one flight.
    """

    uav: str
    item_times: np.ndarray
    takeoff_s: float
    finish_s: float
    landed_s: float
    distance_m: float
    regions: tuple[RegionVisit, ...]
    track: Track
    sorties: tuple = ()


class _Legs:
    """The legs of one flight as parallel lists, built item by item."""

    def __init__(self, airframe: Airframe, max_speed: float, home: tuple[float, float]):
        self.airframe, self.max_speed = airframe, max_speed
        wind = np.asarray(airframe.wind, float)
        self.calm = not wind.any()  # no wind caps a leg (ground_speed_cap: inf)
        self._wind = (float(wind[0]), float(wind[1]), float(wind @ wind))  # east, north, squared: a leg's cap
        self.home = np.array([home[0], home[1], 0.0])
        self.here = self.home.copy()
        self.origin, self.target, self.speed, self.accel, self.jerk_time = [], [], [], [], []
        self.wait, self.state, self.region, self.blend_in, self.waypoint = [], [], [], [], []
        self.first_speed, self.commanded = [], []

    def __len__(self) -> int:
        return len(self.state)

    def _add(self, target, speed, accel, jerk_time, wait, state, region, blend_in, waypoint,
             first_speed=math.nan, commanded=math.nan, *, end: np.ndarray | None = None):
        """Append a leg to ``target``; ``end``: it as a new float array already (never changed in place: the
        leg's end, and the next leg's origin)."""
        end = np.array(target, float) if end is None else end
        self.first_speed.append(first_speed)
        self.commanded.append(commanded)
        self.origin.append(self.here)
        self.target.append(end)
        self.speed.append(speed)
        self.accel.append(accel)
        self.jerk_time.append(jerk_time)
        self.wait.append(wait)
        self.state.append(state)
        self.region.append(region)
        self.blend_in.append(blend_in)
        self.waypoint.append(waypoint)
        self.here = end

    def hold(self, seconds: float, state: str) -> None:
        if seconds > 0:
            self._add(self.here, 1.0, 1.0, 0.0, seconds, state, "", 0.0, False)

    def vertical(self, z: float, state: str, rate: float | None = None, blend_in: float = 0.0) -> bool:
        if abs(z - self.here[2]) < 1e-9:
            return False
        a = self.airframe
        rate = rate if rate is not None else (a.climb_rate if z > self.here[2] else a.descent_rate)
        self._add((self.here[0], self.here[1], z), rate, a.vertical_accel, a.jerk_times()[1], math.nan, state,
                  "", blend_in, False)
        return True

    def straight(self, target, speed: float, state: str, region: str, *, waypoint: bool) -> bool:
        """A straight leg to ``target`` at ``speed`` (capped by wind and the climb/descent rates)."""
        end = np.array(target, float)
        delta = end - self.here
        length = math.sqrt(delta.dot(delta))  # np.linalg.norm's own arithmetic, without its overhead (a leg each)
        if length < 1e-6:
            return False
        a = self.airframe
        cap = math.inf if self.calm else self._wind_cap(delta[:2])
        rise = float(delta[2])
        if rise > 0:
            cap = min(cap, a.climb_rate * length / rise)
        elif rise < 0:
            cap = min(cap, a.descent_rate * length / -rise)
        blended = waypoint and bool(self.waypoint) and self.waypoint[-1]
        # a rounded corner: the autopilot planned this leg with the speed in force before the waypoint
        before = self.commanded[-1] if blended and self.commanded[-1] != speed else math.nan
        self._add(target, min(speed, cap), a.accel, a.jerk_times()[0], math.nan, state, region,
                  a.corner_blend if blended else 0.0, waypoint, first_speed=min(before, cap), commanded=speed,
                  end=end)
        return True

    def _wind_cap(self, horizontal: np.ndarray) -> float:
        """Highest ground speed along ``horizontal`` with airspeed <= max_speed in the wind, m/s."""
        if self.calm:
            return math.inf
        cap = _ground_speed_cap(float(horizontal[0]), float(horizontal[1]), *self._wind, self.max_speed)
        if not cap > 0:
            wind = tuple(float(v) for v in self.airframe.wind)
            raise ValueError(f"wind {wind} m/s is too strong for a UAV of max_speed {self.max_speed:g} m/s")
        return cap


    def land(self) -> None:
        """Descend at the descent rate to LAND_ALT_LOW, then at the land speed; wait until disarmed."""
        a = self.airframe
        if self.here[2] > a.land_alt_low:
            self.vertical(a.land_alt_low, "landing", a.descent_rate)
        blend = a.land_speed / a.vertical_accel + a.jerk_times()[1] if len(self) and self.state[-1] == "landing" else 0
        self.vertical(0.0, "landing", a.land_speed, blend_in=blend)
        self.hold(a.disarm_delay, "landing")


def ground_speed_cap(horizontal, wind, max_speed: float) -> np.ndarray:
    """Highest ground speed m/s along directions ``horizontal`` ``[..., 2]`` with the airspeed within
    ``max_speed`` in a constant ``wind`` (east, north) m/s; ``inf`` without wind or for a zero direction,
    ``<= 0`` (or NaN) where the wind is too strong to make way."""
    horizontal = np.asarray(horizontal, float)
    wind = np.asarray(wind, float)
    if not wind.any():
        return np.full(horizontal.shape[:-1], np.inf)
    norm = np.linalg.norm(horizontal, axis=-1)
    unit = horizontal / np.where(norm > 0, norm, 1.0)[..., None]
    along = unit @ wind
    across2 = float(wind @ wind) - along ** 2
    with np.errstate(invalid="ignore"):
        cap = along + np.sqrt(max_speed ** 2 - across2)
    return np.where(norm > 0, np.where(across2 < max_speed ** 2, cap, np.nan), np.inf)


def _ground_speed_cap(x: float, y: float, east: float, north: float, squared: float, max_speed: float) -> float:
    """:func:`ground_speed_cap` of one direction ``(x, y)`` in the wind ``(east, north)`` (``squared``: its speed
    squared, as ``wind @ wind`` gives it), in floats: the same value to the last bit, without numpy's overhead on
    a single vector (the simulator caps every leg it flies)."""
    norm = math.sqrt(x * x + y * y)
    if norm == 0 or (east == 0 and north == 0):
        return math.inf
    along = x / norm * east + y / norm * north
    across2 = squared - along ** 2  # ** as numpy's scalars square (libm's pow), not along * along
    limit = max_speed ** 2
    return along + math.sqrt(limit - across2) if across2 < limit else math.nan


def fly(items: Sequence[MissionItem], airframe: Airframe | None = None, *, max_speed: float,
        home: tuple[float, float] = (0.0, 0.0), uav: str = "", sample_dt: float = SAMPLE_DT) -> Flight:
    """Fly ``items`` (local metres around the origin, altitudes above home) from the ground at ``home``.

    Parameters
    ----------
    items
        the mission, as the mission layer builds it or :func:`mission.formats.wpl.read_wpl` reads it.
    airframe
        the model's parameters (default :class:`Airframe()`).
    max_speed
        the UAV's top speed, m/s: the speed until the first DO_CHANGE_SPEED and a cap on every speed.
    home
        take-off and return point, local m.
    uav
        id recorded in the result.
    sample_dt
        spacing of the track samples, s.
    """
    airframe = airframe if airframe is not None else Airframe()
    legs, reached_by, landed = _build_legs(items, airframe, max_speed, home)
    return _evaluate(items, legs, leg_timing(legs), reached_by, landed, uav, sample_dt)


def chain_timing(items: Sequence[MissionItem], airframe: Airframe | None = None, *, max_speed: float,
                 home: tuple[float, float] = (0.0, 0.0)) -> tuple[Timing, np.ndarray]:
    """The leg timing of ``items`` without sampling a track (what :func:`fly` computes first).

    Returns the :class:`Timing` of the legs and ``[len(items)]`` the index of the leg whose end reaches each
    item (-1: reached at the start, -2: after the mission ended).
    """
    legs, reached_by, _ = _build_legs(items, airframe if airframe is not None else Airframe(), max_speed, home)
    return leg_timing(legs), reached_by


def _build_legs(items, airframe: Airframe, max_speed: float, home) -> tuple[_Legs, np.ndarray, bool]:
    """The legs of ``items``, the leg reaching each item, and whether the mission ends on the ground."""
    if not max_speed > 0:
        raise ValueError(f"max_speed must be > 0, got {max_speed}")
    legs = _Legs(airframe, float(max_speed), home)
    reached_by = np.full(len(items), -2)     # leg index whose end reaches the item; -1 = at the start
    speed, airborne, ended, last = float(max_speed), False, False, -1
    for index, item in enumerate(items):
        if ended:
            break
        command = item.command
        state = STATE_OF_KIND.get(item.kind, "transit")
        region = (item.region or "") if state in ("scanning", "turn") else ""
        if command == Command.DO_CHANGE_SPEED:
            if item.params[1] > 0:
                speed = min(float(item.params[1]), float(max_speed))
        elif command == Command.NAV_TAKEOFF:
            if not airborne:
                legs.hold(airframe.takeoff_delay, "takeoff")
                airborne = True
            if item.z > legs.here[2]:
                legs.vertical(item.z, "takeoff", airframe.climb_rate)
        elif command == Command.NAV_WAYPOINT:
            z = item.z if item.z != 0 else legs.here[2]
            if not airborne:
                log.info("item %d: waypoint while on the ground, taking off to %.1f m first", index, z)
                legs.hold(airframe.takeoff_delay, "takeoff")
                legs.vertical(z, "takeoff", airframe.climb_rate)
                airborne = True
            legs.straight((item.x, item.y, z), speed, state, region, waypoint=True)
        elif command == Command.NAV_RETURN_TO_LAUNCH:
            if airborne:
                if legs.here[2] < airframe.rtl_alt:
                    legs.vertical(airframe.rtl_alt, "returning", airframe.climb_rate)
                legs.straight((*legs.home[:2], legs.here[2]), min(airframe.rtl_speed, max_speed), "returning", "",
                              waypoint=False)
                legs.hold(airframe.rtl_loiter, "returning")
                legs.land()
            ended = True
        elif command == Command.NAV_LAND:
            if airborne:
                legs.straight((item.x, item.y, legs.here[2]), speed, "transit", "", waypoint=False)
                legs.land()
            ended = True
        reached_by[index] = len(legs) - 1 if item.is_nav else last
        last = reached_by[index]
    return legs, reached_by, ended and airborne


@dataclass(frozen=True)
class Timing:
    """When each of ``K`` legs is flown, s since the take-off command; every array ``[K]``.

    ``duration`` includes the jerk smoothing; ``lost`` is the time lost against flying the leg's length at
    its speed limit (what a corner blend can win back); ``blend`` is how long leg ``k`` overlaps leg
    ``k - 1`` (0 for the first); ``reach`` is when the leg's end waypoint counts as reached (the middle of
    the blend into the next leg).
    """

    profiles: profile.Profiles
    duration: np.ndarray
    lost: np.ndarray
    blend: np.ndarray
    start: np.ndarray
    end: np.ndarray
    reach: np.ndarray


def leg_timing(legs: _Legs) -> Timing:
    """Profiles, corner blends and start/end/reach times of a chain of legs (closed form)."""
    origin, target = np.array(legs.origin).reshape(-1, 3), np.array(legs.target).reshape(-1, 3)
    length = np.linalg.norm(target - origin, axis=1)
    speed, accel, jerk_time = (np.array(v, float) for v in (legs.speed, legs.accel, legs.jerk_time))
    wait, first_speed = np.array(legs.wait, float), np.array(legs.first_speed, float)
    profiles = profile.leg_profiles(length, speed, accel, jerk_time, first_speed=first_speed,
                                    switch=np.full(len(length), legs.airframe.speed_change_lag), wait=wait)
    duration = profiles.duration
    lost = np.where(np.isfinite(wait), 0.0, duration - length / np.fmax(speed, first_speed))
    blend = corner_blends(np.array(legs.blend_in, float), duration, lost)
    start = np.concatenate([[0.0], np.cumsum(duration[:-1] - blend[1:])])
    end = start + duration
    following = np.append(blend[1:], 0.0)
    reach = np.where(following > 0, end - following / 2, end)
    return Timing(profiles=profiles, duration=duration, lost=lost, blend=blend, start=start, end=end, reach=reach)


def corner_blends(blend_in: np.ndarray, duration: np.ndarray, lost: np.ndarray) -> np.ndarray:
    """``[K]`` overlap of every leg with the one before, s: the asked-for ``blend_in``, at most half of either
    leg and the mean time the two legs lose to accelerating and braking; 0 for the first leg."""
    blend = np.array(blend_in, float)
    if len(blend) == 0:
        return blend
    blend[1:] = junction_blend(blend[1:], duration[:-1], lost[:-1], duration[1:], lost[1:])
    blend[0] = 0.0
    return blend


def junction_blend(blend_in, duration_before, lost_before, duration_after, lost_after) -> np.ndarray:
    """How long two consecutive legs overlap at their corner, s (arrays broadcast): ``blend_in`` (the corner
    blend asked for, 0 for a full stop), at most half of either leg and the mean time they lose to
    accelerating and braking."""
    # one side's terms first: a row's or a column's (a cost matrix's) before the pairs'
    one_side = np.minimum(np.asarray(blend_in, float), np.asarray(duration_before, float) / 2)
    return np.maximum(np.minimum(np.minimum(one_side, np.asarray(duration_after, float) / 2),
                                 (np.asarray(lost_before, float) + np.asarray(lost_after, float)) / 2), 0.0)


def _evaluate(items, legs: _Legs, timing: Timing, reached_by: np.ndarray, landed: bool, uav: str,
              sample_dt: float) -> Flight:
    if len(legs) == 0:
        track = Track(*(np.array([v]) for v in (0.0, legs.home[0], legs.home[1], 0.0, 0.0)),
                      state=np.array(["landing"]), region=np.array([""]))
        times = np.where(reached_by >= -1, 0.0, math.nan)
        return Flight(uav=uav, item_times=times, takeoff_s=0.0, finish_s=0.0, landed_s=0.0 if landed else math.nan,
                      distance_m=0.0, regions=(), track=track)
    origin, target = np.array(legs.origin), np.array(legs.target)
    delta = target - origin
    length = np.linalg.norm(delta, axis=1)
    unit = delta / np.where(length > 0, length, 1.0)[:, None]
    profiles, blend, start, end, reach = timing.profiles, timing.blend, timing.start, timing.end, timing.reach

    item_times = np.full(len(items), math.nan)
    ok = reached_by >= -1
    item_times[ok] = np.where(reached_by[ok] >= 0, reach[np.maximum(reached_by[ok], 0)], 0.0)

    blends = [np.linspace(s, s + b, _BLEND_SAMPLES) for s, b in zip(start, blend) if b > 0]
    sample_dt = max(sample_dt, end[-1] / MAX_SAMPLES)  # memory bounded whatever the flight's length
    t = np.unique(np.concatenate([np.arange(0.0, end[-1], sample_dt), start, end, reach, *blends]))
    k = np.clip(np.searchsorted(start, t, side="right") - 1, 0, len(start) - 1)
    prev = np.maximum(k - 1, 0)
    has_prev = k > 0

    s_cur, v_cur = profiles.state(k, t - start[k])
    position = origin[k] + unit[k] * s_cur[:, None]
    velocity = unit[k] * v_cur[:, None]
    blending = np.flatnonzero(has_prev & (t < end[prev]))  # the previous leg is still being flown
    if len(blending):
        j = prev[blending]
        s_prev, v_prev = profiles.state(j, t[blending] - start[j])
        position[blending] += unit[j] * (s_prev - length[j])[:, None]
        velocity[blending] += unit[j] * v_prev[:, None]
    current = np.clip(np.searchsorted(start + blend / 2, t, side="right") - 1, 0, len(start) - 1)
    track = Track(t=t, x=position[:, 0], y=position[:, 1], z=position[:, 2],
                  speed=np.linalg.norm(velocity, axis=1), state=np.array(legs.state)[current],
                  region=np.array(legs.region)[current])
    return Flight(uav=uav, item_times=item_times, takeoff_s=takeoff_time(items, item_times),
                  finish_s=finish_time(items, item_times), landed_s=float(end[-1]) if landed else math.nan,
                  distance_m=float(np.hypot(np.diff(track.x), np.diff(track.y)).sum()),
                  regions=visits_of(items, item_times), track=track)


def takeoff_time(items, times) -> float:
    """When the first take-off item (NAV_TAKEOFF or NAV_VTOL_TAKEOFF) was reached, s (0 without one)."""
    for item, t in zip(items, times):
        if item.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF) and np.isfinite(t):
            return float(t)
    return 0.0


def finish_time(items, times) -> float:
    """Last region item reached; without regions the last waypoint (else the take-off)."""
    regional = [t for item, t in zip(items, times) if item.region and np.isfinite(t)]
    if regional:
        return float(max(regional))
    waypoints = [t for item, t in zip(items, times) if item.command == Command.NAV_WAYPOINT and np.isfinite(t)]
    return float(max(waypoints)) if waypoints else takeoff_time(items, times)


def visits_of(items, times) -> tuple[RegionVisit, ...]:
    spans: dict[str, list[float]] = {}
    for item, t in zip(items, times):
        if item.region and np.isfinite(t):
            span = spans.setdefault(item.region, [t, t])
            span[0], span[1] = min(span[0], t), max(span[1], t)
    return tuple(RegionVisit(region, float(a), float(b)) for region, (a, b) in spans.items())
