"""The scenario's ``terrain:`` key, read and checked: its elevation model (:mod:`mission.inputs.dem`) seen from the
local frame (:class:`mission.model.terrain.Terrain`), the base's altitude against it, and every field on it.

``terrain: {dem: FILE, follow: BOOL, tolerance: M, clearance: M, max_climb: M/S, max_descent: M/S}``.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import shapely

from mission.inputs.reader import Reader
from mission.model.geodesy import Origin
from mission.model.limits import MAX_ALTITUDE, MAX_SPEED, short
from mission.model.scenario import Region
from mission.model.terrain import DEFAULT_CLEARANCE, DEFAULT_TOLERANCE, LIFT_PAD_M, Terrain

TERRAIN_KEYS = {"dem", "follow", "tolerance", "clearance", "max_climb", "max_descent"}
#: the base's ``origin.alt`` may differ from the model's ground there by this much, m, before a warning
BASE_WARN_M = 5.0
#: and by this much before it is refused: the altitudes flown would be off by that
BASE_ERROR_M = 50.0
#: the most points a field's outline and inside are checked at against the model's voids
_FIELD_SAMPLES = 20_000


def parse_terrain(reader: Reader, value, origin: Origin | None, base: tuple[float, float],
                  regions: Sequence[Region], folder: Path, uavs: Sequence = ()) -> Terrain:
    """The :class:`Terrain` of a ``terrain:`` value; the DEM file is read relative to ``folder``. A fixed wing or
    VTOL that would follow the ground below the clearance (it cannot climb in place to its transits) is refused."""
    from mission.inputs.dem import DemError, read_dem

    item = reader.mapping(value, "terrain", TERRAIN_KEYS, required=("dem",))
    if origin is None:
        raise reader.fail("terrain", "needs an origin: {lat, lon, alt} to place the elevation model")
    file = item["dem"]
    if not isinstance(file, str) or not file:
        raise reader.fail("terrain.dem", f"expected a file name, got {short(file)}")
    follow = item.get("follow", False)
    if not isinstance(follow, bool):
        raise reader.fail("terrain.follow", f"expected true or false, got {short(follow)}")
    tolerance = reader.number(item.get("tolerance", DEFAULT_TOLERANCE), "terrain.tolerance", minimum=0.5,
                              maximum=100.0)
    clearance = reader.number(item.get("clearance", DEFAULT_CLEARANCE), "terrain.clearance", minimum=0.0,
                              maximum=MAX_ALTITUDE)
    rates = {key: reader.number(item[key], f"terrain.{key}", minimum=0.1, maximum=MAX_SPEED) if key in item else None
             for key in ("max_climb", "max_descent")}
    for i, u in enumerate(uavs):
        if follow and u.fixed_wing and u.altitude < clearance + LIFT_PAD_M:
            raise reader.fail(f"uavs[{i}].altitude", f"{u.id} at {u.altitude:g} m above the ground is below "
                                                     f"terrain.clearance {clearance:g} m (and its {LIFT_PAD_M:g} m "
                                                     "pad): a fixed wing or VTOL cannot climb in place to its transits")
    path = folder / file
    try:
        grid = read_dem(path)
    except DemError as exc:
        raise reader.fail("terrain.dem", str(exc)) from None
    terrain = Terrain(grid=grid, origin=origin, source=path, follow=follow, tolerance=tolerance, clearance=clearance,
                      **rates)
    ground = float(terrain.height(*base))
    if not math.isfinite(ground):
        raise reader.fail("terrain.dem", f"{path.name} has no height at the base ({base[0]:g}, {base[1]:g})")
    base_alt = origin.alt  # the base's ground, m, as the scenario gives it (z = 0 at home)
    gap = ground - base_alt
    if abs(gap) > BASE_ERROR_M:
        raise reader.fail("origin.alt", f"{base_alt:g} m, but {path.name} puts the ground at the base at "
                                        f"{ground:.1f} m ({gap:+.1f} m): give the base's altitude above mean sea level")
    if abs(gap) > BASE_WARN_M:
        warnings.warn(f"{reader.path}: origin.alt: {base_alt:g} m, but {path.name} puts the ground at the base at "
                      f"{ground:.1f} m ({gap:+.1f} m); the altitudes flown are planned over the model's ground",
                      stacklevel=2)
    terrain = dataclasses.replace(terrain, base_amsl=ground)
    for k, region in enumerate(regions):
        hole = _void_in(terrain, region)
        if hole is not None:
            raise reader.fail(f"regions[{k}]", f"{region.id}: {path.name} has no height at ({hole[0]:.0f}, "
                                               f"{hole[1]:.0f}) (outside the model or a void)")
    return terrain


def _void_in(terrain: Terrain, region: Region) -> tuple[float, float] | None:
    """A point of ``region`` (its outline densified, and a grid inside at the model's spacing, at most
    :data:`_FIELD_SAMPLES` points) where the model has no height, or None."""
    polygon = region.polygon
    spacing = max(terrain.spacing_m, math.sqrt(polygon.area / _FIELD_SAMPLES))
    edge = np.asarray(shapely.segmentize(polygon.exterior, spacing).coords)
    x0, y0, x1, y1 = polygon.bounds
    gx, gy = np.meshgrid(np.arange(x0, x1 + spacing, spacing), np.arange(y0, y1 + spacing, spacing))
    inside = shapely.contains_xy(polygon, gx.ravel(), gy.ravel())
    points = np.vstack([edge, np.column_stack([gx.ravel()[inside], gy.ravel()[inside]])])
    heights = terrain.height(points[:, 0], points[:, 1])
    bad = ~np.isfinite(heights)
    return (float(points[bad][0, 0]), float(points[bad][0, 1])) if bad.any() else None


def terrain_document(terrain: Terrain) -> Mapping:
    """The ``terrain:`` value that reads back to ``terrain`` (the DEM by its absolute path: the document may be
    written anywhere)."""
    document = {"dem": str(Path(terrain.source).resolve()) if terrain.source is not None else "",
                "follow": terrain.follow, "tolerance": terrain.tolerance, "clearance": terrain.clearance}
    for key in ("max_climb", "max_descent"):
        if getattr(terrain, key) is not None:
            document[key] = getattr(terrain, key)
    return document
