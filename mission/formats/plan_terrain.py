"""``plan.json``'s ``terrain`` block (:class:`PlanTerrain`): the elevation model and settings a plan was made over,
the frame its mission files give altitudes in, and each UAV's heights above the ground as planned and as
simulated, typed as the rest of :class:`mission.formats.plan_file.PlanFile`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from mission.formats.document import DocumentPart, items_of, optional_field, part_of, required_field

#: the altitude frames of the mission files: above mean sea level (MAVLink frame 0) or above the ground (10)
FRAMES = ("amsl", "terrain")


@dataclass(frozen=True, kw_only=True)
class UAVHeights(DocumentPart):
    """One UAV's entry of ``terrain.heights``, m above the ground: the lowest and highest along its scanning legs,
    the lowest of its transits and where (local m), as planned; the lowest of its simulated flight outside
    take-off and landing, when (s from its take-off command) and where, once simulated."""

    uav: str = required_field()
    scan_min_m: float | None = optional_field()
    scan_max_m: float | None = optional_field()
    transit_min_m: float | None = optional_field()
    transit_at: tuple[float, ...] | None = optional_field(items_of())
    flown_min_m: float | None = optional_field()
    flown_t_s: float | None = optional_field()
    flown_at: tuple[float, ...] | None = optional_field(items_of())


@dataclass(frozen=True, kw_only=True)
class PlanTerrain(DocumentPart):
    """``terrain``: the DEM's file name, whether the sweeps follow the ground, the tolerance and clearance (m), the
    ground at the base (m AMSL), the altitude frame of the mission files (:data:`FRAMES`) and every UAV's
    heights (:class:`UAVHeights`)."""

    dem: str = required_field()
    follow: bool = required_field()
    tolerance_m: float = required_field()
    clearance_m: float = required_field()
    base_amsl_m: float = required_field()
    frame: str = required_field()
    heights: tuple[UAVHeights, ...] = required_field(items_of(part_of(UAVHeights)))

    @property
    def terrain_frame(self) -> bool:
        """True when the mission files give altitudes above the ground (frame 10)."""
        return self.frame == "terrain"

    @classmethod
    def of(cls, terrain, heights, *, terrain_frame: bool = False) -> PlanTerrain:
        """The block of a :class:`mission.model.terrain.Terrain` and the :class:`mission.stages.terrain.Heights`
        of its UAVs."""
        return cls(dem=Path(terrain.source).name if terrain.source is not None else "", follow=terrain.follow,
                   tolerance_m=terrain.tolerance, clearance_m=terrain.clearance,
                   base_amsl_m=round(terrain.base_amsl, 3), frame=FRAMES[1] if terrain_frame else FRAMES[0],
                   heights=tuple(_heights(h) for h in heights))


def _heights(h) -> UAVHeights:
    def value(v):
        return round(v, 2) if v is not None and math.isfinite(v) else None

    def point(p):
        return tuple(round(float(v), 1) for v in p) if p is not None and all(math.isfinite(v) for v in p) else None

    return UAVHeights(uav=h.uav, scan_min_m=value(h.scan_min_m), scan_max_m=value(h.scan_max_m),
                      transit_min_m=value(h.transit_min_m), transit_at=point(h.transit_at),
                      flown_min_m=value(h.flown_min_m), flown_t_s=value(h.flown_t_s), flown_at=point(h.flown_at))
