"""Parameters of the kinematic fixed-wing and VTOL model, with defaults modelled on ArduPlane and QuadPlane.

Every default is an ArduPlane parameter's default value (named in the field's comment), or fitted to the
ArduPlane software-in-the-loop flights (marked "fitted"); see docs/simulation.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

#: standard gravity, m/s^2
G = 9.80665
#: the kinds of aircraft a UAV may be
AIRFRAMES = ("multirotor", "fixed_wing", "vtol")
#: a sweep line's run-in and run-out, in L1 periods of flight (:meth:`Wing.run_in`)
RUN_IN_PERIODS = 0.6
#: the first line of a pass's run-in, in L1 periods of flight (:meth:`Wing.lead_in`): ArduPlane SITL comes out
#: of a U-turn between lines 9-10 m off the next line after 0.6 periods (150 m at 21 m/s), but out of a transit's
#: last arc 30 m wide (its dense arc waypoints are flown outside); 0.6 periods then left the field's corner at the
#: start of a sortie's first line unseen (98.5 % covered), 0.9 (285 m at 21 m/s) settles it (99.4-99.8 %)
LEAD_IN_PERIODS = 0.9
#: a bank below this, degrees, counts as level: the camera points at the strip under the line
LEVEL_BANK_DEG = 5.0


@dataclass(frozen=True)
class Wing:
    """How one fixed wing (or a VTOL in forward flight) flies, and how a VTOL hovers.

    Parameters
    ----------
    min_speed, max_speed
        the airspeed range, m/s (AIRSPEED_MIN, AIRSPEED_MAX); every commanded speed is clipped to it.
    max_bank
        the bank the plans turn with, degrees: the turn radius at speed ``v`` is ``v^2 / (g tan(max_bank))``.
    turn_radius
        a fixed planning turn radius, m, instead of the one ``max_bank`` gives (None: from the bank).
    roll_limit
        the autopilot's bank limit, degrees (ROLL_LIMIT_DEG 45); above ``max_bank`` so that planned turns
        leave the guidance room to correct.
    roll_tau
        time constant of the bank following its demand, s (RLL2SRV_TCONST 0.5).
    climb_rate, sink_rate
        the fastest climb and sink in forward flight, m/s (TECS_CLMB_MAX 5, TECS_SINK_MAX 5).
    speed_accel
        how fast the airspeed changes, m/s^2. Fitted.
    l1_period, l1_damping
        the L1 guidance's period s and damping (NAVL1_PERIOD 17, NAVL1_DAMPING 0.75).
    wp_radius
        the waypoint radius, m (WP_RADIUS 90): a waypoint at a turn counts as reached up to
        ``min(wp_radius, L1 distance) * min(1, turn / 90 degrees)`` before it.
    takeoff_pitch
        the climb-out pitch of a runway or hand launch take-off, degrees (TKOFF ... param1 of NAV_TAKEOFF).
    takeoff_climb, takeoff_speed
        the runway take-off's climb-out: its vertical speed m/s (None: ``v sin(takeoff_pitch)``, at most
        ``climb_rate``) and the airspeed m/s it speeds up to at ``takeoff_accel`` (None: the commanded one at
        ``speed_accel``). ArduPlane climbs out at full throttle, not at TECS_CLMB_MAX: its SITL plane at 9.6-10.4 m/s,
        speeding up to 27 m/s over the ground in calm air (AIRSPEED_CRUISE 22).
    takeoff_accel
        the ground roll's acceleration to ``min_speed``, m/s^2 (and the climb-out's to ``takeoff_speed``). Fitted.
    glide_slope
        the final approach's slope, degrees: the approach waypoint is this high over its distance from the
        touch-down point.
    landing_decel
        the ground roll's deceleration after touch-down, m/s^2. Fitted.
    hover_climb, hover_descent, hover_land_speed, hover_land_alt
        a VTOL's vertical climb and descent m/s (Q_WP_SPEED_UP 2.5, Q_WP_SPEED_DN 1.5), its last descent
        speed m/s (Q_LAND_SPEED 0.5) and the altitude m it starts below (Q_LAND_FINAL_ALT 6).
    transition_accel, transition_decel
        a VTOL's acceleration from hover to forward flight and its braking back to a hover, m/s^2. Fitted.
    takeoff_delay
        arming to moving, s. Fitted.
    land_disarm_delay
        a runway landing's stop to disarmed, s (ArduPlane's LAND_DISARMDELAY, 20 by default).
    disarm_delay
        a VTOL's touch-down to disarmed, s (QuadPlane SITL: 6.1 to 6.6 s).
    edge_margin
        how far past a region's edges its sweeps reach, m: the outermost lines' swaths and the lines' ends
        (ArduPlane SITL comes out of a turn 1.5 to 10 m off the next line, and settles on it over the first
        100 m: without a margin that strip of the region's edge goes unseen).
    eas2tas
        the true airspeed over the (equivalent) airspeed the autopilot holds: above 1 in thin air, so every
        commanded airspeed is flown that much faster over the ground. 1.03 at 600 m AMSL in the standard
        atmosphere; ArduPlane SITL's atmosphere gives 1.056 at 580 m (its ground speed over its airspeed).
    turn_efficiency
        the heading rate a bank gives, over a coordinated turn's ``g tan(bank) / v``: 1 for a coordinated turn.
        ArduPlane SITL's plane turns at 0.75-0.81 of it (its ATTITUDE yaw rate against its roll), so its turns
        onto a line overshoot further than the bank alone says; 0.7 reproduces the coverage it leaves (the SITL
        test scenarios' value).
    """

    min_speed: float = 12.0
    max_speed: float = 30.0
    max_bank: float = 30.0
    turn_radius: float | None = None
    roll_limit: float = 45.0
    roll_tau: float = 0.5
    climb_rate: float = 5.0
    sink_rate: float = 5.0
    speed_accel: float = 1.0
    l1_period: float = 17.0
    l1_damping: float = 0.75
    wp_radius: float = 90.0
    takeoff_pitch: float = 15.0
    takeoff_climb: float | None = None
    takeoff_speed: float | None = None
    takeoff_accel: float = 2.0
    glide_slope: float = 5.0
    landing_decel: float = 2.0
    hover_climb: float = 2.5
    hover_descent: float = 1.5
    hover_land_speed: float = 0.5
    hover_land_alt: float = 6.0
    transition_accel: float = 1.5
    transition_decel: float = 1.5
    takeoff_delay: float = 2.0
    disarm_delay: float = 6.0
    land_disarm_delay: float = 20.0
    edge_margin: float = 10.0
    eas2tas: float = 1.0
    turn_efficiency: float = 1.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("turn_radius", "takeoff_climb", "takeoff_speed"):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value < 0 or (value == 0 and f.name not in NON_NEGATIVE):
                raise ValueError(f"{f.name} must be a finite number {'>= 0' if f.name in NON_NEGATIVE else '> 0'}, "
                                 f"got {value!r}")
        if self.min_speed > self.max_speed:
            raise ValueError(f"min_speed {self.min_speed:g} exceeds max_speed {self.max_speed:g}")
        if self.takeoff_speed is not None and self.takeoff_speed < self.min_speed:
            raise ValueError(f"takeoff_speed {self.takeoff_speed:g} is below min_speed {self.min_speed:g}")
        if not 0.3 <= self.turn_efficiency <= 1.0:
            raise ValueError(f"turn_efficiency must be in [0.3, 1] (the heading rate over a coordinated turn's), "
                             f"got {self.turn_efficiency!r}")
        if not 0.9 <= self.eas2tas <= 1.5:
            raise ValueError(f"eas2tas must be in [0.9, 1.5] (true over equivalent airspeed), got {self.eas2tas!r}")
        for name in ("max_bank", "roll_limit"):
            if not 0 < getattr(self, name) < 75:
                raise ValueError(f"{name} must be in (0, 75) degrees, got {getattr(self, name)!r}")

    def speed(self, commanded: float) -> float:
        """The true airspeed flown for a commanded one, m/s: clipped to ``[min_speed, max_speed]``, times
        ``eas2tas``."""
        return min(max(float(commanded), self.min_speed), self.max_speed) * self.eas2tas

    def radius(self, speed: float) -> float:
        """The planning turn radius at ``speed`` m/s, m."""
        if self.turn_radius is not None:
            return float(self.turn_radius)
        v = self.speed(speed)
        return v * v / (G * math.tan(math.radians(self.max_bank)))

    def l1_distance(self, speed: float) -> float:
        """The L1 guidance's look-ahead at ground speed ``speed`` m/s, m (ArduPlane's AP_L1_Control)."""
        return max(self.l1_damping * self.l1_period * float(speed) / math.pi, 1.0)

    def run_in(self, speed: float) -> float:
        """How far before a sweep line a turn ends (and after it the next one starts), m: the L1 guidance comes
        out of a turn within a metre of the line, level, after :data:`RUN_IN_PERIODS` of its period (measured
        on this model with U-turns and bulb turns); at least one L1 look-ahead, since a turn may start that
        far before its waypoint."""
        v = self.speed(speed)
        return max(self.l1_distance(v), RUN_IN_PERIODS * self.l1_period * v)

    def lead_in(self, speed: float) -> float:
        """The run-in of a pass's first line, m: :data:`LEAD_IN_PERIODS` of flight, at least :meth:`run_in`
        (the transit before it ends wherever its corners were cut)."""
        return max(self.run_in(speed), LEAD_IN_PERIODS * self.l1_period * self.speed(speed))


NON_NEGATIVE = ("takeoff_delay", "disarm_delay", "land_disarm_delay", "edge_margin")
WING_FIELDS = tuple(f.name for f in fields(Wing))
