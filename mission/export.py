"""Mission files for autopilots, ground stations and GIS: the last stage, the only one in lon/lat.

Per UAV with a mission: ``<id>.waypoints`` (ArduPilot / Mission Planner QGC WPL 110, :mod:`mission.formats.wpl`)
and ``<id>.plan`` (QGroundControl, :mod:`mission.formats.qgc_plan`); for the whole plan ``mission.geojson``
(:mod:`mission.formats.mission_geojson`); ``<id>.kmz`` for DJI (:mod:`mission.formats.wpml`). This module puts
them together and replays a saved ``plan.json`` (:class:`mission.formats.plan_file.PlanFile`) into the missions
it describes.
Over a scenario's terrain every writer gets it and the frame chosen (:data:`TERRAIN_FRAMES`): altitudes above
mean sea level from the elevation model (MAVLink frame 0, QGroundControl's "calc above terrain"; the default) or
ArduPilot's terrain frame (10, above the ground under each waypoint); without a terrain every file is what it was
before terrains (altitudes above home, frame 3).
Texts are built in memory first, so a failure writes nothing. A scenario reaching further from its origin than
:data:`mission.model.geodesy.MAX_RANGE_M` is refused.
"""

from __future__ import annotations

import json
import logging
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from mission.errors import PlanFileError, ScenarioError
from mission.formats.fence import fence_shapes, fence_text
from mission.formats.mission_geojson import mission_geojson
from mission.formats.plan_file import PlanFile, as_plan_file
from mission.formats.qgc_plan import qgc_plan
from mission.formats.wpl import FRAME_GLOBAL_TERRAIN_ALT, rows_text, wpl_rows
from mission.model.scenario import Scenario, require_origin
from mission.stages.missions import UAVMission
from sim.items import Command

log = logging.getLogger(__name__)

#: the mission files' altitude frames over a terrain, as plan.json's ``terrain.frame`` names them, and whether each
#: is ArduPilot's terrain frame (the ``terrain_frame`` of the writers): ``amsl`` above mean sea level from the
#: elevation model (frame 0, the default), ``terrain`` above the ground under each waypoint (frame 10)
TERRAIN_FRAMES = {"amsl": False, "terrain": True}


def terrain_frame_name(terrain_frame: bool) -> str:
    """plan.json's ``terrain.frame`` for the writers' ``terrain_frame``: ``"terrain"`` or ``"amsl"``."""
    return "terrain" if terrain_frame else "amsl"


def planned_terrain_frame(plan: PlanFile | Mapping | None, *, source: str | Path = "plan.json") -> bool:
    """Whether a saved plan's mission files are in ArduPilot's terrain frame: its ``terrain.frame``
    (:data:`TERRAIN_FRAMES`; a :class:`PlanFile` attribute ``terrain`` or an extra field, or a document's key);
    False for a plan without it.

    Raises :class:`PlanFileError` naming ``source`` and ``terrain.frame`` for another value.
    """
    if plan is None:
        return False
    if isinstance(plan, Mapping):
        block = plan.get("terrain")
    else:
        block = getattr(plan, "terrain", None)
        if block is None:
            block = (getattr(plan, "extras", None) or {}).get("terrain")
    if block is None:
        return False
    frame = block.get("frame") if isinstance(block, Mapping) else getattr(block, "frame", None)
    if frame is None:
        return False
    if not isinstance(frame, str) or frame not in TERRAIN_FRAMES:
        raise PlanFileError(source, "terrain.frame", f"expected one of {', '.join(TERRAIN_FRAMES)}, "
                                                     f"got {str(frame)[:40]!r}")
    return TERRAIN_FRAMES[frame]


def file_stem(uav_id: str) -> str:
    """A file name for a UAV id (characters other than letters, digits, ``.``, ``_``, ``-`` become ``_``, and so do
    leading dots: an id ``.`` or ``../x`` gives a visible file, not ``..waypoints``)."""
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", uav_id)
    return re.sub(r"^\.+", lambda dots: "_" * len(dots.group()), stem)


def mission_files(scenario: Scenario, missions: Sequence[UAVMission], *, firmware: str = "px4",
                  dji: bool = False, terrain_frame: bool = False) -> dict[str, str | bytes]:
    """File name -> text of every mission file (``.waypoints`` and ``.plan`` per flying UAV, ``mission.geojson``),
    and the bytes of ``<uav>.kmz`` (DJI WPML, :mod:`mission.formats.wpml`) for every flying UAV marked ``format: dji``
    and, with ``dji``, every other one that can fly a DJI wayline (:func:`dji_reason`: a multirotor with a DJI
    camera preset, within DJI's speeds).

    A UAV with an ``endurance`` gets one pair per sortie, ``<uav>-<k>.waypoints`` / ``.plan`` (k = 1, 2, ...).
    With no-fly zones or a fence, every flying UAV also gets ``<uav>.fence.waypoints`` (its geofence,
    :mod:`mission.formats.fence`; its ``.plan`` holds the same as ``geoFence``).

    Over the scenario's ``terrain`` the altitudes are above mean sea level (frame 0), or with ``terrain_frame``
    in ArduPilot's terrain frame (10) in the ``.waypoints`` and ``.plan``; the ``.kmz`` and ``mission.geojson``
    hold the heights above mean sea level in either case (DJI waylines have no terrain frame).

    Raises :class:`ScenarioError` if the scenario has no ``origin``, ValueError for ``terrain_frame`` without a
    terrain.
    """
    origin = require_origin(scenario)
    terrain = getattr(scenario, "terrain", None)
    if terrain_frame and terrain is None:
        raise ValueError("terrain_frame needs a scenario with a terrain")
    check_file_stems(scenario, missions)
    files = {}
    for m in missions:
        if not m.items:
            log.info("%s flies nothing: no mission files", m.uav.id)
            continue
        shapes = fence_shapes(origin, scenario.airspace, m.uav.altitude)
        if shapes:
            files[f"{file_stem(m.uav.id)}.fence.waypoints"] = fence_text(shapes)
        for name, flight in mission_flights(m):
            rows = wpl_rows(origin, flight.items, home=m.home, terrain=terrain, terrain_frame=terrain_frame)
            unknown = next((row[0] for row in rows if not math.isfinite(row[7])), None)
            if unknown is not None:
                raise ScenarioError(str(getattr(terrain, "source", None) or scenario.source or scenario.name),
                                    "terrain", f"{name}: item {unknown} lies where the elevation model has no "
                                               f"ground height")
            files[f"{name}.waypoints"] = rows_text(rows)
            files[f"{name}.plan"] = json.dumps(qgc_plan(origin, flight, firmware=firmware, airspace=scenario.airspace,
                                                        terrain=terrain, terrain_frame=terrain_frame),
                                               indent=4, allow_nan=False) + "\n"
            if getattr(m.uav, "format", None) == "dji" or (dji and dji_reason(m.uav) is None):
                from mission.formats.wpml import kmz_bytes

                files[f"{name}.kmz"] = kmz_bytes(origin, flight, terrain=terrain)
    files["mission.geojson"] = json.dumps(mission_geojson(scenario, missions), indent=1) + "\n"
    return files


def mission_flights(mission: UAVMission) -> list[tuple[str, UAVMission]]:
    """The mission files' stems of a flying UAV and the mission each holds: ``[(<uav>, mission)]``, or per sortie
    ``[(<uav>-<k>, sortie mission), ...]`` for a UAV with an endurance."""
    stem = file_stem(mission.uav.id)
    if mission.sorties and mission.uav.endurance is not None:
        return [(f"{stem}-{k}", s.mission) for k, s in enumerate(mission.sorties, 1)]
    return [(stem, mission)]


#: how far a mission file's numbers may lie from the plan's and still be its items: latitude and longitude, deg
#: (a file saved again with 6 decimals, as pymavlink's MAVWPLoader.save writes, is 5.5 cm off at most), heights, m,
#: and parameters
WAYPOINT_TOLERANCE = {"degrees": 1e-6, "metres": 1e-3, "parameter": 1e-4}
_NO_HEIGHT = {Command.DO_CHANGE_SPEED, Command.DO_SET_CAM_TRIGG_DIST, Command.NAV_RETURN_TO_LAUNCH}


def check_mission_files(directory: Path, scenario: Scenario, missions: Sequence[UAVMission], *,
                        terrain_frame: bool | None = None) -> list[Path]:
    """Refuse a ``.waypoints`` file in ``directory`` that is not what the plan gives: read every
    ``<uav>.waypoints`` (``<uav>-<k>.waypoints`` per sortie) of ``missions`` present there
    (:func:`mission.formats.wpl.read_wpl`, which refuses a malformed one naming its line) and compare its rows
    with the rows the plan's items are written as (:func:`mission.formats.wpl.wpl_rows`, what ``plan`` and
    ``export`` write and ``fly`` uploads), within :data:`WAYPOINT_TOLERANCE`. The files checked; none without
    an ``origin`` (the plan has no mission files then). Files the plan does not give are not read.

    A file differs when it was edited, and also when the scenario changed since ``plan`` or ``export`` wrote it in a
    way that changes the items (a ``sim:`` value behind the automatic run-out, a survey key, a speed): the
    missions are rebuilt from the scenario as it is now.

    Over the scenario's ``terrain`` the plan's rows are those of the frame chosen (``terrain_frame``: True
    ArduPilot's terrain frame 10, False above mean sea level, frame 0; None: the one the file is written in,
    frame 10 if any of its rows is). A row may also be in frame 0 (absolute) where the plan has another frame;
    every altitude is compared as its height above home: frame 0 minus home's altitude, frame 3 as it is, frame 10
    plus the elevation model's ground under the row minus the ground at the base. Frame 10 without a terrain
    is a difference (the plan has none there).

    A ``<uav>.fence.waypoints`` there must be exactly the geofence the scenario's zones give (what ``fly``
    uploads).

    Raises :class:`ScenarioError` of one line naming the file, its first differing line and the field.
    """
    from mission.formats.wpl import read_wpl

    if getattr(scenario, "origin", None) is None:
        return []
    origin = require_origin(scenario)
    terrain = getattr(scenario, "terrain", None)
    checked = []
    for m in missions:
        if not m.items:
            continue
        for name, flight in mission_flights(m):
            path = Path(directory) / f"{name}.waypoints"
            if not (path.exists() or path.is_symlink()):
                continue
            rows = read_wpl(path).rows
            frame = terrain_frame
            if frame is None:
                frame = terrain is not None and any(r.frame == FRAME_GLOBAL_TERRAIN_ALT for r in rows[1:])
            expected = wpl_rows(origin, flight.items, home=m.home, terrain=terrain,
                                terrain_frame=bool(frame) and terrain is not None)
            difference = _first_difference(rows, expected, terrain)
            if difference is not None:
                where, message = difference
                raise ScenarioError(str(path), where, f"{message}: the file is not the mission plan.json and the "
                                                      f"scenario give (edited, or the scenario changed since it was "
                                                      f"written: export DIR rewrites it; simulate --waypoints FILE "
                                                      f"flies the file alone)")
            checked.append(path)
        fence = Path(directory) / f"{file_stem(m.uav.id)}.fence.waypoints"
        if fence.exists() or fence.is_symlink():
            from mission.inputs.files import read_text

            expected = fence_text(fence_shapes(origin, scenario.airspace, m.uav.altitude))
            if read_text(fence) != expected:
                raise ScenarioError(str(fence), "", "not the geofence the scenario's no_fly zones give (edited, or the "
                                                    "zones changed since it was written: export DIR rewrites it)")
            checked.append(fence)
    return checked


def _first_difference(rows, expected, terrain=None) -> tuple[str, str] | None:
    """Where the file's rows first differ from the plan's (``(field, message)``), or None. Row 0 is home; an
    item's position counts where it has one, its height above home where it flies one (over ``terrain``, a frame
    10 altitude through its ground heights)."""
    from mission.formats.wpl import COLUMNS, FRAME_GLOBAL

    def column(row, k: int) -> str:
        return f"line {row.line}: column {k + 1} ({COLUMNS[k]})"

    def above_home(frame: int, alt: float, lat: float, lon: float, home: float) -> float:
        if frame == FRAME_GLOBAL:
            return alt - home
        if frame == FRAME_GLOBAL_TERRAIN_ALT and terrain is not None:
            return alt + float(terrain.height_at(lat, lon)) - float(terrain.base_amsl)
        return alt

    home_alt, plan_home_alt = rows[0].alt, expected[0][7]
    degrees, metres, parameter = (WAYPOINT_TOLERANCE[k] for k in ("degrees", "metres", "parameter"))
    for k, (row, (seq, current, frame, command, params, lat, lon, alt)) in enumerate(zip(rows, expected)):
        if k == 0 and row.frame != frame:
            return column(row, 2), f"home in frame {row.frame} where the plan has {frame}"
        if row.command != command:
            return column(row, 3), f"command {row.command} where the plan has {command}"
        for p, (got, want) in enumerate(zip(row.params, params)):
            if abs(got - want) > parameter * max(1.0, abs(want)):
                return column(row, 4 + p), f"{got:g} where the plan has {want:g}"
        positioned = k == 0 or (command not in _NO_HEIGHT and command != Command.NAV_TAKEOFF)
        if positioned:
            for c, got, want in ((8, row.lat, lat), (9, row.lon, lon)):
                if abs(got - want) > degrees:
                    return column(row, c), f"{got:.8f} where the plan has {want:.8f}"
        if k == 0:
            if abs(row.alt - alt) > metres:
                return column(row, 10), f"home at {row.alt:g} m where the plan has {alt:g} m"
        elif command not in _NO_HEIGHT:
            if row.frame not in (FRAME_GLOBAL, frame):
                return column(row, 2), f"frame {row.frame} where the plan has {frame}"
            height = above_home(row.frame, row.alt, row.lat, row.lon, home_alt)
            alt = above_home(frame, alt, lat, lon, plan_home_alt)
            if not math.isfinite(height):
                return column(row, 10), "no ground height in the terrain's elevation model under the row"
            if abs(height - alt) > metres:
                return column(row, 10), f"{height:g} m above home where the plan has {alt:g} m"
        if row.autocontinue != 1:
            return column(row, 11), f"{row.autocontinue} where the plan has 1"
        if row.seq != seq:  # (after what the row does: a row left out is named by what the next one does)
            return column(row, 0), f"{row.seq} where the plan has {seq}"
        if row.current != current:
            return column(row, 1), f"{row.current} where the plan has {current}"
    if len(rows) > len(expected):
        return f"line {rows[len(expected)].line}", f"an item the plan does not have (it has {len(expected) - 1})"
    if len(rows) < len(expected):
        missing = Command(expected[len(rows)][3]).name if expected[len(rows)][3] in Command._value2member_map_ \
            else str(expected[len(rows)][3])
        return f"line {rows[-1].line}", (f"the file's last row, where the plan has {len(expected) - len(rows)} item(s) "
                                         f"more (the next: {missing})")
    return None


def check_file_stems(scenario: Scenario, missions: Sequence[UAVMission] = ()) -> None:
    """Raise :class:`ScenarioError` if two UAV ids give the same file name (compared ignoring case, as the
    file systems of Windows and macOS do), whether or not both fly; with ``missions``, also if a sortie's file
    name (``<uav>-<k>``) is another UAV's."""
    seen: dict[str, str] = {}
    for uav in scenario.uavs:
        stem = file_stem(uav.id)
        other = seen.setdefault(stem.casefold(), uav.id)
        if other != uav.id:
            where = scenario.where
            raise ScenarioError(where, "uavs", f"ids {other!r} and {uav.id!r} would both be written as "
                                               f"{stem}.waypoints / {stem}.plan: rename one")
    for m in missions:
        for k in range(1, len(m.sorties) + 1 if m.uav.endurance is not None else 1):
            other = seen.get(f"{file_stem(m.uav.id)}-{k}".casefold())
            if other is not None:
                where = scenario.where
                raise ScenarioError(where, "uavs", f"{m.uav.id!r}'s sortie {k} and {other!r} would both be written "
                                                   f"as {file_stem(other)}.waypoints: rename one")


def write_files(directory: Path, files: dict[str, str | bytes]) -> list[Path]:
    """Write ``files`` (name -> text, or bytes as they are) into ``directory``; the paths written.

    Every name must be one plain file name (no folder, no ``..``); write into a
    :func:`mission.formats.output.staged_directory` so the files replace the old ones together.
    """
    paths = []
    for name, text in files.items():
        if Path(name).name != name or name in ("", ".", "..") or "\x00" in name:
            raise ValueError(f"not a plain file name: {name!r}")
        path = Path(directory) / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8")
        paths.append(path)
    return paths


def dji_reason(uav) -> str | None:
    """Why ``uav`` cannot fly a DJI wayline (:meth:`mission.model.scenario.UAV.dji_problem`), or None."""
    problem = uav.dji_problem()
    return None if problem is None else problem[1]


def dji_skipped(scenario: Scenario) -> dict[str, str]:
    """UAV id -> why (:func:`dji_reason`) of every UAV that ``dji`` (``--dji``) writes no ``.kmz`` for."""
    return {uav.id: why for uav in scenario.uavs if (why := dji_reason(uav)) is not None}


def replay_plan(plan: PlanFile | Mapping, scenario: Scenario, *,
                source: str | Path = "plan.json") -> tuple[UAVMission, ...]:
    """The missions of a saved ``plan.json`` (a :class:`PlanFile`, or its document): its orders, flown with its
    recorded sweep angles (and patterns and sorties).

    Raises :class:`PlanFileError`, its message starting with ``source`` (the file the plan was read
    from) and naming the field, if the plan does not match the scenario
    (:meth:`mission.formats.plan_file.PlanFile.check_scenario`): UAVs or regions differ, a region is not flown
    exactly once, or a UAV is given a region it cannot scan (``V_ij = 0``).
    """
    from mission.stages.missions import route_missions

    plan = as_plan_file(plan, source=source)
    # every order is the scenario's regions, each once, flown by a UAV that can scan it: the routes need no
    # cost table (at 5000 regions a paper table alone is several GB)
    plan.check_scenario(scenario, source=source)
    region_index = {r.id: k for k, r in enumerate(scenario.regions)}
    routes = tuple(tuple(region_index[r] for r in e.order) for e in plan.uavs)
    try:
        angles = {r.id: float(r.sweep_angle_deg) for r in plan.regions or () if r.sweep_angle_deg is not None}
    except (TypeError, ValueError):
        raise PlanFileError(source, "regions", "expected a list of {id, sweep_angle_deg} (degrees)") from None
    missions = route_missions(scenario, routes, sweep_angle=angles,
                              lines_for=_recorded_patterns(plan, scenario, routes, angles, source))
    if not scenario.sorties:
        return missions
    from mission.stages.sorties import replay_sorties

    out = []
    for i, (entry, mission) in enumerate(zip(plan.uavs, missions)):
        if mission.passes:
            if entry.sorties is None:
                raise PlanFileError(source, f"uavs[{i}].sorties", "missing: the scenario has endurances")
            mission = replay_sorties(scenario, mission, [s.document() for s in entry.sorties], str(source),
                                     f"uavs[{i}]")
        out.append(mission)
    return tuple(out)


def _recorded_patterns(plan: PlanFile, scenario: Scenario, routes, angles: dict, source) -> dict | None:
    """The lines of every region whose ``pattern`` plan.json records (flight-time costs chose it with the
    route), rebuilt from its recorded sweep angle: ``{region id: (angle deg, lines [k, 2, 2])}``."""
    from mission.stages.missions import crosshatch_sweeps, wing_pass_patterns
    from mission.stages.multirotor_costs import pattern_lines
    from mission.stages.sweeps import clipped, region_sweeps, sweep_direction

    owner = {scenario.regions[k].id: scenario.uavs[i] for i, route in enumerate(routes) for k in route}
    out = {}
    for row in plan.regions or ():
        if row.pattern is None:
            continue
        rid, index = row.id, row.pattern
        if rid not in angles or rid not in owner:
            raise PlanFileError(source, f"regions: {str(rid)[:40]!r}", "a pattern needs the region's "
                                                                       "sweep_angle_deg and a UAV flying it")
        region = next(r for r in scenario.regions if r.id == rid)
        if owner[rid].fixed_wing:
            _, orders = wing_pass_patterns(region, owner[rid], sweep_angle=angles[rid])
        else:
            sweeps = clipped(region_sweeps(region.polygon, owner[rid].scan_width, sweep_direction(angles[rid])),
                             region.keep_out, region.polygon)
            orders = pattern_lines(sweeps, crosshatch_sweeps(region, owner[rid], sweeps))
        if isinstance(index, float) and index.is_integer():  # a whole number, as the schema's integer takes 1.0
            index = int(index)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(orders):
            raise PlanFileError(source, f"regions: {str(rid)[:40]!r}: pattern",
                                f"expected 0..{len(orders) - 1}, got {str(index)[:20]}")
        out[rid] = (angles[rid], orders[index])
    return out or None
