"""Coverage check: the camera footprints along the simulated tracks against each region's polygon.

While a UAV flies a region's pass its camera sees a swath ``W_i`` wide centred on its track (flat where the
pass starts and ends); the camera runs from the region's entry to its exit, so the turns between sweep lines
count too (:data:`CAMERA_STATES`). The union of those swaths over every UAV, intersected with a region's
polygon, gives the fraction of the region actually seen (shapely, local metres).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import shapely
from shapely.geometry import Polygon

from sim.flight import Track

#: track states during which the camera footprint counts
CAMERA_STATES = ("scanning", "turn")
#: an unseen strip narrower than this, m, is not worth flying again: a flown line's edge wobbles by about as much,
#: which leaves such strips along it
SLIVER_M = 1.0
_STRAIGHT_M = 1e-6
_SIMPLIFY_M = 0.02
#: a swath that changes along a leg (over terrain) is drawn in pieces whose width varies by at most this share; each
#: piece at its narrowest
WIDTH_STEP = 0.005


def footprints(track: Track, width) -> np.ndarray:
    """Footprint polygons of ``track``, one per leg flown with the camera on (a sweep line or a turn).

    Parameters
    ----------
    track
        a simulated track.
    width
        swath width ``W``, m; or ``[k]`` per sample (the swath at the height above the ground where the camera
        is): each leg is then cut into pieces whose width varies by at most :data:`WIDTH_STEP`, each buffered at
        its narrowest.
    """
    on = np.isin(track.state, CAMERA_STATES)
    if not on.any():
        return np.empty(0, dtype=object)
    # one run per leg (a sweep line or a turn): a zig-zag buffered whole would overlap itself, which is slow
    states, inverse = np.unique(track.state, return_inverse=True)
    code = np.where(on, 1 + inverse, 0)
    varying = np.ndim(width) > 0
    if varying:
        widths = np.asarray(width, float)
        scale = max(float(np.nanmax(widths[on])), 1e-9)
        band = np.floor(np.log(np.maximum(widths, 1e-9) / scale) / np.log1p(WIDTH_STEP)).astype(np.int64)
        code = np.where(on, code + (len(states) + 1) * (band - band[on].min() + 1), 0)
    changes = np.flatnonzero(np.diff(code)) + 1
    starts = np.concatenate([[0], changes])
    stops = np.concatenate([changes, [len(code)]])
    starts, stops = starts[on[starts]], stops[on[starts]]
    # the sample that ends a leg belongs to the next leg already; where the camera stays on, overlap the
    # neighbouring legs by one more sample so their flat ends leave no wedge at the corner
    n = len(on)
    stops = np.minimum(stops + np.where(on[np.minimum(stops, n - 1)] & (stops < n), 2, 1), n)
    starts = np.where((starts > 0) & on[np.maximum(starts - 1, 0)], starts - 1, starts)
    long_enough = stops - starts >= 2
    starts, stops = starts[long_enough], stops[long_enough]
    if len(starts) == 0:
        return np.empty(0, dtype=object)
    run = np.repeat(np.arange(len(starts)), stops - starts)
    index = np.arange(len(run)) - np.repeat(np.cumsum(stops - starts) - (stops - starts), stops - starts)
    index += starts[run]
    keep = _bends(track.x, track.y)[index] | (index == starts[run]) | (index == stops[run] - 1)
    run, index = run[keep], index[keep]
    lines = shapely.linestrings(track.x[index], track.y[index], indices=run)
    lines = shapely.simplify(lines, _SIMPLIFY_M)
    if varying:  # each piece at its narrowest (its samples all count, the straight ones included)
        full = np.repeat(np.arange(len(starts)), stops - starts)
        first = np.arange(len(full)) - np.repeat(np.cumsum(stops - starts) - (stops - starts), stops - starts)
        width = np.full(len(starts), np.inf)
        np.minimum.at(width, full, widths[first + starts[full]])
        width = np.maximum(width, 0.0)
    return shapely.buffer(lines, np.asarray(width) / 2, quad_segs=2, cap_style="flat", join_style="round")


def _bends(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``[k]`` False where a sample lies on the segment between its neighbours (to rounding,
    :data:`_STRAIGHT_M`): samples inside a straight leg add nothing to a footprint. A sample where the track
    doubles back along the same line is kept (it is the end of the ground seen). Curves keep all their samples
    here and are simplified afterwards with a global tolerance."""
    bends = np.ones(len(x), dtype=bool)
    if len(x) > 2:
        ax, ay = x[1:-1] - x[:-2], y[1:-1] - y[:-2]
        bx, by = x[2:] - x[:-2], y[2:] - y[:-2]
        span = np.hypot(bx, by)
        offset = np.abs(ax * by - ay * bx) / np.where(span > 0, span, 1.0)
        along = ax * bx + ay * by  # the sample's position along the segment, times its length
        between = (along >= 0) & (along <= span ** 2)
        bends[1:-1] = (offset > _STRAIGHT_M) | (span == 0) | ~between
    return bends


def region_coverage(swaths: Sequence, regions: Mapping[str, Polygon], *,
                    mapper: Callable[[Callable, Sequence], list] | None = None) -> dict[str, float]:
    """Fraction of each region's area inside the union of ``swaths``, per region id (0..1); ``mapper(function,
    items)`` (default: a loop) gives ``[function(x) for x in items]``, e.g. over processes."""
    swaths = np.asarray([s for s in swaths if not s.is_empty], dtype=object)
    tree = shapely.STRtree(swaths) if len(swaths) else None

    def seen(polygon: Polygon) -> float:
        if tree is None or polygon.area <= 0:
            return 0.0
        hits = tree.query(polygon, predicate="intersects")
        if len(hits) == 0:
            return 0.0
        return min(1.0, float(shapely.intersection(shapely.union_all(swaths[hits]), polygon).area / polygon.area))

    polygons = list(regions.values())
    values = mapper(seen, polygons) if mapper is not None else [seen(p) for p in polygons]
    return dict(zip(regions, values))


def coverage_of(tracks: Iterable[tuple[Track, float]], regions: Mapping[str, Polygon], *,
                mapper: Callable[[Callable, Sequence], list] | None = None) -> dict[str, float]:
    """Coverage of ``regions`` by ``(track, swath width m)`` pairs (a width per sample, ``[k]``, as
    :func:`footprints` takes it); ``mapper`` as for :func:`region_coverage`."""
    swaths = [s for track, width in tracks for s in footprints(track, width)]
    return region_coverage(swaths, regions, mapper=mapper)


def unseen_parts(polygon: Polygon, swaths: Sequence, width: float) -> list[Polygon]:
    """The parts of ``polygon`` no footprint of ``swaths`` covers, to be flown again (local m): strips narrower
    than :data:`SLIVER_M` left out, each part grown an eighth of the swath ``width`` m into the seen ground so
    that the new lines' swaths overlap the flown ones."""
    swaths = [s for s in swaths if not s.is_empty]
    rest = polygon.difference(shapely.union_all(swaths)) if swaths else polygon
    rest = rest.buffer(-SLIVER_M / 2).buffer(SLIVER_M / 2 + width / 8).intersection(polygon)
    return [shapely.make_valid(p).buffer(0) for p in getattr(rest, "geoms", [rest])
            if p.geom_type == "Polygon" and not p.is_empty]
