"""QGroundControl ``.plan`` files (plan JSON, ``docs/en/qgc-dev-guide/file_formats/plan.md``: ``fileType``
``"Plan"``, ``mission.items`` of ``SimpleItem``s in ``MAV_FRAME_GLOBAL_RELATIVE_ALT``, ``plannedHomePosition``
[lat, lon, AMSL alt]), one per UAV mission."""

from __future__ import annotations

from mission.formats.fence import fence_shapes, qgc_geofence, qgc_rally
from mission.formats.wpl import FRAME_GLOBAL_RELATIVE_ALT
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
#: QGroundControl altitude mode 1: relative to home
ALTITUDE_RELATIVE = 1
_POSITIONED = {Command.NAV_WAYPOINT, Command.NAV_TAKEOFF, Command.NAV_LAND, Command.NAV_VTOL_TAKEOFF,
               Command.NAV_VTOL_LAND, Command.NAV_LOITER_TO_ALT}
_AT_HOME = {Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF}


def qgc_plan(origin: Origin, mission: UAVMission, *, firmware: str = "px4", airspace=None) -> dict:
    """The QGroundControl ``.plan`` document of one mission (``firmware`` ``"px4"`` or ``"ardupilot"``); with
    an ``airspace`` (:class:`mission.model.airspace.Airspace`) its ``geoFence`` holds the zones the UAV keeps
    out of and the fence, and its ``rallyPoints`` the base (:mod:`mission.formats.fence`)."""
    if firmware not in FIRMWARE:
        raise ValueError(f"firmware must be one of {sorted(FIRMWARE)}, got {firmware!r}")
    home_lat, home_lon, home_alt = (float(v) for v in origin.to_geodetic(*mission.home, 0.0))
    return {
        "fileType": "Plan",
        "geoFence": qgc_geofence(fence_shapes(origin, airspace, mission.uav.altitude)),
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": mission.uav.max_speed,
            "firmwareType": FIRMWARE[firmware],
            "globalPlanAltitudeMode": ALTITUDE_RELATIVE,
            "hoverSpeed": mission.uav.max_speed,
            "items": [_simple_item(origin, item, seq, mission.home) for seq, item in enumerate(mission.items, 1)],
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
