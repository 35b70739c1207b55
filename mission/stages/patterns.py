"""What the flight-time cost model knows of one UAV, of the ways it can fly one region and of the regions'
shapes: the :class:`Vehicle`, its :class:`Patterns` and the :class:`Rectangles` the estimates are built on,
shared by the multirotor's timing (:mod:`mission.stages.multirotor_costs`) and the fixed wing's
(:mod:`mission.stages.wing_costs`)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from mission.model.scenario import UAV, Scenario
from mission.stages.wing_missions import Ends
from sim.airframe import Airframe


@dataclass(frozen=True)
class Patterns:
    """The ways one UAV can fly one region, ``P`` patterns; points local m, times s.

    Attributes
    ----------
    approach, leave
        ``[P, 2]`` where the transit into the pattern ends and where the transit out starts.
    time
        ``[P]`` from the start of the first pattern leg to the end of the last (internal corner blends
        included).
    first, last
        ``[P, 2]`` duration and lost time of the first and the last pattern leg (they blend with the transits).
    lines
        per pattern the sweep lines ``[k, 2, 2]`` in flying order (empty for an estimate).
    angle_deg
        the sweep direction, degrees counter-clockwise from east.
    exact
        True when timed on the exported sweeps, False for the rectangle estimate.
    """

    approach: np.ndarray
    leave: np.ndarray
    time: np.ndarray
    first: np.ndarray
    last: np.ndarray
    lines: tuple[np.ndarray, ...] = ()
    angle_deg: float = math.nan
    exact: bool = False
    entry_heading: np.ndarray | None = None
    """``[P]`` a fixed wing's heading at ``approach`` and (``exit_heading``) at ``leave``, radians
    counter-clockwise from east (None for a multirotor)."""
    exit_heading: np.ndarray | None = None
    order_index: tuple[int, ...] | None = None
    """each pattern's place among every flying order its model gives the region (what ``plan.json``'s ``pattern``
    records); None: its own place (every order timed)."""

    def index_of(self, pattern: int) -> int:
        """Where pattern ``pattern`` stands among every flying order of the region."""
        return pattern if self.order_index is None else self.order_index[pattern]

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """``[P, 3]`` entry and exit Dubins poses ``(x, y, heading)`` of a fixed wing's patterns."""
        return (np.column_stack([self.approach, self.entry_heading]),
                np.column_stack([self.leave, self.exit_heading]))


#: from this many regions on, the arcs between regions far apart are estimated on one pattern each (an ``arc_matrix``
#: with ``near``: :func:`mission.stages.multirotor_costs.arc_matrix`, :func:`mission.stages.wing_costs.arc_matrix`)
FAR_FROM = 300
#: the regions nearest each region whose arcs from and to it are always timed in full
NEAR_REGIONS = 100


def near_pairs(centres: np.ndarray, count: int | None = None) -> np.ndarray:
    """``[m, m]`` whether region ``k`` is among the ``count`` (default :data:`NEAR_REGIONS`) regions nearest region
    ``j`` (itself included) or ``j`` among ``k``'s, by the distance between their ``centres`` ``[m, 2]`` (local m):
    the pairs whose arcs every ``arc_matrix`` times in full (over every pattern end), whatever the distance."""
    m, count = len(centres), NEAR_REGIONS if count is None else count
    near = np.zeros((m, m), bool)
    if count >= m:
        near[:] = True
        return near
    gaps = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=2)
    nearest = np.argpartition(gaps, count - 1, axis=1)[:, :count]
    near[np.arange(m)[:, None], nearest] = True
    return near | near.T


def order_and_reverse(orders: Sequence[np.ndarray]) -> tuple[int, ...]:
    """The places among ``orders`` (flying orders ``[k, 2, 2]``) of the first and of the one flying it backwards (else
    the second): what the cheapest search times (``DirectionSearch.orders``), so that a route can enter the field
    where the first order leaves it."""
    if len(orders) < 2:
        return tuple(range(len(orders)))
    backwards = orders[0][::-1, ::-1]
    return 0, next((i for i in range(1, len(orders)) if np.array_equal(orders[i], backwards)), 1)


def fill_arcs(arcs: np.ndarray, ks: np.ndarray, costs, block_pairs: int, *, columns: bool) -> None:
    """Region-to-region arcs of an ``arc_matrix`` into ``arcs`` ``[m + 1, m + 1]``: the rows of regions ``ks``, and
    with ``columns`` their columns too, by ``costs(js [J, 1], targets [1, K])``, in blocks of about ``block_pairs``
    pairs (small enough that a block's arrays stay in the cache)."""
    m = len(arcs) - 1
    every = np.arange(m)
    block = max(1, block_pairs // m)
    for lo in range(0, len(ks), block):
        js = ks[lo:lo + block]
        arcs[js + 1, 1:] = costs(js[:, None], every[None, :])
    if columns:
        block = max(1, block_pairs // max(len(ks), 1))
        for lo in range(0, m, block):
            js = every[lo:lo + block]
            arcs[js[:, None] + 1, ks[None, :] + 1] = costs(js[:, None], ks[None, :])


def in_full(estimated: np.ndarray, js: np.ndarray, targets: np.ndarray, where: np.ndarray, full) -> np.ndarray:
    """``estimated`` ``[J, K]`` arcs from regions ``js`` ``[J, 1]`` to ``targets`` ``[1, K]``, those ``where`` holds
    replaced by ``full(js [Q], targets [Q])`` (the arcs timed over every pattern end)."""
    rows, cols = np.nonzero(where)
    if len(rows):
        estimated[rows, cols] = full(np.broadcast_to(js, estimated.shape)[rows, cols],
                                     np.broadcast_to(targets, estimated.shape)[rows, cols])
    return estimated


def matrix_rows(m: int, arcs: np.ndarray | None,
                changed: Iterable[int] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What an ``arc_matrix`` of ``m`` regions computes: ``(every region, the regions whose rows and columns are
    computed, the [m + 1, m + 1] matrix they go in)``: all of them in a new matrix, or, with the matrix before
    (``arcs``) and the regions ``changed`` since, those in it (ValueError with one of the two alone)."""
    if (arcs is None) != (changed is None):
        raise ValueError("arc_matrix: an update needs both the matrix before (arcs) and the changed regions")
    every = np.arange(m)
    if arcs is None:
        return every, every, np.zeros((m + 1, m + 1))
    return every, np.unique(np.fromiter(changed, int)), arcs


@dataclass(frozen=True)
class Vehicle:
    """What the cost model needs of one UAV: its scenario entry, airframe, take-off and landing times, s."""

    uav: UAV
    airframe: Airframe
    takeoff: float
    landing: float
    home: np.ndarray
    ends: Ends | None = None
    """a fixed wing's or VTOL's take-off and landing (None for a multirotor)."""
    obstacles: object | None = None
    """what it keeps out of at its altitude (:class:`mission.stages.routes.Obstacles`; None: nothing): its legs
    between fields are the shortest ways round."""
    terrain: object | None = None
    """the ground it follows (:class:`mission.model.terrain.Terrain` with ``follow``; None: a flat world)."""


@dataclass(frozen=True)
class Rectangles:
    """Every region's minimum rotated rectangle, ``m`` regions: ``corners [m, 4, 2]`` (local m), the unit
    vectors ``u`` along its long side and ``v`` along its short side ``[m, 2]`` (from ``corners[:, 0]``), the
    side lengths ``long_len``, ``short_len`` and the mean chord ``A / short_len`` (at most ``long_len``) ``[m]``, m."""

    corners: np.ndarray
    u: np.ndarray
    v: np.ndarray
    long_len: np.ndarray
    short_len: np.ndarray
    chord: np.ndarray

    @classmethod
    def of(cls, scenario: Scenario) -> Rectangles:
        rects = shapely.minimum_rotated_rectangle(np.array([r.polygon for r in scenario.regions], dtype=object))
        corners = np.array([np.asarray(r.exterior.coords)[:4] for r in rects])            # [m, 4, 2]
        area = np.array([r.area for r in scenario.regions])
        side_a, side_b = corners[:, 1] - corners[:, 0], corners[:, 3] - corners[:, 0]
        swap = np.linalg.norm(side_a, axis=1) < np.linalg.norm(side_b, axis=1)
        side_a, side_b = np.where(swap[:, None], side_b, side_a), np.where(swap[:, None], side_a, side_b)
        long_len, short_len = np.linalg.norm(side_a, axis=1), np.linalg.norm(side_b, axis=1)
        return cls(corners=corners, u=side_a / np.maximum(long_len, 1e-9)[:, None],
                   v=side_b / np.maximum(short_len, 1e-9)[:, None], long_len=long_len, short_len=short_len,
                   chord=np.minimum(area / np.maximum(short_len, 1e-9), long_len))

    def layout_angle(self, k: int, *fixed: float | None) -> float:
        """The direction, degrees, one layout of region ``k`` is swept in: the first of ``fixed`` that is not None,
        else its rectangle's long side."""
        return next((a for a in fixed if a is not None), math.degrees(math.atan2(self.u[k, 1], self.u[k, 0])))

    def line_layout(self, width: float) -> tuple[np.ndarray, np.ndarray]:
        """``[m]`` line counts and spacings (m, 0 for one line) of sweeps ``width`` m apart at most across each
        rectangle, the outer lines ``width / 2`` inside, as :func:`mission.stages.sweeps.sweep_lines` lays them."""
        lines = np.where(self.short_len <= width, 1, np.ceil((self.short_len - width) / width - 1e-9) + 1)
        return lines, np.where(lines > 1, (self.short_len - width) / np.maximum(lines - 1, 1), 0.0)

    def pattern_ends(self, width: float, lines: np.ndarray, offset: np.ndarray, length: np.ndarray, extra=0.0):
        """Where the four corner patterns of each rectangle start and end: lines of ``length`` m (``[m]``) from
        ``offset`` m along ``u``, ``lines`` of them across, each run ``extra`` m further out at both ends.
        Returns ``[m, 4, 2]`` entry and exit points and ``[m, 4]`` whether the first (last) line runs along ``u``
        (else against it)."""
        near = np.where(lines > 1, width / 2, self.short_len / 2)
        far = np.where(lines > 1, self.short_len - width / 2, self.short_len / 2)
        odd = lines % 2 == 1
        corner, extra = self.corners[:, 0], np.broadcast_to(np.asarray(extra, float), lines.shape)
        approach, leave, along_in, along_out = [], [], [], []
        for end_side in (0, 1):
            for stack_side in (0, 1):
                across_in, across_out = (near, far) if stack_side == 0 else (far, near)
                out_end = np.where(odd, 1 - end_side, end_side)
                start = offset + end_side * length - (1 - 2 * end_side) * extra
                stop = offset + out_end * length + (2 * out_end - 1) * extra
                approach.append(corner + self.u * start[:, None] + self.v * across_in[:, None])
                leave.append(corner + self.u * stop[:, None] + self.v * across_out[:, None])
                along_in.append(np.full(len(lines), end_side == 0))
                along_out.append(out_end == 1)
        return (np.stack(approach, axis=1), np.stack(leave, axis=1), np.stack(along_in, axis=1),
                np.stack(along_out, axis=1))
