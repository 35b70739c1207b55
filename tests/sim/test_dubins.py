"""Dubins paths (``sim.dubins``): end poses, bounded curvature, optimality against a brute force, known cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim import dubins
from sim.dubins import WORDS, DubinsPath, path_lengths, shortest_path

RADII = (1e-3, 30.0, 1e6)


def random_pairs(rng: np.random.Generator, count: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """``count`` start and end poses ``[count, 3]``: positions within 4 radii of the origin for half of them (where
    CCC words win), within 40 radii for the rest; headings anywhere in (-4 pi, 4 pi)."""
    span = np.where(np.arange(count) < count // 2, 4.0, 40.0)[:, None] * radius
    poses = [np.column_stack([rng.uniform(-1, 1, (count, 2)) * span, rng.uniform(-4 * np.pi, 4 * np.pi, count)])
             for _ in range(2)]
    return poses[0], poses[1]


def angle_diff(a, b):
    """``a - b`` rad wrapped to [-pi, pi)."""
    return np.mod(np.asarray(a) - b + np.pi, 2 * np.pi) - np.pi


def feasible_paths(start, end, radius: float) -> list[DubinsPath]:
    """A DubinsPath for each word of WORDS that has a path from ``start`` to ``end``."""
    segments = dubins._segments(np.asarray(start, float), np.asarray(end, float), radius)
    return [DubinsPath(tuple(start), word, tuple(seg), radius)
            for word, seg in zip(WORDS, segments) if np.isfinite(seg).all()]


@pytest.mark.parametrize("radius", RADII)
def test_every_feasible_word_ends_at_the_requested_pose(radius):
    """For 300 random pose pairs (seeded) and every word that has a path, the sampled path's last pose and
    ``end()`` are the requested end: position to 1e-6 m, heading to 1e-9 rad; its first pose is the start
    (heading wrapped); every word is feasible for some pair."""
    rng = np.random.default_rng(1)
    seen = set()
    for start, end in zip(*random_pairs(rng, 300, radius)):
        for path in feasible_paths(start, end, radius):
            seen.add(path.word)
            samples = path.sample(max(path.length, radius) / 7)
            np.testing.assert_array_equal(samples[-1], path.end())
            np.testing.assert_allclose(samples[-1, :2], end[:2], rtol=0, atol=1e-6, err_msg=path.word)
            assert abs(angle_diff(samples[-1, 2], end[2])) <= 1e-9, path.word
            np.testing.assert_allclose(samples[0, :2], start[:2], rtol=0, atol=0)
            assert abs(angle_diff(samples[0, 2], start[2])) <= 1e-12
    assert seen == set(WORDS)


@pytest.mark.parametrize("radius", (5.0, 80.0))
def test_samples_are_at_most_a_step_apart_and_curvature_is_bounded(radius):
    """Along the shortest path and every other feasible word of 100 random pairs, sampled every <= 1.5 m:
    consecutive samples are <= 1.5 m apart, the heading turns by at most (arc length) / radius between them,
    each move goes the way the aircraft points (its direction within (arc length) / radius of the heading at its
    start), and none is shorter than the chord of a full-curvature arc of that length (no stalls or reversals)."""
    rng = np.random.default_rng(2)
    step = 1.5
    for start, end in zip(*random_pairs(rng, 100, radius)):
        for path in feasible_paths(start, end, radius):
            samples = path.sample(step)
            arc = path.length / (len(samples) - 1)
            assert arc <= step
            moves = np.diff(samples[:, :2], axis=0)
            dist = np.hypot(moves[:, 0], moves[:, 1])
            assert np.all(dist <= step + 1e-9)
            turn = np.abs(angle_diff(samples[1:, 2], samples[:-1, 2]))
            assert np.all(turn <= arc / radius * (1 + 1e-9) + 1e-12), path.word
            assert np.all(dist >= 2 * radius * np.sin(arc / (2 * radius)) * (1 - 1e-9))
            direction = np.arctan2(moves[:, 1], moves[:, 0])
            assert np.all(np.abs(angle_diff(direction, samples[:-1, 2])) <= arc / radius + 1e-9)


def _arc_end(center, sign, radius, heading):
    """Position ``[..., 2]`` at ``heading`` on a circle of ``center`` ``[..., 2]`` flown turning ``sign`` (+1 L)."""
    return center + sign * radius * np.stack([np.sin(heading), -np.cos(heading)], axis=-1)


def _center(point, heading, sign, radius):
    """Centre ``[..., 2]`` of the turn of ``sign`` (+1 L) through ``point`` ``[..., 2]`` at ``heading``."""
    return point + sign * radius * np.stack([-np.sin(heading), np.cos(heading)], axis=-1)


def _roots(residual, grid: int = 4096, iterations: int = 60) -> np.ndarray:
    """Every first-arc angle t in [0, 2 pi) where ``residual(t)`` changes sign between grid points, by bisection."""
    t = np.linspace(0.0, 2 * np.pi, grid + 1)
    g = residual(t)
    lo, hi = t[:-1][np.sign(g[:-1]) * np.sign(g[1:]) <= 0], t[1:][np.sign(g[:-1]) * np.sign(g[1:]) <= 0]
    g_lo = residual(lo)
    for _ in range(iterations):
        mid = (lo + hi) / 2
        g_mid = residual(mid)
        left = np.sign(g_mid) == np.sign(g_lo)
        lo, hi, g_lo = np.where(left, mid, lo), np.where(left, hi, mid), np.where(left, g_mid, g_lo)
    return (lo + hi) / 2


def brute_force_length(start, end, radius: float) -> float:
    """The shortest of every CSC and CCC path from ``start`` to ``end``, found without the closed form.

    For each first and last turn direction, the first arc's angle ``t`` is sampled on a 4096-point grid over a
    full turn; for each ``t`` the rest is geometry: for CSC the straight leaves along the heading reached, so it
    reaches the end's turning circle only where that circle's centre lies ``radius`` to the correct side of the
    line (a residual in ``t``); for CCC the middle circle (opposite turn, tangent to the first at the pose
    reached) must touch the end's circle, centres ``2 radius`` apart. Every sign change of the residual on the
    grid is refined by bisection; the straight (ahead only), the middle and last arcs follow, and the shortest
    total over all roots and words is returned. It finds every CSC/CCC path, including non-optimal ones (CCC
    with a middle arc under pi, CSC with extra loops), so the closed form must equal its minimum.
    """
    x0, h0 = np.asarray(start[:2], float), float(start[2])
    xe, he = np.asarray(end[:2], float), float(end[2])
    best = math.inf
    for first in (1.0, -1.0):
        c0 = _center(x0, h0, first, radius)
        for last in (1.0, -1.0):
            ce = _center(xe, he, last, radius)

            def csc(t, first=first, c0=c0, ce=ce, last=last):
                h1 = h0 + first * t
                rel = ce - _arc_end(c0, first, radius, h1)
                return np.cos(h1) * rel[..., 1] - np.sin(h1) * rel[..., 0] - last * radius

            for t in _roots(csc):
                h1 = h0 + first * t
                rel = ce - _arc_end(c0, first, radius, h1)
                straight = np.cos(h1) * rel[0] + np.sin(h1) * rel[1]
                if straight >= -1e-9 * radius:
                    q = np.mod(last * (he - h1), 2 * np.pi)
                    best = min(best, radius * t + max(straight, 0.0) + radius * q)
            if last != first:
                continue
            middle_sign = -first

            def ccc(t, first=first, c0=c0, ce=ce, middle_sign=middle_sign):
                h1 = h0 + first * t
                cm = _center(_arc_end(c0, first, radius, h1), h1, middle_sign, radius)
                return np.hypot(*(cm - ce).T) - 2 * radius

            for t in _roots(ccc):
                h1 = h0 + first * t
                cm = _center(_arc_end(c0, first, radius, h1), h1, middle_sign, radius)
                touch = (cm + ce) / 2 - cm
                h2 = math.atan2(middle_sign * touch[0], -middle_sign * touch[1])
                p = np.mod(middle_sign * (h2 - h1), 2 * np.pi)
                q = np.mod(last * (he - h2), 2 * np.pi)
                best = min(best, radius * (t + p + q))
    return best


def test_shortest_path_is_no_longer_than_a_brute_force_search():
    """For 120 random pairs (seeded, radius 20 m) the closed-form shortest length is <= the brute-force minimum
    over all CSC and CCC paths (:func:`brute_force_length`: dense first-arc angles, the rest by geometry, roots
    refined by bisection) + 1e-9 relative, and within 1e-7 relative of it; the winners include every word."""
    rng = np.random.default_rng(3)
    radius = 20.0
    winners = set()
    for start, end in zip(*random_pairs(rng, 120, radius)):
        path = shortest_path(start, end, radius)
        brute = brute_force_length(start, end, radius)
        assert path.length <= brute * (1 + 1e-9) + 1e-9, (start, end, path.word)
        assert path.length >= brute * (1 - 1e-7) - 1e-9, (start, end, path.word)
        winners.add(path.word)
    assert winners == set(WORDS)


@pytest.mark.parametrize("radius", RADII)
def test_known_cases(radius):
    """Closed values: straight ahead is the distance (LSL, one straight); a U-turn onto the parallel line 2 r to
    the left (right) is pi r, LSL (RSR) with no straight; reversing in place needs CCC, 7 pi r / 3 (RLR, first of
    the tie with LRL); reversing 2 r ahead is 2 pi r (LSR, first of the tie with RSL, RLR, LRL); 10 r exactly
    behind with the same heading is 2 pi r + 10 r (LSL); the same pose (up to turns of 2 pi) is 0."""
    r = radius
    cases = [
        ((5.0, -2.0, 0.3), (5.0 + 7 * r * math.cos(0.3), -2.0 + 7 * r * math.sin(0.3), 0.3), 7 * r, "LSL"),
        ((0.0, 0.0, 0.0), (0.0, 2 * r, math.pi), math.pi * r, "LSL"),
        ((0.0, 0.0, 0.0), (0.0, -2 * r, -math.pi), math.pi * r, "RSR"),
        ((1.0, 1.0, math.pi / 2), (1.0, 1.0, -math.pi / 2), 7 * math.pi * r / 3, "RLR"),
        ((0.0, 0.0, 0.0), (2 * r, 0.0, math.pi), 2 * math.pi * r, "LSR"),
        ((0.0, 0.0, 0.0), (-10 * r, 0.0, 0.0), 2 * math.pi * r + 10 * r, "LSL"),
        ((3.0, 4.0, 1.0), (3.0, 4.0, 1.0 + 4 * math.pi), 0.0, "LSL"),
    ]
    for start, end, length, word in cases:
        path = shortest_path(start, end, r)
        assert path.length == pytest.approx(length, rel=1e-9, abs=1e-9 * r), (start, end)
        assert path.word == word, (start, end)
        np.testing.assert_allclose(path.end()[:2], end[:2], rtol=0, atol=1e-9 * max(r, 1.0))
        assert abs(angle_diff(path.end()[2], end[2])) <= 1e-9
    assert shortest_path(*cases[0][:2], r).segments == pytest.approx((0.0, 7 * r, 0.0), abs=1e-9 * r)
    assert shortest_path(*cases[1][:2], r).segments[1] == pytest.approx(0.0, abs=1e-9 * r)
    assert path_lengths([cases[3][0]], [cases[3][1]], r)[0, 0] < min(
        p.length for p in feasible_paths(cases[3][0], cases[3][1], r) if "S" in p.word)


def test_headings_are_normalised():
    """Adding whole turns to the headings changes neither the length nor the word; the path's start and every
    sampled heading lie in (-pi, pi] (a start heading of 5 pi is stored as pi)."""
    rng = np.random.default_rng(4)
    starts, ends = random_pairs(rng, 50, 10.0)
    for start, end in zip(starts, ends):
        base = shortest_path(start, end, 10.0)
        for k, m in ((1, -1), (-3, 2)):
            turned = shortest_path(start + [0, 0, 2 * math.pi * k], end + [0, 0, 2 * math.pi * m], 10.0)
            assert turned.length == pytest.approx(base.length, rel=1e-9, abs=1e-9)
            assert turned.word == base.word
        headings = base.sample(2.0)[:, 2]
        assert np.all((headings > -math.pi) & (headings <= math.pi))
    path = shortest_path((0.0, 0.0, 5 * math.pi), (10.0, 0.0, math.pi), 1.0)
    assert path.start == (0.0, 0.0, math.pi)
    assert path.end()[2] == pytest.approx(math.pi)


def test_pose_at_is_vectorised_and_clipped():
    """``pose_at`` of an array of distances ``[2, 3]`` gives poses ``[2, 3, 3]`` equal to one call per distance;
    distances below 0 and above the length give the start and end poses."""
    path = shortest_path((0.0, 0.0, 0.0), (30.0, 12.0, 2.0), 8.0)
    distances = np.array([[-5.0, 0.0, 10.0], [path.length / 2, path.length, path.length + 9.0]])
    poses = path.pose_at(distances)
    assert poses.shape == (2, 3, 3)
    for index in np.ndindex(distances.shape):
        np.testing.assert_array_equal(poses[index], path.pose_at(float(distances[index])))
    np.testing.assert_allclose(poses[0, 0], poses[0, 1])
    np.testing.assert_allclose(poses[1, 2], path.end())
    np.testing.assert_allclose(path.end(), (30.0, 12.0, 2.0), atol=1e-9)


@pytest.mark.parametrize("block", (dubins._BLOCK, 10, 1))
def test_path_lengths_equal_shortest_path_lengths(monkeypatch, block):
    """``path_lengths`` of starts [7, 3] and ends [9, 3] (one end equal to a start, some pairs far apart) has shape
    [7, 9] and equals ``shortest_path(...).length`` of every pair to 1e-9 relative, however many pairs it
    computes at once."""
    monkeypatch.setattr(dubins, "_BLOCK", block)
    rng = np.random.default_rng(5)
    starts, ends = random_pairs(rng, 9, 15.0)
    starts, ends[4] = starts[:7], starts[2]
    lengths = path_lengths(starts, ends, 15.0)
    assert lengths.shape == (7, 9)
    expected = np.array([[shortest_path(s, e, 15.0).length for e in ends] for s in starts])
    np.testing.assert_allclose(lengths, expected, rtol=1e-9, atol=1e-12)
    assert lengths[2, 4] == 0.0


@pytest.mark.parametrize("radius", (0.0, -1.0, math.nan, math.inf))
def test_a_radius_not_positive_and_finite_raises(radius):
    """A radius <= 0 (or NaN, or infinite) is a ValueError for shortest_path, path_lengths and DubinsPath."""
    with pytest.raises(ValueError, match="radius"):
        shortest_path((0, 0, 0), (10, 0, 0), radius)
    with pytest.raises(ValueError, match="radius"):
        path_lengths([(0, 0, 0)], [(10, 0, 0)], radius)
    with pytest.raises(ValueError, match="radius"):
        DubinsPath((0.0, 0.0, 0.0), "LSL", (0.0, 10.0, 0.0), radius)
