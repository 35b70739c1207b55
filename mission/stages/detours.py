"""Legs around the no-fly zones: the obstacles a UAV keeps out of at its altitude, and a mission's items with
every leg that is not a sweep routed around them (corner waypoints inserted on the shortest way round).

The sweeps are laid in the regions the zones left (:func:`mission.inputs.airspace.cut_regions`); what is routed
here is the way between them: from the base to a field, from field to field, and home before the return to
launch (an RTL flies straight home: it starts from the last corner, from which home is in sight).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely

from mission.errors import ScenarioError
from mission.model.limits import short
from mission.model.scenario import UAV, Scenario
from mission.stages.routes import Obstacles, TooManyCorners
from sim.items import Command, MissionItem

#: how far a route's corners stay outside a zone's margin, m
CLEARANCE_M = 2.0
#: the legs routed: their kinds (sweeps and the turns between lines stay in the field)
ROUTED_KINDS = ("transit", "return")


@dataclass(frozen=True, eq=False)
class Keepout:
    """The zones one UAV keeps out of (:class:`~mission.stages.routes.Obstacles`), for legs that may start or
    end a few metres inside their margins: a line's end on a zone's cut edge and its run-out past it, the chord
    of a turn along a round edge. Such a point leaves the shortest way out first (to ``clearance`` m outside)."""

    obstacles: Obstacles

    def exits(self, points) -> tuple[np.ndarray, np.ndarray]:
        """``points`` ``[n, 2]`` with those inside moved out the shortest way, and how far each moved, m."""
        p = np.asarray(points, float).reshape(-1, 2)
        moved, extra = p.copy(), np.zeros(len(p))
        inside = np.flatnonzero(self.obstacles.inside(p)) if len(p) else np.zeros(0, dtype=int)
        if len(inside):
            lines = shapely.shortest_line(self.obstacles.zone.boundary, shapely.points(p[inside]))
            edge = shapely.get_coordinates(lines).reshape(-1, 2, 2)[:, 0]
            away = edge - p[inside]
            norm = np.maximum(np.linalg.norm(away, axis=1), 1e-9)[:, None]
            moved[inside] = edge + away / norm * self.obstacles.clearance
            extra[inside] = np.linalg.norm(moved[inside] - p[inside], axis=1)
        return moved, extra

    def pair_lengths(self, starts, ends) -> np.ndarray:
        """``[n]`` shortest lengths, m, from ``starts[i]`` to ``ends[i]`` (``[n, 2]``) around the zones."""
        a, ea = self.exits(starts)
        b, eb = self.exits(ends)
        return ea + self.obstacles.pair_lengths(a, b) + eb

    def blocked(self, a, b) -> bool:
        """Whether the segment ``a -> b`` (m) enters a zone (a point inside one counts)."""
        return self.obstacles.blocked(a, b)

    def route(self, a, b) -> np.ndarray:
        """``[k, 2]`` the shortest polyline from ``a`` to ``b`` around the zones (leaving them first), m."""
        (pa,), _ = self.exits([a])
        (pb,), _ = self.exits([b])
        path = self.obstacles.route(pa, pb)
        head = [np.asarray(a, float)] if not np.allclose(pa, a) else []
        tail = [np.asarray(b, float)] if not np.allclose(pb, b) else []
        return np.vstack([*head, path, *tail])


def keep_out(scenario: Scenario, uav: UAV) -> Keepout | None:
    """The zones ``uav`` keeps out of at its altitude (grown by their margins) and the outside of the fence, as
    a :class:`Keepout` (None: nothing to keep out of)."""
    airspace = scenario.airspace
    if airspace is None:
        return None
    polygons = list(airspace.keep_out(uav.altitude))
    outside = airspace.outside_fence()
    if outside is not None:
        polygons.append(outside)
    if not polygons:
        return None
    try:
        return _obstacles(tuple(p.wkb for p in polygons))
    except TooManyCorners as exc:
        raise ScenarioError(scenario.where, "no_fly",
                            f"at {uav.id}'s altitude {uav.altitude:g} m {exc} (fewer or coarser zones, or "
                            f"circles merged into polygons)") from None


def check_reachable(scenario: Scenario, vehicles: Sequence, scan_speed: np.ndarray) -> None:
    """Refuse a region no way round the no-fly zones (and inside the fence) leads to from the base, for a UAV
    that could scan it (``scan_speed [n, m] > 0``; ``vehicles``: each UAV's
    :class:`~mission.stages.patterns.Vehicle`, its ``obstacles`` from :func:`keep_out`): a part of a field a zone
    closes in, whose arcs would be infinite."""
    inside = np.array([r.polygon.representative_point().coords[0] for r in scenario.regions])
    for i, vehicle in enumerate(vehicles):
        if vehicle.obstacles is None:
            continue
        can = np.flatnonzero(scan_speed[i] > 0)
        lengths = vehicle.obstacles.pair_lengths(np.broadcast_to(vehicle.home, (len(can), 2)), inside[can])
        if np.isfinite(lengths).all():
            continue
        uav, region = scenario.uavs[i], scenario.regions[int(can[np.argmax(~np.isfinite(lengths))])]
        raise ScenarioError(scenario.where, "no_fly", f"no way round the zones at {uav.id}'s altitude "
                                                      f"{uav.altitude:g} m leads from the base to region "
                                                      f"{short(region.id)} (or a part of it the zones close in): "
                                                      f"move the zones off it, or leave it out")


@lru_cache(maxsize=32)
def _obstacles(wkbs: tuple[bytes, ...]) -> Keepout:
    return Keepout(Obstacles.of([shapely.from_wkb(w) for w in wkbs], clearance=CLEARANCE_M))


def routed_items(items: Sequence[MissionItem], home: tuple[float, float],
                 obstacles: Keepout | None) -> list[MissionItem]:
    """``items`` with each leg between fields (a transit or return waypoint, and the way home before a
    NAV_RETURN_TO_LAUNCH) that would cross ``obstacles`` preceded by the corners of its shortest way round,
    waypoints of the leg's kind at its altitude; the items unchanged without obstacles."""
    if obstacles is None:
        return list(items)
    out: list[MissionItem] = []
    here = (float(home[0]), float(home[1]))
    for item in items:
        target = None
        if item.command == Command.NAV_WAYPOINT:
            target = (item.x, item.y)
        elif item.command == Command.NAV_RETURN_TO_LAUNCH:
            target = (float(home[0]), float(home[1]))
        if target is not None and item.kind in ROUTED_KINDS:
            z = item.z if item.command == Command.NAV_WAYPOINT else _cruise(out, item)
            kind = "return" if item.command == Command.NAV_RETURN_TO_LAUNCH else item.kind
            out += detour(obstacles, here, target, z, kind)
        out.append(item)
        if target is not None:
            here = target
    return out


def _cruise(done: Sequence[MissionItem], item: MissionItem) -> float:
    """The altitude the legs before ``item`` flew at (its own for a positioned item)."""
    return next((i.z for i in reversed(done) if i.command == Command.NAV_WAYPOINT), item.z)


def detour(obstacles: Keepout, here: tuple[float, float], there: tuple[float, float], z: float, kind: str,
           region: str | None = None) -> list[MissionItem]:
    """The corner waypoints (``kind`` items of ``region`` at ``z`` m) of the shortest way round the zones from
    ``here`` to ``there`` (local m); none when the straight leg is clear (a leg between fields, or a turn inside
    a pass from one part of a cut field to another)."""
    if not obstacles.blocked(here, there):
        return []
    return [MissionItem(Command.NAV_WAYPOINT, float(x), float(y), z, kind=kind, region=region)
            for x, y in obstacles.route(here, there)[1:-1]]


@dataclass(frozen=True)
class Clearance:
    """How close one UAV's flight came to the zones it keeps out of: the nearest zone, the least distance
    outside it (m; negative: inside, by that much), when (s from its take-off command) and where (local m)."""

    uav: str
    zone: str
    distance_m: float
    t_s: float
    at: tuple[float, float]


def clearances(scenario: Scenario, flights: Sequence) -> list[Clearance]:
    """Per flight of ``flights`` (:class:`sim.flight.Flight`) whose UAV keeps out of a zone, the closest it came
    to one, from its airborne track samples (above 1 m)."""
    airspace = scenario.airspace
    if airspace is None or not airspace.zones:
        return []
    uavs = {u.id: u for u in scenario.uavs}
    out = []
    for flight in flights:
        uav = uavs[flight.uav]
        zones = [z for z in airspace.zones if airspace.applies(z, uav.altitude)]
        track = flight.track
        up = track.z > 1.0
        if not zones or not up.any():
            continue
        points = shapely.points(track.x[up], track.y[up])
        best = None
        for zone in zones:
            distance = shapely.distance(zone.polygon.boundary, points)
            distance = np.where(shapely.contains(zone.polygon, points), -distance, distance)
            k = int(np.argmin(distance))
            if best is None or distance[k] < best.distance_m:
                best = Clearance(uav=uav.id, zone=zone.id, distance_m=float(distance[k]),
                                 t_s=float(track.t[up][k]), at=(float(track.x[up][k]), float(track.y[up][k])))
        out.append(best)
    return out
