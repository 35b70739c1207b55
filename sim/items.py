"""Mission items in local metres: what the mission layer builds, the exporters write and the simulator flies.

An item mirrors a MAVLink ``MISSION_ITEM`` (same command numbers and params) but its position is local
east/north metres and altitude above home, so the simulator and the recording need no geodesy. The home
position is not an item: a mission starts on the ground at ``home``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum


class Command(IntEnum):
    """MAVLink ``MAV_CMD`` numbers used here."""

    NAV_WAYPOINT = 16
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    NAV_LOITER_TO_ALT = 31
    NAV_VTOL_TAKEOFF = 84
    NAV_VTOL_LAND = 85
    DO_CHANGE_SPEED = 178
    DO_LAND_START = 189
    DO_SET_CAM_TRIGG_DIST = 206
    DO_VTOL_TRANSITION = 3000


NAV_COMMANDS = frozenset({Command.NAV_WAYPOINT, Command.NAV_RETURN_TO_LAUNCH, Command.NAV_LAND,
                          Command.NAV_TAKEOFF, Command.NAV_LOITER_TO_ALT, Command.NAV_VTOL_TAKEOFF,
                          Command.NAV_VTOL_LAND})


@dataclass(frozen=True)
class MissionItem:
    """One mission item.

    Parameters
    ----------
    command
        a ``MAV_CMD`` number (:class:`Command`).
    x, y
        local east/north position, m (ignored by commands without a position).
    z
        altitude above home, m.
    params
        MAVLink param1..param4 (e.g. DO_CHANGE_SPEED: speed type, speed m/s, throttle, unused).
    kind
        what the leg ending at this item is: ``"takeoff"``, ``"transit"``, ``"sweep"`` (along a sweep line),
        ``"turn"`` (between two sweep lines), ``"return"``, or ``""`` for commands that do not move the
        vehicle; items read from a foreign file carry ``""`` or a guess. The camera runs from a region's entry
        to its exit, so the footprint of sweeps and turns alike counts towards coverage.
    region
        id of the region this item belongs to, or None.
    """

    command: int
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    kind: str = ""
    region: str | None = None

    @property
    def is_nav(self) -> bool:
        return self.command in NAV_COMMANDS


#: DO_CHANGE_SPEED speed types: 0 airspeed (what a fixed wing flies), 1 ground speed (a multirotor's)
SPEED_TYPE_AIRSPEED = 0.0
SPEED_TYPE_GROUND = 1.0


def speed_item(speed: float, at, z: float, region: str | None = None, *,
               speed_type: float = SPEED_TYPE_GROUND) -> MissionItem:
    """DO_CHANGE_SPEED to ``speed`` m/s (throttle -1: unchanged, as Mission Planner writes it) at local ``at``."""
    return MissionItem(Command.DO_CHANGE_SPEED, at[0], at[1], z, params=(speed_type, float(speed), -1.0, 0.0),
                       region=region)


def trigger_item(spacing: float, at, z: float, region: str | None) -> MissionItem:
    """DO_SET_CAM_TRIGG_DIST: param1 distance m (0 stops), param2 shutter (0 = default), param3 1 = trigger
    once at once."""
    return MissionItem(Command.DO_SET_CAM_TRIGG_DIST, at[0], at[1], z,
                       params=(float(spacing), 0.0, 1.0 if spacing > 0 else 0.0, 0.0), region=region)
