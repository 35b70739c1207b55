"""QGroundControl ``.plan`` files (plan JSON, ``docs/en/qgc-dev-guide/file_formats/plan.md``: ``fileType``
``"Plan"``, ``mission.items`` of ``SimpleItem``s in ``MAV_FRAME_GLOBAL_RELATIVE_ALT``, ``plannedHomePosition``
[lat, lon, AMSL alt]), one per UAV mission.

Over a terrain (:class:`mission.model.terrain.Terrain`) every item with a position but the take-off carries
QGroundControl's terrain altitude keys as ``SimpleMissionItem::save`` writes them (``AltitudeMode``,
``Altitude``, ``AMSLAltAboveTerrain``; the modes of ``QGroundControlQmlGlobal::AltMode``): by default
``AltitudeModeCalcAboveTerrain`` (3), frame 0, ``Altitude`` the height above the ground under the waypoint and
``AMSLAltAboveTerrain`` = param 7 the altitude above mean sea level (the ground plus ``Altitude``); with
``terrain_frame`` ``AltitudeModeTerrainFrame`` (4), frame 10, ``Altitude`` = param 7 the height above the ground,
``AMSLAltAboveTerrain`` the altitude above mean sea level. The ground is the scenario's elevation model's
(QGroundControl recomputes a "calc above terrain" item's param 7 from its own elevation service when it loads
it: over a different model it moves the waypoint with the ground it knows). The take-off stays relative to home
(QGroundControl's take-off items always are), ``plannedHomePosition``'s altitude is the ground at the base and
``globalPlanAltitudeMode`` is ``AltitudeModeMixed`` (0: every item keeps its own mode).
"""

from __future__ import annotations

import math

from mission.formats.fence import fence_shapes, qgc_geofence, qgc_rally
from mission.formats.wpl import FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_TERRAIN_ALT
from mission.model.choices import FIRMWARE
from mission.model.geodesy import Origin
from mission.stages.missions import UAVMission
from sim.items import Command, MissionItem

#: ``MAV_TYPE_QUADROTOR``: the generic multirotor QGroundControl plans for
VEHICLE_QUADROTOR = 2
#: ``MAV_TYPE`` of each airframe: ``MAV_TYPE_FIXED_WING`` 1, ``MAV_TYPE_VTOL_QUADROTOR`` 20 (QGroundControl's
#: ``QGCMAVLink::isVTOL`` plans every VTOL type alike), and the generic quadrotor for a multirotor
VEHICLE_TYPES = {"fixed_wing": 1, "vtol": 20, "multirotor": VEHICLE_QUADROTOR}
#: ``MAV_FRAME_MISSION``: the frame QGroundControl gives commands without a position
FRAME_MISSION = 2
#: QGroundControl's altitude modes (``QGroundControlQmlGlobal::AltMode``, in its order): mixed (a plan's items
#: each with its own), relative to home (frame 3), absolute (frame 0), calculated above terrain (frame 0, param 7
#: the ground plus ``Altitude``), the terrain frame (frame 10)
ALTITUDE_MIXED, ALTITUDE_RELATIVE, ALTITUDE_ABSOLUTE, ALTITUDE_CALC_ABOVE_TERRAIN, ALTITUDE_TERRAIN_FRAME = range(5)
_POSITIONED = {Command.NAV_WAYPOINT, Command.NAV_TAKEOFF, Command.NAV_LAND, Command.NAV_VTOL_TAKEOFF,
               Command.NAV_VTOL_LAND, Command.NAV_LOITER_TO_ALT}
_AT_HOME = {Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF}


def qgc_plan(origin: Origin, mission: UAVMission, *, firmware: str = "px4", airspace=None, terrain=None,
             terrain_frame: bool = False) -> dict:
    """The QGroundControl ``.plan`` document of one mission (``firmware`` ``"px4"`` or ``"ardupilot"``); with
    an ``airspace`` (:class:`mission.model.airspace.Airspace`) its ``geoFence`` holds the zones the UAV keeps
    out of and the fence, and its ``rallyPoints`` the base (:mod:`mission.formats.fence`). Over a ``terrain``
    the altitudes are QGroundControl's "calc above terrain", or with ``terrain_frame`` its terrain frame (module
    docstring).

    Raises ValueError for ``terrain_frame`` without a terrain or an item where the terrain has no ground height.
    """
    if firmware not in FIRMWARE:
        raise ValueError(f"firmware must be one of {sorted(FIRMWARE)}, got {firmware!r}")
    if terrain_frame and terrain is None:
        raise ValueError("terrain_frame needs a terrain")
    home_lat, home_lon, home_alt = (float(v) for v in origin.to_geodetic(*mission.home, 0.0))
    if terrain is not None:
        home_alt = float(terrain.base_amsl)
    items = [_simple_item(origin, item, seq, mission.home) for seq, item in enumerate(mission.items, 1)]
    if terrain is not None:
        items = [_over_terrain(entry, item, terrain, terrain_frame) for entry, item in zip(items, mission.items)]
    return {
        "fileType": "Plan",
        "geoFence": qgc_geofence(fence_shapes(origin, airspace, mission.uav.altitude)),
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": mission.uav.max_speed,
            "firmwareType": FIRMWARE[firmware],
            "globalPlanAltitudeMode": ALTITUDE_RELATIVE if terrain is None else ALTITUDE_MIXED,
            "hoverSpeed": mission.uav.max_speed,
            "items": items,
            "plannedHomePosition": [round(home_lat, 8), round(home_lon, 8), round(home_alt, 3)],
            "vehicleType": VEHICLE_TYPES[getattr(mission.uav, "airframe", "multirotor")],
            "version": 2,
        },
        "rallyPoints": (qgc_rally(origin, mission.home, mission.uav.altitude) if airspace is not None
                        else {"points": [], "version": 2}),
        "version": 1,
    }


def _simple_item(origin: Origin, item: MissionItem, seq: int, home) -> dict:
    p1, p2, p3, p4 = (float(v) for v in item.params)
    out = {"autoContinue": True, "command": int(item.command), "doJumpId": seq}
    if item.command in _POSITIONED:
        x, y = (home if item.command in _AT_HOME else (item.x, item.y))
        lat, lon, _ = origin.to_geodetic(x, y, 0.0)
        # param4 is yaw: null lets the autopilot keep its heading, as QGroundControl writes it
        out.update({"AMSLAltAboveTerrain": None, "Altitude": float(item.z), "AltitudeMode": ALTITUDE_RELATIVE,
                    "frame": FRAME_GLOBAL_RELATIVE_ALT,
                    "params": [p1, p2, p3, None, round(float(lat), 8), round(float(lon), 8), float(item.z)]})
    else:
        out.update({"frame": FRAME_MISSION, "params": [p1, p2, p3, p4, 0, 0, 0]})
    out["type"] = "SimpleItem"
    return out


def _over_terrain(entry: dict, item: MissionItem, terrain, terrain_frame: bool) -> dict:
    """``entry`` (a SimpleItem relative to home) with the altitudes of QGroundControl's "calc above terrain"
    (frame 0) or terrain frame (frame 10) for an item with a position; the take-off as it is."""
    if item.command not in _POSITIONED or item.command in _AT_HOME:
        return entry
    amsl = float(terrain.base_amsl) + float(item.z)
    above_ground = amsl - float(terrain.height(item.x, item.y))
    if not math.isfinite(above_ground):
        raise ValueError(f"item {entry['doJumpId']} at ({item.x:.1f}, {item.y:.1f}) m lies where the terrain has "
                         f"no ground height")
    mode, frame, param7 = ((ALTITUDE_TERRAIN_FRAME, FRAME_GLOBAL_TERRAIN_ALT, above_ground) if terrain_frame
                           else (ALTITUDE_CALC_ABOVE_TERRAIN, FRAME_GLOBAL, amsl))
    return {**entry, "AMSLAltAboveTerrain": amsl, "Altitude": above_ground, "AltitudeMode": mode, "frame": frame,
            "params": [*entry["params"][:6], param7]}
