"""The airspace a survey flies in: no-fly zones, each with its altitude band and margin, and the operation's
limits (a margin for every zone that gives none, the highest altitude, an optional inclusion fence).

Altitudes are metres above the base, positions local east/north metres. A zone keeps a UAV out where its band
(``floor`` to ``ceiling``, each widened by the zone's margin) holds the UAV's altitude; kept out means out of the
zone grown by its margin, at every point of every leg but its sweeps, and its sweeps cut where they would enter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import shapely
from shapely.geometry import Point, Polygon

#: the default margin around every zone, m (``airspace.margin``)
DEFAULT_MARGIN = 10.0
#: the default highest altitude above the base, m (``airspace.max_altitude``; the common 120 m / 400 ft rule)
DEFAULT_MAX_ALTITUDE = 120.0
#: the default separation between UAVs, m across and in height (``airspace.separation``)
DEFAULT_SEPARATION = (20.0, 10.0)
#: a circle's polygon: this many sides, circumscribed (the polygon holds the whole circle)
CIRCLE_SIDES = 64


def circle_polygon(center: tuple[float, float], radius: float) -> Polygon:
    """The regular :data:`CIRCLE_SIDES`-gon circumscribed about the circle (local m): every point of the circle
    is inside it, its sides at most 0.12 % of the radius outside."""
    outer = radius / math.cos(math.pi / CIRCLE_SIDES)
    return Point(center).buffer(outer, quad_segs=CIRCLE_SIDES // 4)


@dataclass(frozen=True)
class Zone:
    """A no-fly zone: its polygon (local m; a circle as its circumscribed polygon, ``circle`` keeps the center
    and radius as given), its band ``floor``..``ceiling`` (m above the base; None: the ground, no top) and its
    ``margin`` (m; None: the airspace's)."""

    id: str
    polygon: Polygon
    floor: float | None = None
    ceiling: float | None = None
    margin: float | None = None
    circle: tuple[float, float, float] | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Cut:
    """What a zone took from a region: the region, the zone and the area, m^2."""

    region: str
    zone: str
    area_m2: float


@dataclass(frozen=True)
class Airspace:
    """The scenario's zones and limits: ``margin`` (m, for a zone without its own), ``max_altitude`` (m above
    the base), ``fence`` (the inclusion polygon every leg stays in, or None), ``separation`` (horizontal,
    vertical m: two UAVs never closer than both at once) and the ``cuts`` the zones made in the regions when the
    scenario was read."""

    zones: tuple[Zone, ...] = ()
    margin: float = DEFAULT_MARGIN
    max_altitude: float = DEFAULT_MAX_ALTITUDE
    fence: Polygon | None = None
    separation: tuple[float, float] = DEFAULT_SEPARATION
    cuts: tuple[Cut, ...] = field(default=(), compare=False)

    def zone_margin(self, zone: Zone) -> float:
        return self.margin if zone.margin is None else zone.margin

    def applies(self, zone: Zone, altitude: float) -> bool:
        """Whether ``zone`` keeps out a UAV at ``altitude`` m: its band, widened by its margin, holds it."""
        margin = self.zone_margin(zone)
        low = -math.inf if zone.floor is None else zone.floor - margin
        high = math.inf if zone.ceiling is None else zone.ceiling + margin
        return low <= altitude <= high

    def grown(self, zone: Zone) -> Polygon:
        """``zone`` grown by its margin (mitred: corners stay corners), local m: what a UAV keeps out of."""
        return grown(zone.polygon, self.zone_margin(zone))

    def keep_out(self, altitude: float) -> tuple[Polygon, ...]:
        """The zones a UAV at ``altitude`` m keeps out of, each grown by its margin, local m."""
        return tuple(self.grown(z) for z in self.zones if self.applies(z, altitude))

    def outside_fence(self) -> Polygon | None:
        """Everything within 100 km beyond the fence, as a polygon whose hole is the fence (None: no fence)."""
        if self.fence is None:
            return None
        frame = shapely.box(*self.fence.buffer(100_000.0).bounds)
        return Polygon(frame.exterior.coords, [self.fence.exterior.coords])


def grown(polygon: Polygon, margin: float) -> Polygon:
    """``polygon`` grown by ``margin`` m, mitred (a square stays a square), its holes shrunk alike."""
    if margin <= 0:
        return polygon
    return polygon.buffer(margin, join_style="mitre", mitre_limit=4.0)
