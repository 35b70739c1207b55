"""Boustrophedon cellular decomposition: split a polygon (non-convex, with holes) into cells that straight
sweep lines of one direction can cover without leaving the cell.

Stage 1 of the mission chain ``polygon -> cells -> sweeps -> route -> items``. Everything is in local
metres. A *cell* is a polygon whose every line parallel to the sweep direction meets it in at most one
interval (Choset and Pignon's boustrophedon cells): the polygon is cut into pieces at the height of
every non-regular vertex (heights measured across the sweep direction), and pieces are merged upwards as long as
the slice stays one interval, that is where one piece has exactly one neighbour above and that one has
exactly one below. Cells therefore only end at the critical vertices where a slice splits or joins.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Polygon


@dataclass(frozen=True)
class Cells:
    """A polygon decomposed for one sweep direction.

    Attributes
    ----------
    angle_deg
        sweep direction, degrees counter-clockwise from east.
    cells
        the cells in the *rotated* frame, in which sweep lines run along the x axis (rotate by ``angle_deg``
        about (0, 0) to get local metres back); they tile the polygon.
    """

    angle_deg: float
    cells: tuple[Polygon, ...]

    def local(self) -> tuple[Polygon, ...]:
        """The cells in local metres."""
        return tuple(affinity.rotate(c, self.angle_deg, origin=(0.0, 0.0)) for c in self.cells)


def rotate_to_sweep(polygon: Polygon, angle_deg: float) -> Polygon:
    """``polygon`` in the frame whose x axis is the sweep direction ``angle_deg``."""
    return affinity.rotate(polygon, -angle_deg, origin=(0.0, 0.0))


def decompose(polygon: Polygon, angle_deg: float) -> Cells:
    """Boustrophedon cells of ``polygon`` (local m, holes allowed) for sweep lines at ``angle_deg``.

    The polygon is cut into slabs at the heights of its non-regular vertices (between two such heights
    every piece is sliced into one interval), and the pieces are merged as described in the module.

    A convex polygon is one cell. The cells are returned in the rotated frame (see :class:`Cells`).
    """
    rotated = rotate_to_sweep(polygon, angle_deg)
    xmin, ymin, xmax, ymax = rotated.bounds
    scale = max(xmax - xmin, ymax - ymin, 1e-9)
    tol = 1e-9 * scale
    if _is_monotone(rotated, tol):
        return Cells(angle_deg, (shapely.normalize(rotated),))
    heights = _critical_heights(rotated, tol)
    slabs = []  # per slab: list of (piece, bottom interval, top interval)
    pieces = shapely.intersection(rotated, shapely.box(xmin - 1.0, heights[:-1], xmax + 1.0, heights[1:]))
    for lo, hi, piece in zip(heights[:-1], heights[1:], pieces):
        traps = [p for p in _polygons(piece) if p.area > tol * scale]
        traps.sort(key=lambda p: p.bounds[0])
        slabs.append([(p, *_intervals_at(p, (lo, hi), tol)) for p in traps])
    # cell id per piece, merging one-to-one neighbours across slab boundaries
    cell_of: list[list[int]] = []
    members: list[list[Polygon]] = []
    for k, slab in enumerate(slabs):
        ids = []
        for trap, bottom, _top in slab:
            below = [s for s, (_, _, top) in enumerate(slabs[k - 1]) if _overlap(top, bottom, tol)] if k else []
            if len(below) == 1:
                s = below[0]
                above_s = [u for u, (_, b, _) in enumerate(slab) if _overlap(slabs[k - 1][s][2], b, tol)]
                if len(above_s) == 1:
                    cid = cell_of[k - 1][s]
                    members[cid].append(trap)
                    ids.append(cid)
                    continue
            members.append([trap])
            ids.append(len(members) - 1)
        cell_of.append(ids)
    cells = [shapely.normalize(piece) for parts in members for piece in merged_cells(parts)]
    return Cells(angle_deg, tuple(cells))


def merged_cells(parts: list[Polygon]) -> list[Polygon]:
    """The union of one cell's slab pieces: one polygon, or, should the pieces not join up (rounding), every
    separate piece of it, so that no area is lost."""
    return _polygons(shapely.union_all(parts))


def _polygons(geometry) -> list[Polygon]:
    if isinstance(geometry, Polygon):
        return [geometry] if not geometry.is_empty else []
    return [g for g in getattr(geometry, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]


def _rings(polygon: Polygon):
    return [polygon.exterior, *polygon.interiors]


def _critical_heights(polygon: Polygon, tol: float) -> np.ndarray:
    """Sorted distinct heights of the vertices where the slice structure can change: every vertex except the
    regular ones, whose two neighbours lie strictly on opposite sides of it (below and above)."""
    heights = []
    for ring in _rings(polygon):
        y = shapely.get_coordinates(ring)[:-1, 1]
        before, after = np.concatenate((y[-1:], y[:-1])) - y, np.concatenate((y[1:], y[:1])) - y
        regular = ((before < -tol) & (after > tol)) | ((before > tol) & (after < -tol))
        heights.append(y[~regular])
    ys = np.sort(np.concatenate(heights))
    keep = np.concatenate([[True], np.diff(ys) > tol])
    return ys[keep]


def _intervals_at(trap: Polygon, heights: Sequence[float], tol: float) -> list[tuple[float, float] | None]:
    """Per height ``y``, the x-range of the piece's vertices lying on the horizontal line ``y`` (None if none
    does)."""
    xy = shapely.get_coordinates(trap.exterior)
    on = np.abs(xy[None, :, 1] - np.asarray(heights, float)[:, None]) <= 1e3 * tol      # [heights, points]
    lo = np.where(on, xy[None, :, 0], np.inf).min(axis=1)
    hi = np.where(on, xy[None, :, 0], -np.inf).max(axis=1)
    return [(float(a), float(b)) if any_on else None for a, b, any_on in zip(lo, hi, on.any(axis=1))]


def _overlap(a, b, tol: float) -> bool:
    if a is None or b is None:
        return False
    return min(a[1], b[1]) - max(a[0], b[0]) > 1e3 * tol


def _is_monotone(polygon: Polygon, tol: float) -> bool:
    """True if every horizontal line meets ``polygon`` in at most one interval (convex polygons always do)."""
    if polygon.interiors:
        return False
    hull = polygon.convex_hull
    if hull.area - polygon.area <= tol * max(hull.area, 1.0):
        return True
    # the number of intervals only changes at a non-regular vertex: probe once between two such heights
    xmin, _, xmax, _ = polygon.bounds
    heights = _critical_heights(polygon, tol)
    probes = (heights[:-1] + heights[1:]) / 2
    for y in probes:
        cut = polygon.intersection(shapely.LineString([(xmin - 1.0, y), (xmax + 1.0, y)]))
        if len(getattr(cut, "geoms", [cut])) > 1:
            return False
    return True
