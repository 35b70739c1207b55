"""Dubins paths: the shortest paths of bounded curvature between two oriented points in the plane.

A fixed-wing UAV that turns with a radius of at least ``r`` flies from one pose to the next along a Dubins path:
a turn, a straight or an opposite turn, then a turn (the words of :data:`WORDS`; Dubins 1957). The segment lengths
are the closed form of Shkel & Lumelsky (2001), "Classification of the Dubins set" (LaValle, *Planning
Algorithms*, 15.3.1), solved on the normalised problem: start at the origin, end on the x axis at
``d = distance / r``, headings ``alpha`` and ``beta`` measured from that axis.

Poses are ``(x, y, heading)``: local metres east and north, heading in radians counter-clockwise from east (as
``atan2(dy, dx)``). ``L`` turns counter-clockwise, ``R`` clockwise, ``S`` is straight. Any real heading is
accepted; output headings are wrapped to (-pi, pi].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

WORDS = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")
_TURN = {"L": 1.0, "S": 0.0, "R": -1.0}
#: ``[6, 3]`` the turn of each segment of each word (1 left, 0 straight, -1 right)
_WORD_TURNS = np.array([[_TURN[c] for c in word] for word in WORDS])
_TWO_PI = 2.0 * math.pi
#: normalised slack: an arc this close to a full turn is none; circles this close are coincident or tangent
_EPS = 1e-12
#: relative slack within which the earlier of two words in WORDS order is the shortest
_TIE = 1e-12
#: pose pairs per block in path_lengths (bounds its temporary memory to about 100 MB)
_BLOCK = 1 << 18


@dataclass(frozen=True)
class DubinsPath:
    """One Dubins path: three segments flown from ``start`` with turns of ``radius``.

    Parameters
    ----------
    start
        ``(x, y, heading)``: m, m, rad.
    word
        one of :data:`WORDS`: the turn direction (``L``, ``R``) or straight (``S``) of each segment.
    segments
        length of each of the three segments, m (>= 0).
    radius
        turn radius, m (> 0).
    """

    start: tuple[float, float, float]
    word: str
    segments: tuple[float, float, float]
    radius: float

    def __post_init__(self):
        if self.word not in WORDS:
            raise ValueError(f"word must be one of {WORDS}, not {self.word!r}")
        if len(self.segments) != 3 or not all(math.isfinite(s) and s >= 0 for s in self.segments):
            raise ValueError(f"segments must be three finite lengths >= 0, not {self.segments}")
        _check_radius(self.radius)

    @property
    def length(self) -> float:
        """Total length, m."""
        return float(sum(self.segments))

    def pose_at(self, distance) -> np.ndarray:
        """Poses ``[..., 3]`` (x m, y m, heading rad) at ``distance`` m along the path (array-like ``[...]``,
        clipped to ``[0, length]``)."""
        bounds = np.cumsum((0.0, *self.segments))
        s = np.clip(np.asarray(distance, dtype=float), 0.0, bounds[-1])
        index = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, 2)
        curvature = np.array([_TURN[c] for c in self.word]) / self.radius
        knots = [np.asarray(self.start, dtype=float)]
        for k in range(2):
            knots.append(_advance(knots[-1], curvature[k], self.segments[k]))
        pose = _advance(np.stack(knots)[index], curvature[index], s - bounds[index])
        pose[..., 2] = _wrap(pose[..., 2])
        return pose

    def end(self) -> np.ndarray:
        """The end pose ``[3]`` (x m, y m, heading rad)."""
        return self.pose_at(self.length)

    def sample(self, step: float) -> np.ndarray:
        """Poses ``[k, 3]`` (x m, y m, heading rad) evenly spaced at most ``step`` m apart along the path, from
        the start to the end pose (``k >= 2``)."""
        if not step > 0:
            raise ValueError(f"step must be > 0, not {step}")
        count = max(1, math.ceil(self.length / step))
        return self.pose_at(np.linspace(0.0, self.length, count + 1))


def shortest_path(start, end, radius: float) -> DubinsPath:
    """The shortest Dubins path from pose ``start`` to pose ``end`` (each ``(x m, y m, heading rad)``) with turns
    of ``radius`` m (> 0, else ValueError); of words equally short the first in :data:`WORDS` order."""
    radius = _check_radius(radius)
    start, end = _poses(start, 1), _poses(end, 1)
    segments = _segments(start, end, radius)
    lengths = segments.sum(axis=-1)
    best = int(np.argmax(lengths <= lengths.min() * (1.0 + _TIE)))
    origin = (float(start[0]), float(start[1]), float(_wrap(start[2])))
    return DubinsPath(origin, WORDS[best], tuple(float(s) for s in segments[best]), radius)


def path_lengths(starts, ends, radius: float) -> np.ndarray:
    """Shortest Dubins path lengths ``[A, B]``, m, from every pose of ``starts`` ``[A, 3]`` to every pose of
    ``ends`` ``[B, 3]`` (x m, y m, heading rad) with turns of ``radius`` m (> 0, else ValueError)."""
    radius = _check_radius(radius)
    starts, ends = _poses(starts, 2), _poses(ends, 2)
    out = np.empty((len(starts), len(ends)))
    rows = max(1, _BLOCK // max(1, len(ends)))
    for i in range(0, len(starts), rows):
        out[i : i + rows] = _segments(starts[i : i + rows, None], ends[None], radius).sum(axis=-1).min(axis=-1)
    return out


def pair_lengths(starts, ends, radius: float) -> np.ndarray:
    """Shortest Dubins path lengths ``[...]``, m, from each pose of ``starts`` to the matching pose of ``ends``
    (``[..., 3]``, broadcast against each other)."""
    radius = _check_radius(radius)
    starts, ends = np.broadcast_arrays(np.asarray(starts, float), np.asarray(ends, float))
    if starts.shape[-1:] != (3,):
        raise ValueError(f"expected poses of shape [..., 3], not {list(starts.shape)}")
    return _segments(starts, ends, radius).sum(axis=-1).min(axis=-1)


def pair_times(starts, ends, radius: float, speed: float, wind) -> np.ndarray:
    """Seconds ``[...]`` to fly the shortest Dubins path (the one :func:`pair_lengths` measures) from each pose of
    ``starts`` to the matching pose of ``ends`` (``[..., 3]``, broadcast) at the airspeed ``speed`` m/s in the
    steady ``wind`` (east, north) m/s, the path held over the ground: the integral of ``ds / g(track)``, with
    ``g = sqrt(V^2 - w_perp^2) + w_par`` the ground speed along the track of an aircraft crabbing into the
    wind. In closed form: ``1 / g(a) = (sqrt(V^2 - w^2 sin^2 a) - w cos a) / (V^2 - w^2)``, ``a`` the track from
    the wind's downwind direction, whose integral over an arc is an incomplete elliptic integral of the second
    kind. Calm air gives the lengths over ``speed``; a wind as fast as the airspeed, inf."""
    radius, speed = _check_radius(radius), float(speed)
    starts, ends = np.broadcast_arrays(np.asarray(starts, float), np.asarray(ends, float))
    if starts.shape[-1:] != (3,):
        raise ValueError(f"expected poses of shape [..., 3], not {list(starts.shape)}")
    east, north = (float(v) for v in wind)
    w = math.hypot(east, north)
    segments = _segments(starts, ends, radius)
    if w == 0.0:
        return segments.sum(axis=-1).min(axis=-1) / speed
    if w >= speed:
        return np.full(starts.shape[:-1], np.inf)
    best = np.argmin(segments.sum(axis=-1), axis=-1)
    flown = np.take_along_axis(segments, best[..., None, None], axis=-2)[..., 0, :]     # [..., 3] m
    turns = _WORD_TURNS[best]                                                           # [..., 3]
    m, slack = (w / speed) ** 2, speed * speed - w * w

    def across(a):  # the integral of (V^2 - w^2) / g over the track angle, from 0 to a
        return speed * special.ellipeinc(a, m) - w * np.sin(a)

    a = starts[..., 2] - math.atan2(north, east)
    seconds = np.zeros(best.shape)
    at_a = np.array(across(a))  # each segment's start is the last one's end: its integral is computed once
    for k in range(3):
        turn, length = turns[..., k], flown[..., k]
        b = a + turn * length / radius
        turning = np.asarray(turn != 0.0)
        at_b = at_a.copy()  # a straight segment ends at the angle it starts at (b == a)
        at_b[turning] = across(np.asarray(b)[turning])
        arc = radius * turn * (at_b - at_a)
        straight = length * (np.sqrt(speed * speed - w * w * np.sin(a) ** 2) - w * np.cos(a))
        seconds += np.where(turning, arc, straight)
        a, at_a = b, at_b
    return seconds / slack


def _segments(start: np.ndarray, end: np.ndarray, radius: float) -> np.ndarray:
    """Segment lengths ``[..., 6, 3]``, m, of every word of WORDS from poses ``start`` to ``end`` (broadcast
    ``[..., 3]``); inf where a word has no path."""
    dx, dy = end[..., 0] - start[..., 0], end[..., 1] - start[..., 1]
    theta = np.arctan2(dy, dx)
    alpha, beta = np.mod(start[..., 2] - theta, _TWO_PI), np.mod(end[..., 2] - theta, _TWO_PI)
    d = np.hypot(dx, dy) / radius
    lsl, lsr, lrl = _left_words(alpha, beta, d)
    rsr, rsl, rlr = _left_words(-alpha, -beta, d)
    return radius * np.stack([lsl, rsr, lsr, rsl, rlr, lrl], axis=-2)


def _left_words(alpha: np.ndarray, beta: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised ``(t, p, q)`` ``[..., 3]`` of LSL, LSR and LRL (inf where infeasible); the mirror image in the
    x axis, ``(-alpha, -beta)``, gives RSR, RSL and RLR."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    u, v = d + sa - sb, cb - ca
    gap = np.hypot(u, v)
    toward = np.arctan2(v, u)
    phi = np.where(gap < _EPS, alpha, toward)
    lsl = np.stack([_mod2pi(phi - alpha), gap, _mod2pi(beta - phi)], axis=-1)

    w, z = d + sa + sb, -ca - cb
    p_sq = w * w + z * z - 4.0
    p = np.sqrt(np.maximum(p_sq, 0.0))
    phi = np.arctan2(z, w) - np.arctan2(-2.0, p)
    lsr = np.stack([_mod2pi(phi - alpha), p, _mod2pi(phi - beta)], axis=-1)
    lsr = np.where((p_sq >= -_EPS)[..., None], lsr, np.inf)

    middle = _mod2pi(_TWO_PI - np.arccos(np.clip(1.0 - gap * gap / 8.0, -1.0, 1.0)))
    t = _mod2pi(toward - alpha + middle / 2.0)
    lrl = np.stack([t, middle, _mod2pi(beta - alpha - t + middle)], axis=-1)
    lrl = np.where((gap <= 4.0 + _EPS)[..., None], lrl, np.inf)
    return lsl, lsr, lrl


def _advance(pose: np.ndarray, curvature, distance) -> np.ndarray:
    """Poses ``[..., 3]`` after ``distance`` m (``[...]``) from poses ``[..., 3]`` at ``curvature`` 1/m
    (``[...]``, > 0 turning left); headings not wrapped."""
    half = 0.5 * np.asarray(curvature) * distance
    chord = distance * np.sinc(half / math.pi)
    heading = pose[..., 2] + half
    return np.stack([pose[..., 0] + chord * np.cos(heading), pose[..., 1] + chord * np.sin(heading),
                     pose[..., 2] + 2.0 * half], axis=-1)


def _mod2pi(angle: np.ndarray) -> np.ndarray:
    """``angle`` rad in [0, 2 pi), an angle within _EPS below a full turn being 0."""
    angle = np.mod(angle, _TWO_PI)
    return np.where(angle >= _TWO_PI - _EPS, 0.0, angle)


def _wrap(heading):
    """``heading`` rad wrapped to (-pi, pi]."""
    wrapped = math.pi - np.mod(math.pi - np.asarray(heading, dtype=float), _TWO_PI)
    return np.where(wrapped <= -math.pi, wrapped + _TWO_PI, wrapped)


def _poses(poses, ndim: int) -> np.ndarray:
    """``poses`` as a float array of ``ndim`` dimensions with 3 columns, else ValueError."""
    array = np.asarray(poses, dtype=float)
    if array.ndim != ndim or array.shape[-1] != 3:
        raise ValueError(f"expected poses of shape {'[3]' if ndim == 1 else '[n, 3]'}, not {list(array.shape)}")
    return array


def _check_radius(radius: float) -> float:
    """``radius`` as a float if finite and > 0, else ValueError."""
    radius = float(radius)
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be finite and > 0, m, not {radius}")
    return radius
