"""Geofences: the no-fly zones a UAV keeps out of at its altitude as exclusion polygons and circles, and the
operation's fence as an inclusion polygon, written for the autopilots.

- ``<uav>.fence.waypoints``: QGC WPL 110 rows of ArduPilot's fence items, as pymavlink's
  ``MissionItemProtocol_Fence`` (MAVProxy's ``fence load``, Mission Planner) reads them: no home row, one row
  per polygon vertex (``MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION`` 5001 / ``_EXCLUSION`` 5002, param1 the
  polygon's vertex count) and one per circle (``MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION`` 5003 / ``_EXCLUSION``
  5004, param1 the radius, m), latitude and longitude in ``MAV_FRAME_GLOBAL``;
- QGroundControl's ``.plan`` ``geoFence`` (version 2: ``polygons`` of ``{inclusion, polygon, version 1}``,
  ``circles`` of ``{inclusion, circle: {center, radius}, version 1}``, as QGCFencePolygon and QGCFenceCircle save
  them) and ``rallyPoints`` (version 2, points ``[lat, lon, alt]``: the base).

A zone's own outline is written, not grown by its margin (the margin is the plan's; the autopilot's fence
margin is its own ``FENCE_MARGIN``), and only a zone whose band holds the UAV's altitude: ArduPilot's fences
have no floor or ceiling. A zone's holes cannot be written (the fence forbids them too: it errs on the safe side).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from mission.formats.wpl import rows_text
from mission.model.geodesy import Origin

POLYGON_INCLUSION, POLYGON_EXCLUSION, CIRCLE_INCLUSION, CIRCLE_EXCLUSION = 5001, 5002, 5003, 5004
#: MAV_FRAME_GLOBAL: fence items have no altitude
FRAME_GLOBAL = 0


@dataclass(frozen=True)
class FenceShape:
    """One fence item: an inclusion or exclusion polygon (``vertices``, (lat, lon) degrees, not closed) or
    circle (``center`` (lat, lon) and ``radius`` m); ``name`` the zone's id (``fence``: the inclusion fence)."""

    name: str
    inclusion: bool
    vertices: tuple[tuple[float, float], ...] = ()
    center: tuple[float, float] | None = None
    radius: float | None = None


def fence_shapes(origin: Origin, airspace, altitude: float) -> list[FenceShape]:
    """The fence items of a UAV flying at ``altitude`` m: the operation's fence (inclusion), then every zone of
    ``airspace`` (:class:`mission.model.airspace.Airspace`, or None) that keeps it out (exclusion)."""
    if airspace is None:
        return []

    def geodetic(points) -> tuple[tuple[float, float], ...]:
        out = []
        for x, y in points:
            lat, lon, _ = origin.to_geodetic(float(x), float(y), 0.0)
            out.append((round(float(lat), 8), round(float(lon), 8)))
        return tuple(out)

    shapes = []
    if airspace.fence is not None:
        shapes.append(FenceShape("fence", True, geodetic(list(airspace.fence.exterior.coords)[:-1])))
    for zone in airspace.zones:
        if not airspace.applies(zone, altitude):
            continue
        if zone.circle is not None:
            (center,) = geodetic([zone.circle[:2]])
            shapes.append(FenceShape(zone.id, False, center=center, radius=float(zone.circle[2])))
        else:
            shapes.append(FenceShape(zone.id, False, geodetic(list(zone.polygon.exterior.coords)[:-1])))
    return shapes


def fence_rows(shapes: Sequence[FenceShape]) -> list[tuple]:
    """The rows ``(seq, current, frame, command, (p1, p2, p3, p4), lat, lon, alt)`` of ``shapes``' fence items,
    what ``<uav>.fence.waypoints`` holds and ``fly`` uploads (mission type FENCE)."""
    rows = []
    for shape in shapes:
        if shape.center is not None:
            command = CIRCLE_INCLUSION if shape.inclusion else CIRCLE_EXCLUSION
            rows.append((len(rows), 0, FRAME_GLOBAL, command, (shape.radius, 0.0, 0.0, 0.0), *shape.center, 0.0))
            continue
        command = POLYGON_INCLUSION if shape.inclusion else POLYGON_EXCLUSION
        for lat, lon in shape.vertices:
            rows.append((len(rows), 0, FRAME_GLOBAL, command, (float(len(shape.vertices)), 0.0, 0.0, 0.0), lat, lon,
                         0.0))
    return rows


def fence_text(shapes: Sequence[FenceShape]) -> str:
    """The QGC WPL 110 text of ``shapes``' fence items (no home row)."""
    return rows_text(fence_rows(shapes))


def qgc_geofence(shapes: Sequence[FenceShape]) -> dict:
    """QGroundControl's ``geoFence`` block of ``shapes``."""
    return {"circles": [{"circle": {"center": list(s.center), "radius": s.radius}, "inclusion": s.inclusion,
                         "version": 1} for s in shapes if s.center is not None],
            "polygons": [{"inclusion": s.inclusion, "polygon": [list(v) for v in s.vertices], "version": 1}
                         for s in shapes if s.center is None],
            "version": 2}


def qgc_rally(origin: Origin, home: tuple[float, float], altitude: float) -> dict:
    """QGroundControl's ``rallyPoints`` block: the base, at ``altitude`` m above it."""
    lat, lon, _ = origin.to_geodetic(float(home[0]), float(home[1]), 0.0)
    return {"points": [[round(float(lat), 8), round(float(lon), 8), float(altitude)]], "version": 2}
