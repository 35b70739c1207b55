"""Shortest transit routes around no-fly zones, in the local east/north frame (metres).

The zones are polygons (holes allowed, overlaps merged into their union). A route is the shortest polyline
that never enters a zone's interior and bends only at the graph's *nodes*: the convex corners of the union's
rings (exterior and holes), each pushed out along its bisector to the mitre point ``clearance`` m from both of
its edges, so a route that rounds a corner passes ``clearance`` m off it. A pushed corner that lands inside a
zone is dropped. An edge (node to node, query point to node, or query point to query point) is allowed when the
segment does not enter the interior of the union; touching a zone or running along its boundary is allowed.

Reflex corners are left out to keep the graph small. Exact shortest paths never bend there, but with pushed
corners and edges allowed anywhere outside the zones they sometimes could, where another zone is near: a route
is then slightly longer than over all pushed corners (by at most 1.4 clearances in 2,700 random tests).

:meth:`Obstacles.of` builds the node-to-node visibility and the all-pairs shortest-path table once; a length
query then costs the visibility of its points to the nodes and a min-plus product:
``length(a, b) = |ab|`` if ``a`` sees ``b``, else ``min |au| + D[u, v] + |vb|`` over the nodes ``u`` seen from
``a`` and ``v`` seen from ``b``.

Complexity, with ``V`` nodes (at most :data:`MAX_NODES`) and ``E`` zone edges; ``k <= E`` is the number of
zone edges whose bounding box meets a segment's (all segment tests are vectorised, in bounded chunks):

- :meth:`Obstacles.of`: ``O(V^2 k)`` for the visibility, ``O(V^3)`` worst case for the shortest paths
  (Dijkstra from every node); memory ``12 V^2`` bytes for the distance (float64) and predecessor (int32)
  tables, 48 MB at ``V = 2000``.
- :meth:`Obstacles.lengths` for ``n`` starts and ``m`` ends: ``O((n + m) V k + n m k)`` visibility plus
  ``O(n V^2 + n m V)`` min-plus; :meth:`Obstacles.pair_lengths`: ``O(n V k + n V^2)``;
  :meth:`Obstacles.route`: ``O(V k + V^2)``.

Without zones everything is the Euclidean distance, computed with numpy only.

A hole so narrow that its pushed corners land in the zone has no nodes: a point in it reaches only the points it
sees directly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

#: the most route nodes (pushed convex corners) accepted: the all-pairs table holds MAX_NODES^2 floats
MAX_NODES = 2000

#: metres: a point this close to a zone's boundary is on it, not inside
_TOL = 1e-7

#: elements per temporary array in the vectorised kernels (bounds their memory at a few hundred MB)
_CHUNK = 1 << 21

#: a corner is pushed at most this many clearances away (the mitre limit of spikes)
_MITRE = 5.0

#: zone edges per bounding box in the edge index
_CHAIN = 8

_POLYGON, _MULTIPOLYGON, _COLLECTION = 3, 6, 7


def _xy(points) -> np.ndarray:
    """Points as a float [n, 2] array (one point may be given as a pair)."""
    return np.asarray(points, dtype=float).reshape(-1, 2)


def _polygonal(geometry) -> list[shapely.Polygon]:
    """The non-empty polygons in a geometry (collections and multipolygons flattened)."""
    out = []
    for part in shapely.get_parts(geometry):
        kind = shapely.get_type_id(part)
        if kind == _POLYGON and not part.is_empty:
            out.append(part)
        elif kind in (_MULTIPOLYGON, _COLLECTION):
            out.extend(_polygonal(part))
    return out


def _ring_coords(polygons: Sequence[shapely.Polygon]) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates [p, 2] of all rings (closing point repeated) and each coordinate's ring index [p]."""
    rings = shapely.get_rings(np.asarray(polygons, dtype=object))
    return shapely.get_coordinates(rings, return_index=True)


def _corners(polygons: Sequence[shapely.Polygon], clearance: float) -> np.ndarray:
    """[v, 2] the convex corners (interior angle below 180 degrees) of every ring, pushed out by ``clearance``.

    A corner moves along the bisector of its edges' outward normals to the mitre point, ``clearance`` m from
    both edge lines, but at most ``_MITRE * clearance`` m from the corner (sharp spikes).
    """
    oriented = shapely.orient_polygons(np.asarray(polygons, dtype=object), exterior_cw=False)
    coords, ring = _ring_coords(oriented)  # every ring has the zone on its left
    keep = np.r_[ring[1:] == ring[:-1], False]  # drop each ring's closing point
    corners, ring = coords[keep], ring[keep]
    starts = np.flatnonzero(np.r_[True, ring[1:] != ring[:-1]])
    count = np.repeat(np.diff(np.r_[starts, len(ring)]), np.diff(np.r_[starts, len(ring)]))
    first = np.repeat(starts, np.diff(np.r_[starts, len(ring)]))
    pos = np.arange(len(ring)) - first
    into = corners - corners[first + (pos - 1) % count]
    out = corners[first + (pos + 1) % count] - corners
    into /= np.hypot(*into.T)[:, None]
    out /= np.hypot(*out.T)[:, None]
    convex = into[:, 0] * out[:, 1] - into[:, 1] * out[:, 0] > 1e-9
    normal = np.stack([into[:, 1], -into[:, 0]], axis=1) + np.stack([out[:, 1], -out[:, 0]], axis=1)
    cos_half = np.hypot(*normal.T) / 2  # cosine of half the turn: the mitre point is clearance / it away
    push = clearance / np.maximum(cos_half, 1 / _MITRE)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = normal / (2 * cos_half)[:, None]
    nodes = corners + push[:, None] * unit
    return nodes[convex & np.isfinite(nodes).all(axis=1)]


def _minplus(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """[n, m] ``min_k x[i, k] + y[k, j]`` of x [n, k] and y [k, m], in row chunks of bounded memory."""
    n, k = x.shape
    m = y.shape[1]
    out = np.full((n, m), math.inf)
    if k == 0:
        return out
    rows = max(1, _CHUNK // max(1, k * m))
    for lo in range(0, n, rows):
        out[lo : lo + rows] = (x[lo : lo + rows, :, None] + y[None]).min(axis=1)
    return out


class TooManyCorners(ValueError):
    """No-fly zones with more route corners than :data:`MAX_NODES` (the visibility graph's size bound)."""


@dataclass(frozen=True, eq=False)
class Obstacles:
    """No-fly polygons (local m, already grown by their margins) and the visibility graph between their corners.

    ``polygons`` are the parts of the zones' union; ``nodes`` [V, 2] the route corners (m); ``dist`` [V, V] the
    shortest route lengths between nodes (m, ``inf`` when none); ``pred`` [V, V] the predecessor of node ``j``
    on the shortest route from node ``i`` (scipy's convention, negative for none).
    """

    polygons: tuple[shapely.Polygon, ...]
    clearance: float
    zone: shapely.Geometry | None
    edges: np.ndarray
    chain_first: np.ndarray
    chain_size: np.ndarray
    chain_box: np.ndarray
    edge_tree: shapely.STRtree | None
    nodes: np.ndarray
    dist: np.ndarray
    pred: np.ndarray

    @classmethod
    def of(cls, polygons: Sequence[shapely.Polygon], *, clearance: float = 1.0) -> Obstacles:
        """The obstacles of ``polygons`` (local m) with route corners ``clearance`` m off the zones.

        Raises ValueError for a negative clearance, :class:`TooManyCorners` for more than :data:`MAX_NODES` route
        corners.
        """
        if not clearance >= 0.0:
            raise ValueError(f"the clearance around no-fly zones must be >= 0 m, not {clearance}")
        parts = [p for g in polygons if g is not None and not g.is_empty for p in _polygonal(shapely.make_valid(g))]
        if not parts:
            none = np.zeros(0, dtype=np.int64)
            return cls((), float(clearance), None, np.zeros((4, 0)), none, none, np.zeros((0, 4)), None,
                       np.zeros((0, 2)), np.zeros((0, 0)), np.zeros((0, 0), dtype=np.int32))
        union = tuple(_polygonal(shapely.union_all(np.asarray(parts, dtype=object))))
        zone = union[0] if len(union) == 1 else shapely.MultiPolygon(union)
        shapely.prepare(zone)

        coords, ring = _ring_coords(union)
        k = np.flatnonzero(ring[1:] == ring[:-1])
        k = k[np.any(coords[k] != coords[k + 1], axis=1)]
        edge_start, edge_end = coords[k], coords[k + 1]
        # runs of up to _CHAIN consecutive edges of a ring, indexed by their bounding boxes
        ring = ring[k]
        new_ring = np.r_[True, ring[1:] != ring[:-1]]
        rank = np.arange(len(k)) - np.maximum.accumulate(np.where(new_ring, np.arange(len(k)), 0))
        chain_first = np.flatnonzero(new_ring | (rank % _CHAIN == 0))
        chain_size = np.diff(np.r_[chain_first, len(k)])
        low = np.minimum.reduceat(np.minimum(edge_start, edge_end), chain_first)
        high = np.maximum.reduceat(np.maximum(edge_start, edge_end), chain_first)
        chain_box = np.hstack([(low + high) / 2, (high - low) / 2])
        edge_tree = shapely.STRtree(shapely.box(low[:, 0], low[:, 1], high[:, 0], high[:, 1]))

        nodes = np.unique(_corners(union, clearance), axis=0)
        if len(nodes) > MAX_NODES:
            raise TooManyCorners(f"the no-fly zones have {len(nodes)} route corners, more than {MAX_NODES}: "
                                 "simplify them")
        empty = np.zeros((0, 0))
        edges = np.ascontiguousarray(np.hstack([edge_start, edge_end]).T)
        obstacles = cls(union, float(clearance), zone, edges, chain_first, chain_size, chain_box, edge_tree, nodes,
                        empty, empty.astype(np.int32))
        nodes = nodes[~obstacles.inside(nodes)]  # pushed into another zone, or across a narrow hole

        v = len(nodes)
        i, j = np.triu_indices(v, 1)
        seen = obstacles._clear(nodes[i], nodes[j])
        i, j = i[seen], j[seen]
        weight = np.hypot(*(nodes[i] - nodes[j]).T)
        graph = csr_matrix((weight, (i, j)), shape=(v, v))
        dist, pred = shortest_path(graph, method="D", directed=False, return_predecessors=True)
        object.__setattr__(obstacles, "nodes", nodes)
        object.__setattr__(obstacles, "dist", dist)
        object.__setattr__(obstacles, "pred", pred.astype(np.int32))
        return obstacles

    def inside(self, points) -> np.ndarray:
        """[n] bool: which of ``points`` [n, 2] (m) are strictly inside a zone (more than 1e-7 m in)."""
        p = _xy(points)
        if self.zone is None:
            return np.zeros(len(p), dtype=bool)
        out = shapely.contains_xy(self.zone, p[:, 0], p[:, 1])
        near = np.flatnonzero(out)
        if len(near):
            out[near] = shapely.distance(self.zone.boundary, shapely.points(p[near])) > _TOL
        return out

    def blocked(self, a, b) -> bool:
        """Whether the segment from ``a`` to ``b`` (m) enters the interior of a zone."""
        p, q = _xy(a), _xy(b)
        if self.inside(np.r_[p, q]).any():
            return True
        return not bool(self._clear(p, q)[0])

    def route(self, a, b) -> np.ndarray:
        """[k, 2] the shortest polyline (m) from ``a`` to ``b`` around the zones, ``k >= 2``.

        Raises ValueError when ``a`` or ``b`` is inside a zone or no route joins them.
        """
        p = self._checked(a, "the route's start")[0]
        q = self._checked(b, "the route's end")[0]
        if self.zone is None or self._clear(p[None], q[None])[0]:
            return np.array([p, q])
        ra, rb = self._reach(p[None])[0], self._reach(q[None])[0]
        total = ra[:, None] + self.dist + rb[None, :]
        if not np.isfinite(total).any():
            raise ValueError(f"no route from ({p[0]:.1f}, {p[1]:.1f}) to ({q[0]:.1f}, {q[1]:.1f}) "
                             "around the no-fly zones")
        u, v = np.unravel_index(np.argmin(total), total.shape)
        path = [v]
        while path[-1] != u:
            path.append(self.pred[u, path[-1]])
        return np.vstack([p, self.nodes[path[::-1]], q])

    def lengths(self, starts, ends) -> np.ndarray:
        """[n, m] shortest route lengths (m) from each of ``starts`` [n, 2] to each of ``ends`` [m, 2].

        ``inf`` where no route joins them; raises ValueError for a point inside a zone.
        """
        a = self._checked(starts, "start point")
        b = self._checked(ends, "end point")
        direct = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
        if self.zone is None or direct.size == 0:
            return direct
        n, m = len(a), len(b)
        clear = self._clear(np.repeat(a, m, axis=0), np.tile(b, (n, 1))).reshape(n, m)
        ra, rb = self._reach(a), self._reach(b)
        used = np.flatnonzero(np.isfinite(ra).any(axis=0))
        from_a = _minplus(ra[:, used], self.dist[used])
        used = np.flatnonzero(np.isfinite(rb).any(axis=0))
        via = _minplus(from_a[:, used], rb[:, used].T)
        return np.where(clear, direct, via)

    def pair_lengths(self, starts, ends) -> np.ndarray:
        """[n] shortest route length (m) from ``starts[i]`` to ``ends[i]`` (both [n, 2]); ``inf`` where none."""
        a = self._checked(starts, "start point")
        b = self._checked(ends, "end point")
        if len(a) != len(b):
            raise ValueError(f"{len(a)} starts but {len(b)} ends")
        direct = np.hypot(*(a - b).T)
        if self.zone is None or len(a) == 0:
            return direct
        clear = self._clear(a, b)
        ra, rb = self._reach(a), self._reach(b)
        used = np.flatnonzero(np.isfinite(ra).any(axis=0))
        via = (_minplus(ra[:, used], self.dist[used]) + rb).min(axis=1) if len(self.nodes) else np.inf
        return np.where(clear, direct, via)

    def _checked(self, points, what: str) -> np.ndarray:
        """``points`` as [n, 2]; ValueError naming the first that is not finite or inside a zone."""
        p = _xy(points)
        bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
        if len(bad):
            raise ValueError(f"{what} {tuple(p[bad[0]])} is not a finite position")
        bad = np.flatnonzero(self.inside(p))
        if len(bad):
            x, y = p[bad[0]]
            raise ValueError(f"{what} ({x:.1f}, {y:.1f}) is inside a no-fly zone")
        return p

    def _reach(self, points: np.ndarray) -> np.ndarray:
        """[n, V] distance (m) from each of ``points`` [n, 2] to each node it sees, ``inf`` to the others."""
        n, v = len(points), len(self.nodes)
        p, q = np.repeat(points, v, axis=0), np.tile(self.nodes, (n, 1))
        return np.where(self._clear(p, q), np.hypot(*(p - q).T), math.inf).reshape(n, v)

    def _clear(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """[s] bool: whether each segment ``p[i] -> q[i]`` (both [s, 2], m) stays out of the zones' interior.

        The end points must not be strictly inside a zone. A segment is blocked when it properly crosses a zone
        edge, or when one of its pieces between the zone corners it touches has its midpoint strictly inside.
        """
        out = np.ones(len(p), dtype=bool)
        if self.edge_tree is None:
            return out
        step = max(1024, _CHUNK // len(self.chain_first))  # candidate pairs per segment grow with the chains
        for lo in range(0, len(p), step):
            out[lo : lo + step] = self._clear_chunk(p[lo : lo + step], q[lo : lo + step])
        return out

    def _clear_chunk(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        s = len(p)
        blocked = np.zeros(s, dtype=bool)
        px, py = p[:, 0], p[:, 1]
        dx, dy = q[:, 0] - px, q[:, 1] - py
        length = np.hypot(dx, dy)
        length[length == 0.0] = math.inf  # a point: no crossing, no touch (its end points are not inside)
        nx, ny = dx / length, dy / length
        offset = nx * py - ny * px

        # candidate chains of zone edges: bounding boxes overlap and the segment's line meets the chain's box
        seg, chain = self.edge_tree.query(shapely.linestrings(np.stack([p, q], axis=1)))
        cx, cy, hx, hy = self.chain_box[chain].T
        fx, fy = nx[seg], ny[seg]
        meets = np.abs(fx * cy - fy * cx - offset[seg]) <= np.abs(fx) * hy + np.abs(fy) * hx + _TOL
        seg, chain = seg[meets], chain[meets]
        count = self.chain_size[chain]
        seg = np.repeat(seg, count)
        edge = np.repeat(self.chain_first[chain] - np.cumsum(count) + count, count) + np.arange(len(seg))

        # signed distances of the edge's ends from the segment's line: keep the edges that meet the line
        x0, y0, x1, y1 = self.edges[:, edge]
        fx, fy, off = nx[seg], ny[seg], offset[seg]
        h1 = fx * y0 - fy * x0 - off
        h2 = fx * y1 - fy * x1 - off
        keep = ~(((h1 > _TOL) & (h2 > _TOL)) | ((h1 < -_TOL) & (h2 < -_TOL)))
        seg, h1, h2, x0, y0, x1, y1 = seg[keep], h1[keep], h2[keep], x0[keep], y0[keep], x1[keep], y1[keep]
        s1 = np.where(np.abs(h1) <= _TOL, 0.0, np.sign(h1))
        s2 = np.where(np.abs(h2) <= _TOL, 0.0, np.sign(h2))
        ex, ey = x1 - x0, y1 - y0
        el = np.hypot(ex, ey)
        ex, ey = ex / el, ey / el
        ax, ay = x0 - px[seg], y0 - py[seg]  # the edge's start from the segment's
        sx, sy, ls = dx[seg], dy[seg], length[seg]
        h3 = ey * ax - ex * ay  # the segment's start from the edge's line
        h4 = h3 + ex * sy - ey * sx  # its end
        s3 = np.where(np.abs(h3) <= _TOL, 0.0, np.sign(h3))
        s4 = np.where(np.abs(h4) <= _TOL, 0.0, np.sign(h4))
        proper = (s1 * s2 < 0) & (s3 * s4 < 0)
        blocked[seg[proper]] = True

        # a zone corner on the segment (strictly between its ends), or an end of the segment on a zone edge
        t = (ax * sx + ay * sy) / ls**2
        margin = _TOL / ls
        touch = (s1 == 0) & (t > margin) & (t < 1 - margin)
        along_p = -(ax * ex + ay * ey)
        along_q = along_p + sx * ex + sy * ey
        on_end = ((s3 == 0) & (along_p >= -_TOL) & (along_p <= el + _TOL)) | (
            (s4 == 0) & (along_q >= -_TOL) & (along_q <= el + _TOL)
        )
        flagged = np.zeros(s, dtype=bool)
        flagged[seg[touch | on_end]] = True
        flagged &= ~blocked
        if not flagged.any():
            return ~blocked

        # between consecutive touch points a flagged segment is wholly inside or outside: test the midpoints
        touch &= flagged[seg]
        ends = np.flatnonzero(flagged)
        who = np.r_[seg[touch], ends, ends]
        at = np.r_[t[touch], np.zeros(len(ends)), np.ones(len(ends))]
        order = np.lexsort((at, who))
        who, at = who[order], at[order]
        pair = np.flatnonzero((who[1:] == who[:-1]) & (at[1:] > at[:-1]))
        mid = (at[pair] + at[pair + 1]) / 2
        owner = who[pair]
        points = p[owner] + mid[:, None] * (q[owner] - p[owner])
        blocked[owner[self.inside(points)]] = True
        return ~blocked
