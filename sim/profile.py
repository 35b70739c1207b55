"""Analytic speed profiles of straight legs, evaluated for many legs and times at once.

A leg's speed is first a piecewise-linear function of time (a trapezoid: accelerate at ``a``, cruise, brake at
``a`` to a stop after exactly the leg's length; optionally a change from a first speed limit to a second one
part-way), then smoothed by a moving average of width ``tj = a / jerk``. Smoothing a trapezoid gives the
jerk-limited S-curve (acceleration ``<= a``, speed ``<= v``, jerk ``a / tj``, exact when the leg reaches its
acceleration limit and cruises; jerk up to ``2 a / tj`` where acceleration turns straight into braking, on
short legs and at speed changes) and lengthens the leg by ``tj``; ``tj = 0`` keeps the plain trapezoid.
Everything is closed form (piecewise polynomials) on numpy arrays; nothing steps through time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: breakpoints per leg: start, up to four changes of slope, stop
BREAKPOINTS = 6


def trapezoid(length, speed, accel):
    """Trapezoid timing of rest-to-rest legs.

    Parameters
    ----------
    length, speed, accel
        leg length m (>= 0), speed limit m/s (> 0) and acceleration limit m/s^2 (> 0), broadcastable arrays.

    Returns
    -------
    peak, ramp, cruise
        peak speed m/s, duration of each of the accelerate and brake phases s, duration at peak speed s.
    """
    length, speed, accel = np.broadcast_arrays(*(np.asarray(v, float) for v in (length, speed, accel)))
    peak = np.minimum(speed, np.sqrt(length * accel))
    ramp = peak / accel
    cruise = np.maximum(length / np.where(peak > 0, peak, 1.0) - ramp, 0.0)
    return peak, ramp, cruise


@dataclass(frozen=True)
class Profiles:
    """Speed profiles of ``K`` legs.

    Attributes
    ----------
    times, speeds
        ``[K, BREAKPOINTS]`` breakpoints of the unsmoothed speed, s since the leg's start and m/s; the first
        is ``(0, 0)``, the last ``(end, 0)``, repeated as padding.
    jerk_time
        ``[K]`` smoothing width ``tj``, s.
    """

    times: np.ndarray
    speeds: np.ndarray
    jerk_time: np.ndarray

    def __post_init__(self):
        span = np.diff(self.times, axis=1)
        rise = np.diff(self.speeds, axis=1)
        slope = np.divide(rise, span, out=np.zeros_like(rise), where=span > 0)
        position = np.concatenate([np.zeros((len(span), 1)), np.cumsum((self.speeds[:, :-1] + self.speeds[:, 1:])
                                                                        / 2 * span, axis=1)], axis=1)
        step = position[:, :-1] * span + (2 * self.speeds[:, :-1] + self.speeds[:, 1:]) * span ** 2 / 6
        integral = np.concatenate([np.zeros((len(span), 1)), np.cumsum(step, axis=1)], axis=1)
        for name, value in (("_slope", slope), ("_position", position), ("_integral", integral)):
            object.__setattr__(self, name, value)

    @property
    def length(self) -> np.ndarray:
        """``[K]`` leg lengths, m."""
        return self._position[:, -1]

    @property
    def duration(self) -> np.ndarray:
        """``[K]`` leg durations including the jerk smoothing, s."""
        return self.times[:, -1] + self.jerk_time

    def _raw(self, leg: np.ndarray, t: np.ndarray):
        """Unsmoothed (distance, integral of distance, speed) of legs ``leg`` at local times ``t``."""
        times = self.times[leg]
        end = times[:, -1]
        u = np.clip(t, 0.0, end)
        i = np.clip((times <= u[:, None]).sum(axis=1) - 1, 0, BREAKPOINTS - 2)
        flat, flat_slope = leg * BREAKPOINTS + i, leg * (BREAKPOINTS - 1) + i
        du = u - self.times.ravel()[flat]
        v0, x0 = self.speeds.ravel()[flat], self._position.ravel()[flat]
        slope = self._slope.ravel()[flat_slope]
        x = x0 + v0 * du + slope * du ** 2 / 2
        y = self._integral.ravel()[flat] + x0 * du + v0 * du ** 2 / 2 + slope * du ** 3 / 6
        y = y + self.length[leg] * np.maximum(t - end, 0.0)
        v = np.where((t < 0) | (t > end), 0.0, v0 + slope * du)
        return np.where(t < 0, 0.0, x), np.where(t < 0, 0.0, y), v

    def state(self, leg, t) -> tuple[np.ndarray, np.ndarray]:
        """(distance m, speed m/s) along legs ``leg`` at local times ``t`` (s since each leg's start)."""
        leg, t = np.broadcast_arrays(np.asarray(leg, int), np.asarray(t, float))
        leg, t = leg.ravel(), t.ravel()
        tj = self.jerk_time[leg]
        smooth = tj > 0
        width = np.where(smooth, tj, 1.0)
        x, y, v = self._raw(leg, t)
        x_before, y_before, _ = self._raw(leg, t - width)
        position = np.clip(np.where(smooth, (y - y_before) / width, x), 0.0, self.length[leg])
        return position, np.where(smooth, (x - x_before) / width, v)


def leg_profiles(length, speed, accel, jerk_time, *, first_speed=None, switch=None, wait=None) -> Profiles:
    """Profiles of legs flown from rest to rest.

    Parameters
    ----------
    length, speed, accel, jerk_time
        ``[K]`` length m, speed limit m/s, acceleration m/s^2 and jerk time s.
    first_speed, switch
        ``[K]`` optional: the speed limit in force at the start (m/s) and when ``speed`` replaces it (s since
        the start, unsmoothed); NaN where there is no such change. A leg too short to finish the change before
        braking is flown at ``speed`` throughout.
    wait
        ``[K]`` optional: duration s of legs that hold still (NaN for moving legs).
    """
    length, speed, accel, jerk_time = (np.asarray(v, float).copy() for v in (length, speed, accel, jerk_time))
    k = len(length)
    nan = np.full(k, np.nan)
    first = nan if first_speed is None else np.asarray(first_speed, float)
    switch = nan if switch is None else np.asarray(switch, float)
    wait = nan if wait is None else np.asarray(wait, float)
    is_wait = np.isfinite(wait)
    length[is_wait], jerk_time[is_wait] = 0.0, 0.0

    peak, ramp, cruise = trapezoid(length, speed, accel)
    end = 2 * ramp + cruise
    times = np.stack([np.zeros(k), ramp, ramp + cruise, end, end, end], axis=1)
    speeds = np.stack([np.zeros(k), peak, peak, np.zeros(k), np.zeros(k), np.zeros(k)], axis=1)

    changed = np.isfinite(first) & np.isfinite(switch) & ~is_wait & (first != speed)
    if changed.any():
        t_c, v_c = _changed(length[changed], first[changed], speed[changed], accel[changed], switch[changed])
        ok = np.all(np.isfinite(t_c), axis=1)
        rows = np.flatnonzero(changed)[ok]
        times[rows], speeds[rows] = t_c[ok], v_c[ok]
    times[is_wait] = 0.0
    times[is_wait, 1:] = wait[is_wait, None]
    speeds[is_wait] = 0.0
    return Profiles(times=times, speeds=speeds, jerk_time=jerk_time)


def leg_durations(length, speed, accel, jerk_time, *, first_speed=None, switch=None) -> np.ndarray:
    """``[K]`` durations s of moving legs, exactly ``leg_profiles(...).duration`` without building the
    profiles (for costing many legs at once); arguments as :func:`leg_profiles`."""
    length, speed, accel, jerk_time = np.broadcast_arrays(*(np.asarray(v, float) for v in (length, speed, accel,
                                                                                            jerk_time)))
    peak, ramp, cruise = trapezoid(length, speed, accel)
    end = 2 * ramp + cruise
    if first_speed is not None and switch is not None:
        first, switch = np.broadcast_arrays(np.asarray(first_speed, float), np.asarray(switch, float))
        first, switch = np.broadcast_to(first, length.shape), np.broadcast_to(switch, length.shape)
        changed = np.isfinite(first) & np.isfinite(switch) & (first != speed)
        if changed.any():  # every leg's change timed at once (a cost matrix's transits all change), no gathering
            reach, _, settle, cruise, stop = _change_phases(length, first, speed, accel, switch)
            stop = _changed_stop(reach, settle, cruise, stop)
            end = np.where(changed & ~np.isnan(stop), stop, end)
    return end + jerk_time


def cruising_legs(speed, accel, jerk_time, *, first_speed=None, switch=None):
    """Legs long enough to cruise, in closed form: ``(shortest, offset)`` ``[K]`` such that a leg of length
    ``L >= shortest`` m lasts ``L / speed + offset`` s as :func:`leg_durations` times it (up to rounding): it reaches
    ``speed`` (after the change from ``first_speed`` at ``switch``, where there is one) and holds it before braking.
    Arguments as :func:`leg_durations`, without the length."""
    speed, accel, jerk_time = np.broadcast_arrays(*(np.asarray(v, float) for v in (speed, accel, jerk_time)))
    shortest, offset = speed ** 2 / accel, speed / accel + jerk_time  # rest to rest: 2 ramps of v / a, cruise between
    if first_speed is None or switch is None:
        return shortest, offset
    first, switch = (np.broadcast_to(np.asarray(v, float), speed.shape) for v in (first_speed, switch))
    changed = np.isfinite(first) & np.isfinite(switch) & (first != speed)
    zero = np.zeros(speed.shape)
    reach, _, settle, cruise, stop = _change_phases(zero, first, speed, accel, switch)
    # at length 0 the cruise is -(the distance the change and the braking take) / speed: the shortest leg that cruises
    ok = changed & np.isfinite(reach) & np.isfinite(settle) & np.isfinite(stop)
    return np.where(ok, -cruise * speed, shortest), np.where(ok, stop + jerk_time, offset)


def _change_phases(length, first, second, accel, switch):
    """The phases of legs that start under limit ``first`` and switch to ``second`` at time ``switch``
    (:func:`_changed`): the first acceleration's end, the speed at the switch, the second limit reached, the
    cruise's duration (negative where the leg is too short for that), the stop."""
    reach = np.minimum(first / accel, switch)            # end of the first acceleration
    v_switch = accel * reach
    settle = switch + np.abs(second - v_switch) / accel  # the second limit reached
    x_switch = v_switch ** 2 / (2 * accel) + v_switch * (switch - reach)
    x_settle = x_switch + (v_switch + second) / 2 * (settle - switch)
    brake = second ** 2 / (2 * accel)
    cruise = (length - x_settle - brake) / second
    stop = settle + cruise + second / accel
    return reach, v_switch, settle, cruise, stop


def _changed_stop(reach, settle, cruise, stop):
    """The stop times of :func:`_change_phases`, NaN where :func:`_changed` gives a NaN row."""
    finite = np.isfinite(reach) & np.isfinite(settle) & np.isfinite(settle + cruise) & np.isfinite(stop)
    return np.where(finite & ~(cruise < 0), stop, np.nan)


def _changed(length, first, second, accel, switch):
    """Breakpoints of legs that start under limit ``first`` and switch to ``second`` at time ``switch``:
    accelerate towards ``first``, at ``switch`` move at ``accel`` to ``second``, cruise, brake. NaN rows where
    the leg is too short for that."""
    reach, v_switch, settle, cruise, stop = _change_phases(length, first, second, accel, switch)
    t = np.stack([np.zeros_like(length), reach, switch, settle, settle + cruise, stop], axis=1)
    v = np.stack([np.zeros_like(length), v_switch, v_switch, second, second, np.zeros_like(length)], axis=1)
    t[cruise < 0] = np.nan
    return t, v
