"""The ground of a scenario with a terrain, in the recordings: the elevation model as a shaded mesh, the fields
draped on it, and the height above ground of a track.

Everything is in the recording's local frame (east, north m; z m above home, the ground at the base), where the
ground at ``(x, y)`` is at ``terrain.height(x, y) - terrain.base_amsl``. Without a terrain nothing here is
called, so a flat scenario's recording is what it was.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import rerun as rr
import shapely
from shapely.geometry import Polygon

TERRAIN = "world/terrain"
#: the ground mesh has at most this many vertices (the DEM is resampled coarser beyond it)
MAX_VERTICES = 250_000
#: the mesh reaches this far beyond the fields, base and tracks: at least MARGIN_M, or MARGIN_SHARE of the span
MARGIN_M, MARGIN_SHARE = 100.0, 0.1
#: the draped fields are cut into at most this many cells of the ground grid, all together (coarser beyond it)
MAX_DRAPE_CELLS = 20_000
#: how far above the ground the draped fills, camera swaths, photo footprints and outlines sit, m (so the mesh
#: does not hide them; in the order of the flat scene's lifts)
FILL_LIFT_M, SWATH_LIFT_M, FOOTPRINT_LIFT_M, OUTLINE_LIFT_M = 1.0, 1.1, 1.2, 1.5
#: the mesh's colour ramp from the lowest to the highest ground: (share of the height range, RGB 0-255)
RAMP = ((0.0, (86, 130, 76)), (0.35, (150, 170, 100)), (0.7, (190, 165, 120)), (1.0, (235, 228, 215)))
#: how much the hill shading darkens a slope turned away from the light (0: none, 1: to black)
SHADE = 0.45
#: the light's direction for the hill shading (from the north-west, 45 degrees up), unit vector
LIGHT = np.array([-1.0, 1.0, math.sqrt(2.0)]) / 2.0


@dataclass(frozen=True)
class GroundGrid:
    """The ground sampled on a regular local grid: ``x [nx]``, ``y [ny]`` m and ``height [ny, nx]`` m AMSL
    (NaN where the model has none); ``step`` m between samples."""

    x: np.ndarray
    y: np.ndarray
    height: np.ndarray
    step: float


def ground_z(terrain, x, y) -> np.ndarray:
    """The ground at local ``x, y`` in the recording's frame (m above home); 0 (the base's ground) where the
    model has no height."""
    return np.nan_to_num(np.asarray(terrain.height(x, y), float) - float(terrain.base_amsl), nan=0.0)


def extent(points: Iterable[np.ndarray]) -> tuple[float, float, float, float]:
    """The bounds ``(x0, y0, x1, y1)`` m of every ``[k, >=2]`` point array, grown by the margin."""
    xy = np.concatenate([np.asarray(p, float).reshape(-1, np.asarray(p).shape[-1])[:, :2] for p in points])
    xy = xy[np.isfinite(xy).all(axis=1)]
    (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
    margin = max(MARGIN_M, MARGIN_SHARE * max(x1 - x0, y1 - y0))
    return float(x0 - margin), float(y0 - margin), float(x1 + margin), float(y1 + margin)


def scene_points(scenario, missions: Sequence = (), tracks: Iterable = ()) -> list[np.ndarray]:
    """The points the ground must lie under: the fields' rings, the base, every mission item and track."""
    points = [np.asarray(scenario.base, float)[None, :2]]
    points += [np.asarray(r.polygon.exterior.coords)[:, :2] for r in scenario.regions]
    for mission in missions:
        xy = [(item.x, item.y) for item in mission.items if item.is_nav and (item.x, item.y) != (0.0, 0.0)]
        if xy:
            points.append(np.array(xy, float))
    for track in tracks:
        if len(track.t):
            points.append(np.c_[track.x, track.y])
    return points


def sample_ground(terrain, bounds: tuple[float, float, float, float], max_vertices: int = MAX_VERTICES) -> GroundGrid:
    """The ground over ``bounds`` (local ``x0, y0, x1, y1`` m) at the model's spacing, coarser if that would take
    more than ``max_vertices`` samples; the grid's corners are on the bounds."""
    x0, y0, x1, y1 = bounds
    width, height = max(x1 - x0, 1.0), max(y1 - y0, 1.0)
    step = max(float(terrain.spacing_m), math.sqrt(width * height / max_vertices))
    while True:
        nx, ny = int(math.ceil(width / step)) + 1, int(math.ceil(height / step)) + 1
        if nx * ny <= max_vertices:
            break
        step *= 1.01
    x, y = np.linspace(x0, x0 + (nx - 1) * step, nx), np.linspace(y0, y0 + (ny - 1) * step, ny)
    gx, gy = np.meshgrid(x, y)
    return GroundGrid(x=x, y=y, height=np.asarray(terrain.height(gx, gy), float), step=step)


def ramp_colors(height: np.ndarray) -> np.ndarray:
    """RGB 0-255 ``[k, 3]`` (float) of ``height`` on :data:`RAMP`, from its lowest to its highest value."""
    low, high = float(np.min(height)), float(np.max(height))
    share = (height - low) / (high - low) if high > low else np.zeros_like(height)
    stops = np.array([s for s, _ in RAMP])
    rgb = np.array([c for _, c in RAMP], float)
    return np.column_stack([np.interp(share, stops, rgb[:, k]) for k in range(3)])


def ground_mesh(ground: GroundGrid, base_amsl: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The grid as a triangle mesh in the recording's frame: vertices ``[v, 3]`` (z = height - ``base_amsl``),
    normals ``[v, 3]``, triangles ``[t, 3]`` (two per grid cell whose corners all have a height) and colours
    ``[v, 3]`` uint8 (the height ramp, hill-shaded). Samples without a height are left out."""
    ny, nx = ground.height.shape
    known = np.isfinite(ground.height)
    index = np.full((ny, nx), -1, dtype=np.int64)
    index[known] = np.arange(int(known.sum()))
    gx, gy = np.meshgrid(ground.x, ground.y)
    z = ground.height - base_amsl
    vertices = np.column_stack([gx[known], gy[known], z[known]])
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]  # a cell's four corners
    lower = np.column_stack([a.ravel(), b.ravel(), d.ravel()])
    upper = np.column_stack([a.ravel(), d.ravel(), c.ravel()])
    triangles = np.concatenate([t[(t >= 0).all(axis=1)] for t in (lower, upper)]).astype(np.uint32)
    filled = np.where(known, z, np.nanmean(z) if known.any() else 0.0)
    dz_dy, dz_dx = np.gradient(filled, ground.step)
    normals = np.stack([-dz_dx, -dz_dy, np.ones_like(filled)], axis=-1)[known]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    light = np.clip(normals @ LIGHT, 0.0, 1.0)
    colors = ramp_colors(z[known]) * (1.0 - SHADE + SHADE * light)[:, None] if len(vertices) else np.zeros((0, 3))
    return vertices, normals, triangles, np.clip(np.round(colors), 0, 255).astype(np.uint8)


def log_ground(rec: rr.RecordingStream, terrain, bounds: tuple[float, float, float, float]) -> GroundGrid:
    """Log the ground over ``bounds`` as a static shaded mesh at :data:`TERRAIN`; returns the grid sampled."""
    ground = sample_ground(terrain, bounds)
    vertices, normals, triangles, colors = ground_mesh(ground, float(terrain.base_amsl))
    if len(triangles):
        rec.log(TERRAIN, rr.Mesh3D(vertex_positions=vertices, vertex_normals=normals, vertex_colors=colors,
                                   triangle_indices=triangles), static=True)
    return ground


def drape_ring(terrain, coords, step: float, lift: float = OUTLINE_LIFT_M) -> np.ndarray:
    """A closed ring (``[k, 2]`` m) on the ground: its edges cut at most ``step`` m apart, each point at the
    ground's height plus ``lift``, ``[k', 3]``."""
    ring = np.asarray(shapely.get_coordinates(shapely.segmentize(shapely.LineString(np.asarray(coords)[:, :2]),
                                                                  max(step, 0.1))))
    return np.c_[ring, ground_z(terrain, ring[:, 0], ring[:, 1]) + lift]


def drape_step(polygons: Sequence[Polygon], step: float, max_cells: int = MAX_DRAPE_CELLS) -> float:
    """The cell size, m, to drape all ``polygons`` at: ``step``, or coarser so that their bounding boxes take
    at most ``max_cells`` cells together."""
    boxes = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in (p.bounds for p in polygons))
    return max(float(step), math.sqrt(boxes / max_cells))


def drape_polygon(terrain, polygon: Polygon, step: float, lift: float = FILL_LIFT_M,
                  max_cells: int = MAX_DRAPE_CELLS) -> tuple[np.ndarray, np.ndarray]:
    """``polygon`` laid on the ground: cut along a grid of ``step`` m (coarser beyond ``max_cells`` cells), each
    piece triangulated (holes respected), every vertex at the ground's height plus ``lift``. Returns vertices
    ``[3t, 3]`` and triangles ``[t, 3]``."""
    x0, y0, x1, y1 = polygon.bounds
    step = max(step, math.sqrt(max((x1 - x0) * (y1 - y0), 1.0) / max_cells), 0.1)
    xs, ys = np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step)
    gx, gy = np.meshgrid(xs[:-1], ys[:-1])
    cells = shapely.box(gx.ravel(), gy.ravel(), gx.ravel() + step, gy.ravel() + step)
    shapely.prepare(polygon)
    cells = cells[shapely.intersects(polygon, cells)]
    pieces = shapely.intersection(cells, polygon, grid_size=None)
    pieces = shapely.get_parts(pieces)
    pieces = pieces[shapely.get_type_id(pieces) == shapely.GeometryType.POLYGON]
    pieces = pieces[shapely.area(pieces) > 0]
    triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(pieces))
    triangles = triangles[shapely.area(triangles) > 0]
    corners = shapely.get_coordinates(shapely.get_exterior_ring(triangles)).reshape(-1, 4, 2)[:, :3].reshape(-1, 2)
    vertices = np.c_[corners, ground_z(terrain, corners[:, 0], corners[:, 1]) + lift]
    return vertices, np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)


def above_ground(terrain, track, at) -> np.ndarray:
    """The track's height above the ground, m, at times ``at`` s: its position interpolated (held at its ends)
    and :meth:`Terrain.above_ground` of it; NaN where the model has no height."""
    t = np.asarray(track.t, float)
    x, y, z = (np.interp(at, t, np.asarray(v, float)) for v in (track.x, track.y, track.z))
    return np.asarray(terrain.above_ground(x, y, z), float)


def straight_runs(xy: np.ndarray, tolerance_m: float = 0.5) -> np.ndarray:
    """A path's corners in plan view: ``xy [k, 2]`` m without the points within ``tolerance_m`` of the straight
    line through their neighbours (a transit split where the ground bends is one straight run on a map)."""
    if len(xy) < 3:
        return xy
    return np.asarray(shapely.get_coordinates(shapely.simplify(shapely.LineString(xy), tolerance_m,
                                                               preserve_topology=False)))
