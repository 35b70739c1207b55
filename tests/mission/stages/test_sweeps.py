"""Sweep lines: inside the polygon (within half a swath), spaced at most one swath, covering >= 99.5 %; the
fastest direction and the flying order."""

import dataclasses
import itertools
import math

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import box
from shapes import SHAPES, WIDTHS, random_fields

from mission.stages.decompose import decompose
from mission.stages.sweeps import (
    CoverageTime,
    best_sweeps,
    candidate_angles,
    flying_order,
    footprints,
    region_sweeps,
    serpentine,
    sweep_direction,
)

ANGLES = (0.0, 27.0, 90.0, 143.0)
CASES = [(name, width, angle) for name in sorted(SHAPES) for width in WIDTHS for angle in ANGLES]


@pytest.mark.parametrize("name, width, angle", CASES)
def test_every_sweep_point_is_within_half_a_swath_of_the_polygon(name, width, angle):
    """Line ends may run past an oblique edge, but never further than W/2 from the polygon."""
    polygon = SHAPES[name]
    points = shapely.points(region_sweeps(polygon, width, angle).lines.reshape(-1, 2))
    assert len(points) > 0
    assert shapely.distance(polygon, points).max() <= width / 2 + 1e-6


@pytest.mark.parametrize("name, width, angle", CASES)
def test_footprints_cover_at_least_99_5_percent(name, width, angle):
    """The union of the W-wide footprints of the sweep lines covers the polygon (holes excluded)."""
    polygon = SHAPES[name]
    covered = polygon.intersection(footprints(region_sweeps(polygon, width, angle).lines, width)).area
    assert covered / polygon.area >= 0.995


@pytest.mark.parametrize("name, width, angle", CASES)
def test_spacing_never_exceeds_the_swath_and_edges_are_half_a_swath_in(name, width, angle):
    """Within each cell neighbouring lines are at most W apart; the outer lines are W/2 inside the cell
    (or the single line is in the middle of a cell narrower than W)."""
    polygon = SHAPES[name]
    sweeps = region_sweeps(polygon, width, angle)
    cells = decompose(polygon, angle).cells
    assert len(cells) == len(sweeps.cells)
    direction = np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])
    normal = np.array([-direction[1], direction[0]])
    for cell, lines in zip(cells, sweeps.cells):
        across = lines[:, 0] @ normal
        assert np.allclose(lines[:, 1] @ normal, across)          # lines run along the sweep direction
        assert np.all(np.diff(across) <= width + 1e-9)
        _, ymin, _, ymax = cell.bounds
        if ymax - ymin > width:
            assert across[0] - ymin == pytest.approx(width / 2) and ymax - across[-1] == pytest.approx(width / 2)
        else:
            assert across == pytest.approx([(ymin + ymax) / 2])


def test_line_reaches_past_an_oblique_edge_so_no_wedge_is_left():
    """On a triangle a line clipped at its centre would leave a wedge; ours spans its whole footprint strip."""
    triangle = SHAPES["obtuse-triangle"]
    width = 40.0
    lines = region_sweeps(triangle, width, 0.0).lines
    centre_clipped = []
    for (_, y), _ in lines:
        cut = triangle.intersection(shapely.LineString([(-1e3, y), (1e3, y)]))
        centre_clipped.append(np.array(cut.coords))
    clipped_cover = triangle.intersection(footprints(np.array(centre_clipped), width)).area / triangle.area
    ours = triangle.intersection(footprints(lines, width)).area / triangle.area
    assert clipped_cover < 0.99 and ours >= 0.9999


def test_narrow_region_gets_one_line_through_the_middle():
    """A strip narrower than the swath is covered by one line along its middle."""
    lines = region_sweeps(box(0, 0, 500, 12), 20.0, 0.0).lines
    assert lines.shape == (1, 2, 2)
    assert lines[0].tolist() == [[0.0, 6.0], [500.0, 6.0]]


def test_best_angle_follows_a_long_rotated_field():
    """A long thin field rotated by 27 degrees is swept along its length: the fewest turns."""
    field = affinity.rotate(box(0, 0, 600, 90), 27.0, origin=(0, 0))
    best = best_sweeps(field, 30.0, CoverageTime(8.0))
    assert best.angle_deg == pytest.approx(27.0, abs=1e-6)
    assert len(best.lines) == 3


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_best_angle_is_no_worse_than_100_random_angles(name):
    """Fields2Cover's check: the chosen direction beats (or ties) 100 random ones under the same objective."""
    polygon, objective = SHAPES[name], CoverageTime(6.0)
    best = objective(best_sweeps(polygon, 25.0, objective))
    rng = np.random.default_rng(7)
    others = [objective(region_sweeps(polygon, 25.0, a)) for a in rng.uniform(0, 180, 100)]
    assert best <= min(others) + 1e-9


def test_candidate_angles_include_the_hull_edges():
    """The minimum-width direction of a convex polygon is parallel to one of its edges: always a candidate."""
    angles = candidate_angles(SHAPES["rotated-rectangle"])
    assert np.min(np.abs(angles - 27.0)) < 1e-6 and np.min(np.abs(angles - 117.0)) < 1e-6
    assert np.all((angles >= 0) & (angles < 180))


def test_objective_counts_turns():
    """Same length, more legs: the objective grows by speed / accel per extra leg."""
    objective = CoverageTime(speed=10.0, accel=2.5)
    one = region_sweeps(box(0, 0, 300, 20), 20.0, 0.0)      # one 300 m line
    assert objective(one) == pytest.approx(300 / 10 + 1 * 10 / 2.5)


def test_serpentine_alternates_direction():
    """Every second line is flown backwards, so each line starts where the previous one ended (same side)."""
    lines = region_sweeps(box(0, 0, 100, 100), 20.0, 0.0).lines
    flown = serpentine(lines, reverse=False, flip=False)
    assert np.allclose(flown[1:, 0, 0], flown[:-1, 1, 0])
    assert np.allclose(flown[1:, 0, 1] - flown[:-1, 1, 1], 20.0)


def brute_order_cost(sweeps, start, end):
    """Shortest distance over every cell order and corner choice (exponential), for checking."""
    options = [[serpentine(c, reverse=r, flip=f) for r in (False, True) for f in (False, True)]
               for c in sweeps.cells]

    def inner(o):
        return np.linalg.norm(o[1:, 0] - o[:-1, 1], axis=1).sum()

    best = math.inf
    for order in itertools.permutations(range(len(options))):
        for choice in itertools.product(range(4), repeat=len(options)):
            chain = [options[c][o] for c, o in zip(order, choice)]
            cost = np.linalg.norm(chain[0][0, 0] - start) + np.linalg.norm(chain[-1][-1, 1] - end)
            cost += sum(inner(o) for o in chain)
            cost += sum(np.linalg.norm(b[0, 0] - a[-1, 1]) for a, b in zip(chain[:-1], chain[1:]))
            best = min(best, cost)
    return best


def segments(lines):
    """The lines as a sorted list of undirected segments."""
    return sorted(tuple(sorted(map(tuple, np.round(line, 9).tolist()))) for line in lines)


@pytest.mark.parametrize("name, angle", [("U", 0.0), ("hole", 0.0), ("hole", 90.0), ("L", 135.0)])
def test_cell_order_is_the_shortest(name, angle):
    """The order and corners of the cells give the shortest path from start to end (brute force)."""
    sweeps = region_sweeps(SHAPES[name], 20.0, angle)
    start, end = np.array([-150.0, -80.0]), np.array([500.0, 90.0])
    assert 2 <= len(sweeps.cells) <= 4
    flown = flying_order(sweeps, start, end)
    cost = (np.linalg.norm(flown[0, 0] - start) + np.linalg.norm(flown[1:, 0] - flown[:-1, 1], axis=1).sum()
            + np.linalg.norm(end - flown[-1, 1]))
    assert cost == pytest.approx(brute_order_cost(sweeps, start, end), rel=1e-9)
    assert segments(flown) == segments(sweeps.lines)


def test_entry_and_exit_face_the_previous_and_next_regions():
    """A rectangle approached from the north-east and left towards the south-west is entered at its
    north-east corner and left at the south-west one (5 lines, so the corners are opposite)."""
    sweeps = region_sweeps(box(0, 0, 200, 100), 20.0, 0.0)
    flown = flying_order(sweeps, (400.0, 300.0), (-400.0, -300.0))
    assert flown[0, 0].tolist() == [200.0, 90.0] and flown[-1, 1].tolist() == [0.0, 10.0]
    back = flying_order(sweeps, (-400.0, -300.0), (400.0, 300.0))
    assert back[0, 0].tolist() == [0.0, 10.0] and back[-1, 1].tolist() == [200.0, 90.0]


def test_exact_cell_order_is_never_longer_than_greedy():
    """On a 9-cell polygon the exact order (Held-Karp) is at most the greedy chain's length."""
    from mission.stages.sweeps import chain_cells

    sweeps = region_sweeps(SHAPES["two-holes-comb"], 20.0, 0.0)
    assert len(sweeps.cells) == 9
    start, end = (-150.0, -80.0), (500.0, 90.0)
    _, exact = chain_cells(sweeps, start, end, exact_cells=9)
    _, greedy = chain_cells(sweeps, start, end, exact_cells=0)
    assert exact <= greedy + 1e-9


@pytest.mark.parametrize("cells", [2, 3, 4, 5])
def test_the_cell_order_programme_is_the_brute_force_optimum(cells):
    """The Held-Karp programme over cells with four corner options each (every subset of one size extended at
    once) finds the cheapest chain that brute force over every order and option finds, on random costs and on
    costs with ties (rounded), and visits every cell once."""
    import itertools

    from mission.stages.sweeps import _exact_order

    rng = np.random.default_rng(cells)
    for trial in range(6):
        first, last, move = rng.random((cells, 4)), rng.random((cells, 4)), rng.random((cells, 4, cells, 4))
        if trial % 2:
            first, last, move = first.round(1), last.round(1), move.round(1)
        picks = _exact_order(first, last, move)

        def cost(chain, first=first, last=last, move=move):
            return first[chain[0]] + sum(move[a + b] for a, b in zip(chain[:-1], chain[1:])) + last[chain[-1]]

        best = min(cost(list(zip(order, options))) for order in itertools.permutations(range(cells))
                   for options in itertools.product(range(4), repeat=cells))
        assert sorted(c for c, _ in picks) == list(range(cells))
        assert cost(picks) == pytest.approx(best, abs=1e-12)


def test_the_four_serpentines_of_a_cell_are_serpentine_s_orders():
    """The four orders the cell chain compares are :func:`serpentine`'s (reverse, flip) = (no, no), (no, yes),
    (yes, no), (yes, yes), line for line, for one to six lines."""
    from mission.stages.sweeps import _serpentines

    rng = np.random.default_rng(0)
    for k in range(1, 7):
        lines = rng.random((k, 2, 2))
        orders = _serpentines(lines)
        expected = [serpentine(lines, reverse=r, flip=f) for r in (False, True) for f in (False, True)]
        assert orders.shape == (4, k, 2, 2)
        assert all(np.array_equal(o, e) for o, e in zip(orders, expected))


def test_a_search_of_few_candidates_tries_those_of_lowest_bound():
    """``candidates=N`` is the search over the N candidate directions of lowest lower bound alone (in their own
    order), never faster than the search over them all."""
    for polygon, width, _ in random_fields(12):
        objective = CoverageTime(7.0)
        angles = candidate_angles(polygon)
        lows = objective.lower_bound(polygon, width, angles)
        few = np.sort(np.argsort(lows, kind="stable")[:5])
        coarse = best_sweeps(polygon, width, objective, refine=0, candidates=5)
        assert coarse.angle_deg == best_sweeps(polygon, width, objective, angles[few], refine=0).angle_deg
        assert objective(coarse) >= objective(best_sweeps(polygon, width, objective, refine=0)) - 1e-9


def test_one_candidate_unrefined_is_the_sweeps_of_the_direction_of_lowest_bound_never_timed():
    """``candidates=1, refine=0`` (the step past the coarsest search) gives the sweeps of the direction of lowest
    bound, laid out as ``region_sweeps`` lays them out, without timing them (the objective, which counts its calls,
    is never called)."""

    @dataclasses.dataclass(frozen=True)
    class BoundOnly:
        inner: CoverageTime
        calls: list

        def lower_bound(self, polygon, width, angles):
            return self.inner.lower_bound(polygon, width, angles)

        def __call__(self, sweeps):
            self.calls.append(sweeps)
            return self.inner(sweeps)

    for polygon, width, _ in random_fields(12):
        objective = CoverageTime(7.0)
        angles = candidate_angles(polygon)
        lowest = angles[np.argmin(objective.lower_bound(polygon, width, np.array([sweep_direction(a)
                                                                                   for a in angles])))]
        counted = BoundOnly(objective, [])
        one = best_sweeps(polygon, width, counted, refine=0, candidates=1)
        laid = region_sweeps(polygon, width, sweep_direction(lowest))
        assert one.angle_deg == sweep_direction(lowest) and len(one.cells) == len(laid.cells)
        assert all(np.array_equal(a, b) for a, b in zip(one.cells, laid.cells))
        assert counted.calls == []


def test_random_fields_are_covered_within_half_a_swath():
    """On 60 random non-convex fields (some with holes), any width and direction: coverage >= 99.5 % and no
    sweep point further than W/2 from the field."""
    for polygon, width, angle in random_fields(60):
        lines = flying_order(region_sweeps(polygon, width, angle), (-500.0, 0.0), (500.0, 0.0))
        assert polygon.intersection(footprints(lines, width)).area / polygon.area >= 0.995
        assert shapely.distance(polygon, shapely.points(lines.reshape(-1, 2))).max() <= width / 2 + 1e-6


def test_objective_in_a_weak_wind_is_the_calm_objective_to_the_bit():
    """A wind that cannot cap the scan speed on any leg (speed <= max_speed - |wind|) leaves the objective
    exactly the calm one on every shape and direction, so calm-air sweeps stay what they were."""
    calm = CoverageTime(6.0)
    weak = CoverageTime(6.0, wind=(3.0, -4.0), max_speed=11.0)
    assert not weak.windy
    for name in sorted(SHAPES):
        for angle in ANGLES:
            sweeps = region_sweeps(SHAPES[name], 25.0, angle)
            assert weak(sweeps) == calm(sweeps)


def test_objective_in_wind_times_each_leg_at_its_capped_ground_speed():
    """Three 300 m lines along a 6 m/s wind towards the east at 11 m/s, Vmax 12: eastbound at 11, westbound at
    12 - 6 = 6 m/s (the airspeed capped), the two 20 m cross-legs across the wind at min(11, sqrt(144 - 36));
    each leg's stop-and-go at its own ground speed. By hand, against the objective."""
    sweeps = region_sweeps(box(0, 0, 300, 60), 20.0, 0.0)
    assert len(sweeps.lines) == 3
    objective = CoverageTime(11.0, accel=2.5, wind=(6.0, 0.0), max_speed=12.0)
    across = min(11.0, math.sqrt(144 - 36))
    # the serpentine starts at the first line's start: east, west, east
    expected = (2 * 300 / 11 + 300 / 6 + 2 * 20 / across) + (2 * 11 + 6 + 2 * across) / 2.5
    assert objective(sweeps) == pytest.approx(expected)
    assert objective(sweeps) > CoverageTime(11.0)(sweeps)


def test_objective_refuses_a_wind_the_uav_cannot_fly_against():
    """A wind as strong as max_speed would give no way upwind: refused where the objective is made."""
    with pytest.raises(ValueError, match="max_speed"):
        CoverageTime(8.0, wind=(0.0, 10.0), max_speed=10.0)


def _fields_for_bounds():
    """The named shapes at both widths, 40 random fields with their own widths, and fields a whole number of
    swaths high along a candidate direction (where the bound is the time itself, up to rounding)."""
    exact = [(box(0, 0, 7.3, 7.3), 7.3), (box(0, 0, 1000, 10 * (3 + 9e-10)), 10.0), (box(0, 0, 130, 60), 20.0)]
    return [(SHAPES[name], width) for name in sorted(SHAPES) for width in WIDTHS] + \
        [(polygon, width) for polygon, width, _ in random_fields(40, seed=11)] + exact


@pytest.mark.parametrize("objective", [CoverageTime(6.0), CoverageTime(11.0, wind=(6.0, -3.0), max_speed=12.0)],
                         ids=["calm", "windy"])
def test_the_objective_s_lower_bound_never_exceeds_the_time_it_bounds(objective):
    """:meth:`CoverageTime.lower_bound`, from a polygon's area and height alone, is at most the objective of the
    sweeps actually laid at every candidate direction of every shape and random field, calm and windy: the
    direction search may skip a direction by it without missing the best."""
    for polygon, width in _fields_for_bounds():
        angles = candidate_angles(polygon)
        lows = objective.lower_bound(polygon, width, angles)
        times = np.array([objective(region_sweeps(polygon, width, a)) for a in angles])
        assert np.all(lows <= times), (polygon.wkt[:60], width, (lows - times).max())
        assert np.all(lows > 0)


class _Unbounded:
    """The same objective without its lower bound: the search lays out every candidate direction."""

    def __init__(self, objective):
        self.objective = objective

    def __call__(self, sweeps):
        return self.objective(sweeps)


def test_the_direction_search_with_the_bound_finds_what_trying_every_direction_finds():
    """Skipping the directions the bound rules out gives the very sweeps (direction and lines) the search over
    every candidate gives, on every shape and random field, calm and windy, with and without refinement; and it
    lays out fewer directions in all."""
    laid = {"bounded": 0, "every": 0}
    for objective in (CoverageTime(6.0), CoverageTime(11.0, wind=(6.0, -3.0), max_speed=12.0)):
        for polygon, width in _fields_for_bounds():
            for refine in (0, 2):
                found = {}
                for name, used in (("bounded", objective), ("every", _Unbounded(objective))):
                    counted = _Counting(used)
                    found[name] = best_sweeps(polygon, width, counted, refine=refine)
                    laid[name] += counted.calls
                assert found["bounded"].angle_deg == found["every"].angle_deg
                assert np.array_equal(found["bounded"].lines, found["every"].lines)
    assert laid["bounded"] < laid["every"], laid


class _Counting:
    """``objective`` counting its calls (one per direction laid out); its lower bound passed on if it has one."""

    def __init__(self, objective):
        self.objective, self.calls = objective, 0
        if hasattr(objective, "lower_bound"):
            self.lower_bound = objective.lower_bound

    def __call__(self, sweeps):
        self.calls += 1
        return self.objective(sweeps)
