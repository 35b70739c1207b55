"""Fly one fixed wing's or VTOL's mission items: a kinematic aircraft steered as ArduPlane steers it.

The aircraft flies at its airspeed in the air mass, between ``min_speed`` and ``max_speed``, and turns by
banking: the L1 guidance of ArduPlane's ``AP_L1_Control`` gives a lateral acceleration towards a point one L1
distance ahead on the track from the previous waypoint to the next (from the ground velocity: air velocity plus
the steady ``wind``, so a crosswind leg is flown crabbed), the bank follows its demand with a first-order lag
and is limited to ``roll_limit``, and the heading turns at ``turn_efficiency * g tan(bank) / v`` (``v`` the airspeed:
a turn at a steady bank is a circle in the air mass, drifting downwind over the ground). A waypoint is
reached as ArduPlane reaches it: within ``min(wp_radius, L1) * min(1, turn / 90 degrees)`` of it, or once past
the line through it square to the track. So a line is captured with the overshoot the guidance shows, and
a turn is flown with the radius the bank allows, not on the spot. Altitude moves towards each waypoint's in
proportion to the leg flown, within the climb and sink rates.

Take-off: NAV_TAKEOFF rolls along the take-off heading until its airspeed (the ground speed less the
tailwind component) is ``min_speed`` and climbs holding that heading at ``takeoff_pitch`` (at most
``climb_rate``; at ``takeoff_climb`` if given) to its altitude; NAV_VTOL_TAKEOFF climbs vertically at
``hover_climb``, then the aircraft turns on the spot to its next waypoint and accelerates to flying speed
(the transition: from the headwind component's airspeed, drifting with the wind). Landing: NAV_LAND glides
from the previous waypoint's altitude to the touch-down point and rolls out from its ground speed along its
track; NAV_VTOL_LAND brakes from its ground speed to a hover over its point (the back transition) and
descends. Hovering (the vertical climb and descent, the braking) holds its position: no drift. Times
count from the take-off command, every step ``dt`` long (the integration step, 0.1 s).

The camera counts (track state ``"scanning"``) only on a sweep leg flown with less than
:data:`sim.wing.LEVEL_BANK_DEG` of bank; a banked sweep leg is ``"turning"`` like the turns between lines.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sim.flight import SAMPLE_DT, Flight, Track, finish_time, takeoff_time, visits_of
from sim.items import Command, MissionItem
from sim.wing import LEVEL_BANK_DEG, G, Wing

#: integration step, s
DT = 0.1
#: the altitude's time constant towards its target, s
ALTITUDE_TAU = 1.0
#: a flight longer than this, s, is refused (a waypoint the guidance never reaches)
MAX_FLIGHT_S = 48 * 3600.0


class FlightTooLong(ValueError):
    """A flight that goes on past :data:`MAX_FLIGHT_S` of simulated time (it is stopped there)."""


#: leg kinds (MissionItem.kind) of a fixed wing -> state of the track while flying them
WING_STATE_OF_KIND = {"takeoff": "takeoff", "transit": "transit", "sweep": "scanning", "turn": "turning",
                      "wing_turn": "turning", "return": "returning", "land": "landing", "": "transit"}
_LEVEL = math.tan(math.radians(LEVEL_BANK_DEG))
#: the next items whose direction sets how early a waypoint counts as reached (others: as a 90-degree turn)
_TURN_TARGETS = frozenset({Command.NAV_WAYPOINT, Command.NAV_LAND, Command.NAV_VTOL_LAND})


class _Aircraft:
    """The integrated state and the sampled track of one flight."""

    def __init__(self, wing: Wing, home, heading: float, speed: float, dt: float, wind=(0.0, 0.0)):
        self.wing, self.dt = wing, dt
        self.we, self.wn = float(wind[0]), float(wind[1])
        self.windy = self.we != 0.0 or self.wn != 0.0
        self.x, self.y, self.z = float(home[0]), float(home[1]), 0.0
        self.psi, self.v, self.bank = float(heading), 0.0, 0.0
        self.commanded = wing.speed(speed)
        self.t = 0.0
        self.samples: list[tuple] = []
        self.state, self.region = "takeoff", ""
        self.alpha = 1.0 - math.exp(-dt / wing.roll_tau)
        self.accel = wing.speed_accel

    @property
    def at(self) -> tuple[float, float, float]:
        """Where the aircraft is: local m, altitude m."""
        return self.x, self.y, self.z

    def record(self, vertical: float = 0.0, ground: float | None = None) -> None:
        """Sample the state; the speed is the 3-D ground speed (``ground``: the horizontal one, default the
        airspeed, as in calm air)."""
        if self.t > MAX_FLIGHT_S:  # every step is sampled: this bounds the work and the memory of any flight
            raise FlightTooLong(f"the flight goes on past {MAX_FLIGHT_S / 3600:g} h (a waypoint it cannot reach, or "
                                f"a mission longer than any the simulator flies)")
        state = self.state
        if state == "scanning" and abs(math.tan(self.bank)) >= _LEVEL:
            state = "turning"
        self.samples.append((self.t, self.x, self.y, self.z, math.hypot(self.v if ground is None else ground, vertical),
                             state, self.region))

    def ground_velocity(self) -> tuple[float, float, float]:
        """``(east, north, speed)`` m/s over the ground at an airspeed of at least 1 m/s (as the guidance
        reads it)."""
        v = max(self.v, 1.0)
        vx, vy = v * math.cos(self.psi), v * math.sin(self.psi)
        if not self.windy:
            return vx, vy, v
        vx, vy = vx + self.we, vy + self.wn
        return vx, vy, max(math.hypot(vx, vy), 1.0)

    def tailwind(self) -> float:
        """The wind's component along the heading, m/s (negative: a headwind)."""
        return self.we * math.cos(self.psi) + self.wn * math.sin(self.psi)

    def _advance(self, turn_accel: float, climb: float) -> None:
        wing, dt = self.wing, self.dt
        limit = math.radians(wing.roll_limit)
        demand = max(-limit, min(limit, math.atan(turn_accel / G)))
        self.bank += (demand - self.bank) * self.alpha
        self.psi += wing.turn_efficiency * G * math.tan(self.bank) / max(self.v, 1.0) * dt
        self.psi = (self.psi + math.pi) % (2 * math.pi) - math.pi
        step = self.accel * dt
        self.v += max(-step, min(step, self.commanded - self.v))
        if self.windy:
            gx, gy = self.v * math.cos(self.psi) + self.we, self.v * math.sin(self.psi) + self.wn
            self.x += gx * dt
            self.y += gy * dt
            ground = math.hypot(gx, gy)
        else:
            self.x += self.v * math.cos(self.psi) * dt
            self.y += self.v * math.sin(self.psi) * dt
            ground = None
        self.z = max(self.z + climb * dt, 0.0)
        self.t += dt
        self.record(climb, ground)

    def _climb(self, target_z: float) -> float:
        """Vertical speed towards ``target_z``: closing the gap in :data:`ALTITUDE_TAU` seconds (one step if the
        step is longer), within the climb and sink rates."""
        w = self.wing
        return max(-w.sink_rate, min(w.climb_rate, (target_z - self.z) / max(self.dt, ALTITUDE_TAU)))

    def l1_accel(self, a, b, velocity=None) -> float:
        """Lateral acceleration m/s^2 (positive turns left) tracking the leg ``a -> b`` (ArduPlane's
        ``update_waypoint``), from the ground ``velocity`` (default :meth:`ground_velocity`)."""
        vx, vy, v = self.ground_velocity() if velocity is None else velocity
        l1 = self.wing.l1_distance(v)
        abx, aby = b[0] - a[0], b[1] - a[1]
        length = math.hypot(abx, aby)
        if length < 0.1:
            return self._towards(b, vx, vy, l1)
        ux, uy = abx / length, aby / length
        rx, ry = self.x - a[0], self.y - a[1]
        from_a = math.hypot(rx, ry)
        along = rx * ux + ry * uy
        if from_a > l1 and along / max(from_a, 1.0) < -0.7071:
            return self._towards(a, vx, vy, l1)
        if along > length + 3 * v:
            return self._towards(b, vx, vy, l1)
        cross = ux * ry - uy * rx                      # left of the track, m
        nu2 = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
        nu1 = math.asin(max(-0.7071, min(0.7071, cross / l1)))
        return self._lateral(-(nu1 + nu2), v * v, l1)

    def _towards(self, point, vx, vy, l1) -> float:
        """The L1 acceleration flying straight at ``point``."""
        dx, dy = point[0] - self.x, point[1] - self.y
        return self._lateral(math.atan2(vx * dy - vy * dx, vx * dx + vy * dy), vx * vx + vy * vy, l1)

    def _lateral(self, nu: float, v2: float, l1: float) -> float:
        """``K_L1 v^2 / L1 sin(nu)``, the angle ``nu`` to the L1 point clipped to a right angle either way."""
        nu = max(-math.pi / 2, min(math.pi / 2, nu))
        return 4 * self.wing.l1_damping ** 2 * v2 / l1 * math.sin(nu)

    # -- phases ------------------------------------------------------------------------------------------
    def leg(self, a, b, after) -> None:
        """Fly from waypoint ``a`` (x, y, z) to ``b`` until it counts as reached; ``after`` is the waypoint
        flown to next (None: an unknown turn, counted as 90 degrees)."""
        wing = self.wing
        abx, aby = b[0] - a[0], b[1] - a[1]
        length = math.hypot(abx, aby)
        turn = math.pi / 2
        if after is not None and length > 0.1:
            bcx, bcy = after[0] - b[0], after[1] - b[1]
            if math.hypot(bcx, bcy) > 0.1:
                turn = abs(math.atan2(abx * bcy - aby * bcx, abx * bcx + aby * bcy))
        share = min(1.0, turn / (math.pi / 2))
        while True:
            velocity = self.ground_velocity()
            accept = min(wing.wp_radius, wing.l1_distance(velocity[2])) * share
            dx, dy = self.x - b[0], self.y - b[1]
            if math.hypot(dx, dy) <= accept or (length > 0.1 and dx * abx + dy * aby > 0):
                return
            progress = 1.0 if length <= 0.1 else min(max(((self.x - a[0]) * abx + (self.y - a[1]) * aby)
                                                         / length ** 2, 0.0), 1.0)
            self._advance(self.l1_accel(a, b, velocity), self._climb(a[2] + (b[2] - a[2]) * progress))

    def wait(self, seconds: float) -> None:
        end = self.t + seconds
        while self.t < end - 1e-9:
            self.t = min(self.t + self.dt, end)
            self.record()

    def _straight(self, speed: float, airspeed: float | None = None) -> None:
        """One step straight along the heading at ``speed`` m/s over the ground, unbanked (on the ground or
        hovering; ``airspeed``: the airspeed then, default ``speed``)."""
        self.v = speed if airspeed is None else airspeed
        self.x += speed * math.cos(self.psi) * self.dt
        self.y += speed * math.sin(self.psi) * self.dt
        self.t += self.dt
        self.record(ground=None if airspeed is None else speed)

    def _drifting(self, airspeed: float) -> None:
        """One step straight along the heading at ``airspeed`` m/s in the air mass, unbanked (a transition)."""
        self.v = airspeed
        gx, gy = airspeed * math.cos(self.psi) + self.we, airspeed * math.sin(self.psi) + self.wn
        self.x += gx * self.dt
        self.y += gy * self.dt
        self.t += self.dt
        self.record(ground=math.hypot(gx, gy))

    def runway_takeoff(self, z: float) -> None:
        wing = self.wing
        self.wait(wing.takeoff_delay)
        if self.windy:  # the roll is over the ground: it lifts off once its airspeed is min_speed
            tail, ground = self.tailwind(), 0.0
            rotate = max(wing.min_speed + tail, 0.0)
            while ground < rotate - 1e-9:
                ground = min(ground + wing.takeoff_accel * self.dt, rotate)
                self._straight(ground, max(ground - tail, 0.0))
            self.v = wing.min_speed
        while self.v < wing.min_speed - 1e-9:
            self._straight(min(self.v + wing.takeoff_accel * self.dt, wing.min_speed))
        pitch = math.radians(wing.takeoff_pitch)
        cruise = self.commanded
        if wing.takeoff_speed is not None:  # full throttle: up to the climb-out's airspeed, as fast as on the roll
            self.commanded, self.accel = wing.takeoff_speed * wing.eas2tas, wing.takeoff_accel
        while self.z < z - 1e-6:
            rate = min(wing.climb_rate, self.v * math.sin(pitch)) if wing.takeoff_climb is None else wing.takeoff_climb
            self._advance(0.0, min(rate, (z - self.z) / self.dt))
        self.commanded, self.accel = cruise, wing.speed_accel

    def vertical(self, z: float, rate: float) -> None:
        while abs(self.z - z) > 1e-6:
            step = max(-rate * self.dt, min(rate * self.dt, z - self.z))
            self.z = z if abs(z - self.z - step) < 1e-9 else self.z + step
            self.t += self.dt
            self.record(step / self.dt)

    def transition(self, towards) -> None:
        """From a hover, face ``towards`` and accelerate to flying speed along it."""
        self.psi = math.atan2(towards[1] - self.y, towards[0] - self.x)
        self.bank = 0.0
        if self.windy:  # holding its position it already flew the headwind's airspeed
            airspeed = min(max(-self.tailwind(), 0.0), self.wing.min_speed)
            while airspeed < self.wing.min_speed - 1e-9:
                airspeed = min(airspeed + self.wing.transition_accel * self.dt, self.wing.min_speed)
                self._drifting(airspeed)
            self.v = airspeed
            return
        while self.v < self.wing.min_speed - 1e-9:
            self._straight(min(self.v + self.wing.transition_accel * self.dt, self.wing.min_speed))

    def runway_landing(self, a, point) -> None:
        """Glide from ``a`` (x, y, z) down to ``point`` (x, y) and roll out to a stop."""
        wing = self.wing
        self.commanded = wing.min_speed
        length = max(math.hypot(point[0] - a[0], point[1] - a[1]), 1.0)
        while self.z > 1e-6:
            along = ((self.x - a[0]) * (point[0] - a[0]) + (self.y - a[1]) * (point[1] - a[1])) / length
            left = max(length - along, 0.0)
            target = a[2] * left / length
            climb = max(-wing.sink_rate, min(0.0, (target - self.z) / self.dt))
            if left <= 0.0:
                climb = -min(wing.sink_rate, self.z / self.dt)
            self._advance(self.l1_accel(a, point), climb)
        self.bank = 0.0
        if self.windy:  # on its wheels: along its track, from its ground speed
            gx, gy, _ = self.ground_velocity()
            self.psi, self.v = math.atan2(gy, gx), math.hypot(gx, gy)
        while self.v > 1e-9:
            self._straight(max(self.v - wing.landing_decel * self.dt, 0.0))
        self.wait(wing.land_disarm_delay)

    def vtol_landing(self, a, point) -> None:
        """Fly towards ``point`` (x, y), brake to a hover over it and descend vertically."""
        wing = self.wing
        while True:
            gap = math.hypot(point[0] - self.x, point[1] - self.y)
            speed = self.ground_velocity()[2] if self.windy else self.v
            if gap <= speed ** 2 / (2 * wing.transition_decel) or gap < 1.0:
                break
            self._advance(self.l1_accel(a, point), self._climb(a[2]))
        self.bank = 0.0
        if self.windy:  # the braking holds its position over the ground: from its ground speed, drift-free
            gx, gy, _ = self.ground_velocity()
            self.psi, self.v = math.atan2(gy, gx), math.hypot(gx, gy)
        while self.v > 1e-9:
            gap = math.hypot(point[0] - self.x, point[1] - self.y)
            decel = min(self.v ** 2 / (2 * gap) if gap > 0.5 else math.inf, 4 * wing.transition_decel)
            if gap > 0.5:
                self.psi = math.atan2(point[1] - self.y, point[0] - self.x)
            self._straight(max(self.v - decel * self.dt, 0.0))
        if self.z > wing.hover_land_alt:
            self.vertical(wing.hover_land_alt, wing.hover_descent)
        self.vertical(0.0, wing.hover_land_speed)
        self.wait(wing.disarm_delay)


def fly_wing(items: Sequence[MissionItem], wing: Wing, *, speed: float, home=(0.0, 0.0), heading: float = 0.0,
             uav: str = "", sample_dt: float = SAMPLE_DT, start=None, dt: float = DT,
             wind=(0.0, 0.0)) -> Flight:
    """Fly ``items`` (local metres, altitudes above home) with the fixed-wing model.

    Parameters
    ----------
    items
        the mission: take-off (NAV_TAKEOFF or NAV_VTOL_TAKEOFF), waypoints, speed changes, landing.
    wing
        the aircraft's parameters.
    speed
        the airspeed flown until the first DO_CHANGE_SPEED, m/s.
    home
        take-off point, local m.
    heading
        the heading the aircraft stands at (and takes off along), radians counter-clockwise from east.
    start
        ``(x, y, z, heading rad, speed m/s)`` to start in flight instead (how a pass is timed on its own):
        the items then begin with the leg from there.
    sample_dt
        spacing of the track samples, s.
    wind
        the steady wind, (east, north) m/s: where the air moves. The track's speeds are ground speeds.
    """
    craft = _Aircraft(wing, home, heading, speed, dt, wind)
    hovering, airborne, landed = False, False, False
    if start is not None:
        craft.x, craft.y, craft.z, craft.psi, craft.v = (float(v) for v in start)
        airborne = True
    here = craft.at
    craft.record()
    after_of = [None] * len(items)  # the position of the waypoint or landing flown after each item
    following = None
    for k in range(len(items) - 1, -1, -1):
        after_of[k] = following
        if items[k].is_nav:
            following = (items[k].x, items[k].y) if items[k].command in _TURN_TARGETS else None
    times = np.full(len(items), math.nan)
    land_start = next((k for k, item in enumerate(items) if item.command == Command.DO_LAND_START), None)
    index = 0
    visited_rtl = False
    while index < len(items):
        item = items[index]
        command = item.command
        craft.state = WING_STATE_OF_KIND.get(item.kind, "transit")
        craft.region = (item.region or "") if craft.state in ("scanning", "turning") else ""
        if command == Command.DO_CHANGE_SPEED:
            if item.params[1] > 0:
                craft.commanded = wing.speed(float(item.params[1]))
        elif command == Command.NAV_TAKEOFF:
            craft.state = "takeoff"
            if not airborne:
                craft.runway_takeoff(item.z)
                airborne = True
            here = craft.at
        elif command == Command.NAV_VTOL_TAKEOFF:
            craft.state = "takeoff"
            if not airborne:
                craft.wait(wing.takeoff_delay)
                craft.vertical(item.z, wing.hover_climb)
                airborne, hovering = True, True
            here = craft.at
        elif command == Command.NAV_WAYPOINT:
            target = (item.x, item.y, item.z if item.z != 0 else craft.z)
            if not airborne:
                craft.runway_takeoff(target[2])
                airborne = True
                here = craft.at
            if hovering:
                craft.transition(target)
                hovering = False
                here = craft.at
            craft.leg(here, target, after_of[index])
            here = target
        elif command in (Command.NAV_LAND, Command.NAV_VTOL_LAND):
            craft.state = "landing"
            if airborne:
                if hovering:
                    craft.transition((item.x, item.y))
                    hovering = False
                if command == Command.NAV_LAND:
                    craft.runway_landing(here, (item.x, item.y))
                else:
                    craft.vtol_landing(here, (item.x, item.y))
                landed = True
            times[index] = craft.t
            break
        elif command == Command.NAV_RETURN_TO_LAUNCH:
            craft.state = "returning"
            if airborne and land_start is not None and not visited_rtl:
                times[index] = craft.t
                visited_rtl = True
                index = land_start
                continue
            if airborne:
                target = (float(home[0]), float(home[1]), craft.z)
                craft.leg(here, target, None)
            times[index] = craft.t
            break
        times[index] = craft.t
        index += 1
    return _flight(items, craft, times, landed, uav, sample_dt)


def _flight(items, craft: _Aircraft, times: np.ndarray, landed: bool, uav: str, sample_dt: float) -> Flight:
    t, x, y, z, speed, state, region = (np.array(v) for v in zip(*craft.samples))
    t, x, y, z, speed = (v.astype(float) for v in (t, x, y, z, speed))
    bucket = np.floor(t / max(sample_dt, craft.dt) + 1e-9)
    changed = np.ones(len(t), bool)
    changed[1:] = (bucket[1:] != bucket[:-1]) | (state[1:] != state[:-1]) | (region[1:] != region[:-1])
    changed[:-1] |= (state[:-1] != state[1:]) | (region[:-1] != region[1:])
    changed[-1] = True
    keep = np.flatnonzero(changed)
    track = Track(t=t[keep], x=x[keep], y=y[keep], z=z[keep], speed=speed[keep], state=state[keep].astype(str),
                  region=region[keep].astype(str))
    return Flight(uav=uav, item_times=times, takeoff_s=takeoff_time(items, times), finish_s=finish_time(items, times),
                  landed_s=float(craft.t) if landed else math.nan,
                  distance_m=float(np.hypot(np.diff(x), np.diff(y)).sum()), regions=visits_of(items, times),
                  track=track)
