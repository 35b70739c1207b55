"""Airframe parameters of the kinematic multirotor model, with defaults modelled on ArduPilot Copter.

Every default is either an ArduCopter parameter's default value (named in the field's comment) or was fitted
to the software-in-the-loop flights in ``tests/data/calibration`` (marked "fitted"); see README "Simulation".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class Airframe:
    """How one multirotor accelerates, climbs, turns, returns and lands.

    Parameters
    ----------
    accel
        horizontal acceleration limit, m/s^2 (WPNAV_ACCEL 250 cm/s^2).
    jerk
        horizontal jerk limit, m/s^3 (WPNAV_JERK 1 m/s^3); ``inf`` gives plain trapezoid speed profiles.
    climb_rate
        vertical speed when climbing, m/s (WPNAV_SPEED_UP 250 cm/s).
    descent_rate
        vertical speed when descending above ``land_alt_low``, m/s (WPNAV_SPEED_DN 150 cm/s).
    vertical_accel
        vertical acceleration limit, m/s^2 (WPNAV_ACCEL_Z 100 cm/s^2).
    vertical_jerk
        vertical jerk limit, m/s^3 (PSC_JERK_Z 5 m/s^3).
    corner_blend
        how long before a waypoint the next leg starts, s: the autopilot rounds a corner by flying the end of
        one leg and the start of the next at once (ArduCopter's S-curve "fast waypoints"); 0 gives
        stop-and-turn. Fitted: 3.75 s (1.5 x the jerk time ``accel / jerk``).
    speed_change_lag
        at a rounded corner, how long after the next leg starts a DO_CHANGE_SPEED given at the corner begins
        to act, s: ArduCopter plans the next leg with the speed in force before it and runs the command only
        once the waypoint is complete. Fitted: 5.5 s.
    takeoff_delay
        time from the take-off command to the start of the climb (arming, spool-up), s. Fitted: 3.3 s.
    rtl_speed
        horizontal speed of the return to launch, m/s (RTL_SPEED 0 = WPNAV_SPEED 1000 cm/s); capped at the
        UAV's ``max_speed``.
    rtl_alt
        minimum altitude of the return to launch, m (RTL_ALT 1500 cm); a lower UAV climbs to it first.
    rtl_loiter
        hover over home before descending, s (RTL_LOIT_TIME 5000 ms).
    land_alt_low
        altitude below which the descent slows to ``land_speed``, m (LAND_ALT_LOW 1000 cm).
    land_speed
        final descent speed, m/s (LAND_SPEED 50 cm/s).
    disarm_delay
        time from touch-down to disarmed (landing detector, spool-down), s. Fitted: 3.5 s.
    wind
        constant wind (east, north), m/s; a leg's ground speed is capped so the airspeed stays within the
        UAV's ``max_speed`` (0, 0 by default).
    """

    accel: float = 2.5
    jerk: float = 1.0
    climb_rate: float = 2.5
    descent_rate: float = 1.5
    vertical_accel: float = 1.0
    vertical_jerk: float = 5.0
    corner_blend: float = 3.75
    speed_change_lag: float = 5.5
    takeoff_delay: float = 3.3
    rtl_speed: float = 10.0
    rtl_alt: float = 15.0
    rtl_loiter: float = 5.0
    land_alt_low: float = 10.0
    land_speed: float = 0.5
    disarm_delay: float = 3.5
    wind: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        for name in POSITIVE:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and not math.isnan(value)):
                raise ValueError(f"{name} must be > 0, got {value!r}")
        for name in NON_NEGATIVE:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not all(math.isfinite(v) for v in self.jerk_times()):
            raise ValueError("accel, vertical_accel must be finite")
        wind = tuple(float(v) for v in self.wind)
        if len(wind) != 2 or not all(math.isfinite(v) for v in wind):
            raise ValueError(f"wind must be [east, north] m/s, got {self.wind!r}")
        object.__setattr__(self, "wind", wind)

    def jerk_times(self) -> tuple[float, float]:
        """Horizontal and vertical jerk times ``accel / jerk``, s (0 for an unlimited jerk)."""
        return self.accel / self.jerk, self.vertical_accel / self.vertical_jerk


POSITIVE = ("accel", "jerk", "climb_rate", "descent_rate", "vertical_accel", "vertical_jerk", "rtl_speed",
            "land_speed")
NON_NEGATIVE = ("corner_blend", "speed_change_lag", "takeoff_delay", "rtl_alt", "rtl_loiter", "land_alt_low",
                "disarm_delay")
AIRFRAME_FIELDS = tuple(f.name for f in fields(Airframe))
