"""Elevation models from files: SRTM ``.hgt`` / ``.hgt.zip`` tiles and single-band GeoTIFFs, read into a
:class:`~mission.model.terrain.Grid`; a GeoTIFF writer that round-trips a grid; and a synthetic hilly DEM for
generated scenarios (``generate --terrain``).

Every failure to read is a :class:`DemError` with a one-line message naming the file, raised before a file
larger than :data:`MAX_SAMPLES` samples is read whole. GeoTIFF georeferencing follows OGC GeoTIFF 1.1
(19-008r4): raster (I, J) -> model (X, Y) through ModelTiepointTag + ModelPixelScaleTag (``X = X_t + (I - I_t)
Sx``, ``Y = Y_t - (J - J_t) Sy``) or ModelTransformationTag (a 4 x 4 row-major matrix); with PixelIsArea the
raster point (0, 0) is the outer corner of the first pixel, so its sample sits at (0.5, 0.5), with PixelIsPoint
at (0, 0).
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import re
import stat
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np

from mission.model.geodesy import Origin
from mission.model.terrain import Grid

#: the most samples a DEM may have (a 3601 x 3601 SRTM1 tile is 13 million): larger files are refused unread
MAX_SAMPLES = 50_000_000
#: SRTM's void value, and the GDAL_NODATA the writer gives voids
VOID = -32768
#: the heights an elevation model's samples may have, m AMSL (the Dead Sea's shore at -430 m, Everest at 8849 m): a
#: sample beyond them is a void its file does not mark (-9999 without a GDAL_NODATA tag), never ground to fly over
MIN_ELEVATION, MAX_ELEVATION = -500.0, 9000.0
#: SRTM3 (3 arc-second) and SRTM1 (1 arc-second) tiles: samples a side
HGT_SIZES = (1201, 3601)
#: the TIFF tags of GeoTIFF (OGC 19-008r4) and GDAL's no-data tag
PIXEL_SCALE, TIEPOINT, TRANSFORMATION, GEOKEYS, GDAL_NODATA = 33550, 33922, 34264, 34735, 42113
#: GeoKeys: GTModelTypeGeoKey, GTRasterTypeGeoKey, GeodeticCRSGeoKey (GeographicTypeGeoKey), ProjectedCRSGeoKey
MODEL_TYPE, RASTER_TYPE, GEOGRAPHIC_TYPE, PROJECTED_TYPE = 1024, 1025, 2048, 3072
MODEL_PROJECTED, MODEL_GEOGRAPHIC = 1, 2
PIXEL_IS_AREA, PIXEL_IS_POINT = 1, 2
USER_DEFINED = 32767
#: metres per degree of latitude (WGS-84 mean), for the synthetic DEM's spacing in degrees
M_PER_DEG = 111_320.0
#: the synthetic DEM covers the bounds asked for plus at least this, m
SYNTHETIC_MARGIN = 500.0
#: ... in at most this many samples (its spacing grows to fit: 16 MB as float32)
SYNTHETIC_MAX_SAMPLES = 4_000_000
#: the steepest ground of the synthetic DEM (rise over run): a multirotor follows it at survey speed
SYNTHETIC_MAX_SLOPE = 0.20

_HGT_NAME = re.compile(r"([NS])(\d{2})([EW])(\d{3})", re.IGNORECASE)


class DemError(ValueError):
    """An elevation model that cannot be read; ``str()`` is one line, ``"file: message"``."""

    def __init__(self, path: str | Path, message: str):
        self.path, self.message = Path(path), message
        super().__init__(f"{Path(path).name}: {message}")


def read_dem(path: Path) -> Grid:
    """The elevation model in ``path``: an SRTM ``.hgt`` / ``.hgt.zip`` tile or a GeoTIFF (``.tif``, ``.tiff``).

    Returns a :class:`Grid` of heights m AMSL (float64, NaN voids). Raises :class:`DemError` naming the file
    for a file that cannot be read, is not what its name says, has more than :data:`MAX_SAMPLES` samples, is
    under 2 x 2 or is all void.
    """
    path = Path(path)
    name = path.name.lower()
    try:
        info = os.stat(path)
    except OSError as exc:
        raise DemError(path, f"cannot be read ({exc.strerror or exc})") from None
    if not stat.S_ISREG(info.st_mode):  # a FIFO is never opened, so nothing blocks
        raise DemError(path, "is a folder, not a file" if stat.S_ISDIR(info.st_mode) else
                       "not a regular file (a device, FIFO or socket is not read)")
    if name.endswith(".hgt.zip"):
        grid = _read_hgt_zip(path)
    elif name.endswith(".hgt"):
        corner = _hgt_corner(path, path.name)
        grid = _hgt_grid(path, _read_limited(path, 2 * max(HGT_SIZES) ** 2), corner)
    elif name.endswith((".tif", ".tiff")):
        grid = _read_geotiff(path)
    else:
        raise DemError(path, "unknown elevation model format (expected .hgt, .hgt.zip, .tif or .tiff)")
    finite = np.isfinite(grid.heights)
    if not finite.any():
        raise DemError(path, "every sample is void")
    wild = finite & ((grid.heights < MIN_ELEVATION) | (grid.heights > MAX_ELEVATION))
    if wild.any():
        row, col = (int(v) for v in np.argwhere(wild)[0])
        raise DemError(path, f"a height of {grid.heights[row, col]:g} m at row {row}, column {col}, outside "
                             f"[{MIN_ELEVATION:g}, {MAX_ELEVATION:g}] m AMSL: a void the file does not mark? "
                             f"({int(wild.sum())} such samples; give the file its GDAL_NODATA)")
    return grid


def _read_limited(path: Path, most: int) -> bytes:
    """The bytes of ``path``, refused unread when it holds more than ``most``."""
    try:
        size = path.stat().st_size
        if size > most:
            raise DemError(path, f"not an SRTM tile: {size} bytes (a tile has {_hgt_bytes()})")
        with open(path, "rb") as file:
            return file.read(most + 1)
    except OSError as exc:
        raise DemError(path, f"cannot be read ({exc.strerror or exc})") from None


def _hgt_bytes() -> str:
    return " or ".join(f"{2 * n * n} ({n} x {n})" for n in HGT_SIZES)


def _hgt_corner(path: Path, name: str) -> tuple[float, float]:
    """(lat, lon) degrees of the south-west corner a tile's name gives (``N47E010``, ``S12W077``)."""
    match = _HGT_NAME.match(name)
    if match is None:
        raise DemError(path, f"not an SRTM tile name: {name!r} (expected its south-west corner, as N47E010.hgt)")
    ns, lat, ew, lon = match.groups()
    lat = int(lat) * (-1 if ns.upper() == "S" else 1)
    lon = int(lon) * (-1 if ew.upper() == "W" else 1)
    if not (-90 <= lat <= 89 and -180 <= lon <= 179):
        raise DemError(path, f"not an SRTM tile name: {name!r} (corner outside the globe)")
    return float(lat), float(lon)


def _hgt_grid(path: Path, data: bytes, corner: tuple[float, float]) -> Grid:
    """The grid of an SRTM tile's bytes: big-endian int16 rows north to south, samples at the grid points."""
    n = next((n for n in HGT_SIZES if len(data) == 2 * n * n), None)
    if n is None:
        raise DemError(path, f"not an SRTM tile: {len(data)} bytes (a tile has {_hgt_bytes()})")
    raw = np.frombuffer(data, dtype=">i2").reshape(n, n)
    heights = np.where(raw == VOID, np.nan, raw.astype(float))
    lat, lon = corner
    return Grid(heights=heights, crs="EPSG:4326", x0=lon, y0=lat + 1.0, dx=1.0 / (n - 1), dy=-1.0 / (n - 1))


def _read_hgt_zip(path: Path) -> Grid:
    """The one ``.hgt`` in a zip, its declared size checked before it is inflated."""
    most = 2 * max(HGT_SIZES) ** 2
    try:
        with zipfile.ZipFile(path) as archive:
            members = [m for m in archive.infolist() if not m.is_dir()]
            tiles = [m for m in members if m.filename.lower().endswith(".hgt")]
            if len(tiles) != 1:
                raise DemError(path, f"not an SRTM zip: it holds {len(tiles)} .hgt files, expected one")
            member = tiles[0]
            if member.file_size > most:
                raise DemError(path, f"not an SRTM tile: {member.filename} is {member.file_size} bytes "
                                     f"(a tile has {_hgt_bytes()})")
            with archive.open(member) as file:
                data = file.read(most + 1)
    except DemError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError, RuntimeError, ValueError) as exc:
        raise DemError(path, f"not a readable zip ({_one_line(exc)})") from None
    except OSError as exc:
        raise DemError(path, f"cannot be read ({exc.strerror or exc})") from None
    inner = Path(member.filename).name
    corner = _hgt_corner(path, inner) if _HGT_NAME.match(inner) else _hgt_corner(path, path.name)
    return _hgt_grid(path, data, corner)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def _read_geotiff(path: Path) -> Grid:
    import tifffile

    try:
        with _quiet_tifffile(), tifffile.TiffFile(path) as tif:
            if not tif.pages:
                raise DemError(path, "not a GeoTIFF: no image")
            page = tif.pages.first if hasattr(tif.pages, "first") else tif.pages[0]
            tags = {tag.code: tag.value for tag in page.tags.values()}
            if GEOKEYS not in tags:
                raise DemError(path, "not a GeoTIFF: no GeoKeyDirectoryTag")
            if page.samplesperpixel != 1 or len(page.shape) != 2:
                raise DemError(path, f"not a single-band elevation model: {page.samplesperpixel} bands, "
                                     f"shape {tuple(page.shape)}")
            if np.dtype(page.dtype).kind not in "iuf":
                raise DemError(path, f"not an elevation model: samples of type {np.dtype(page.dtype)}")
            rows, cols = page.shape
            if rows * cols > MAX_SAMPLES:
                raise DemError(path, f"too large: {rows} x {cols} samples, more than {MAX_SAMPLES:,}; "
                                     "crop it to the survey area")
            if rows < 2 or cols < 2:
                raise DemError(path, f"too small: {rows} x {cols} samples, at least 2 x 2 needed")
            crs, raster_type = _geokeys(path, tags[GEOKEYS])
            x0, y0, dx, dy = _georeference(path, tags, raster_type)
            nodata = _nodata(path, tags.get(GDAL_NODATA))
            data = page.asarray()
    except DemError:
        raise
    except (tifffile.TiffFileError, struct.error, ValueError, TypeError, KeyError, IndexError, zlib.error,
            ImportError, MemoryError) as exc:
        raise DemError(path, f"not a readable GeoTIFF ({_one_line(exc)})") from None
    except OSError as exc:
        raise DemError(path, f"cannot be read ({exc.strerror or exc})") from None
    data = np.asarray(data).reshape(rows, cols)
    heights = data.astype(float)
    if nodata is not None:
        heights[_is_nodata(data, nodata)] = np.nan
    heights[~np.isfinite(heights)] = np.nan
    return Grid(heights=heights, crs=crs, x0=x0, y0=y0, dx=dx, dy=dy)


@contextlib.contextmanager
def _quiet_tifffile():
    """tifffile's own warnings (a GDAL_NODATA it cannot parse, one out of its type's range) kept off stderr: what
    matters of them is checked here, and refused in one line naming the file."""
    logger = logging.getLogger("tifffile")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _geokeys(path: Path, directory) -> tuple[str, int]:
    """The CRS (``"EPSG:<code>"``) and the raster type of a GeoKeyDirectoryTag's SHORTs: a header
    (KeyDirectoryVersion, KeyRevision, MinorRevision, NumberOfKeys), then (KeyID, TIFFTagLocation, Count,
    Value_Offset) per key, the value inline when TIFFTagLocation is 0."""
    import pyproj

    values = [int(v) for v in np.atleast_1d(np.asarray(directory)).ravel()]
    if len(values) < 4 or values[0] != 1 or len(values) < 4 + 4 * values[3]:
        raise DemError(path, "not a GeoTIFF: a broken GeoKeyDirectoryTag")
    keys = {}
    for k in range(values[3]):
        key, location, _, value = values[4 + 4 * k: 8 + 4 * k]
        if location == 0:
            keys[key] = value
    model = keys.get(MODEL_TYPE)
    if model not in (None, MODEL_PROJECTED, MODEL_GEOGRAPHIC):
        raise DemError(path, f"unsupported GTModelTypeGeoKey {model} (only projected 1 or geographic 2)")
    if model is None:
        model = MODEL_PROJECTED if PROJECTED_TYPE in keys else MODEL_GEOGRAPHIC
    key_name = "ProjectedCRSGeoKey" if model == MODEL_PROJECTED else "GeographicTypeGeoKey"
    code = keys.get(PROJECTED_TYPE if model == MODEL_PROJECTED else GEOGRAPHIC_TYPE)
    if code is None or code in (0, USER_DEFINED):
        what = "missing" if code is None else ("user-defined" if code == USER_DEFINED else "undefined")
        raise DemError(path, f"no EPSG code for the CRS ({key_name} {what}); reproject it to an EPSG CRS")
    crs = f"EPSG:{code}"
    try:
        parsed = pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError:
        raise DemError(path, f"unknown CRS {crs} ({key_name})") from None
    if parsed.is_geographic != (model == MODEL_GEOGRAPHIC):
        raise DemError(path, f"{crs} is {'geographic' if parsed.is_geographic else 'not geographic'} but "
                             f"GTModelTypeGeoKey says {'geographic' if model == MODEL_GEOGRAPHIC else 'projected'}")
    raster = keys.get(RASTER_TYPE, PIXEL_IS_AREA)
    if raster not in (PIXEL_IS_AREA, PIXEL_IS_POINT):
        raise DemError(path, f"unsupported GTRasterTypeGeoKey {raster} (PixelIsArea 1 or PixelIsPoint 2)")
    return crs, raster


def _georeference(path: Path, tags: dict, raster_type: int) -> tuple[float, float, float, float]:
    """``x0, y0, dx, dy`` (CRS units) of the sample at row 0, column 0 and the steps per column and row."""
    half = 0.5 if raster_type == PIXEL_IS_AREA else 0.0
    if TRANSFORMATION in tags:
        m = [float(v) for v in np.asarray(tags[TRANSFORMATION], float).ravel()]
        if len(m) != 16:
            raise DemError(path, "not a GeoTIFF: ModelTransformationTag does not hold 16 values")
        if m[1] != 0 or m[4] != 0:
            raise DemError(path, "a rotated or sheared grid (ModelTransformationTag); only north-up grids")
        dx, dy = m[0], m[5]
        x0, y0 = m[3] + half * dx, m[7] + half * dy
    elif TIEPOINT in tags and PIXEL_SCALE in tags:
        tie = [float(v) for v in np.asarray(tags[TIEPOINT], float).ravel()]
        scale = [float(v) for v in np.asarray(tags[PIXEL_SCALE], float).ravel()]
        if len(tie) < 6 or len(scale) < 2:
            raise DemError(path, "not a GeoTIFF: a broken ModelTiepointTag or ModelPixelScaleTag")
        i, j, _, x, y, _ = tie[:6]
        dx, dy = scale[0], -scale[1]
        x0, y0 = x + (half - i) * dx, y + (half - j) * dy
    else:
        raise DemError(path, "not a GeoTIFF: no ModelTransformationTag, nor ModelTiepointTag with "
                             "ModelPixelScaleTag")
    if not all(math.isfinite(v) for v in (x0, y0, dx, dy)) or dx == 0 or dy == 0:
        raise DemError(path, f"not a GeoTIFF: a degenerate grid step {dx!r}, {dy!r}")
    return x0, y0, dx, dy


def _nodata(path: Path, value) -> float | None:
    if value is None:
        return None
    text = value.decode("ascii", "replace") if isinstance(value, bytes) else str(value)
    try:
        return float(text.strip().strip("\x00"))
    except ValueError:
        raise DemError(path, f"a GDAL_NODATA that is not a number: {text.strip()!r}") from None


def _is_nodata(data: np.ndarray, nodata: float) -> np.ndarray:
    """Where ``data`` holds ``nodata`` as its own type stores it (a float32 file's -3.4e38 included)."""
    if math.isnan(nodata):
        return np.isnan(data) if data.dtype.kind == "f" else np.zeros(data.shape, bool)
    if data.dtype.kind in "iu":
        info = np.iinfo(data.dtype)
        if nodata != int(nodata) or not info.min <= nodata <= info.max:
            return np.zeros(data.shape, bool)
    with np.errstate(over="ignore", invalid="ignore"):
        return data == np.asarray(nodata).astype(data.dtype)


def geotiff_bytes(grid: Grid, path: Path | str = "grid.tif") -> bytes:
    """``grid`` as the bytes of a GeoTIFF that :func:`read_dem` reads back as the same grid: float32 heights, voids
    as GDAL_NODATA -32768, PixelIsPoint, the CRS as an EPSG geographic or projected GeoKey (the caller writes them:
    :func:`mission.formats.output.write_checked`). Raises :class:`DemError` naming ``path`` for a CRS with no EPSG
    code."""
    import pyproj
    import tifffile

    path = Path(path)
    try:
        crs = pyproj.CRS.from_user_input(grid.crs)
    except pyproj.exceptions.CRSError:
        raise DemError(path, f"unknown CRS {grid.crs!r}") from None
    code = crs.to_epsg()
    if code is None or code >= USER_DEFINED:
        raise DemError(path, f"the CRS {grid.crs!r} has no EPSG code a GeoTIFF key can hold")
    geographic = bool(crs.is_geographic)
    keys = [1, 1, 0, 3,
            MODEL_TYPE, 0, 1, MODEL_GEOGRAPHIC if geographic else MODEL_PROJECTED,
            RASTER_TYPE, 0, 1, PIXEL_IS_POINT,
            GEOGRAPHIC_TYPE if geographic else PROJECTED_TYPE, 0, 1, code]
    heights = np.where(np.isfinite(grid.heights), grid.heights, VOID).astype(np.float32)
    buffer = io.BytesIO()
    tifffile.imwrite(buffer, heights, photometric="minisblack", metadata=None, extratags=[
        (PIXEL_SCALE, "d", 3, (grid.dx, -grid.dy, 0.0), True),
        (TIEPOINT, "d", 6, (0.0, 0.0, 0.0, grid.x0, grid.y0, 0.0), True),
        (GEOKEYS, "H", len(keys), tuple(keys), True),
        (GDAL_NODATA, "s", 0, str(VOID), True),
    ])
    return buffer.getvalue()


def synthetic_dem(origin: Origin, bounds: tuple[float, float, float, float], *, seed: int, relief: float = 80.0,
                  spacing: float = 10.0) -> Grid:
    """Rolling hills around ``origin``: a deterministic elevation model (EPSG:4326) for generated scenarios.

    Parameters
    ----------
    origin
        the scenario's origin; the ground at local (0, 0) is ``origin.alt`` m (to a few mm, bilinearly).
    bounds
        ``(xmin, ymin, xmax, ymax)`` local m to cover; the grid covers them plus :data:`SYNTHETIC_MARGIN` m.
    seed
        the same seed gives the same hills.
    relief
        the typical height of a hill, m (each is 40-100 % of it, a quarter of them hollows).
    spacing
        the sample spacing, m (coarser when the area would take more than :data:`SYNTHETIC_MAX_SAMPLES`).

    The ground is a sum of Gaussian hills (standard deviations 6-12 times their height, so each is at most
    about 10 % steep, about one per 1.5 km x 1.5 km) on a regional slope of 1-3 %, scaled down where needed
    so that no slope exceeds :data:`SYNTHETIC_MAX_SLOPE` (20 %).
    """
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    if not (all(math.isfinite(v) for v in bounds) and xmin <= xmax and ymin <= ymax):
        raise ValueError(f"bounds must be finite (xmin, ymin, xmax, ymax), got {bounds!r}")
    if not (math.isfinite(relief) and relief >= 0 and math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"relief must be >= 0 and spacing > 0 m, got {relief!r}, {spacing!r}")
    margin = SYNTHETIC_MARGIN + spacing
    xmin, ymin, xmax, ymax = xmin - margin, ymin - margin, xmax + margin, ymax + margin
    edge = np.linspace(0.0, 1.0, 65)
    ex = np.concatenate([xmin + (xmax - xmin) * edge, np.full(65, xmax), xmin + (xmax - xmin) * edge,
                         np.full(65, xmin)])
    ey = np.concatenate([np.full(65, ymin), ymin + (ymax - ymin) * edge, np.full(65, ymax),
                         ymin + (ymax - ymin) * edge])
    lat, lon, _ = origin.to_geodetic(ex, ey)
    south, north, west, east = lat.min(), lat.max(), lon.min(), lon.max()
    cos_lat = max(math.cos(math.radians(max(abs(south), abs(north)))), 1e-3)
    width_m, height_m = (east - west) * M_PER_DEG * cos_lat, (north - south) * M_PER_DEG
    step = max(spacing, math.sqrt(width_m * height_m / SYNTHETIC_MAX_SAMPLES))
    dlat, dlon = step / M_PER_DEG, step / (M_PER_DEG * cos_lat)
    rows, cols = int(math.ceil((north - south) / dlat)) + 1, int(math.ceil((east - west) / dlon)) + 1
    lats = north - dlat * np.arange(rows)
    lons = west + dlon * np.arange(cols)
    x, y, _ = origin.to_local(lats[:, None], lons[None, :])
    heights = _hills(np.asarray(x), np.asarray(y), (xmin, ymin, xmax, ymax), np.random.default_rng(seed), relief)
    slope = _steepest(heights, x, y)
    if slope > SYNTHETIC_MAX_SLOPE:
        heights = heights * (SYNTHETIC_MAX_SLOPE / slope)
    grid = Grid(heights=heights, crs="EPSG:4326", x0=float(west), y0=float(north), dx=dlon, dy=-dlat)
    at_origin = float(grid.sample(origin.lon, origin.lat))
    return Grid(heights=np.round(heights + (origin.alt - at_origin), 3), crs=grid.crs, x0=grid.x0, y0=grid.y0,
                dx=grid.dx, dy=grid.dy)


def _hills(x: np.ndarray, y: np.ndarray, box: tuple[float, float, float, float], rng: np.random.Generator,
           relief: float) -> np.ndarray:
    """Gaussian hills and hollows on a regional slope, m, at local ``x, y`` [rows, cols] m."""
    xmin, ymin, xmax, ymax = box
    count = int(np.clip(round((xmax - xmin) * (ymax - ymin) / 1500.0 ** 2), 3, 400))
    grade = rng.uniform(0.01, 0.03)
    heading = rng.uniform(0.0, 2 * math.pi)
    heights = grade * (x * math.cos(heading) + y * math.sin(heading))
    for _ in range(count):
        amplitude = relief * rng.uniform(0.4, 1.0) * (-1.0 if rng.uniform() < 0.25 else 1.0)
        sigma = max(abs(amplitude), 1.0) * rng.uniform(6.0, 12.0)
        cx, cy = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        heights = heights + amplitude * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * sigma ** 2))
    return heights


def _steepest(heights: np.ndarray, x: np.ndarray, y: np.ndarray) -> float:
    """The largest slope (rise over run) between neighbouring samples of a grid at local ``x, y`` m."""
    slopes = [np.abs(np.diff(heights, axis=axis)) / np.hypot(np.diff(x, axis=axis), np.diff(y, axis=axis))
              for axis in (0, 1)]
    return float(max(s.max() for s in slopes))
