"""DJI WPML waypoint missions: ``<uav>.kmz`` for DJI Pilot 2 (and FlightHub 2), one per DJI UAV.

Written for DJI Pilot 2 v10 (WPML ``http://www.dji.com/wpmz/1.0.2``, DJI Cloud API's "DJI WPML" reference:
https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/overview.html, template-kml.html,
waylines-wpml.html, common-element.html; the drone and payload enumeration values of
https://developer.dji.com/doc/cloud-api-tutorial/en/overview/product-support.html). A KMZ is a ZIP archive holding
``wpmz/template.kml`` (the editable waypoint template), ``wpmz/waylines.wpml`` (what the aircraft executes) and
the ``wpmz/res/`` folder.

The mission's NAV_WAYPOINTs become the Placemarks one for one, in order, heights relative to the take-off point
(``relativeToStartPoint``, as the MAVLink missions' altitudes above home), each with the speed of the leg that
leaves it (DO_CHANGE_SPEED); the take-off is DJI's own climb to ``takeOffSecurityHeight`` (the UAV's altitude)
and the return is ``finishAction goHome`` at ``globalRTHHeight`` (the highest waypoint, at least the UAV's
altitude). The aircraft's heading follows the wayline (``followWayline``, turning the short way,
``followBadArc``); with ``gimbalPitchMode usePointSetting`` every waypoint points the gimbal straight down
(``gimbalPitchAngle`` / ``waypointGimbalPitchAngle`` -90). Every region's pass is one action group from its
entry to its last waypoint: the gimbal turned straight down at the entry (``gimbalHeadingYawBase north``, the
only base the specification gives these drones), and ``takePhoto`` (``fileSuffix`` the region's id, the lens of
the template's ``payloadParam imageFormat``) on a ``multipleDistance`` trigger every trigger distance (the MAVLink
missions' DO_SET_CAM_TRIGG_DIST). Waypoints stop and turn (``toPointAndStopWithDiscontinuityCurvature``), the
turn the simulator and the flight-time costs assume with ``corner_blend: 0``. The wayline's ``duration`` is the
path's time at the written speeds (a lower bound: without the climbs and the stops at turns). The archive's
entries carry a fixed date, so the same mission gives the same bytes.

Heights: the aircraft flies ``executeHeight`` (``relativeToStartPoint``), which is exact. The WGS-84 ellipsoid
heights the specification also asks for (the template's ``ellipsoidHeight``, ``takeOffRefPoint``'s third value)
are **approximations**: the take-off point's ellipsoid height is taken as the scenario's ``origin.alt`` (the
ground at the take-off point assumed at the origin's altitude) and a waypoint's as that plus its relative height.
That is exact when ``origin.alt`` is an ellipsoid height; when it is a height above mean sea level, both are off
by the geoid undulation there (about -107 to +85 m), because no geoid model is available offline (pyproj has no
EGM96 grid, ``us_nga_egm96_15.tif``, installed: only PROJ's no-op "ballpark" vertical transformation).

Over a terrain (:class:`mission.model.terrain.Terrain`) the heights come from its elevation model: a waypoint's
height above mean sea level is the ground at the take-off point (``base_amsl``, from the model) plus its height
above the take-off point, and the template says so (``heightMode EGM96``, the specification's "use the altitude
above mean sea level": the heights of SRTM and most DEMs are EGM96 orthometric heights; ``height`` and
``globalHeight`` then hold them, exact to the model). The specification's executable wayline has no EGM96 mode
(``executeHeightMode`` is ``WGS84``, ``relativeToStartPoint`` or ``realTimeFollowSurface``), so:

- with PROJ's EGM96 geoid grid installed (:func:`geoid_undulation`), the wayline is ``WGS84`` and
  ``executeHeight`` the ellipsoid height, height above mean sea level plus the geoid undulation N there, exact to
  the grid; ``ellipsoidHeight`` and ``takeOffRefPoint`` likewise;
- without it (the usual case offline), the wayline stays ``relativeToStartPoint`` with the exact heights above
  the take-off point (the same path over the model's ground: the ground at the take-off point is ``base_amsl``),
  and ``ellipsoidHeight`` and ``takeOffRefPoint``'s height are the heights above mean sea level taken for
  ellipsoid heights, **approximations off by N** (tens of metres); DJI Pilot 2 rebuilds the wayline from the
  EGM96 template with its own geoid when the mission is edited there.

DJI's ``aboveGroundLevel`` template mode is FlightHub 2's only and ``realTimeFollowSurface`` the mapping
templates' only: a terrain-frame mission (MAVLink frame 10) is written as this one.
"""

from __future__ import annotations

import io
import math
import re
import warnings
import zipfile
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from lxml import etree

from mission.model.camera import MAX_WAYLINE_SPEED, MIN_WAYLINE_SPEED
from mission.model.geodesy import Origin
from mission.stages.missions import UAVMission
from sim.items import Command

KML_NS = "http://www.opengis.net/kml/2.2"
WPML_NS = "http://www.dji.com/wpmz/1.0.2"
TEMPLATE = "wpmz/template.kml"
WAYLINES = "wpmz/waylines.wpml"
RESOURCES = "wpmz/res/"
TURN_MODE = "toPointAndStopWithDiscontinuityCurvature"
_NSMAP = {None: KML_NS, "wpml": WPML_NS}
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


#: the gimbal's pitch over the whole mission: straight down, degrees
GIMBAL_PITCH = -90
#: the lowest and highest take-off security and return heights written, m above the take-off point
MIN_HEIGHT, MAX_HEIGHT = 1.2, 1500.0


@dataclass(frozen=True)
class Waypoint:
    """One Placemark: ``lon``, ``lat`` degrees, ``height`` m above the take-off point, ``speed`` m/s of the leg
    leaving it, ``region`` it belongs to (None in transit), ``east``, ``north`` its local metres."""

    lon: float
    lat: float
    height: float
    speed: float
    region: str | None
    east: float = 0.0
    north: float = 0.0


@dataclass(frozen=True)
class PhotoRun:
    """Photos every ``distance`` m from waypoint ``start`` to waypoint ``end`` (Placemark indices) over
    ``region``."""

    start: int
    end: int
    distance: float
    region: str | None = None


def waypoints(origin: Origin, mission: UAVMission) -> tuple[list[Waypoint], list[PhotoRun]]:
    """The Placemarks of ``mission`` (its NAV_WAYPOINTs in order) and the photo runs (its camera trigger
    spans, one per region pass)."""
    points: list[Waypoint] = []
    runs: list[PhotoRun] = []
    speed, trigger_at = float(mission.uav.max_speed), None
    xy, rows = [], []
    for item in mission.items:
        if item.command == Command.NAV_WAYPOINT:
            xy.append((item.x, item.y))
            rows.append([item.z, speed, item.region])
        elif item.command == Command.DO_CHANGE_SPEED:
            speed = float(item.params[1])
            if rows:
                rows[-1][1] = speed  # the leg leaving the last waypoint flies at the new speed
        elif item.command == Command.DO_SET_CAM_TRIGG_DIST:
            if item.params[0] > 0:
                trigger_at = (len(rows) - 1, float(item.params[0]))
            elif trigger_at is not None:
                start = trigger_at[0]
                runs.append(PhotoRun(start=start, end=len(rows) - 1, distance=trigger_at[1],
                                     region=rows[start][2] if start >= 0 else None))
                trigger_at = None
    if xy:
        arr = np.asarray(xy, float)
        lat, lon, _ = origin.to_geodetic(arr[:, 0], arr[:, 1], 0.0)
        points = [Waypoint(lon=float(a), lat=float(b), height=float(z), speed=float(v), region=r,
                           east=float(e), north=float(n))
                  for a, b, (e, n), (z, v, r) in zip(np.atleast_1d(lon), np.atleast_1d(lat), arr, rows)]
    return points, runs


def takeoff_ellipsoid_height(origin: Origin, heights: Heights | None = None) -> float:
    """The take-off point's WGS-84 ellipsoid height, m: ``origin.alt`` (an approximation when that is a height
    above mean sea level: see the module docstring), or over a terrain ``heights.takeoff_ellipsoid``."""
    return float(origin.alt) if heights is None else heights.takeoff_ellipsoid


@dataclass(frozen=True)
class Heights:
    """A mission's heights over a terrain: ``base_amsl`` the ground at the take-off point, m above mean sea
    level (EGM96), and ``undulation`` the geoid undulation N there, m (ellipsoid minus EGM96 height; None
    without a geoid grid: the ellipsoid heights are then the AMSL ones, approximations)."""

    base_amsl: float
    undulation: float | None

    @property
    def exact_ellipsoid(self) -> bool:
        return self.undulation is not None

    @property
    def takeoff_ellipsoid(self) -> float:
        return self.base_amsl + (self.undulation or 0.0)

    def amsl(self, height: float) -> float:
        """A height above the take-off point as a height above mean sea level, m."""
        return self.base_amsl + height

    def ellipsoid(self, height: float) -> float:
        """A height above the take-off point as a WGS-84 ellipsoid height, m (an approximation without N)."""
        return self.amsl(height) + (self.undulation or 0.0)


def mission_heights(origin: Origin, mission: UAVMission, terrain) -> Heights | None:
    """The :class:`Heights` of ``mission`` over ``terrain`` (None without one)."""
    if terrain is None:
        return None
    lat, lon, _ = (float(v) for v in origin.to_geodetic(*mission.home, 0.0))
    return Heights(base_amsl=float(terrain.base_amsl), undulation=geoid_undulation(lat, lon))


@lru_cache(maxsize=256)
def geoid_undulation(lat: float, lon: float) -> float | None:
    """The EGM96 geoid undulation N at ``lat, lon`` degrees, m (WGS-84 ellipsoid height minus EGM96 height),
    through PROJ's ``us_nga_egm96_15.tif`` grid; None when the grid is not installed (PROJ would fall back to
    its "ballpark" transformation, N = 0)."""
    import pyproj
    from pyproj.transformer import TransformerGroup

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pyproj warns that the best transformation's grid is missing
        group = TransformerGroup(pyproj.CRS("EPSG:4326+5773"), pyproj.CRS("EPSG:4979"), always_xy=True)
    for transformer in group.transformers:
        if "ballpark" in transformer.description.lower():
            continue
        _, _, ellipsoid = transformer.transform(lon, lat, 0.0)
        if math.isfinite(ellipsoid):
            return float(ellipsoid)
    return None


def duration_s(mission: UAVMission, points: list[Waypoint]) -> float:
    """The wayline's time at the written speeds, s: the take-off point to the first waypoint and the last back
    at ``globalTransitionalSpeed``, each leg between them at the ``waypointSpeed`` of the waypoint it leaves
    (horizontal and vertical together); the climb to ``takeOffSecurityHeight`` and the stops at turns are not
    counted, so it is a lower bound."""
    if not points:
        return 0.0
    xyz = np.array([(p.east, p.north, p.height) for p in points], float)
    legs = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    between = float(np.sum(legs / np.array([_speed(p.speed) for p in points[:-1]], float)))
    home = np.asarray(mission.home, float)
    transit = np.linalg.norm(xyz[0, :2] - home) + np.linalg.norm(xyz[-1, :2] - home)
    return between + float(transit) / _speed(mission.uav.max_speed)


def _sub(parent, tag: str, text=None, ns: str = WPML_NS):
    element = etree.SubElement(parent, f"{{{ns}}}{tag}")
    if text is not None:
        element.text = _text(text)
    return element


def _text(value) -> str:
    if isinstance(value, float):
        return f"{value:.8f}".rstrip("0").rstrip(".") if value != int(value) else str(int(value))
    return str(value)


def _speed(value: float) -> float:
    return round(min(max(value, MIN_WAYLINE_SPEED), MAX_WAYLINE_SPEED), 3)


def _height(value: float) -> float:
    return round(min(max(value, MIN_HEIGHT), MAX_HEIGHT), 3)


def _mission_config(document, origin: Origin, mission: UAVMission, points: list[Waypoint],
                    heights: Heights | None = None) -> None:
    payload = mission.uav.camera.dji
    config = _sub(document, "missionConfig")
    _sub(config, "flyToWaylineMode", "safely")
    _sub(config, "finishAction", "goHome")
    _sub(config, "exitOnRCLost", "executeLostAction")
    _sub(config, "executeRCLostAction", "goBack")
    _sub(config, "takeOffSecurityHeight", _height(mission.uav.altitude))
    lat, lon, _ = (float(v) for v in origin.to_geodetic(*mission.home, 0.0))
    _sub(config, "takeOffRefPoint", f"{lat:.8f},{lon:.8f},{takeoff_ellipsoid_height(origin, heights):.3f}")
    _sub(config, "globalTransitionalSpeed", _speed(mission.uav.max_speed))
    _sub(config, "globalRTHHeight", _height(max([mission.uav.altitude] + [p.height for p in points])))
    drone = _sub(config, "droneInfo")
    _sub(drone, "droneEnumValue", payload.drone_enum)
    _sub(drone, "droneSubEnumValue", payload.drone_sub_enum)
    info = _sub(config, "payloadInfo")
    _sub(info, "payloadEnumValue", payload.payload_enum)
    _sub(info, "payloadPositionIndex", 0)


def _heading(parent, tag: str) -> None:
    heading = _sub(parent, tag)
    _sub(heading, "waypointHeadingMode", "followWayline")
    _sub(heading, "waypointHeadingPathMode", "followBadArc")


def _placemark(folder, k: int, point: Waypoint, takeoff: float, *, template: bool, heights: Heights | None = None):
    mark = etree.SubElement(folder, f"{{{KML_NS}}}Placemark")
    geometry = etree.SubElement(mark, f"{{{KML_NS}}}Point")
    coordinates = etree.SubElement(geometry, f"{{{KML_NS}}}coordinates")
    coordinates.text = f"{point.lon:.8f},{point.lat:.8f}"
    _sub(mark, "index", k)
    height = round(point.height, 3)
    if heights is not None:  # the template EGM96, the wayline WGS84 with a geoid, else relative
        height = round(heights.amsl(point.height) if template else
                       heights.ellipsoid(point.height) if heights.exact_ellipsoid else point.height, 3)
    if template:
        ellipsoid = takeoff + point.height if heights is None else heights.ellipsoid(point.height)
        _sub(mark, "ellipsoidHeight", round(ellipsoid, 3))  # an approximation without a geoid: module docstring
        _sub(mark, "height", height)
        _sub(mark, "useGlobalHeight", 0)
        _sub(mark, "useGlobalSpeed", 0)
        _sub(mark, "waypointSpeed", _speed(point.speed))
        _sub(mark, "useGlobalHeadingParam", 1)
        _sub(mark, "useGlobalTurnParam", 1)
        _sub(mark, "gimbalPitchAngle", GIMBAL_PITCH)
    else:
        _sub(mark, "executeHeight", height)
        _sub(mark, "waypointSpeed", _speed(point.speed))
        _heading(mark, "waypointHeadingParam")
        turn = _sub(mark, "waypointTurnParam")
        _sub(turn, "waypointTurnMode", TURN_MODE)
        _sub(turn, "waypointTurnDampingDist", 0)
    _sub(mark, "useStraightLine", 1)
    return mark


def _gimbal_heading(mark) -> None:
    """The wayline's gimbal pitch at a waypoint (``gimbalPitchMode usePointSetting``), after its actions."""
    gimbal = _sub(mark, "waypointGimbalHeadingParam")
    _sub(gimbal, "waypointGimbalPitchAngle", GIMBAL_PITCH)
    _sub(gimbal, "waypointGimbalYawAngle", 0)


def _file_suffix(region: str | None) -> str:
    """The region's id as a media file name suffix (letters, digits, ``-`` and ``_``)."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", region) if region else "survey"


def _photo_group(mark, group_id: int, run: PhotoRun, action_id: int, lens: str) -> int:
    """A gimbal-down action at ``run.start`` and ``takePhoto`` every ``run.distance`` m to ``run.end``; the next
    free action id."""
    down = _sub(mark, "actionGroup")
    _sub(down, "actionGroupId", 2 * group_id)
    _sub(down, "actionGroupStartIndex", run.start)
    _sub(down, "actionGroupEndIndex", run.start)
    _sub(down, "actionGroupMode", "sequence")
    trigger = _sub(down, "actionTrigger")
    _sub(trigger, "actionTriggerType", "reachPoint")
    action = _sub(down, "action")
    _sub(action, "actionId", action_id)
    _sub(action, "actionActuatorFunc", "gimbalRotate")
    params = _sub(action, "actionActuatorFuncParam")
    for tag, value in (("gimbalHeadingYawBase", "north"), ("gimbalRotateMode", "absoluteAngle"),
                       ("gimbalPitchRotateEnable", 1), ("gimbalPitchRotateAngle", GIMBAL_PITCH),
                       ("gimbalRollRotateEnable", 0), ("gimbalRollRotateAngle", 0),
                       ("gimbalYawRotateEnable", 0), ("gimbalYawRotateAngle", 0),
                       ("gimbalRotateTimeEnable", 0), ("gimbalRotateTime", 0), ("payloadPositionIndex", 0)):
        _sub(params, tag, value)
    photos = _sub(mark, "actionGroup")
    _sub(photos, "actionGroupId", 2 * group_id + 1)
    _sub(photos, "actionGroupStartIndex", run.start)
    _sub(photos, "actionGroupEndIndex", run.end)
    _sub(photos, "actionGroupMode", "sequence")
    trigger = _sub(photos, "actionTrigger")
    _sub(trigger, "actionTriggerType", "multipleDistance")
    _sub(trigger, "actionTriggerParam", round(run.distance, 3))
    action = _sub(photos, "action")
    _sub(action, "actionId", action_id + 1)
    _sub(action, "actionActuatorFunc", "takePhoto")
    params = _sub(action, "actionActuatorFuncParam")
    _sub(params, "payloadPositionIndex", 0)
    _sub(params, "fileSuffix", _file_suffix(run.region))
    _sub(params, "payloadLensIndex", lens)
    _sub(params, "useGlobalPayloadLensIndex", 1)  # the template's payloadParam imageFormat, the same lens
    return action_id + 2


def _document(origin: Origin, mission: UAVMission, *, template: bool, heights: Heights | None = None) -> bytes:
    points, runs = waypoints(origin, mission)
    root = etree.Element(f"{{{KML_NS}}}kml", nsmap=_NSMAP)
    document = etree.SubElement(root, f"{{{KML_NS}}}Document")
    if template:
        _sub(document, "author", "uav-survey")
    _mission_config(document, origin, mission, points, heights)
    folder = etree.SubElement(document, f"{{{KML_NS}}}Folder")
    lens = mission.uav.camera.dji.lens
    cruise = _speed(max((p.speed for p in points), default=mission.uav.max_speed))
    if template:
        _sub(folder, "templateType", "waypoint")
        _sub(folder, "templateId", 0)
        system = _sub(folder, "waylineCoordinateSysParam")
        _sub(system, "coordinateMode", "WGS84")
        _sub(system, "heightMode", "relativeToStartPoint" if heights is None else "EGM96")
        _sub(folder, "autoFlightSpeed", cruise)
        _sub(folder, "globalHeight", round(mission.uav.altitude if heights is None
                                           else heights.amsl(mission.uav.altitude), 3))
        # no caliFlightEnable: the specification has it in the mapping templates only (M300/M350 RTK)
        _sub(folder, "gimbalPitchMode", "usePointSetting")
        _heading(folder, "globalWaypointHeadingParam")
        _sub(folder, "globalWaypointTurnMode", TURN_MODE)
        _sub(folder, "globalUseStraightLine", 1)
        payload = _sub(folder, "payloadParam")
        _sub(payload, "payloadPositionIndex", 0)
        _sub(payload, "imageFormat", lens)
    else:
        _sub(folder, "templateId", 0)
        _sub(folder, "executeHeightMode", "WGS84" if heights is not None and heights.exact_ellipsoid
             else "relativeToStartPoint")
        _sub(folder, "waylineId", 0)
        _sub(folder, "distance", round(mission.flight_distance_m, 1))
        duration = round(duration_s(mission, points), 1)
        if duration > 0:
            _sub(folder, "duration", duration)
        _sub(folder, "autoFlightSpeed", cruise)
    starts = {run.start: (g, run) for g, run in enumerate(runs)}
    action_id, takeoff = 0, takeoff_ellipsoid_height(origin, heights)
    for k, point in enumerate(points):
        mark = _placemark(folder, k, point, takeoff, template=template, heights=heights)
        if k in starts:
            group, run = starts[k]
            action_id = _photo_group(mark, group, run, action_id, lens)
        if not template:
            _gimbal_heading(mark)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def template_kml(origin: Origin, mission: UAVMission, *, terrain=None) -> bytes:
    """``wpmz/template.kml``: the waypoint template (``templateType waypoint``) of ``mission`` (over a
    ``terrain``, heights above mean sea level: module docstring)."""
    return _document(origin, mission, template=True, heights=mission_heights(origin, mission, terrain))


def waylines_wpml(origin: Origin, mission: UAVMission, *, terrain=None) -> bytes:
    """``wpmz/waylines.wpml``: the executable wayline of ``mission`` (over a ``terrain``, ellipsoid heights where
    a geoid grid gives them: module docstring)."""
    return _document(origin, mission, template=False, heights=mission_heights(origin, mission, terrain))


def kmz_bytes(origin: Origin, mission: UAVMission, *, terrain=None) -> bytes:
    """The ``.kmz`` archive of ``mission`` (needs a UAV whose camera has DJI enumeration values); over a
    ``terrain`` its heights come from the elevation model (module docstring)."""
    if mission.uav.camera is None or getattr(mission.uav.camera, "dji", None) is None:
        raise ValueError(f"{mission.uav.id} has no DJI camera")
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name, data in ((TEMPLATE, template_kml(origin, mission, terrain=terrain)),
                           (WAYLINES, waylines_wpml(origin, mission, terrain=terrain)), (RESOURCES, b"")):
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_STORED if name.endswith("/") else zipfile.ZIP_DEFLATED
            if name.endswith("/"):
                info.external_attr = 0o40755 << 16 | 0x10
            archive.writestr(info, data)
    return buffer.getvalue()
