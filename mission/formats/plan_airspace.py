"""``plan.json``'s ``airspace`` block (:class:`PlanAirspace`): the no-fly zones, what they cut from the regions,
each UAV's closest approach to them and the closest approach between UAVs, typed as the rest of
:class:`mission.formats.plan_file.PlanFile`."""

from __future__ import annotations

from dataclasses import dataclass

from mission.formats.document import DocumentPart, items_of, optional_field, part_of, required_field


@dataclass(frozen=True, kw_only=True)
class AirspaceCut(DocumentPart):
    """One cut of ``airspace.cuts``: what a no-fly zone (grown by its margin; ``fence``: outside the fence) took
    from a region, m^2."""

    region: str = required_field()
    zone: str = required_field()
    area_m2: float = required_field()


@dataclass(frozen=True, kw_only=True)
class ZoneClearance(DocumentPart):
    """One UAV's entry of ``airspace.clearance``: the zone its simulated flight came closest to, how far outside
    it (m) and when (s from its take-off command)."""

    uav: str = required_field()
    zone: str = required_field()
    distance_m: float = required_field()
    t_s: float = required_field()


@dataclass(frozen=True, kw_only=True)
class ClosestApproach(DocumentPart):
    """``airspace.closest_approach``: the two UAVs whose simulated flights came closest, when (s) and how far
    apart across and in height (m)."""

    uavs: tuple[str, ...] = required_field(items_of())
    t_s: float = required_field()
    horizontal_m: float = required_field()
    vertical_m: float = required_field()


@dataclass(frozen=True, kw_only=True)
class PlanAirspace(DocumentPart):
    """``airspace``: the scenario's no-fly zones (ids), what they cut from the regions, and (once simulated)
    each UAV's closest approach to them."""

    zones: tuple[str, ...] = required_field(items_of())
    cuts: tuple[AirspaceCut, ...] = required_field(items_of(part_of(AirspaceCut)))
    clearance: tuple[ZoneClearance, ...] | None = optional_field(items_of(part_of(ZoneClearance)))
    closest_approach: ClosestApproach | None = optional_field(part_of(ClosestApproach))

    @classmethod
    def of(cls, airspace, clearances=None, approach=None) -> PlanAirspace:
        """The block of a :class:`mission.model.airspace.Airspace`, the
        :class:`mission.stages.detours.Clearance` of the simulated flights (None: not simulated) and their
        :class:`mission.stages.separation.Approach`."""
        return cls(zones=tuple(z.id for z in airspace.zones),
                   cuts=tuple(AirspaceCut(region=c.region, zone=c.zone, area_m2=round(c.area_m2, 1))
                              for c in airspace.cuts),
                   clearance=None if clearances is None else tuple(
                       ZoneClearance(uav=c.uav, zone=c.zone, distance_m=round(c.distance_m, 2), t_s=round(c.t_s, 1))
                       for c in clearances),
                   closest_approach=None if approach is None else ClosestApproach(
                       uavs=tuple(approach.uavs), t_s=round(approach.t_s, 1),
                       horizontal_m=round(approach.horizontal_m, 2), vertical_m=round(approach.vertical_m, 2)))
