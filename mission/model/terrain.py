"""The ground under a survey: an elevation model (:class:`Grid`, heights AMSL on a regular grid in the file's
own CRS) seen from the scenario's local frame (:class:`Terrain`), with the scenario's ``terrain:`` settings.

Heights between samples are bilinear in the grid's own coordinates (as QGroundControl and ArduPilot's terrain
database interpolate); a point outside the grid or next to a void sample has no height (NaN). Reading the files
is :mod:`mission.inputs.dem`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from mission.model.geodesy import Origin

#: ``terrain.tolerance`` when not given: how far (m) the height above ground may stray from the UAV's altitude
DEFAULT_TOLERANCE = 5.0
#: ``terrain.clearance`` when not given: the least height (m) above the ground a transit keeps
DEFAULT_CLEARANCE = 30.0
#: transits are lifted this much above the clearance, m: the ground between two samples may rise a little above
#: both (bilinear), and an autopilot's altitude holds to about a metre
LIFT_PAD_M = 1.0
#: metres per degree of latitude (WGS-84 mean), to state a geographic grid's spacing in metres
_M_PER_DEG = 111_320.0
#: the finest step, m, a leg over the ground is sampled at (a LiDAR model's half-metre pixels; a model finer still is
#: sampled no finer: its heights within half a metre of each other)
MIN_SPACING_M = 0.5


@dataclass(frozen=True, eq=False)
class Grid:
    """Heights AMSL on a regular grid.

    Attributes
    ----------
    heights
        ``[rows, cols]`` m above mean sea level, float64, NaN where the file has a void.
    crs
        the CRS of the grid's coordinates, as pyproj reads it (``"EPSG:4326"``, a WKT or PROJ string).
    x0, y0
        CRS coordinates of the sample at row 0, column 0 (degrees lon/lat for a geographic CRS, else metres).
    dx, dy
        step from one column and one row to the next, in CRS units (``dy < 0`` for a north-up grid).
    """

    heights: np.ndarray
    crs: str
    x0: float
    y0: float
    dx: float
    dy: float

    def __post_init__(self):
        heights = np.array(self.heights, dtype=float)
        if heights.ndim != 2 or min(heights.shape) < 2:
            raise ValueError(f"heights must be [rows >= 2, cols >= 2], got shape {heights.shape}")
        if not (self.dx != 0 and self.dy != 0 and math.isfinite(self.dx) and math.isfinite(self.dy)):
            raise ValueError(f"grid steps must be finite and non-zero, got {self.dx!r}, {self.dy!r}")
        heights.flags.writeable = False
        object.__setattr__(self, "heights", heights)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Grid):
            return NotImplemented
        return ((self.crs, self.x0, self.y0, self.dx, self.dy) == (other.crs, other.x0, other.y0, other.dx, other.dy)
                and np.array_equal(self.heights, other.heights, equal_nan=True))

    def __hash__(self) -> int:
        return hash((self.crs, self.x0, self.y0, self.dx, self.dy, self.heights.shape))

    @cached_property
    def geographic(self) -> bool:
        """True when the grid's coordinates are degrees (lon, lat)."""
        import pyproj

        return bool(pyproj.CRS.from_user_input(self.crs).is_geographic)

    @cached_property
    def wgs84(self) -> bool:
        """True when the grid's coordinates are WGS-84 lon/lat, the local frame's own: no transform needed (any
        other CRS, a geographic one on another datum included, is transformed)."""
        import pyproj

        crs = pyproj.CRS.from_user_input(self.crs)
        return bool(crs.is_geographic and crs.equals(pyproj.CRS.from_epsg(4326), ignore_axis_order=True))

    def sample(self, gx, gy) -> np.ndarray:
        """Bilinear heights m at CRS coordinates ``gx, gy`` (arrays broadcast); NaN outside the grid or where a
        void sample is one of the four around the point."""
        gx, gy = np.broadcast_arrays(np.asarray(gx, float), np.asarray(gy, float))
        rows, cols = self.heights.shape
        c = (gx - self.x0) / self.dx
        r = (gy - self.y0) / self.dy
        inside = (c >= 0) & (c <= cols - 1) & (r >= 0) & (r <= rows - 1)
        c0 = np.clip(np.floor(np.where(inside, c, 0.0)), 0, cols - 2).astype(int)
        r0 = np.clip(np.floor(np.where(inside, r, 0.0)), 0, rows - 2).astype(int)
        fc, fr = np.where(inside, c, 0.0) - c0, np.where(inside, r, 0.0) - r0
        h = self.heights
        top = h[r0, c0] * (1 - fc) + h[r0, c0 + 1] * fc
        bottom = h[r0 + 1, c0] * (1 - fc) + h[r0 + 1, c0 + 1] * fc
        value = top * (1 - fr) + bottom * fr
        return np.where(inside, value, np.nan)[()]


@dataclass(frozen=True)
class Terrain:
    """A scenario's ``terrain:``: its elevation model in the local frame and how the UAVs fly over it.

    Attributes
    ----------
    grid
        the elevation model.
    origin
        the scenario's origin: local (east, north) m are projected through it to the grid's CRS.
    source
        the DEM file it was read from.
    follow
        fly every sweep at the UAV's altitude above the ground (True), or keep altitudes above the base and
        only check the clearance (False).
    tolerance
        how far the height above ground along a sweep may stray from the UAV's altitude, m.
    clearance
        the least height above the ground of every transit, m.
    max_climb, max_descent
        vertical speed limits, m/s, over the airframe's own (None: the airframe's).
    base_amsl
        the ground at the base (the take-off point), m AMSL: a mission's altitudes above home plus this are
        its altitudes above mean sea level.
    """

    grid: Grid
    origin: Origin
    source: Path | None = field(default=None, compare=False)
    follow: bool = False
    tolerance: float = DEFAULT_TOLERANCE
    clearance: float = DEFAULT_CLEARANCE
    max_climb: float | None = None
    max_descent: float | None = None
    base_amsl: float = 0.0

    def height(self, x, y) -> np.ndarray:
        """Ground heights AMSL, m, at local ``x, y`` (east, north m; arrays broadcast); NaN where the model has
        none."""
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        lat, lon, _ = self.origin.to_geodetic(x, y)
        gx, gy = (lon, lat) if self.grid.wgs84 else self._from_lonlat(lon, lat)
        return self.grid.sample(gx, gy)

    def height_at(self, lat, lon) -> np.ndarray:
        """Ground heights AMSL, m, at geodetic ``lat, lon`` degrees (arrays broadcast); NaN where none."""
        lat, lon = np.broadcast_arrays(np.asarray(lat, float), np.asarray(lon, float))
        gx, gy = (lon, lat) if self.grid.wgs84 else self._from_lonlat(lon, lat)
        return self.grid.sample(gx, gy)

    def above_ground(self, x, y, z) -> np.ndarray:
        """Heights above the ground, m, of local points ``x, y`` at ``z`` m above home (arrays broadcast)."""
        return self.base_amsl + np.asarray(z, float) - self.height(x, y)

    def _from_lonlat(self, lon, lat):
        return _transformer(self.grid.crs).transform(lon, lat)

    @cached_property
    def spacing_m(self) -> float:
        """The model's sample spacing, m (the finer of its two directions, at the origin's latitude), at least
        :data:`MIN_SPACING_M`: the step its legs are sampled at (a finer one would only multiply the samples of a
        transit)."""
        dx, dy = abs(self.grid.dx), abs(self.grid.dy)
        if self.grid.geographic:
            dx, dy = dx * _M_PER_DEG * math.cos(math.radians(self.origin.lat)), dy * _M_PER_DEG
        return max(float(min(dx, dy)), MIN_SPACING_M)

    def along(self, a, b, step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The ground under the straight leg ``a -> b`` (local m): ``(s [k] m from a, heights [k] m AMSL)``,
        sampled at most ``step`` m apart (default: the model's spacing), both ends included."""
        a, b = np.asarray(a, float)[:2], np.asarray(b, float)[:2]
        length = float(np.linalg.norm(b - a))
        step = step if step is not None else self.spacing_m
        k = max(int(math.ceil(length / step)), 1) + 1
        s = np.linspace(0.0, length, k)
        u = (b - a) / length if length > 0 else np.zeros(2)
        return s, self.height(a[0] + s * u[0], a[1] + s * u[1])


@lru_cache(maxsize=8)
def _transformer(crs: str):
    """lon/lat (WGS-84) -> the grid's CRS, x/y order."""
    import pyproj

    return pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)
