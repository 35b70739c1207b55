"""The scenario's domain model: the fleet (:class:`UAV`), the fields (:class:`Region`) and the whole
:class:`Scenario`, immutable, in local metres east and north of the base's frame; and the planner ``Problem``
a scenario gives. Reading and writing scenario files is :mod:`mission.inputs.scenario_file`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from mission.errors import ScenarioError
from mission.model.geodesy import MAX_RANGE_M, Origin
from planner import Problem

#: ``reserve`` when not given: this share of ``endurance``
DEFAULT_RESERVE_SHARE = 0.2
#: ``swap_time`` when not given, s
DEFAULT_SWAP_TIME = 120.0
#: mission file formats a UAV may ask for beyond the MAVLink ones every UAV gets
UAV_FORMATS = ("dji",)
#: ``approach_distance`` when not given, m
DEFAULT_APPROACH_DISTANCE = 300.0


@dataclass(frozen=True)
class UAV:
    """``U_i = <Vmax_i, H_i, W_i>``: transit speed m/s, altitude m, camera swath m.

    ``trigger_spacing`` (m), if set, makes the exported missions trigger the camera by distance over regions.
    ``turnaround`` (m, default 0) extends every sweep line by that much at both ends (extra waypoints) so the
    autopilot rounds its corners outside the field, like QGroundControl's survey "turnaround distance".
    ``sim`` overrides the scenario's simulator parameters for this UAV (:class:`sim.airframe.Airframe` fields).
    With a ``camera`` (:class:`mission.model.camera.Camera`) and a survey, ``survey`` is what they give
    (:class:`mission.model.camera.SurveyGeometry`) and ``altitude``, ``scan_width`` (the line spacing) and
    ``trigger_spacing`` (the trigger distance) come from it. ``format`` ``"dji"`` also writes its DJI WPML KMZ.

    ``endurance`` (s of flight per battery, take-off command to disarm; None: unlimited) makes the UAV fly its
    route in sorties of at most ``endurance - reserve`` s (``reserve`` s kept unused, default 20 % of the
    endurance), with ``swap_time`` s on the ground between them and at most ``batteries`` sorties (None:
    unlimited).

    ``airframe`` is ``multirotor`` (the default), ``fixed_wing`` or ``vtol``. A fixed wing or VTOL has a
    ``wing`` (:class:`sim.wing.Wing`: its airspeed range, the bank or radius it turns with, its climb and sink
    rates) and lands along ``landing_heading`` (degrees clockwise from north, None: the mission layer's
    default) from ``approach_distance`` m out.
    """

    id: str
    max_speed: float
    altitude: float
    scan_width: float
    trigger_spacing: float | None = None
    turnaround: float = 0.0
    sim: Mapping[str, object] = field(default_factory=dict, compare=False)
    camera: object | None = None
    survey: object | None = None
    format: str | None = None
    endurance: float | None = None
    reserve: float = 0.0
    swap_time: float = DEFAULT_SWAP_TIME
    batteries: int | None = None
    airframe: str = "multirotor"
    wing: object | None = None
    landing_heading: float | None = None
    approach_distance: float = DEFAULT_APPROACH_DISTANCE

    @property
    def fixed_wing(self) -> bool:
        """True for a fixed wing or a VTOL (it flies its survey and transits as a fixed wing)."""
        return self.airframe != "multirotor"

    def dji_problem(self) -> tuple[str, str] | None:
        """``(field, why)`` this UAV cannot fly a DJI wayline (not a multirotor, no DJI camera preset of
        :data:`mission.model.camera.CAMERAS`, faster than DJI's wayline speeds), or None: what ``format: dji``
        refuses and ``--dji`` skips."""
        from mission.model.camera import MAX_WAYLINE_SPEED

        if self.fixed_wing:
            return "format", ("a VTOL" if self.airframe == "vtol" else "a fixed wing") + ", not a multirotor"
        if self.camera is None or getattr(self.camera, "dji", None) is None:
            return "camera", "no DJI camera preset"
        if self.max_speed > MAX_WAYLINE_SPEED:
            return "max_speed", f"max_speed {self.max_speed:g} m/s, above DJI's {MAX_WAYLINE_SPEED:g} m/s wayline limit"
        return None

    @property
    def budget(self) -> float:
        """Flight time one sortie may take, s: ``endurance - reserve`` (inf without an endurance)."""
        return self.endurance - self.reserve if self.endurance is not None else math.inf


@dataclass(frozen=True)
class Region:
    """A field to survey: its polygon in local metres and the scan speed of each UAV that can scan it.

    ``polygon`` is the given outline, or an axis-aligned square of the given area around ``center``.
    ``scan_speed`` maps UAV ids to ``V_ij > 0``, m/s; absent UAVs cannot scan the region. The polygon's
    holes (no-scan islands) are excluded from its area. ``sweep_angle`` (degrees counter-clockwise from east)
    fixes the sweep direction; None lets the mission layer choose the fastest.
    """

    id: str
    polygon: Polygon
    scan_speed: Mapping[str, float]
    from_center: bool = False
    sweep_angle: float | None = None
    crosshatch: bool = False
    """Fly a second pass at 90 degrees to the first (3D mapping)."""
    square: tuple[float, float, float] | None = field(default=None, compare=False)
    """``(center x, center y, area)`` as given for a ``from_center`` region, m and m^2 (written back as such)."""
    keep_out: Polygon | None = field(default=None, compare=False)
    """The no-fly zones (grown by their margins) that cut it, as one geometry, local m: its sweep lines stop at
    them (None: none cut it)."""

    @property
    def area(self) -> float:
        return float(self.polygon.area)

    @property
    def center(self) -> tuple[float, float]:
        c = self.polygon.centroid
        return float(c.x), float(c.y)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: base (local east/north m), fleet and regions.

    ``origin`` is the geodetic position of the local frame's (0, 0), needed to export autopilot missions.
    ``sim`` holds the simulator parameters every UAV flies with (:class:`sim.airframe.Airframe` fields,
    defaults for the rest). ``objective`` (``scanned`` or ``landed``, None: not given) is what plans of it
    minimise unless the command line says otherwise.
    """

    name: str
    base: tuple[float, float]
    uavs: tuple[UAV, ...]
    regions: tuple[Region, ...]
    source: Path | None = field(default=None, compare=False)
    origin: Origin | None = None
    sim: Mapping[str, object] = field(default_factory=dict, compare=False)
    objective: str | None = None
    geojson: Path | None = field(default=None, compare=False)
    """The ``regions_geojson`` file the scenario was read with, if any."""
    kml: Path | None = field(default=None, compare=False)
    """The ``regions_kml`` file the scenario was read with, if any."""
    airspace: object | None = None
    """The no-fly zones and limits (:class:`mission.model.airspace.Airspace`), None without ``no_fly`` and
    ``airspace`` (the regions are those the zones left)."""
    wind: object | None = None
    """The forecast wind (:class:`mission.model.wind.Wind`), None for calm air: every UAV's simulated and costed
    flight is in it (the wind at its altitude)."""
    terrain: object | None = None
    """The ground under the survey (:class:`mission.model.terrain.Terrain`: its elevation model and the
    ``terrain:`` settings), None over a flat world (every altitude above the base)."""

    @property
    def where(self) -> Path | str:
        """What a refusal of this scenario names: the file it was read from, else its name."""
        return self.source if self.source is not None else self.name

    @property
    def files(self) -> tuple[Path, ...]:
        """The files the scenario was read from (its YAML, its regions GeoJSON or KML): no output replaces them."""
        dem = self.terrain.source if self.terrain is not None else None
        return tuple(p for p in (self.source, self.geojson, self.kml, dem) if p is not None)

    @property
    def windy(self) -> bool:
        """True when the scenario has a wind that is not calm."""
        return self.wind is not None and not self.wind.calm

    def in_calm_air(self) -> Scenario:
        """This scenario without its wind (its UAVs' own ``sim: {wind}`` dropped too): what a plan for calm air
        is made, or a flight is compared, in."""
        import dataclasses

        uavs = tuple(dataclasses.replace(u, sim={k: v for k, v in u.sim.items() if k != "wind"})
                     if "wind" in (u.sim or {}) else u for u in self.uavs)
        return dataclasses.replace(self, wind=None, uavs=uavs)

    @property
    def sorties(self) -> bool:
        """True when some UAV has an ``endurance`` (its routes are flown in sorties, the objective ``landed``)."""
        return any(u.endurance is not None for u in self.uavs)

    def problem(self, *, scan_time: np.ndarray | None = None, flight_time: np.ndarray | None = None,
                objective: str | None = None) -> Problem:
        """The planner's immutable problem (node 0 = base, centres from the polygons' centroids); with
        endurances, their :class:`planner.sorties.Endurance` and the ``landed`` objective (default; ``objective``
        another). ``scan_time`` ``[n, m]`` and ``flight_time`` ``[n, m + 1, m + 1]``, s, replace Eq. 1-2's times (the
        flight-time costs': at a thousand fields Eq. 1-2's table alone is 400 MB)."""
        ids = [u.id for u in self.uavs]
        speed = np.array([[r.scan_speed.get(uid, 0.0) for r in self.regions] for uid in ids])
        endurance = None
        if self.sorties:
            from planner.sorties import Endurance

            endurance = Endurance(budget=[u.budget for u in self.uavs], swap=[u.swap_time for u in self.uavs],
                                  batteries=[u.batteries or 0 for u in self.uavs])
        return Problem(positions=np.array([self.base, *(r.center for r in self.regions)]),
                       area=np.array([r.area for r in self.regions]),
                       max_speed=np.array([u.max_speed for u in self.uavs]),
                       scan_width=np.array([u.scan_width for u in self.uavs]),
                       scan_speed=speed, uav_ids=tuple(ids), region_ids=tuple(r.id for r in self.regions),
                       objective=objective or ("landed" if endurance is not None else "scanned"), endurance=endurance,
                       scan_time=scan_time, flight_time=flight_time)


def require_origin(scenario: Scenario) -> Origin:
    """The scenario's origin; raises :class:`ScenarioError` if it has none or reaches beyond the local frame."""
    origin = scenario.origin
    where = scenario.where
    if origin is None:
        raise ScenarioError(where, "origin", "missing (autopilot files need origin: {lat, lon, alt})")
    places = [("base", np.asarray([scenario.base], float))]
    places += [(f"regions: {r.id}", np.asarray(r.polygon.exterior.coords)) for r in scenario.regions]
    for name, xy in places:
        far = float(np.hypot(xy[:, 0], xy[:, 1]).max())  # the frame's distances from (0, 0) are geodesic
        if far > MAX_RANGE_M:
            raise ScenarioError(where, name, f"{far / 1000:.1f} km from the origin, beyond the "
                                              f"{MAX_RANGE_M / 1000:.0f} km the local projection is accurate for")
    return origin
