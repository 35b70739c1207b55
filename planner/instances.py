"""Random instances as in the paper's Sect. 5.1 (docs/paper-reading.md, erratum 8).

Areas by UUniFast (Bini & Buttazzo), centres uniform in a square field, drag factors ``d_ij`` uniform in
``[d - delta, d + delta]`` with ``delta = min(d, 1 - d)`` and ``V_ij = d_ij Vmax_i``. The paper gives no total
area, field size or UAV ranges; the defaults chosen here (a 20 km square field whose area is ``A_total``, the
base at its centre, a moderately heterogeneous fleet with ``Vmax`` in 12-18 m/s, ``W`` in 15-25 m and ``H`` in
50-120 m) put the 4-UAV, ``u = 0.02`` completion times in the paper's range (about two hours).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.problem import Problem


@dataclass(frozen=True)
class InstanceSpec:
    """How to draw an instance. Lengths in m, speeds in m/s."""

    regions: int
    uavs: int
    area_ratio: float = 0.02
    drag: float = 0.9
    field_size: float = 20_000.0
    speed_range: tuple[float, float] = (12.0, 18.0)
    width_range: tuple[float, float] = (15.0, 25.0)
    altitude_range: tuple[float, float] = (50.0, 120.0)
    unscannable: float = 0.0
    """Fraction of (UAV, region) pairs made unscannable (``V_ij = 0``); every region keeps one UAV."""

    def __post_init__(self):
        if self.regions < 1 or self.uavs < 1:
            raise ValueError("regions and uavs must be >= 1")
        numbers = (self.area_ratio, self.drag, self.field_size, self.unscannable, *self.speed_range,
                   *self.width_range, *self.altitude_range)
        if not all(math.isfinite(v) for v in numbers):
            raise ValueError("every number must be finite")
        if not 0 < self.area_ratio <= 1:
            raise ValueError("area_ratio must lie in (0, 1]")
        if not 0 < self.drag <= 1:
            raise ValueError("drag must lie in (0, 1]")
        if self.field_size <= 0:
            raise ValueError("field_size must be > 0")
        for name in ("speed_range", "width_range", "altitude_range"):
            low, high = getattr(self, name)
            if not 0 < low <= high:
                raise ValueError(f"{name} must satisfy 0 < low <= high")
        if not 0 <= self.unscannable < 1:
            raise ValueError("unscannable must lie in [0, 1)")


@dataclass(frozen=True)
class Instance:
    """A drawn instance. ``centres [m, 2]`` m, ``areas [m]`` m^2, ``max_speed, altitude, scan_width [n]``,
    ``drag [n, m]`` (0 where a UAV cannot scan), ``base [2]`` m."""

    base: np.ndarray
    centres: np.ndarray
    areas: np.ndarray
    max_speed: np.ndarray
    altitude: np.ndarray
    scan_width: np.ndarray
    drag: np.ndarray

    def problem(self) -> Problem:
        return Problem(positions=np.vstack([self.base, self.centres]), area=self.areas,
                       max_speed=self.max_speed, scan_width=self.scan_width,
                       scan_speed=self.drag * self.max_speed[:, None])


def uunifast(count: int, total: float, rng: np.random.Generator) -> np.ndarray:
    """UUniFast: ``count`` non-negative ratios summing to ``total``, uniform over that simplex."""
    ratios = np.empty(count)
    remaining = total
    for j in range(count - 1):
        following = remaining * rng.random() ** (1.0 / (count - 1 - j))
        ratios[j] = remaining - following
        remaining = following
    ratios[-1] = remaining
    return ratios


def random_instance(spec: InstanceSpec, rng: np.random.Generator) -> Instance:
    """Draw one instance following ``spec``."""
    m, n = spec.regions, spec.uavs
    areas = uunifast(m, spec.area_ratio, rng) * spec.field_size**2
    areas = np.maximum(areas, 1e-6 * spec.area_ratio * spec.field_size**2)
    half = spec.field_size / 2
    centres = rng.uniform(-half, half, size=(m, 2))
    delta = min(spec.drag, 1 - spec.drag)
    drag = rng.uniform(spec.drag - delta, spec.drag + delta, size=(n, m))
    drag = np.where(drag > 0, drag, spec.drag)
    if spec.unscannable > 0:
        blocked = rng.random((n, m)) < spec.unscannable
        keeper = rng.integers(n, size=m)
        blocked[keeper, np.arange(m)] = False
        drag = np.where(blocked, 0.0, drag)
    return Instance(base=np.zeros(2), centres=centres, areas=areas,
                    max_speed=rng.uniform(*spec.speed_range, size=n),
                    altitude=rng.uniform(*spec.altitude_range, size=n),
                    scan_width=rng.uniform(*spec.width_range, size=n), drag=drag)
