"""The immutable coverage problem: a fleet, a set of regions and their times (the paper's model, Sect. 3.1, or
given ones)."""

from __future__ import annotations

import dataclasses
import mmap
from dataclasses import dataclass, field

import numpy as np

OBJECTIVES = ("scanned", "landed")
"""What a UAV's finish time is: the end of its last scan (the paper's), or its return to the base."""


def _frozen(array, dtype=float) -> np.ndarray:
    out = np.array(array, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


def _owned_frozen(array: np.ndarray) -> np.ndarray:
    """``array`` (freshly built here, no one else holds it) made read-only without a copy."""
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Problem:
    """Heterogeneous multi-UAV coverage problem of ``n`` UAVs and ``m`` regions.

    Node 0 is the take-off base, node ``j + 1`` is region ``j``. All arrays are read-only.

    Parameters
    ----------
    positions
        ``[m + 1, 2]`` base then region centres, local east/north metres.
    area
        ``[m]`` scan area ``A_j`` of each region, m^2; 0 makes the region a point to visit (scan time 0 when
        derived by Eq. 1), which is how routing benchmarks (TSP, mTSP) are expressed.
    max_speed
        ``[n]`` transit speed ``Vmax_i``, m/s.
    scan_width
        ``[n]`` camera swath ``W_i``, m.
    scan_speed
        ``[n, m]`` scan speed ``V_ij``, m/s; 0 where UAV ``i`` cannot scan region ``j``.
    distance
        optional ``[m + 1, m + 1]`` flight distances ``D``, m; Euclidean between ``positions`` if omitted.
        Planners use it only where the paper orders or groups regions by distance, never for times.
    uav_ids, region_ids
        names for reports; default ``U1..Un`` and ``R1..Rm``.
    scan_time
        optional ``[n, m]`` time ``TS_ij`` UAV ``i`` takes to scan region ``j``, s: finite and >= 0 where
        ``V_ij > 0``, ``inf`` exactly where ``V_ij = 0``. If omitted, ``A_j / (V_ij W_i)`` (Eq. 1).
    flight_time
        optional ``[n, m + 1, m + 1]`` transit time ``TF_ijk`` of UAV ``i`` from the end of node ``j``'s scan
        to the start of node ``k``'s, s, finite and >= 0; row 0 starts at the take-off command (the climb
        included), column 0 is the return to the base (the landing included where the costs model it). It
        need be neither symmetric nor metric. If omitted, ``D_jk / Vmax_i`` (Eq. 2).
    objective
        ``"scanned"`` (the paper's): a UAV finishes at the end of its last scan; ``"landed"``: its finish
        includes the return ``TF_i,last,0``. A UAV with an empty route finishes at 0 either way.
    endurance
        optional :class:`planner.sorties.Endurance`: per UAV the flight time one battery allows, the swap time
        and the batteries; a UAV with a finite budget flies its route in sorties (:mod:`planner.sorties`) and
        finishes at its last landing. Needs ``objective="landed"``.

    The given times are copied, except a flight-time table handed over read-only in memory of its own (or of an
    mmap of its own), which is shared; only these arrays, never ``distance / max_speed``, are what planners
    optimise.
    """

    positions: np.ndarray
    area: np.ndarray
    max_speed: np.ndarray
    scan_width: np.ndarray
    scan_speed: np.ndarray
    distance: np.ndarray | None = None
    uav_ids: tuple[str, ...] = ()
    region_ids: tuple[str, ...] = ()
    scan_time: np.ndarray | None = field(default=None, repr=False)
    flight_time: np.ndarray | None = field(default=None, repr=False)
    objective: str = "scanned"
    endurance: object | None = field(default=None, repr=False)
    _euclidean: bool = field(init=False, repr=False, compare=False)
    _derived_scan: bool = field(init=False, repr=False, compare=False)
    _derived_flight: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        positions = _frozen(self.positions)
        area = _frozen(self.area)
        max_speed = _frozen(self.max_speed)
        scan_width = _frozen(self.scan_width)
        scan_speed = _frozen(self.scan_speed)
        m, n = area.shape[0] if area.ndim == 1 else -1, max_speed.shape[0] if max_speed.ndim == 1 else -1
        if m < 1 or n < 1:
            raise ValueError("area and max_speed must be non-empty 1-D arrays")
        if positions.shape != (m + 1, 2):
            raise ValueError(f"positions must have shape ({m + 1}, 2), got {positions.shape}")
        if scan_width.shape != (n,) or scan_speed.shape != (n, m):
            raise ValueError(f"scan_width must be ({n},) and scan_speed ({n}, {m})")
        arrays = {"positions": positions, "area": area, "max_speed": max_speed,
                  "scan_width": scan_width, "scan_speed": scan_speed}
        for name, value in arrays.items():
            if not np.all(np.isfinite(value)):
                raise ValueError(f"{name} must be finite")
        if np.any(area < 0):
            raise ValueError("area must be >= 0")
        if np.any(max_speed <= 0) or np.any(scan_width <= 0):
            raise ValueError("max_speed and scan_width must be positive")
        if np.any(scan_speed < 0) or np.any(scan_speed > max_speed[:, None] * (1 + 1e-9)):
            raise ValueError("scan_speed must lie in [0, max_speed]")
        if np.any((scan_speed > 0).sum(axis=0) == 0):
            raise ValueError("every region needs at least one UAV with scan_speed > 0")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}")
        if self.endurance is not None:
            budget = np.asarray(self.endurance.budget)
            if budget.shape != (n,):
                raise ValueError(f"endurance must give {n} UAVs, got {budget.shape}")
            if np.isfinite(budget).any() and self.objective != "landed":
                raise ValueError("an endurance needs objective 'landed' (sorties end at their landing)")
        if self.distance is None:
            distance = _euclidean(positions)
        else:
            distance = np.array(self.distance, dtype=float)
            if distance.shape != (m + 1, m + 1) or np.any(distance < 0) or not np.all(np.isfinite(distance)):
                raise ValueError(f"distance must be a finite non-negative ({m + 1}, {m + 1}) array")
        distance = _owned_frozen(distance)  # built or copied here: no one else holds it
        set_("_euclidean", self.distance is None)
        uav_ids = tuple(self.uav_ids) or tuple(f"U{i + 1}" for i in range(n))
        region_ids = tuple(self.region_ids) or tuple(f"R{j + 1}" for j in range(m))
        if len(uav_ids) != n or len(region_ids) != m:
            raise ValueError("uav_ids and region_ids must name every UAV and region")
        set_("_derived_scan", self.scan_time is None)
        set_("_derived_flight", self.flight_time is None)
        if self.scan_time is None:
            with np.errstate(divide="ignore"):
                scan_time = np.where(scan_speed > 0, area[None, :] / (scan_speed * scan_width[:, None]), np.inf)
        else:
            scan_time = _checked_scan_time(self.scan_time, scan_speed > 0)
        if self.flight_time is None:
            flight_time = distance[None, :, :] / max_speed[:, None, None]
        else:
            flight_time = _checked_flight_time(self.flight_time, n, m)
        for name, value in {**arrays, "distance": distance, "uav_ids": uav_ids, "region_ids": region_ids,
                            "scan_time": _owned_frozen(scan_time),
                            "flight_time": _owned_frozen(flight_time)}.items():
            set_(name, value)

    @property
    def num_uavs(self) -> int:
        return self.max_speed.shape[0]

    @property
    def num_regions(self) -> int:
        return self.area.shape[0]

    @property
    def can_scan(self) -> np.ndarray:
        """``[n, m]`` boolean, ``V_ij > 0``."""
        return self.scan_speed > 0

    @property
    def sorties(self) -> bool:
        """True when some UAV's flights are limited by its battery (routes are split into sorties)."""
        return self.endurance is not None and bool(np.isfinite(self.endurance.budget).any())

    @property
    def landed(self) -> bool:
        """True when finish times include the return to the base (``objective == "landed"``)."""
        return self.objective == "landed"

    def replace(self, **changes) -> Problem:
        """A new problem with some fields changed.

        Derived data follow the new fields: a Euclidean ``distance`` and times derived by Eq. 1-2 are
        recomputed. Times given explicitly are kept as they are (changing ``scan_speed`` or ``max_speed``
        does not rescale them) unless ``scan_time`` / ``flight_time`` are among the changes; pass ``None``
        to derive them again.
        """
        for name, derived in (("distance", self._euclidean), ("scan_time", self._derived_scan),
                              ("flight_time", self._derived_flight)):
            if derived and name not in changes:
                changes[name] = None
        return dataclasses.replace(self, **changes)


def _euclidean(positions: np.ndarray) -> np.ndarray:
    """``[k, k]`` distances between ``positions`` ``[k, 2]``, bitwise ``np.linalg.norm`` of their differences, in two
    ``[k, k]`` arrays (the norm's ``[k, k, 2]`` temporaries take six: 1.2 GB at 5000 regions)."""
    x, y = positions[:, 0], positions[:, 1]
    distance = np.subtract(x[:, None], x[None, :])
    np.multiply(distance, distance, out=distance)
    dy = np.subtract(y[:, None], y[None, :])
    np.multiply(dy, dy, out=dy)
    np.add(distance, dy, out=distance)
    del dy
    return np.sqrt(distance, out=distance)


def _checked_scan_time(value, can_scan: np.ndarray) -> np.ndarray:
    """``value`` as a float array after checking it is a valid ``[n, m]`` scan-time table."""
    scan = np.array(value, dtype=float)
    if scan.shape != can_scan.shape:
        raise ValueError(f"scan_time must have shape {can_scan.shape}, got {scan.shape}")
    if np.isnan(scan).any():
        raise ValueError("scan_time must not be NaN")
    if not np.all(np.isfinite(scan[can_scan])) or np.any(scan[can_scan] < 0):
        raise ValueError("scan_time must be finite and >= 0 where scan_speed > 0")
    if not np.all(np.isposinf(scan[~can_scan])):
        raise ValueError("scan_time must be inf exactly where scan_speed == 0")
    return scan


def _checked_flight_time(value, n: int, m: int) -> np.ndarray:
    """``value`` as a float array after checking it is a valid ``[n, m + 1, m + 1]`` flight-time table."""
    if isinstance(value, np.ndarray) and value.dtype == float and not value.flags.writeable and (
            value.flags.owndata or isinstance(value.base, mmap.mmap)):
        # read-only already (another problem's, or handed over frozen), its memory its own or an mmap's of its own
        # (the shared memory a builder's worker processes wrote): shared, not copied
        flight = value
    else:
        flight = np.array(value, dtype=float)
    if flight.shape != (n, m + 1, m + 1):
        raise ValueError(f"flight_time must have shape ({n}, {m + 1}, {m + 1}), got {flight.shape}")
    # two reductions, no [n, m + 1, m + 1] temporaries (a NaN or an inf anywhere makes one of them not finite)
    low, high = (flight.min(), flight.max()) if flight.size else (0.0, 0.0)
    if not (np.isfinite(low) and np.isfinite(high)):
        raise ValueError("flight_time must be finite (no NaN or inf)")
    if low < 0:
        raise ValueError("flight_time must be >= 0")
    return flight
