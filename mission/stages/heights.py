"""Heights above the ground: how close each leg of a mission comes to it (:func:`lowest_legs`, the clearance
check), and each UAV's heights as planned and as simulated (:class:`Heights`, ``plan.json``'s ``terrain``
block). Local metres, ``z`` above home (the ground under the base)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from mission.errors import MissionError
from mission.stages.terrain import SCAN_KINDS, dem_name
from sim.items import Command, MissionItem
from sim.run import SWAP_STATE

#: the least height above the ground, m, of a fixed wing's landing approach (from DO_LAND_START to the approach
#: point; the glide from there to the runway is the runway's)
LANDING_CLEARANCE_M = 10.0


@dataclass(frozen=True)
class LowLeg:
    """The closest a leg comes to the ground: the item index ending it, its kind (``"landing"`` for a fixed
    wing's approach, after its DO_LAND_START), the height above ground m and where (local m)."""

    index: int
    kind: str
    height_m: float
    at: tuple[float, float]
    top_m: float = math.nan
    """the highest it comes above the ground, m"""


def lowest_legs(items: Sequence[MissionItem], home: tuple[float, float], terrain) -> list[LowLeg]:
    """Per moving leg of ``items`` its lowest height above the ground, sampled at half the model's spacing along
    the straight leg; NAV_RETURN_TO_LAUNCH's flight home at the height it starts at (its descent at home left
    out); take-off, landing and vertical legs (a transit's climb from a pass lower than the clearance, or its
    descent into one) are left out: they end on the ground or at a pass by design."""
    out = []
    here, landing = None, False
    for k, item in enumerate(items):
        if item.command == Command.DO_LAND_START:
            landing = True
        if not item.is_nav:
            continue
        if item.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF):
            here, landing = (home[0], home[1], item.z), False
            continue
        if item.command == Command.NAV_RETURN_TO_LAUNCH and here is not None:  # home at the height it is at
            item = MissionItem(Command.NAV_WAYPOINT, home[0], home[1], here[2], kind="return")
        elif item.command in (Command.NAV_RETURN_TO_LAUNCH, Command.NAV_LAND, Command.NAV_VTOL_LAND) or here is None:
            here = None
            continue
        if math.hypot(item.x - here[0], item.y - here[1]) < 1e-6:
            here = (item.x, item.y, item.z)
            continue
        s, ground = terrain.along(here[:2], (item.x, item.y), step=terrain.spacing_m / 2)
        z = np.interp(s, [0.0, s[-1]], [here[2], item.z])
        agl = z + terrain.base_amsl - ground
        if not np.isfinite(agl).all():
            k_void = int(np.flatnonzero(~np.isfinite(agl))[0])
            f = s[k_void] / s[-1]
            x, y = here[0] + f * (item.x - here[0]), here[1] + f * (item.y - here[1])
            raise MissionError(f"{dem_name(terrain)} has no height at ({x:.0f}, {y:.0f}) under the leg to item {k + 1}")
        m = int(np.argmin(agl))
        f = s[m] / s[-1] if s[-1] > 0 else 0.0
        at = (here[0] + f * (item.x - here[0]), here[1] + f * (item.y - here[1]))
        out.append(LowLeg(index=k, kind="landing" if landing else item.kind, height_m=float(agl[m]),
                          at=(float(at[0]), float(at[1])), top_m=float(agl.max())))
        here = None if items[k].command == Command.NAV_RETURN_TO_LAUNCH else (item.x, item.y, item.z)
    return out


@dataclass(frozen=True)
class Heights:
    """One UAV's heights above the ground, m: the lowest and highest along its scanning legs, the lowest of its
    transits (a fixed wing's landing approach apart) and where (local m), as planned (the straight legs between
    its waypoints); the lowest of its simulated flight outside take-off and landing, when (s) and where, once
    flown."""

    uav: str
    scan_min_m: float
    scan_max_m: float
    transit_min_m: float
    transit_at: tuple[float, float]
    flown_min_m: float | None = None
    flown_t_s: float | None = None
    flown_at: tuple[float, float] | None = None


def planned_heights(uav: str, legs: Sequence[LowLeg]) -> Heights:
    """The :class:`Heights` of a mission as planned, from its :func:`lowest_legs`; NaN where it has no such leg."""
    scan = [leg for leg in legs if leg.kind in SCAN_KINDS]
    transit = [leg for leg in legs if leg.kind not in SCAN_KINDS and leg.kind != "landing"]
    low = min(transit, key=lambda leg: leg.height_m, default=None)
    return Heights(uav=uav, scan_min_m=min((leg.height_m for leg in scan), default=math.nan),
                   scan_max_m=max((leg.top_m for leg in scan), default=math.nan),
                   transit_min_m=low.height_m if low is not None else math.nan,
                   transit_at=low.at if low is not None else (math.nan, math.nan))


def flown_lowest(heights: Heights, track, terrain) -> Heights:
    """``heights`` with the lowest height above the ground of the simulated ``track`` (outside take-off and
    landing: on the ground there by design), when and where."""
    airborne = ~np.isin(track.state, ("takeoff", "landing", SWAP_STATE))
    if not airborne.any():
        return heights
    above = terrain.above_ground(track.x, track.y, track.z)
    above = np.where(airborne & np.isfinite(above), above, np.inf)
    k = int(np.argmin(above))
    return replace(heights, flown_min_m=float(above[k]), flown_t_s=float(track.t[k]),
                   flown_at=(float(track.x[k]), float(track.y[k])))
