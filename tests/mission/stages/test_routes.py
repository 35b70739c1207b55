"""Shortest routes around no-fly zones (mission.stages.routes) against hand-computed detours and brute force.

The brute force is independent of the module: plain shapely LineString checks in Python loops for the
visibility, Dijkstra with a heap for the shortest paths, corners pushed out with the same mitre rule.
"""

import heapq
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.polygon import orient

from mission.stages.routes import MAX_NODES, Obstacles

SQUARE = shapely.box(-10, -10, 10, 10)


def enters(route: np.ndarray, zone) -> bool:
    """Whether the polyline enters the zone's interior (more than 1e-6 m deep)."""
    return LineString(route).intersects(zone.buffer(-1e-6))


def polyline_length(route: np.ndarray) -> float:
    return float(np.hypot(*np.diff(route, axis=0).T).sum())


def pushed_corners(zone, clearance: float, convex_only: bool) -> list[tuple[float, float]]:
    """The zone's ring corners moved to their mitre points ``clearance`` off both edges (at most 5 clearances)."""
    out = []
    for polygon in getattr(zone, "geoms", [zone]):
        polygon = orient(polygon, 1.0)  # exterior anticlockwise, holes clockwise: the zone on the left
        for ring in [polygon.exterior, *polygon.interiors]:
            coords = [np.array(c) for c in ring.coords[:-1]]
            for k, corner in enumerate(coords):
                into = corner - coords[k - 1]
                out_of = coords[(k + 1) % len(coords)] - corner
                into, out_of = into / np.linalg.norm(into), out_of / np.linalg.norm(out_of)
                if convex_only and into[0] * out_of[1] - into[1] * out_of[0] <= 1e-9:
                    continue
                normal = np.array([into[1], -into[0]]) + np.array([out_of[1], -out_of[0]])
                cos_half = np.linalg.norm(normal) / 2
                if cos_half < 1e-12:
                    continue
                out.append(tuple(corner + min(clearance / cos_half, 5 * clearance) * normal / (2 * cos_half)))
    core = zone.buffer(-1e-7)
    return [c for c in out if not core.contains(Point(c))]


class BruteForce:
    """Dijkstra on the complete visibility graph of the given corners, checked segment by segment."""

    def __init__(self, zone, corners):
        self.zone, self.corners = zone, list(corners)
        n = len(self.corners)
        self.adjacent = [[] for _ in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                if self.free(self.corners[i], self.corners[j]):
                    w = math.dist(self.corners[i], self.corners[j])
                    self.adjacent[i].append((j, w))
                    self.adjacent[j].append((i, w))

    def free(self, p, q) -> bool:
        return p == q or not LineString([p, q]).relate_pattern(self.zone, "T********")

    def length(self, a, b) -> float:
        a, b = tuple(map(float, a)), tuple(map(float, b))
        if self.free(a, b):
            return math.dist(a, b)
        n = len(self.corners)
        seen_from_b = {i: math.dist(c, b) for i, c in enumerate(self.corners) if self.free(c, b)}
        dist = [math.inf] * n
        heap = []
        for i, c in enumerate(self.corners):
            if self.free(a, c):
                dist[i] = math.dist(a, c)
                heap.append((dist[i], i))
        heapq.heapify(heap)
        best = math.inf
        while heap:
            d, u = heapq.heappop(heap)
            if d > dist[u] or d >= best:
                continue
            if u in seen_from_b:
                best = min(best, d + seen_from_b[u])
            for v, w in self.adjacent[u]:
                if d + w < dist[v]:
                    dist[v] = d + w
                    heapq.heappush(heap, (d + w, v))
        return best


def random_polygon(rng, convex: bool) -> Polygon:
    """A convex hull of scattered points, or a star-shaped (usually concave) polygon, 8-25 m across."""
    centre, size, count = rng.uniform(0, 100, 2), rng.uniform(8, 25), int(rng.integers(4, 12))
    if convex:
        return shapely.convex_hull(shapely.multipoints(centre + rng.normal(0, size / 2, (count, 2))))
    angle = np.sort(rng.uniform(0, 2 * np.pi, count))
    radius = rng.uniform(0.3 * size, size, count)
    return Polygon(np.c_[centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)])


def random_instances(count: int, seed: int):
    """(polygons, zone, clearance, points outside the zones) for ``count`` random instances."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        polygons = [random_polygon(rng, rng.random() < 0.4) for _ in range(int(rng.integers(1, 5)))]
        zone = shapely.union_all([shapely.make_valid(p) for p in polygons])
        clearance = float(rng.choice([0.5, 1.0, 2.0]))
        points = rng.uniform(-20, 120, (60, 2))
        points = points[[not zone.buffer(-1e-6).contains(Point(p)) for p in points]][:5]
        yield polygons, zone, clearance, points


def test_without_zones_lengths_are_euclidean_and_routes_straight():
    """No zone: every length is the straight distance and a route is just its two end points."""
    rng = np.random.default_rng(1)
    starts, ends = rng.uniform(-500, 500, (7, 2)), rng.uniform(-500, 500, (5, 2))
    free = Obstacles.of([])
    expected = np.hypot(starts[:, None, 0] - ends[None, :, 0], starts[:, None, 1] - ends[None, :, 1])
    np.testing.assert_allclose(free.lengths(starts, ends), expected, rtol=1e-12)
    np.testing.assert_allclose(free.pair_lengths(starts[:5], ends), np.diag(expected[:5]), rtol=1e-12)
    np.testing.assert_array_equal(free.route(starts[0], ends[0]), [starts[0], ends[0]])
    assert not free.blocked(starts[0], ends[0])
    assert not free.inside(starts).any()
    assert len(free.nodes) == 0


def test_square_wall_is_rounded_on_the_short_side_at_the_clearance():
    """A square between a and b: the route rounds its two upper corners 1 m off, not the longer lower side."""
    zones = Obstacles.of([SQUARE], clearance=1.0)
    a, b = np.array([-30.0, 0.0]), np.array([30.0, 3.0])
    route = zones.route(a, b)
    over = math.dist(a, (-11, 11)) + 22 + math.dist((11, 11), b)
    under = math.dist(a, (-11, -11)) + 22 + math.dist((11, -11), b)
    tight = math.dist(a, (-10, 10)) + 20 + math.dist((10, 10), b)  # the shortest route with no clearance
    assert not enters(route, SQUARE)
    np.testing.assert_allclose(route, [a, (-11, 11), (11, 11), b], atol=1e-9)
    assert zones.lengths([a], [b])[0, 0] == pytest.approx(over, rel=1e-12)
    assert tight < over <= tight + 4 * zones.clearance
    assert over < under
    assert zones.blocked(a, b)


def test_segments_touching_corners_or_running_along_edges_are_not_blocked():
    """Touching a corner or sliding along an edge is allowed; a chord through corners or a reflex corner is not."""
    zones = Obstacles.of([SQUARE])
    assert not zones.blocked((-20, 0), (0, 20))  # touches the corner (-10, 10) only
    assert not zones.blocked((-20, -10), (20, -10))  # along the bottom edge
    assert not zones.blocked((-10, -10), (10, -10))  # along the edge, between corners
    assert zones.blocked((-10, -10), (10, 10))  # the diagonal, corner to corner
    assert zones.blocked((-11, -11), (11, 11))  # the same from outside, through both corners
    assert zones.blocked((-10, 0), (10, 0))  # boundary to boundary through the middle
    l_shape = Obstacles.of([shapely.box(0, 0, 20, 10), shapely.box(0, 0, 10, 20)])
    assert l_shape.blocked((20, 20), (0, 0))  # in through the reflex corner (10, 10)
    assert not l_shape.blocked((20, 20), (10, 10))  # up to the reflex corner
    np.testing.assert_array_equal(zones.inside([(0, 0), (10, 0), (10 - 1e-9, 0), (11, 0)]), [True, False, False, False])


def test_lengths_equal_brute_force_on_the_same_corners():
    """Random convex and concave zones: lengths equal Dijkstra over the pushed convex corners, routes stay out."""
    pairs = 0
    for polygons, zone, clearance, points in random_instances(20, seed=7):
        zones = Obstacles.of(polygons, clearance=clearance)
        corners = pushed_corners(zone, clearance, convex_only=True)
        np.testing.assert_allclose(np.array(sorted(map(tuple, zones.nodes))), np.array(sorted(corners)), atol=1e-9)
        brute = BruteForce(zone, corners)
        lengths = zones.lengths(points, points)
        for i in range(len(points)):
            for j in range(i + 1, len(points)):
                expected = brute.length(points[i], points[j])
                assert lengths[i, j] == pytest.approx(expected, rel=1e-6), (i, j)
                if math.isfinite(expected):
                    route = zones.route(points[i], points[j])
                    assert not enters(route, zone)
                    assert polyline_length(route) == pytest.approx(expected, rel=1e-6)
                pairs += 1
    assert pairs >= 150


def test_dropping_reflex_corners_lengthens_routes_by_under_two_clearances():
    """Against Dijkstra over all pushed corners (reflex ones too): never shorter, at most 2 clearances longer.

    A route may bend at a pushed reflex corner when another zone is near it: the convex corners alone then
    give a slightly longer route (up to 1.4 clearances over 2,700 random pairs).
    """
    longer = []
    for polygons, zone, clearance, points in random_instances(20, seed=11):
        zones = Obstacles.of(polygons, clearance=clearance)
        brute = BruteForce(zone, pushed_corners(zone, clearance, convex_only=False))
        lengths = zones.lengths(points, points)
        for i in range(len(points)):
            for j in range(i + 1, len(points)):
                expected = brute.length(points[i], points[j])
                if math.isinf(expected):
                    assert math.isinf(lengths[i, j])
                    continue
                assert expected * (1 - 1e-9) <= lengths[i, j] <= expected + 2 * clearance
                longer.append(lengths[i, j] - expected)
    assert len(longer) >= 150


def test_lengths_pair_lengths_and_route_polylines_agree():
    """On several zones, the matrix's diagonal, the pair lengths and the route polylines give the same lengths."""
    rng = np.random.default_rng(3)
    polygons = [random_polygon(rng, convex=k % 2 == 0) for k in range(6)]
    zones = Obstacles.of(polygons, clearance=1.5)
    points = rng.uniform(-20, 120, (80, 2))
    points = points[~zones.inside(points)][:24]
    starts, ends = points[:12], points[12:]
    matrix = zones.lengths(starts, ends)
    assert matrix.shape == (12, 12) and np.isfinite(matrix).all()
    np.testing.assert_allclose(zones.pair_lengths(starts, ends), np.diag(matrix), rtol=1e-12)
    routes = [zones.route(s, e) for s, e in zip(starts, ends)]
    np.testing.assert_allclose([polyline_length(r) for r in routes], np.diag(matrix), rtol=1e-9)
    for route, s, e in zip(routes, starts, ends):
        np.testing.assert_array_equal(route[[0, -1]], [s, e])
        assert not enters(route, zones.zone)
    assert (matrix >= np.hypot(starts[:, None, 0] - ends[None, :, 0], starts[:, None, 1] - ends[None, :, 1])).all()


def test_a_point_inside_a_zone_is_refused_by_name():
    """A start or end strictly inside a zone is a ValueError naming it; a point on the boundary is accepted."""
    zones = Obstacles.of([SQUARE])
    with pytest.raises(ValueError, match=r"start point \(2\.0, 3\.0\) is inside a no-fly zone"):
        zones.lengths([(2, 3)], [(30, 0)])
    with pytest.raises(ValueError, match=r"\(-4\.0, 0\.0\) is inside"):
        zones.route((30, 0), (-4, 0))
    with pytest.raises(ValueError, match="inside"):
        zones.pair_lengths([(30, 0)], [(0, 0)])
    assert zones.lengths([(10, 0)], [(30, 0)])[0, 0] == pytest.approx(20.0)


def test_a_point_in_a_hole_has_no_route_out():
    """A point in a zone's hole reaches the rest of the hole but nothing outside: inf, and route refuses."""
    ring = Polygon(shapely.box(-50, -50, 50, 50).exterior.coords, [shapely.box(-20, -20, 20, 20).exterior.coords])
    zones = Obstacles.of([ring], clearance=1.0)
    in_hole, also_in_hole, outside = (0.0, 0.0), (15.0, -15.0), (80.0, 0.0)
    assert not zones.inside([in_hole]).any()
    lengths = zones.lengths([in_hole, outside], [also_in_hole, outside])
    assert lengths[0, 0] == pytest.approx(math.dist(in_hole, also_in_hole))
    assert math.isinf(lengths[0, 1]) and math.isinf(lengths[1, 0])
    assert lengths[1, 1] == 0.0
    assert math.isinf(zones.pair_lengths([in_hole], [outside])[0])
    with pytest.raises(ValueError, match="no route"):
        zones.route(in_hole, outside)


def test_a_concave_hole_is_routed_around_its_inner_corner():
    """In an L-shaped hole, a route between the two arms bends at the hole's inner corner, 1 m off it."""
    hole = [(0, 0), (40, 0), (40, 10), (10, 10), (10, 40), (0, 40)]
    zones = Obstacles.of([Polygon(shapely.box(-30, -30, 70, 70).exterior.coords, [hole])], clearance=1.0)
    a, b = (35.0, 5.0), (5.0, 35.0)
    route = zones.route(a, b)
    np.testing.assert_allclose(route, [a, (9, 9), b], atol=1e-9)
    assert zones.lengths([a], [b])[0, 0] == pytest.approx(2 * math.dist(a, (9, 9)))


def test_overlapping_zones_are_rounded_as_their_union():
    """Two overlapping boxes form one L: the route rounds the L's outer corners; no corner lies in either box."""
    left, right = shapely.box(0, 0, 30, 10), shapely.box(20, 5, 35, 40)
    zones = Obstacles.of([left, right], clearance=1.0)
    assert len(zones.polygons) == 1
    a, b = np.array([10.0, 20.0]), np.array([40.0, 2.0])
    route = zones.route(a, b)
    np.testing.assert_allclose(route, [a, (-1, 11), (-1, -1), (31, -1), b], atol=1e-9)
    expected = math.dist(a, (-1, 11)) + 12 + 32 + math.dist((31, -1), b)
    assert zones.lengths([a], [b])[0, 0] == pytest.approx(expected, rel=1e-12)
    assert not enters(route, left) and not enters(route, right)
    assert not any(left.contains(Point(c)) or right.contains(Point(c)) for c in zones.nodes)


def test_too_many_corners_are_refused():
    """A zone with more than MAX_NODES convex corners is a ValueError, before any visibility work."""
    circle = Point(0, 0).buffer(1000, quad_segs=(MAX_NODES + 100) // 4)
    with pytest.raises(ValueError, match=str(MAX_NODES)):
        Obstacles.of([circle])
    with pytest.raises(ValueError, match="clearance"):
        Obstacles.of([SQUARE], clearance=-1.0)
