"""What a plan's missions and simulated flights are checked against before the plan is written: the terrain's
clearance, the airspace's fence and no-fly zones, and the separation between UAVs (each check raises a
:class:`mission.errors.MissionError` saying what to change; nothing is written then)."""

from __future__ import annotations

import numpy as np
import shapely

from mission.errors import MissionError
from mission.model.scenario import Scenario
from mission.stages.detours import clearances
from sim.run import SimResult

#: how far outside the fence, or inside a no-fly zone, m, a simulated position still counts as on its edge (the
#: rounding of a sweep cut to it, of coordinates read from lon/lat)
FENCE_TOLERANCE_M = 0.01


def check_terrain(scenario: Scenario, missions) -> list:
    """Every flying UAV's :class:`mission.stages.terrain.Heights` as planned; refuse a plan with a transit (or,
    without ``follow``, any leg) closer to the ground than ``terrain.clearance``, or a sweep below the UAV's
    altitude above the ground by more than the tolerance."""
    from mission.stages.heights import LANDING_CLEARANCE_M, lowest_legs, planned_heights
    from mission.stages.terrain import SCAN_KINDS

    terrain = scenario.terrain
    heights = []
    for m in missions:
        if not m.items:
            continue
        legs = lowest_legs(m.items, m.home, terrain)
        for leg in legs:
            scan = leg.kind in SCAN_KINDS
            if scan and terrain.follow:  # the band is [altitude, altitude + tolerance]: half a metre for the ground
                least, what = m.uav.altitude - 0.5, f"its altitude {m.uav.altitude:g} m"  # between two samples
            elif leg.kind == "landing":
                least, what = LANDING_CLEARANCE_M, f"the landing approach's {LANDING_CLEARANCE_M:g} m"
            else:
                least, what = terrain.clearance, f"terrain.clearance {terrain.clearance:g} m"
            if leg.height_m < least - 0.01:
                name = "sweep" if scan else leg.kind if leg.kind in ("landing", "return") else "transit"
                hint = "" if terrain.follow or m.uav.fixed_wing else " or give terrain.follow: true"
                raise MissionError(f"{m.uav.id}'s {name} leg to item {leg.index + 1} passes {leg.height_m:.1f} m "
                                   f"above the ground at ({leg.at[0]:.0f}, {leg.at[1]:.0f}), under {what}: raise "
                                   f"its altitude{hint}; the plan is not written")
        heights.append(planned_heights(m.uav.id, legs))
    return heights


def check_zones(scenario: Scenario, simulated: SimResult) -> None:
    """Refuse a plan whose simulated flight enters a no-fly zone (its margin may be grazed where a corner is
    blended, the zone itself never) or leaves the fence."""
    fence = scenario.airspace.fence if scenario.airspace is not None else None
    # a sweep the fence cuts ends on it: on the fence (to a centimetre of rounding) is inside
    inside = shapely.buffer(fence, FENCE_TOLERANCE_M) if fence is not None else None
    for flight in simulated.flights if fence is not None else ():
        t = flight.track
        outside = ~shapely.contains_xy(inside, t.x, t.y) & (t.z > 1.0)
        if outside.any():
            k = int(np.argmax(outside))
            raise MissionError(f"the simulated flight of {flight.uav} leaves airspace.fence at {t.t[k]:.0f} s "
                               f"({t.x[k]:.0f}, {t.y[k]:.0f}): the plan is not written")
    for c in clearances(scenario, simulated.flights):
        if c.distance_m < -FENCE_TOLERANCE_M:  # a line laid on a zone's edge (margin 0) is outside it
            raise MissionError(f"the simulated flight of {c.uav} enters no_fly zone {c.zone} by {-c.distance_m:.1f} m "
                               f"at {c.t_s:.0f} s ({c.at[0]:.0f}, {c.at[1]:.0f}): the plan is not written")


def check_separation(scenario: Scenario, simulated: SimResult):
    """The closest approach of the simulated flights and the take-off delays that keep them apart
    (:mod:`mission.stages.separation`: none when they are apart already); refuse a plan in which two UAVs break
    ``airspace.separation`` and holding one back does not help."""
    from mission.stages.separation import MAX_DELAY_S, closest_approach, start_delays

    horizontal, vertical = scenario.airspace.separation
    approach = closest_approach(simulated.flights, scenario.base, horizontal, vertical)
    if approach is None or not approach.conflict:
        return approach, {}
    delays = start_delays(simulated.flights, scenario.base, horizontal, vertical)
    if delays is None:
        a, b = approach.uavs
        raise MissionError(f"{a} and {b} come {approach.horizontal_m:.0f} m apart across and "
                           f"{approach.vertical_m:.0f} m in height at {approach.t_s:.0f} s (airspace.separation "
                           f"{horizontal:g} / {vertical:g} m), and holding one back up to {MAX_DELAY_S:g} s does "
                           "not keep them apart: give them altitudes at least that far apart; the plan is not written")
    return closest_approach(simulated.flights, scenario.base, horizontal, vertical, delays), delays
