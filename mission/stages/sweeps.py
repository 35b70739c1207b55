"""Boustrophedon sweep lines over a region, the sweep direction that covers it fastest, and the flying order.

Stage 2 of ``polygon -> cells -> sweeps -> route -> items``, local metres throughout. In every cell
(:mod:`mission.stages.decompose`) the lines run along the sweep direction, spaced evenly at most one swath ``W``
apart, the first and the last half a swath inside the cell, so the footprints (``W``-wide strips centred on
the lines) reach the boundary. Each line spans the whole part of the cell inside its own footprint strip,
not only the cell at the line's centre: where an edge is oblique the line runs on past it (by at most
``W / 2`` across, never further from the polygon than that), so its footprint leaves no uncovered wedge.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.optimize import minimize_scalar
from shapely.geometry import Polygon

from mission.stages.decompose import Cells, decompose
from sim.flight import ground_speed_cap

#: default horizontal acceleration, m/s^2: ArduCopter's WPNAV_ACCEL (the calibration flights' value)
DEFAULT_ACCEL = 2.5
#: candidate sweep directions besides the polygon's own edge directions, degrees
ANGLE_GRID_DEG = 10.0
#: relative margin taken off :meth:`CoverageTime.lower_bound`
BOUND_MARGIN = 1e-6
#: how many of the best candidate directions :func:`best_sweeps` refines by default
REFINE = 2


@dataclass(frozen=True)
class Sweeps:
    """The sweep lines of one region for one swath width and direction.

    Attributes
    ----------
    angle_deg
        sweep direction, degrees counter-clockwise from east, in [0, 180).
    width
        swath ``W``, m.
    cells
        per cell, its lines as an array ``[k, 2, 2]`` (line, start/end, x/y) in local metres, ordered across
        the sweep direction and each running along ``angle_deg`` (not yet in flying order).
    """

    angle_deg: float
    width: float
    cells: tuple[np.ndarray, ...]

    @property
    def lines(self) -> np.ndarray:
        """All lines ``[k, 2, 2]``, local m."""
        return np.concatenate(self.cells) if self.cells else np.zeros((0, 2, 2))

    @property
    def sweep_length(self) -> float:
        """Total length of the lines, m."""
        return float(_lengths(self.lines).sum())


@dataclass(frozen=True)
class CoverageTime:
    """Objective: seconds to fly a region's sweeps at ``speed``, entry to exit.

    Lines, the cross-legs between them and the moves between cells (in the best cell order, see
    :func:`flying_order`; greedy beyond :data:`OBJECTIVE_EXACT_CELLS` cells) are flown at ``speed`` (m/s);
    every leg adds ``speed / accel`` seconds for the stop-and-go at its ends (the upper bound measured on
    ArduCopter, see the calibration flights). Fewer turns and less length both lower it.

    In a ``wind`` (east, north m/s, where the air moves; None: calm) each leg is flown, as the simulator flies
    it, at the ground speed ``min(speed, ground_speed_cap(leg, wind, max_speed))`` (the airspeed kept within
    ``max_speed``, :func:`sim.flight.ground_speed_cap`), in the order and direction the serpentine flies it,
    and its stop-and-go at that speed. A wind too weak to cap any leg (``speed <= max_speed - |wind|``) gives
    exactly the calm time.
    """

    speed: float
    accel: float = DEFAULT_ACCEL
    wind: tuple[float, float] | None = None
    max_speed: float = math.inf

    def __post_init__(self):
        if not (self.speed > 0 and self.accel > 0):
            raise ValueError(f"speed and accel must be > 0, got {self.speed}, {self.accel}")
        if self.wind is not None and not self.max_speed > math.hypot(*self.wind):
            raise ValueError(f"max_speed must exceed the wind's {math.hypot(*self.wind):g} m/s, got {self.max_speed}")

    @property
    def windy(self) -> bool:
        """Whether the wind can cap a leg's ground speed below ``speed`` (else the calm time)."""
        return self.wind is not None and self.speed > self.max_speed - math.hypot(*self.wind)

    def __call__(self, sweeps: Sweeps) -> float:
        chain, connecting = chain_cells(sweeps, None, None, exact_cells=OBJECTIVE_EXACT_CELLS)
        lines = sum(len(c) for c in chain)
        if not self.windy:
            return self.calm_seconds(sweeps.sweep_length, connecting, lines)
        points = np.concatenate(chain).reshape(-1, 2)       # line starts and ends in flying order
        legs = np.diff(points, axis=0)                      # lines, cross-legs and moves between cells
        length = np.linalg.norm(legs, axis=1)
        cap = ground_speed_cap(legs, self.wind, self.max_speed)
        ground = np.minimum(self.speed, np.where(cap > 0, cap, 0.0))   # NaN or <= 0: no way made
        moving = length > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            seconds = np.where(moving, length / ground, 0.0)
        return float(seconds.sum() + (ground[moving] / self.accel).sum())

    def calm_seconds(self, length: float, connecting: float, lines: int) -> float:
        """Seconds in calm air of ``lines`` lines ``length`` m long in all, with ``connecting`` m flown between them."""
        return (length + connecting) / self.speed + max(2 * lines - 1, 0) * self.speed / self.accel

    def lower_bound(self, polygon: Polygon, width: float, angles: np.ndarray) -> np.ndarray:
        """Seconds ``[a]`` that the sweeps of ``polygon`` (swath ``width``) at each of ``angles`` (degrees) take
        at least, from its area and its height ``H`` across each direction alone: the lines are at least ``A / W``
        long (each spans its cell's part of its own ``W``-wide strip, and the strips cover the cell), the legs
        between them climb at least from the lowest line to the highest, ``H - W``, and there are at least
        ``H / W`` lines. In a wind only the length counts (a leg's stop-and-go is at its ground speed). Less
        :data:`BOUND_MARGIN`, so that rounding (the exact bound of a field a whole number of swaths high, the line
        count's own tolerance) never puts it above the time."""
        xy = shapely.get_coordinates(polygon.exterior)
        theta = np.radians(np.asarray(angles, float))
        across = xy @ np.stack([-np.sin(theta), np.cos(theta)])              # [points, angles]
        height = across.max(axis=0) - across.min(axis=0)
        seconds = (polygon.area / width + np.maximum(height - width, 0.0)) / self.speed
        if not self.windy:
            lines = np.maximum(1.0, np.ceil(height / width - 1e-6))
            seconds = seconds + np.maximum(2 * lines - 1, 0) * self.speed / self.accel
        return seconds * (1.0 - BOUND_MARGIN)


def sweep_lines(cell: Polygon, width: float) -> np.ndarray:
    """Sweep lines ``[k, 2, 2]`` of one cell given in the rotated frame (lines along +x), bottom to top.

    ``k = 1`` (through the middle) when the cell is at most ``width`` across; otherwise the first and last
    lines are ``width / 2`` inside and the spacing is ``<= width``. Each line spans the x-range of the cell's
    part inside the strip ``|y - y_line| <= width / 2``.
    """
    return cells_sweep_lines([cell], width)[0]


def cells_sweep_lines(cells: Sequence[Polygon], width: float) -> list[np.ndarray]:
    """:func:`sweep_lines` of each of ``cells``, all strips at once."""
    if width <= 0:
        raise ValueError(f"width must be > 0, got {width}")
    levels = []
    for cell in cells:
        xmin, ymin, xmax, ymax = cell.bounds
        height = ymax - ymin
        if height <= width:
            levels.append(np.array([(ymin + ymax) / 2]))
        else:
            count = 1 + math.ceil((height - width) / width - 1e-9)
            levels.append(np.linspace(ymin + width / 2, ymax - width / 2, count))
    ys = np.concatenate(levels) if levels else np.zeros(0)
    owner = np.repeat(np.arange(len(cells)), [len(y) for y in levels])
    lo, hi = _strip_extents(cells, owner, ys - width / 2, ys + width / 2)
    out = []
    for k in range(len(cells)):
        ok = (owner == k) & (hi > lo)
        lines = np.empty((int(ok.sum()), 2, 2))
        lines[:, 0, 0], lines[:, 1, 0] = lo[ok], hi[ok]
        lines[:, :, 1] = ys[ok, None]
        out.append(lines)
    return out


def _strip_extents(polygons: Sequence[Polygon], owner: np.ndarray, bottom: np.ndarray,
                   top: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x-range ``(lo, hi)`` ``[s]`` of ``polygons[owner[s]]`` within each horizontal strip ``bottom <= y <= top``.

    The extremes of a polygon's part in a strip lie at its vertices inside the strip or where its edges
    cross the strip's two sides, so they are found from the edges alone (vectorised over edges and strips, a
    strip meeting only its own polygon's).
    """
    rings = [(k, shapely.get_coordinates(r)) for k, p in enumerate(polygons) for r in (p.exterior, *p.interiors)]
    xy = np.concatenate([r for _, r in rings])
    of_point = np.concatenate([np.full(len(r), k) for k, r in rings])
    a = np.concatenate([r[:-1] for _, r in rings])
    b = np.concatenate([r[1:] for _, r in rings])
    of_edge = np.concatenate([np.full(len(r) - 1, k) for k, r in rings])
    candidates, inside = [xy[:, 0][None, :].repeat(len(bottom), 0)], [
        (xy[:, 1][None, :] >= bottom[:, None]) & (xy[:, 1][None, :] <= top[:, None])
        & (of_point[None, :] == owner[:, None])]
    dy = b[:, 1] - a[:, 1]
    own = of_edge[None, :] == owner[:, None]
    for level in (bottom, top):
        t = np.divide(level[:, None] - a[None, :, 1], dy[None, :], out=np.full((len(level), len(a)), -1.0),
                      where=dy[None, :] != 0)
        candidates.append(a[None, :, 0] + t * (b - a)[None, :, 0])
        inside.append((t >= 0) & (t <= 1) & own)
    x, ok = np.concatenate(candidates, axis=1), np.concatenate(inside, axis=1)
    return np.where(ok, x, np.inf).min(axis=1), np.where(ok, x, -np.inf).max(axis=1)


def region_sweeps(polygon: Polygon, width: float, angle_deg: float) -> Sweeps:
    """Decompose ``polygon`` (local m) for direction ``angle_deg`` and lay sweep lines of swath ``width`` in
    every cell."""
    angle = float(angle_deg) % 180.0
    cells: Cells = decompose(polygon, angle)
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    rotation = np.array([[c, s], [-s, c]])  # row vectors: local = rotated @ rotation
    return Sweeps(angle_deg=angle, width=float(width),
                  cells=tuple(lines @ rotation for lines in cells_sweep_lines(cells.cells, width)))


#: sweep directions are kept to this many decimals of a degree, so plan.json replays them exactly
ANGLE_DECIMALS = 3


def clipped(sweeps: Sweeps, keep_out, polygon: Polygon | None = None) -> Sweeps:
    """``sweeps`` with every line cut short where it would enter ``keep_out`` (a geometry, local m: the no-fly
    zones grown by their margins; a line spans its cell's extent across its whole swath, which on a curved or
    notched zone edge reaches over the zone), the part kept the longest; a line left with nothing dropped. What
    the shortened lines' swaths no longer see of ``polygon`` (the region) is flown by extra lines through each
    such part (:data:`FILL_MIN_SHARE` of a swath square or :data:`FILL_MIN_REGION_SHARE` of the region, the
    smaller), in the cell nearest to it. Unchanged for None."""
    if keep_out is None:
        return sweeps
    cells = []
    for lines in sweeps.cells:
        kept = [k for k in (_clip_line(line, keep_out) for line in lines) if k is not None]
        cells.append(np.array(kept, float).reshape(-1, 2, 2))
    if polygon is not None and any(len(c) for c in cells):
        cells = _filled(cells, polygon, keep_out, sweeps.width, sweeps.angle_deg)
    return Sweeps(angle_deg=sweeps.angle_deg, width=sweeps.width, cells=tuple(c for c in cells if len(c)))


#: a part of a region the clipped lines leave unseen is given its own line from this share of ``W^2`` up, or
#: from this share of the region's area (a small field a zone left little of), whichever is smaller (1 m^2 at least)
FILL_MIN_SHARE = 0.05
FILL_MIN_REGION_SHARE = 0.005


def _clip_line(line: np.ndarray, keep_out) -> np.ndarray | None:
    rest = shapely.LineString(line).difference(keep_out)
    parts = [g for g in getattr(rest, "geoms", [rest]) if isinstance(g, shapely.LineString) and g.length > 0]
    if not parts:
        return None
    a, b = np.asarray(max(parts, key=lambda g: g.length).coords)[[0, -1]]
    return np.array([a, b] if np.dot(b - a, line[1] - line[0]) >= 0 else [b, a])


def _filled(cells: list[np.ndarray], polygon: Polygon, keep_out, width: float, angle_deg: float) -> list[np.ndarray]:
    """``cells`` with a line through each part of ``polygon`` their swaths leave unseen."""
    seen = shapely.union_all([footprints(c, width) for c in cells if len(c)])
    rest = polygon.difference(seen)
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    along, across = np.array([c, s]), np.array([-s, c])
    cells = [c.copy() for c in cells]
    for part in getattr(rest, "geoms", [rest]):
        if not isinstance(part, Polygon) or part.area < max(min(FILL_MIN_SHARE * width * width,
                                                                 FILL_MIN_REGION_SHARE * polygon.area), 1.0):
            continue
        xy = shapely.get_coordinates(part)
        u = xy @ along
        middle = float(np.dot(np.asarray(part.representative_point().coords[0]), across))
        line = _clip_line(np.array([along * u.min() + across * middle, along * u.max() + across * middle]), keep_out)
        if line is None or np.linalg.norm(line[1] - line[0]) < 1e-6:
            continue
        near = min(range(len(cells)), key=lambda k: np.inf if not len(cells[k]) else
                   float(np.abs(cells[k].reshape(-1, 2) @ across - middle).min()))
        lines = np.concatenate([cells[near], line[None]])
        cells[near] = lines[np.argsort(lines[:, 0] @ across, kind="stable")]
    return cells


def sweep_direction(angle_deg: float) -> float:
    """``angle_deg`` as a sweep direction: in [0, 180) and rounded to 0.001 degrees (:data:`ANGLE_DECIMALS`),
    the resolution at which every direction, fixed or searched, is flown and recorded."""
    return round(float(angle_deg) % 180.0, ANGLE_DECIMALS) % 180.0


def candidate_angles(polygon: Polygon, step_deg: float = ANGLE_GRID_DEG, edges: int = 8) -> np.ndarray:
    """Sweep directions worth trying, degrees in [0, 180): the convex hull's edge directions (the minimum
    width direction is one of them), the directions of the polygon's ``edges`` longest edges, and a regular
    grid of ``step_deg``; directions closer than 0.5 degrees are tried once."""
    angles = [np.arange(0.0, 180.0, step_deg)]
    for ring, keep in ((polygon.convex_hull.exterior, None), (polygon.exterior, edges)):
        d = np.diff(np.asarray(ring.coords), axis=0)
        length = np.hypot(d[:, 0], d[:, 1])
        d = d[np.argsort(-length, kind="stable")[:keep]]
        d = d[np.hypot(d[:, 0], d[:, 1]) > 0]
        angles.insert(0, np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180.0)
    angles = np.concatenate(angles) % 180.0
    chosen: list[float] = []
    for a in angles:
        if all(min(abs(a - b), 180.0 - abs(a - b)) >= 0.5 for b in chosen):
            chosen.append(float(a))
    return np.array(chosen)


def best_sweeps(polygon: Polygon, width: float, objective: CoverageTime,
                angles: Sequence[float] | None = None, *, refine: int = REFINE,
                candidates: int | None = None) -> Sweeps:
    """The sweeps of ``polygon`` whose direction minimises ``objective``.

    Tries ``angles`` (default: :func:`candidate_angles`), then refines the ``refine`` best of them with a
    bounded scalar search (:func:`scipy.optimize.minimize_scalar`) within half a grid step either side,
    since with turns counted the best direction need not be an edge's. Directions are rounded to 0.001
    degrees (:func:`sweep_direction`). Ties go to the first candidate.

    An objective with a ``lower_bound(polygon, width, angles)`` (:meth:`CoverageTime.lower_bound`) has its
    candidates tried in the order of their bounds, and one whose bound exceeds the ``max(refine, 1)``-th best
    time found is not laid out: it could not be among the best, so the result is the same. ``candidates`` (None:
    all) tries only that many of the angles, those of lowest bound (the first ones without a bound): coarser. One
    angle left and none refined: its sweeps, without timing them.
    """
    angles = np.asarray(candidate_angles(polygon) if angles is None else angles, float)
    bound, best_of = getattr(objective, "lower_bound", None), max(refine, 1)
    lows = None if bound is None else bound(polygon, width, np.array([sweep_direction(a) for a in angles]))
    if candidates is not None and len(angles) > candidates:
        keep = np.arange(candidates) if lows is None else np.sort(np.argsort(lows, kind="stable")[:candidates])
        angles, lows = angles[keep], None if lows is None else lows[keep]
    if refine == 0 and len(angles) == 1:  # nothing to rank: the one direction's sweeps, its objective unneeded
        return region_sweeps(polygon, width, sweep_direction(angles[0]))
    tried: dict[float, tuple[float, Sweeps]] = {}
    rank: dict[float, int] = {}  # ties: the candidates in their order, then the refinement's directions in turn
    for k, a in enumerate(angles):
        rank.setdefault(sweep_direction(a), k)

    def cost(angle: float) -> float:
        angle = sweep_direction(angle)
        if angle not in tried:
            sweeps = region_sweeps(polygon, width, angle)
            tried[angle] = (objective(sweeps), sweeps)
            rank.setdefault(angle, len(angles) + len(tried))
        return tried[angle][0]

    if lows is None or len(angles) <= best_of:
        laid_out = range(len(angles))
    else:
        laid_out, kept = [], []  # kept: the best_of lowest times so far
        for k in np.argsort(lows, kind="stable"):
            if len(kept) == best_of and lows[k] > kept[-1]:
                continue
            laid_out.append(int(k))
            kept = sorted([*kept, cost(angles[k])])[:best_of]
    ranked = sorted(laid_out, key=lambda k: (cost(angles[k]), k))
    for k in ranked[:refine]:
        angle = angles[k]
        minimize_scalar(cost, bounds=(angle - ANGLE_GRID_DEG / 2, angle + ANGLE_GRID_DEG / 2), method="bounded",
                        options={"xatol": 0.2})
    best = min(tried, key=lambda a: (tried[a][0], rank[a]))
    return tried[best][1]


def serpentine(lines: np.ndarray, *, reverse: bool, flip: bool) -> np.ndarray:
    """One cell's lines ``[k, 2, 2]`` in boustrophedon flying order: from the last line if ``reverse``, the
    first line flown backwards if ``flip``, and every next line in the opposite direction."""
    order = lines[::-1] if reverse else lines
    flown = order.copy()
    backwards = np.arange(len(order)) % 2 == (0 if flip else 1)
    flown[backwards] = order[backwards][:, ::-1]
    return flown


def flying_order(sweeps: Sweeps, start: tuple[float, float] | None = None,
                 end: tuple[float, float] | None = None) -> np.ndarray:
    """All lines ``[k, 2, 2]`` in the order and direction flown, coming from ``start`` and going on to ``end``.

    Each cell is flown as a serpentine from one of its four corners; the order of the cells and their
    corners minimise the distance flown from ``start`` (if given) through every cell to ``end`` (if given):
    exactly (dynamic programming over subsets) up to :data:`EXACT_CELLS` cells, greedily (nearest next
    entry, every first cell tried) beyond. Local m.
    """
    chain, _ = chain_cells(sweeps, start, end)
    return np.concatenate(chain) if chain else np.zeros((0, 2, 2))


#: up to this many cells the cell order is exact (beyond, and in the angle search beyond the second value, greedy)
EXACT_CELLS = 9
OBJECTIVE_EXACT_CELLS = 4


def chain_cells(sweeps: Sweeps, start, end, exact_cells: int = EXACT_CELLS) -> tuple[list[np.ndarray], float]:
    """The flown cells in order and the distance of everything but the sweep lines (approach, cross-legs,
    moves between cells, departure)."""
    options = [_serpentines(lines) for lines in sweeps.cells if len(lines)]   # per cell [4, lines, 2, 2]
    k = len(options)
    if k == 0:
        return [], 0.0
    entries = np.array([opts[:, 0, 0] for opts in options])      # [k, 4, 2]
    exits = np.array([opts[:, -1, 1] for opts in options])       # [k, 4, 2]
    inner = np.array([_cross_legs(opts) for opts in options])    # [k, 4] cross-legs
    first = (np.linalg.norm(entries - np.asarray(start, float), axis=2) if start is not None
             else np.zeros((k, 4))) + inner
    last = np.linalg.norm(exits - np.asarray(end, float), axis=2) if end is not None else np.zeros((k, 4))
    # move[c, o, d, p]: from the exit of cell c flown as option o to the entry of cell d as option p
    move = np.linalg.norm(exits[:, :, None, None, :] - entries[None, None, :, :, :], axis=4) + inner[None, None]
    picks = _exact_order(first, last, move) if k <= exact_cells else _greedy_order(first, last, move)
    cost = first[picks[0]] + sum(move[a + b] for a, b in zip(picks[:-1], picks[1:])) + last[picks[-1]]
    return [options[c][o] for c, o in picks], float(cost)


def _serpentines(lines: np.ndarray) -> np.ndarray:
    """The four :func:`serpentine` orders ``[4, k, 2, 2]`` of one cell's lines ``[k, 2, 2]``: (reverse, flip) =
    (no, no), (no, yes), (yes, no), (yes, yes)."""
    order = np.stack([lines, lines, lines[::-1], lines[::-1]])
    odd = np.arange(len(lines)) % 2 == 1
    backwards = np.stack([odd, ~odd, odd, ~odd])[:, :, None, None]
    return np.where(backwards, order[:, :, ::-1], order)


def _cross_legs(orders: np.ndarray) -> np.ndarray:
    """The length of the moves between consecutive lines of each of ``orders`` ``[o, k, 2, 2]``, m ``[o]``."""
    gaps = orders[:, 1:, 0] - orders[:, :-1, 1]
    return np.linalg.norm(gaps, axis=2).sum(axis=1)


def _exact_order(first: np.ndarray, last: np.ndarray, move: np.ndarray) -> list[tuple[int, int]]:
    """Held-Karp over cells with four corner options each; ties go to the lower cell and option."""
    k = first.shape[0]
    if k == 1:  # what the programme below finds for one cell
        return [(0, int(np.argmin(first[0] + last[0])))]
    flat = move.reshape(4 * k, k, 4)
    cells = np.arange(k)
    best = np.full((1 << k, k, 4), np.inf)
    back = np.full((1 << k, k, 4), -1)
    best[1 << cells, cells] = first
    masks = np.arange(1 << k)
    inside = (masks[:, None] >> cells & 1).astype(bool)                      # [2^k, k]
    size = inside.sum(axis=1)
    # (subset, cell added) has one predecessor, the subset: every subset of one size is extended at once
    for count in range(1, k):
        layer = masks[size == count]
        reach = best[layer].reshape(len(layer), -1)[:, :, None, None] + flat[None]   # [s, 4k, k, 4]
        src, cost = reach.argmin(axis=1), reach.min(axis=1)                          # [s, k, 4]
        at, out = np.nonzero(~inside[layer])
        nxt = layer[at] | (1 << out)
        best[nxt, out] = cost[at, out]
        back[nxt, out] = src[at, out]
    mask = (1 << k) - 1
    c, o = divmod(int(np.argmin(best[mask] + last)), 4)
    picks = [(c, o)]
    while back[mask, c, o] >= 0:
        previous = divmod(int(back[mask, c, o]), 4)
        mask &= ~(1 << c)
        c, o = previous
        picks.append((c, o))
    return picks[::-1]


def _greedy_order(first: np.ndarray, last: np.ndarray, move: np.ndarray) -> list[tuple[int, int]]:
    """Nearest next entry from every possible first (cell, option), all chains at once; the cheapest chain
    (ties to the lowest first cell and option)."""
    k = first.shape[0]
    starts = np.arange(4 * k)
    cell, option = np.divmod(starts, 4)
    cost = first.reshape(-1).copy()
    left = np.ones((4 * k, k), bool)
    left[starts, cell] = False
    chains = [np.column_stack([cell, option])]
    for _ in range(k - 1):
        step = np.where(left[:, :, None], move[cell, option], np.inf).reshape(4 * k, -1)   # [starts, 4k]
        pick = step.argmin(axis=1)
        cost += step[starts, pick]
        cell, option = np.divmod(pick, 4)
        left[starts, cell] = False
        chains.append(np.column_stack([cell, option]))
    cost += last[cell, option]
    best = int(np.argmin(cost))
    return [(int(c[best, 0]), int(c[best, 1])) for c in chains]


def footprints(lines: np.ndarray, width: float):
    """The union of the ``width``-wide rectangular footprints of ``lines`` ``[k, 2, 2]`` (shapely geometry)."""
    strips = [shapely.LineString(line).buffer(width / 2, cap_style="flat") if _lengths(line[None])[0] > 0
              else shapely.Point(line[0]).buffer(width / 2) for line in lines]
    # snap rounding at 1 um: GEOS's plain union can drop strips that exactly touch each other
    return shapely.union_all(strips, grid_size=1e-6)


def _lengths(lines: np.ndarray) -> np.ndarray:
    return np.linalg.norm(lines[:, 1] - lines[:, 0], axis=1) if len(lines) else np.zeros(0)
