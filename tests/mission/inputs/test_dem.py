"""Elevation models from files (:mod:`mission.inputs.dem`): SRTM tiles at their named corner with voids as NaN,
GeoTIFFs georeferenced as the GeoTIFF standard says, the writer's round trip, the synthetic hills of
``generate --terrain``, and every broken file refused in one line naming it.

What the GeoTIFF reading relies on (and what the tests below check by hand):

- OGC GeoTIFF 1.1 (OGC 19-008r4, "Coordinate transformations", https://docs.ogc.org/is/19-008r4/19-008r4.html):
  ModelTiepointTag (33922) pairs raster (I, J, K) with model (X, Y, Z), ModelPixelScaleTag (33550) holds
  (ScaleX, ScaleY, ScaleZ) with ``X = X_t + (I - I_t) ScaleX`` and ``Y = Y_t - (J - J_t) ScaleY``;
  ModelTransformationTag (34264) is a 4 x 4 row-major matrix from (I, J, K, 1) to (X, Y, Z, 1).
  GeoKeyDirectoryTag (34735) is SHORTs: KeyDirectoryVersion, KeyRevision, MinorRevision, NumberOfKeys, then
  (KeyID, TIFFTagLocation, Count, Value_Offset) per key, the value inline when TIFFTagLocation is 0; keys
  GTModelTypeGeoKey 1024 (1 projected, 2 geographic), GTRasterTypeGeoKey 1025 (1 PixelIsArea, 2 PixelIsPoint,
  32767 user-defined), GeodeticCRSGeoKey / GeographicTypeGeoKey 2048, ProjectedCRSGeoKey 3072.
- The raster space of PixelIsArea puts raster (0, 0) at the outer corner of the first pixel, so its sample
  (centre) is at raster (0.5, 0.5); with PixelIsPoint raster (0, 0) is the first sample itself (GDAL RFC 33,
  "GTiff - Fixing PixelIsPoint Interpretation", https://gdal.org/development/rfc/rfc33_gtiff_pixelispoint.html,
  and the GeoTIFF list's "GeoTIFF geographic grid alignment" thread of May 2010, whose PixelIsPoint grid has
  its tie point at (-0.5, -0.5) for the same samples as a PixelIsArea grid tied at (0, 0)).
- GDAL_NODATA (42113) is the no-data value as ASCII text (GDAL's GTiff driver).
"""

import io
import os
import zipfile

import numpy as np
import pyproj
import pytest
import tifffile

from mission.inputs import dem
from mission.inputs.dem import DemError, geotiff_bytes, read_dem, synthetic_dem
from mission.model.geodesy import Origin
from mission.model.terrain import Grid, Terrain


def write_tif(path, grid):
    """Write ``grid`` as the GeoTIFF ``path`` (:func:`mission.inputs.dem.geotiff_bytes`)."""
    path.write_bytes(geotiff_bytes(grid, path))

UTM32 = 32632


def hgt_bytes(heights: np.ndarray) -> bytes:
    return np.asarray(heights, dtype=">i2").tobytes()


def keys(*entries: tuple[int, int]) -> tuple[int, ...]:
    """A GeoKeyDirectoryTag of inline (key, value) entries."""
    out = [1, 1, 0, len(entries)]
    for key, value in entries:
        out += [key, 0, 1, value]
    return tuple(out)


def geotiff(path, data, geokeys, *, scale=(30.0, 30.0, 0.0), tie=(0.0, 0.0, 0.0, 500_000.0, 5_200_000.0, 0.0),
            transform=None, nodata=None):
    """A GeoTIFF written with tifffile and the tags as given (independent of
    :func:`mission.inputs.dem.geotiff_bytes`)."""
    tags = []
    if transform is not None:
        tags.append((34264, "d", 16, tuple(transform), True))
    else:
        tags += [(33550, "d", 3, tuple(scale), True), (33922, "d", len(tie), tuple(tie), True)]
    if geokeys is not None:
        tags.append((34735, "H", len(geokeys), tuple(geokeys), True))
    if nodata is not None:
        tags.append((42113, "s", 0, nodata, True))
    tifffile.imwrite(path, data, extratags=tags, metadata=None)
    return path


UTM_KEYS = keys((1024, 1), (1025, 1), (3072, UTM32))


@pytest.mark.parametrize("n", [1201, 3601])
def test_hgt_tile_is_read_at_its_named_corner_with_its_size_giving_the_step(tmp_path, n):
    """A 1201 (SRTM3) and a 3601 (SRTM1) tile N47E010: big-endian int16 rows north to south, the first sample at
    (10 E, 48 N), one sample every 1/(n-1) degree, heights as written."""
    rows, cols = np.mgrid[0:n, 0:n]
    heights = (rows + cols).astype(np.int16)  # distinct along rows and columns, in the heights ground has
    path = tmp_path / "N47E010.hgt"
    path.write_bytes(hgt_bytes(heights))
    grid = read_dem(path)
    assert grid.crs == "EPSG:4326" and grid.heights.shape == (n, n) and grid.heights.dtype == np.float64
    assert (grid.x0, grid.y0, grid.dx, grid.dy) == (10.0, 48.0, 1 / (n - 1), -1 / (n - 1))
    np.testing.assert_array_equal(grid.heights, heights)
    assert grid.sample(10.0, 48.0) == heights[0, 0]
    assert grid.sample(11.0, 47.0) == pytest.approx(heights[-1, -1])  # the south-east corner: the last sample


@pytest.mark.parametrize("name, x0, y0", [("S12W077.hgt", -77.0, -11.0), ("n00e000.hgt", 0.0, 1.0),
                                          ("S01E179.hgt", 179.0, 0.0), ("N35W120.SRTMGL3.hgt", -120.0, 36.0)])
def test_hgt_name_south_and_west_are_negative(tmp_path, name, x0, y0):
    """The name's south-west corner: S and W count negative, lower case reads too, a suffix after the corner
    (NASA's ``.SRTMGL3``) is allowed; row 0 is the north edge, a degree above the corner."""
    path = tmp_path / name
    path.write_bytes(hgt_bytes(np.zeros((1201, 1201))))
    grid = read_dem(path)
    assert (grid.x0, grid.y0) == (x0, y0)


def test_hgt_voids_are_nan_and_no_height_is_made_up_next_to_them(tmp_path):
    """-32768 samples are NaN; a point whose four surrounding samples include a void has no height, while one
    a cell away keeps its bilinear height."""
    heights = np.full((1201, 1201), 250, np.int16)
    heights[600, 600] = -32768
    path = tmp_path / "N47E010.hgt"
    path.write_bytes(hgt_bytes(heights))
    grid = read_dem(path)
    assert np.isnan(grid.heights[600, 600]) and np.isnan(grid.heights).sum() == 1
    step = 1 / 1200
    assert np.isnan(grid.sample(10 + 600.5 * step, 48 - 599.5 * step))
    assert grid.sample(10 + 602.5 * step, 48 - 599.5 * step) == pytest.approx(250.0)


def test_bilinear_height_between_samples_is_the_hand_computed_one(tmp_path):
    """Four samples 100, 120 (row 20, cols 10-11) and 140, 200 (row 21): at a quarter of the way east and half
    way south the height is 0.5 (0.75 100 + 0.25 120) + 0.5 (0.75 140 + 0.25 200) = 130 m, through the tile's
    lon/lat and through a local frame (``Terrain.height``) at that point."""
    heights = np.zeros((1201, 1201), np.int16)
    heights[20, 10], heights[20, 11], heights[21, 10], heights[21, 11] = 100, 120, 140, 200
    path = tmp_path / "N47E010.hgt"
    path.write_bytes(hgt_bytes(heights))
    grid = read_dem(path)
    lon, lat = 10 + 10.25 / 1200, 48 - 20.5 / 1200
    assert grid.sample(lon, lat) == pytest.approx(130.0, abs=1e-9)
    terrain = Terrain(grid, Origin(lat, lon, 130.0))
    assert float(terrain.height(0.0, 0.0)) == pytest.approx(130.0, abs=1e-6)


def test_hgt_zip_reads_the_tile_it_holds(tmp_path):
    """A ``.hgt.zip`` holding one deflated ``N47E010.hgt`` reads as the same grid as the bare tile; its corner
    comes from the tile's name inside."""
    rows, cols = np.mgrid[0:1201, 0:1201]
    heights = (1500 + rows - cols).astype(np.int16)
    heights[3, 4] = -32768
    bare = tmp_path / "N47E010.hgt"
    bare.write_bytes(hgt_bytes(heights))
    zipped = tmp_path / "tile.hgt.zip"
    with zipfile.ZipFile(zipped, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("N47E010.hgt", hgt_bytes(heights))
    a, b = read_dem(bare), read_dem(zipped)
    assert (a.x0, a.y0, a.dx, a.dy) == (b.x0, b.y0, b.dx, b.dy) == (10.0, 48.0, 1 / 1200, -1 / 1200)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert np.isnan(b.heights[3, 4])


@pytest.mark.parametrize("raster_type, x0, y0", [(1, 500_015.0, 5_199_985.0), (2, 500_000.0, 5_200_000.0)])
def test_pixel_is_area_puts_the_first_sample_half_a_pixel_in(tmp_path, raster_type, x0, y0):
    """The same tie point (raster (0, 0) at E 500000, N 5200000) and 30 m pixels: PixelIsArea's first sample is
    the centre of the first pixel, 15 m east and 15 m south of the tie point; PixelIsPoint's is the tie point."""
    data = np.arange(12, dtype=np.int16).reshape(3, 4)
    path = geotiff(tmp_path / "utm.tif", data, keys((1024, 1), (1025, raster_type), (3072, UTM32)))
    grid = read_dem(path)
    assert grid.crs == f"EPSG:{UTM32}"
    assert (grid.x0, grid.y0, grid.dx, grid.dy) == (x0, y0, 30.0, -30.0)
    np.testing.assert_array_equal(grid.heights, data)
    assert grid.sample(x0 + 30.0, y0 - 60.0) == data[2, 1]


def test_a_tie_point_off_the_first_pixel_and_no_raster_type_mean_pixel_is_area(tmp_path):
    """A tie point at raster (2, 1) = (1000, 2000) with 10 x 20 pixels puts raster (0, 0) at (980, 2020); without
    GTRasterTypeGeoKey the raster is PixelIsArea (GDAL's default), the first sample at (985, 2010)."""
    path = geotiff(tmp_path / "off.tif", np.ones((4, 4), np.float32), keys((1024, 1), (3072, UTM32)),
                   scale=(10.0, 20.0, 0.0), tie=(2.0, 1.0, 0.0, 1000.0, 2000.0, 0.0))
    grid = read_dem(path)
    assert (grid.x0, grid.y0, grid.dx, grid.dy) == (985.0, 2010.0, 10.0, -20.0)


def test_model_transformation_without_rotation_is_read(tmp_path):
    """A ModelTransformationTag with 5 m columns and -5 m rows, raster (0, 0) at (300000, 4000000), PixelIsPoint:
    the first sample there; the same matrix with a shear term is refused."""
    matrix = [5.0, 0.0, 0.0, 300_000.0, 0.0, -5.0, 0.0, 4_000_000.0, 0, 0, 0, 0, 0, 0, 0, 1]
    path = geotiff(tmp_path / "m.tif", np.zeros((3, 3), np.float32), keys((1024, 1), (1025, 2), (3072, UTM32)),
                   transform=matrix)
    grid = read_dem(path)
    assert (grid.x0, grid.y0, grid.dx, grid.dy) == (300_000.0, 4_000_000.0, 5.0, -5.0)
    matrix[1] = 0.5
    sheared = geotiff(tmp_path / "sheared.tif", np.zeros((3, 3), np.float32),
                      keys((1024, 1), (1025, 2), (3072, UTM32)), transform=matrix)
    with pytest.raises(DemError, match="sheared.tif: a rotated or sheared grid"):
        read_dem(sheared)


@pytest.mark.parametrize("dtype, nodata", [(np.int16, "-9999"), (np.uint16, "65535"), (np.int32, "-32768"),
                                           (np.float32, "-3.4028234663852886e+38"), (np.float64, "nan"),
                                           (np.uint8, "0")])
def test_any_numeric_type_reads_as_float64_with_gdal_nodata_as_nan(tmp_path, dtype, nodata):
    """Samples of every numeric type read as float64 heights; the GDAL_NODATA value (as the file's own type
    holds it, float32's lowest included) becomes NaN, the other samples stay as written."""
    data = np.array([[10, 20, 30], [40, 50, 60]], dtype=dtype)
    data[0, 1] = np.asarray(float(nodata)).astype(dtype)
    path = geotiff(tmp_path / "n.tif", data, keys((1024, 2), (1025, 2), (2048, 4326)),
                   scale=(0.001, 0.001, 0.0), tie=(0.0, 0.0, 0.0, 10.0, 47.0, 0.0), nodata=nodata)
    grid = read_dem(path)
    assert grid.heights.dtype == np.float64 and grid.crs == "EPSG:4326"
    assert np.isnan(grid.heights[0, 1]) and np.isnan(grid.heights).sum() == 1
    assert grid.heights[1, 2] == 60.0 and grid.heights[0, 0] == 10.0


def test_geotiff_bytes_round_trips_the_grid(tmp_path):
    """``read_dem(geotiff_bytes(grid))`` is the grid: the same CRS, first sample and steps exactly, the heights to
    float32 precision, NaN voids where they were; no temporary file is left beside it."""
    rng = np.random.default_rng(1)
    heights = 700 + rng.normal(0, 40, (30, 40))
    heights[5, 7] = heights[0, 0] = np.nan
    grid = Grid(heights=heights, crs="EPSG:4326", x0=10.123456789012, y0=47.98765432101, dx=1 / 3600, dy=-1 / 3600)
    path = tmp_path / "g.tif"
    write_tif(path, grid)
    back = read_dem(path)
    assert (back.crs, back.x0, back.y0, back.dx, back.dy) == (grid.crs, grid.x0, grid.y0, grid.dx, grid.dy)
    np.testing.assert_array_equal(np.isnan(back.heights), np.isnan(heights))
    np.testing.assert_array_equal(back.heights, heights.astype(np.float32).astype(float))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.tif"]
    write_tif(path, grid)  # replaces it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.tif"]


def test_a_utm_grid_round_trips_through_terrain_height(tmp_path):
    """A grid in UTM 32N (EPSG:32632) of the plane h = 500 + 0.01 (E - E0) + 0.02 (N - N0), written and read back,
    gives at local points around an origin the heights of that plane at their UTM coordinates computed apart
    with pyproj (bilinear is exact on a plane)."""
    e0, n0 = 500_000.0, 5_200_000.0
    easting, northing = e0 + 25.0 * np.arange(200), n0 - 25.0 * np.arange(200)
    plane = 500 + 0.01 * (easting[None, :] - e0) + 0.02 * (northing[:, None] - n0)
    path = tmp_path / "utm.tif"
    write_tif(path, Grid(heights=plane, crs=f"EPSG:{UTM32}", x0=e0, y0=n0, dx=25.0, dy=-25.0))
    grid = read_dem(path)
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", f"EPSG:{UTM32}", always_xy=True)
    olon, olat = pyproj.Transformer.from_crs(f"EPSG:{UTM32}", "EPSG:4326", always_xy=True).transform(
        e0 + 2500.0, n0 - 2500.0)
    origin = Origin(olat, olon, 550.0)
    terrain = Terrain(grid, origin)
    x, y = np.array([0.0, 1000.0, -1500.0, 2000.0]), np.array([0.0, -700.0, 1200.0, 1900.0])
    lat, lon, _ = origin.to_geodetic(x, y)
    e, n = to_utm.transform(lon, lat)
    expected = 500 + 0.01 * (np.asarray(e) - e0) + 0.02 * (np.asarray(n) - n0)
    np.testing.assert_allclose(terrain.height(x, y), expected, atol=1e-3)
    assert np.isnan(terrain.height(10_000.0, 0.0))  # off the grid: no height


def test_synthetic_dem_is_rolling_hills_over_the_bounds_with_the_origin_at_its_altitude():
    """Over a 3 km x 2.5 km survey: the DEM covers it and 500 m around it, its ground at (0, 0) is origin.alt
    within 0.5 m, its samples are about 10 m apart, its relief is that of hills (tens of metres, not a plain nor
    a mountain range), and no slope between neighbouring samples exceeds 20 %."""
    origin = Origin(46.5, 8.0, 812.0)
    bounds = (-1000.0, -500.0, 2000.0, 2000.0)
    grid = synthetic_dem(origin, bounds, seed=11)
    terrain = Terrain(grid, origin)
    assert grid.crs == "EPSG:4326" and not np.isnan(grid.heights).any()
    assert abs(float(terrain.height(0.0, 0.0)) - 812.0) <= 0.5
    edge = np.linspace(0, 1, 50)
    for x, y in ((-1500 + 4000 * edge, np.full(50, -1000.0)), (-1500 + 4000 * edge, np.full(50, 2500.0)),
                 (np.full(50, -1500.0), -1000 + 3500 * edge), (np.full(50, 2500.0), -1000 + 3500 * edge)):
        assert np.isfinite(terrain.height(x, y)).all()
    assert terrain.spacing_m == pytest.approx(10.0, rel=0.01)
    gx, gy = np.meshgrid(np.linspace(-1000, 2000, 301), np.linspace(-500, 2000, 251))
    h = terrain.height(gx, gy)
    assert 20.0 <= np.ptp(h) <= 400.0
    slope = max(np.abs(np.diff(h, axis=0)).max(), np.abs(np.diff(h, axis=1)).max()) / 10.0
    assert slope <= 0.20 + 1e-6


def test_synthetic_dem_is_the_same_for_a_seed_and_other_for_another():
    """The same seed gives the same grid sample for sample; another seed other hills."""
    origin = Origin(47.0, 10.0, 600.0)
    a, b = (synthetic_dem(origin, (0, 0, 1000, 1000), seed=3) for _ in range(2))
    c = synthetic_dem(origin, (0, 0, 1000, 1000), seed=4)
    assert (a.x0, a.y0, a.dx, a.dy) == (b.x0, b.y0, b.dx, b.dy)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert a.heights.shape == c.heights.shape and not np.array_equal(a.heights, c.heights)


def test_synthetic_dem_is_flattened_to_its_slope_limit(monkeypatch):
    """The hills are at most about 10 % steep each, but where they add up past the limit the ground is scaled
    down until no slope between neighbouring samples exceeds it: with the limit lowered to 3 %, the steepest
    slope is 3 % (not less: scaled to the limit, not flattened further), and the origin still sits at its
    altitude."""
    monkeypatch.setattr(dem, "SYNTHETIC_MAX_SLOPE", 0.03)
    origin = Origin(47.0, 10.0, 600.0)
    grid = synthetic_dem(origin, (-500, -500, 500, 500), seed=2)
    x, y, _ = origin.to_local(grid.y0 + grid.dy * np.arange(grid.heights.shape[0])[:, None],
                              grid.x0 + grid.dx * np.arange(grid.heights.shape[1])[None, :])
    h = grid.heights
    steepest = max((np.abs(np.diff(h, axis=a)) / np.hypot(np.diff(x, axis=a), np.diff(y, axis=a))).max()
                   for a in (0, 1))
    assert 0.029 <= steepest <= 0.03 + 1e-3
    assert abs(float(Terrain(grid, origin).height(0.0, 0.0)) - 600.0) <= 0.5


def _zip(path, members):
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def _tiny_tile():
    return hgt_bytes(np.zeros((1201, 1201)))


REFUSALS = {
    "short.hgt": (lambda p: p.write_bytes(b"\0" * 1000), "not an SRTM tile name"),
    "N47E010.hgt": (lambda p: p.write_bytes(b"\0" * 1000), "not an SRTM tile: 1000 bytes"),
    "N99E010.hgt": (lambda p: p.write_bytes(_tiny_tile()), "corner outside the globe"),
    "N46E009.hgt": (lambda p: p.write_bytes(hgt_bytes(np.full((1201, 1201), -32768))), "every sample is void"),
    "N45E009.hgt": (lambda p: p.write_bytes(b"\0" * (2 * 3601 * 3601 + 2)), "not an SRTM tile"),
    "notzip.hgt.zip": (lambda p: p.write_bytes(b"PK not really"), "not a readable zip"),
    "two.hgt.zip": (lambda p: _zip(p, {"N47E010.hgt": _tiny_tile(), "N47E011.hgt": _tiny_tile()}),
                    "holds 2 .hgt files, expected one"),
    "none.hgt.zip": (lambda p: _zip(p, {"readme.txt": b"hi"}), "holds 0 .hgt files"),
    "bomb.hgt.zip": (lambda p: _zip(p, {"N47E010.hgt": b"\0" * 40_000_000}), "is 40000000 bytes"),
    "text.tif": (lambda p: p.write_text("not a tiff"), "not a readable GeoTIFF"),
    "plain.tif": (lambda p: tifffile.imwrite(p, np.zeros((4, 4), np.float32)), "not a GeoTIFF: no GeoKeyDirectoryTag"),
    "userdefined.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 1), (3072, 32767))),
                        "user-defined"),
    "nocrs.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 1), (1025, 1))), "no EPSG code"),
    "unknown.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 1), (3072, 3))), "unknown CRS EPSG:3"),
    "mismatch.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 2), (2048, UTM32))),
                     "is not geographic but GTModelTypeGeoKey says geographic"),
    "geocentric.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 3), (2048, 4978))),
                       "unsupported GTModelTypeGeoKey 3"),
    "rgb.tif": (lambda p: geotiff(p, np.zeros((4, 4, 3), np.uint8), UTM_KEYS), "not a single-band"),
    "complex.tif": (lambda p: geotiff(p, np.zeros((4, 4), np.complex64), UTM_KEYS), "samples of type complex64"),
    "line.tif": (lambda p: geotiff(p, np.zeros((1, 5), np.float32), UTM_KEYS), "too small: 1 x 5"),
    "void.tif": (lambda p: geotiff(p, np.full((4, 4), -9999, np.int16), UTM_KEYS, nodata="-9999"),
                 "every sample is void"),
    "badnodata.tif": (lambda p: geotiff(p, np.zeros((4, 4)), UTM_KEYS, nodata="none"), "GDAL_NODATA"),
    "nogeoref.tif": (lambda p: tifffile.imwrite(p, np.zeros((4, 4)), extratags=[(34735, "H", 12, keys(
        (1024, 1), (3072, UTM32)), True)]), "no ModelTransformationTag"),
    "flat.tif": (lambda p: geotiff(p, np.zeros((4, 4)), UTM_KEYS, scale=(30.0, 0.0, 0.0)), "degenerate grid step"),
    "raster.tif": (lambda p: geotiff(p, np.zeros((4, 4)), keys((1024, 1), (1025, 32767), (3072, UTM32))),
                   "unsupported GTRasterTypeGeoKey 32767"),
    "brokenkeys.tif": (lambda p: geotiff(p, np.zeros((4, 4)), (1, 1, 0, 5, 1024, 0, 1, 1)),
                       "a broken GeoKeyDirectoryTag"),
    "heights.png": (lambda p: p.write_bytes(b"\x89PNG"), "unknown elevation model format"),
    "missing.tif": (lambda p: None, "cannot be read"),
    # a void the file does not mark (-9999 without GDAL_NODATA), a spike: no ground is that low or high (a pit of
    # -9999 m once gave a terrain-following plan waypoints 200 m underground, exit 0)
    "pit.tif": (lambda p: geotiff(p, np.array([[850, 851], [-9999, 852]], np.int16), UTM_KEYS),
                "a height of -9999 m at row 1, column 0, outside [-500, 9000] m AMSL"),
    "spike.tif": (lambda p: geotiff(p, np.array([[850, 1e9], [849, 852]], np.float32), UTM_KEYS),
                  "a height of 1e+09 m at row 0, column 1"),
    "fifo.tif": (lambda p: os.mkfifo(p), "not a regular file"),
    "N46E010.hgt": (lambda p: os.mkfifo(p), "not a regular file"),
    "folder.tif": (lambda p: p.mkdir(), "is a folder"),
}


@pytest.mark.parametrize("name", list(REFUSALS))
def test_every_broken_file_is_refused_in_one_line_naming_it(tmp_path, name):
    """Each broken, mislabelled or unusable file (wrong size or name, a zip that is not one or holds the wrong
    members or a tile too large to be one, a TIFF that is no GeoTIFF, a CRS without an EPSG code, several bands,
    a grid under 2 x 2, all void, no georeference...) raises DemError, a ValueError, whose message is one line
    starting with the file's name and saying what is wrong; no library exception leaks through."""
    make, message = REFUSALS[name]
    path = tmp_path / name
    make(path)
    with pytest.raises(DemError) as caught:
        read_dem(path)
    text = str(caught.value)
    assert isinstance(caught.value, ValueError)
    assert text.startswith(f"{name}: ") and message in text and "\n" not in text, text


def test_a_geotiff_whose_nodata_tifffile_cannot_parse_is_one_line_and_no_warning(tmp_path, caplog):
    """A GDAL_NODATA that is not a number: the DemError says so, and tifffile's own warning about it is not
    logged (it was a second line on stderr, before the error)."""
    import logging

    path = geotiff(tmp_path / "bad.tif", np.zeros((4, 4)), UTM_KEYS, nodata="abc")
    with caplog.at_level(logging.WARNING), pytest.raises(DemError, match="a GDAL_NODATA that is not a number"):
        read_dem(path)
    assert not [r for r in caplog.records if r.name.startswith("tifffile")], caplog.records


def test_a_model_finer_than_half_a_metre_is_sampled_every_half_metre(tmp_path):
    """A grid of 5 mm by 1 m pixels (a 24-million-sample model once took over a minute to plan, every leg sampled
    every 2.3 mm): its legs are sampled at ``MIN_SPACING_M``, as a half-metre model's are."""
    from mission.model.terrain import MIN_SPACING_M

    path = geotiff(tmp_path / "fine.tif", np.full((3, 400), 500.0), UTM_KEYS, scale=(0.005, 1.0, 0.0))
    grid = read_dem(path)
    terrain = Terrain(grid=grid, origin=Origin(lat=46.9, lon=9.0, alt=500.0))
    assert terrain.spacing_m == MIN_SPACING_M
    s, _ = terrain.along((0.0, 0.0), (1.0, 0.0))
    assert np.allclose(np.diff(s), MIN_SPACING_M)


def test_a_truncated_geotiff_is_refused_in_one_line(tmp_path):
    """A GeoTIFF cut short (its strips missing, or its directory) is a one-line DemError naming it."""
    path = tmp_path / "whole.tif"
    write_tif(path, Grid(heights=np.ones((50, 50)), crs="EPSG:4326", x0=10, y0=47, dx=1e-3, dy=-1e-3))
    data = path.read_bytes()
    for cut in (len(data) // 2, 200, 9):
        (tmp_path / "cut.tif").write_bytes(data[:cut])
        with pytest.raises(DemError, match=r"^cut.tif: not a readable GeoTIFF") as caught:
            read_dem(tmp_path / "cut.tif")
        assert "\n" not in str(caught.value)


def test_a_geotiff_over_the_sample_bound_is_refused_before_its_samples_are_read(tmp_path, monkeypatch):
    """With the bound at 100 samples, a 20 x 20 GeoTIFF is refused as too large, and its samples are never
    decoded (``TiffPage.asarray`` is not called)."""
    path = geotiff(tmp_path / "big.tif", np.zeros((20, 20), np.float32), UTM_KEYS)
    monkeypatch.setattr(dem, "MAX_SAMPLES", 100)

    def never(*args, **kwargs):
        raise AssertionError("the samples were read")

    monkeypatch.setattr(tifffile.TiffPage, "asarray", never)
    with pytest.raises(DemError, match=r"^big.tif: too large: 20 x 20 samples"):
        read_dem(path)


def test_an_hgt_zip_too_large_is_refused_before_it_is_inflated(tmp_path, monkeypatch):
    """A zip whose tile declares more bytes than an SRTM1 tile is refused from its directory: the member is never
    opened."""
    path = _zip(tmp_path / "N47E010.hgt.zip", {"N47E010.hgt": b"\0" * (2 * 3601 * 3601 + 2)})

    def never(*args, **kwargs):
        raise AssertionError("the member was inflated")

    monkeypatch.setattr(zipfile.ZipFile, "open", never)
    with pytest.raises(DemError, match=r"^N47E010.hgt.zip: not an SRTM tile: N47E010.hgt is 25934404 bytes"):
        read_dem(path)


def test_geotiff_bytes_refuses_a_crs_without_an_epsg_code(tmp_path):
    """A grid in a PROJ string CRS with no EPSG code cannot be written as GeoKeys: a one-line DemError naming the
    file, and nothing is written."""
    grid = Grid(heights=np.zeros((3, 3)), crs="+proj=tmerc +lat_0=12.3 +lon_0=4.56 +ellps=WGS84", x0=0, y0=0,
                dx=1, dy=-1)
    with pytest.raises(DemError, match=r"^odd.tif: the CRS .* has no EPSG code"):
        write_tif(tmp_path / "odd.tif", grid)
    assert list(tmp_path.iterdir()) == []


def test_geotiff_written_by_the_writer_has_the_standard_tags(tmp_path):
    """The writer's file, read with tifffile's own GeoTIFF decoder: PixelIsPoint, geographic EPSG:4326, the tie
    point at raster (0, 0) on the first sample, GDAL_NODATA -32768 where a void was, float32 samples."""
    heights = np.array([[1.0, np.nan], [3.0, 4.0]])
    path = tmp_path / "t.tif"
    write_tif(path, Grid(heights=heights, crs="EPSG:4326", x0=10.0, y0=47.0, dx=0.5, dy=-0.25))
    with tifffile.TiffFile(path) as tif:
        meta = tif.geotiff_metadata
        data = tif.pages[0].asarray()
        nodata = tif.pages[0].tags[42113].value
    assert int(meta["GTRasterTypeGeoKey"]) == 2 and int(meta["GTModelTypeGeoKey"]) == 2
    assert int(meta["GeographicTypeGeoKey"]) == 4326
    assert list(meta["ModelTiepoint"]) == [0.0, 0.0, 0.0, 10.0, 47.0, 0.0]
    assert list(meta["ModelPixelScale"])[:2] == [0.5, 0.25]
    assert data.dtype == np.float32 and data[0, 1] == -32768 and float(nodata) == -32768


def test_read_dem_accepts_bytes_written_in_memory_too(tmp_path):
    """The reader needs nothing of the writer's: a tifffile-written GeoTIFF from an in-memory buffer, saved as a
    ``.tiff``, reads as the grid its tags describe."""
    buffer = io.BytesIO()
    tifffile.imwrite(buffer, np.full((2, 3), 42, np.int16), metadata=None, extratags=[
        (33550, "d", 3, (10.0, 10.0, 0.0), True), (33922, "d", 6, (0, 0, 0, 600_000.0, 5_000_000.0, 0), True),
        (34735, "H", 16, keys((1024, 1), (1025, 2), (3072, UTM32)), True)])
    path = tmp_path / "mem.tiff"
    path.write_bytes(buffer.getvalue())
    grid = read_dem(path)
    assert (grid.x0, grid.y0, grid.dx, grid.dy) == (600_000.0, 5_000_000.0, 10.0, -10.0)
    assert (grid.heights == 42).all() and grid.heights.shape == (2, 3)


def test_a_geographic_dem_on_another_datum_is_transformed_to_wgs84():
    """A DEM in NAD27 lon/lat (EPSG:4267) is not read as if it were WGS-84: the height at a local point is the
    grid's bilinear value at that point's NAD27 coordinates (pyproj), which differ by tens of metres on the ground
    from its WGS-84 ones, so on a sloping grid the height differs from the untransformed one."""
    import pyproj

    from mission.model.geodesy import Origin
    from mission.model.terrain import Grid, Terrain

    lon0, lat0 = -100.01, 40.01
    step = 0.0005
    cols, rows = np.meshgrid(np.arange(41), np.arange(41))
    heights = 500.0 + 2.0 * cols  # 2 m per column: about 1 m per 21 m eastwards
    grid = Grid(heights.astype(float), "EPSG:4267", lon0, lat0, step, -step)
    terrain = Terrain(grid=grid, origin=Origin(40.0, -100.0, 500.0))
    lon, lat = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:4267", always_xy=True).transform(-100.0, 40.0)
    assert float(terrain.height(0.0, 0.0)) == pytest.approx(float(grid.sample(lon, lat)), abs=1e-6)
    assert abs(float(terrain.height(0.0, 0.0)) - float(grid.sample(-100.0, 40.0))) > 0.5
    assert terrain.spacing_m == pytest.approx(step * 111_320.0 * np.cos(np.radians(40.0)), rel=1e-3)
