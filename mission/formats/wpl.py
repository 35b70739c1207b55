"""ArduPilot / Mission Planner ``QGC WPL 110`` mission files: write ours, read anyone's.

Format (mavlink.io file formats; pymavlink ``mavwp``): a ``QGC WPL 110`` line, then one line per item of 12
tab-separated fields ``seq current frame command p1 p2 p3 p4 lat lon alt autocontinue``. Row 0 is home in
``MAV_FRAME_GLOBAL`` (absolute altitude); mission items follow in ``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3).
Writing keeps 8 decimals of latitude and longitude (about 1 mm), as Mission Planner does, where
``MAVWPLoader.save`` would round to 6 (about 11 cm). Reading follows pymavlink's ``MAVWPLoader`` (fields split on
white space, ``#`` comments and blank lines skipped; pymavlink stays the tests' independent reader) and checks
every field: each refusal is one line ``FILE: line N: column C (field): ...`` naming the file's line.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mission.errors import ScenarioError
from mission.inputs.files import read_text
from mission.model.geodesy import MAX_RANGE_M, Origin
from mission.model.limits import MAX_ALTITUDE, MAX_LENGTH, MAX_ORIGIN_ALT, MAX_SPEED, MIN_SPEED, short
from sim.items import Command, MissionItem

FRAME_GLOBAL = 0
FRAME_GLOBAL_RELATIVE_ALT = 3
#: ``MAV_FRAME_GLOBAL_TERRAIN_ALT``: altitude above the ground under the waypoint (ArduPilot's terrain database)
FRAME_GLOBAL_TERRAIN_ALT = 10
_POSITIONLESS = {Command.DO_CHANGE_SPEED, Command.DO_SET_CAM_TRIGG_DIST, Command.NAV_RETURN_TO_LAUNCH}
#: MAV_FRAME's global frames, those an item with a position may be in (the common message set's MAV_FRAME):
#: altitude above mean sea level (GLOBAL 0, GLOBAL_INT 5), above home (GLOBAL_RELATIVE_ALT 3 and 6), above the
#: ground (GLOBAL_TERRAIN_ALT 10 and 11); an item without one may be in MAV_FRAME_MISSION (2), "not a coordinate
#: frame", too
_ABSOLUTE_FRAMES = frozenset({FRAME_GLOBAL, 5})
_POSITION_FRAMES = _ABSOLUTE_FRAMES | {FRAME_GLOBAL_RELATIVE_ALT, 6, FRAME_GLOBAL_TERRAIN_ALT, 11}
_FRAME_MISSION = 2
HEADER = "QGC WPL 110"
#: the 12 fields of a row, in the file's order
COLUMNS = ("seq", "current", "frame", "command", "param1", "param2", "param3", "param4", "latitude", "longitude",
           "altitude", "autocontinue")
#: the whole-number fields and their MAVLink ranges (MISSION_ITEM: uint16 seq and command, uint8 the others)
_INTEGERS = {"seq": 65535, "current": 255, "frame": 255, "command": 65535, "autocontinue": 255}
#: home's altitude (absolute, m), as a scenario's origin.alt may be; any altitude field at most this large
MIN_HOME_ALT, MAX_HOME_ALT = -MAX_ALTITUDE, MAX_ORIGIN_ALT
#: DO_CHANGE_SPEED's speed values meaning "no change" (-1) and "back to the default" (-2), MAVLink's
_SPEED_KEEP = -2.0


@dataclass(frozen=True)
class WaypointRow:
    """One row of a QGC WPL 110 file as written: its ``line`` in the file (from 1), the 12 fields (``params``
    p1..p4, ``lat``/``lon`` degrees, ``alt`` m in the row's frame)."""

    line: int
    seq: int
    current: int
    frame: int
    command: int
    params: tuple[float, float, float, float]
    lat: float
    lon: float
    alt: float
    autocontinue: int


@dataclass(frozen=True)
class WaypointFile:
    """A mission read from a file: ``home`` is row 0 (the local frame's origin), ``items`` the rest, and ``rows``
    every row as written (home first)."""

    home: Origin
    items: tuple[MissionItem, ...]
    rows: tuple[WaypointRow, ...] = ()


def wpl_rows(origin: Origin, items: Sequence[MissionItem], home: tuple[float, float] = (0.0, 0.0), *,
             terrain=None, terrain_frame: bool = False) -> list[tuple[int, int, int, int, tuple, float, float, float]]:
    """The rows of the QGC WPL 110 file of ``items`` (local metres around ``origin``) for a UAV starting at local
    ``home``: ``(seq, current, frame, command, (p1, p2, p3, p4), lat deg, lon deg, alt m)``, row 0 home
    (absolute altitude). They are what the file holds and what :mod:`mission.fly.link` uploads.

    Take-off (NAV_TAKEOFF, NAV_VTOL_TAKEOFF) is written without a position (the autopilot climbs where it
    stands, a fixed wing along its heading), as Mission Planner does. Altitudes are relative to home (frame 3),
    or, over a ``terrain`` (:class:`mission.model.terrain.Terrain`), above mean sea level (frame 0, home at the
    ground under the base, as QGroundControl's "calc above terrain" writes them) or, with ``terrain_frame``,
    above the ground under each waypoint (frame 10, ArduPilot's terrain frame); take-off stays relative.
    """
    home_lat, home_lon, home_alt = (float(v) for v in origin.to_geodetic(home[0], home[1], 0.0))
    if terrain is not None:
        home_alt = float(terrain.base_amsl)
    rows = [(0, 1, FRAME_GLOBAL, int(Command.NAV_WAYPOINT), (0.0, 0.0, 0.0, 0.0), home_lat, home_lon, home_alt)]
    for seq, item in enumerate(items, start=1):
        if item.command in _POSITIONLESS or item.command in (Command.NAV_TAKEOFF, Command.NAV_VTOL_TAKEOFF):
            lat = lon = 0.0
        else:
            lat, lon, _ = origin.to_geodetic(item.x, item.y, 0.0)
        z = 0.0 if item.command in (Command.DO_CHANGE_SPEED, Command.DO_SET_CAM_TRIGG_DIST, Command.DO_LAND_START) \
            else item.z
        frame = FRAME_GLOBAL_RELATIVE_ALT
        if terrain is not None and item.is_nav and item.command not in _POSITIONLESS and (lat, lon) != (0.0, 0.0):
            frame, z = FRAME_GLOBAL, home_alt + z
            if terrain_frame:
                frame, z = FRAME_GLOBAL_TERRAIN_ALT, z - float(terrain.height(item.x, item.y))
        rows.append((seq, 0, frame, int(item.command), tuple(float(v) for v in item.params),
                     float(lat), float(lon), float(z)))
    return rows


def wpl_text(origin: Origin, items: Sequence[MissionItem], home: tuple[float, float] = (0.0, 0.0)) -> str:
    """The QGC WPL 110 text of ``items`` (local metres around ``origin``) for a UAV starting at local ``home``
    (the rows of :func:`wpl_rows`, latitude and longitude to 8 decimals)."""
    return rows_text(wpl_rows(origin, items, home))


def rows_text(rows) -> str:
    """The QGC WPL 110 text of ``rows`` ``(seq, current, frame, command, (p1..p4), lat, lon, alt)``: parameters
    to 6 decimals, latitude and longitude to 8, every item auto-continue."""
    lines = [HEADER]
    for seq, current, frame, command, params, lat, lon, alt in rows:
        p = "\t".join(f"{v:.6f}" for v in params)
        lines.append(f"{seq}\t{current}\t{frame}\t{command}\t{p}\t{lat:.8f}\t{lon:.8f}\t{alt:.6f}\t1")
    return "\n".join(lines) + "\n"


def write_wpl(path: Path, origin: Origin, items: Sequence[MissionItem], home: tuple[float, float] = (0.0, 0.0)) -> None:
    Path(path).write_text(wpl_text(origin, items, home), encoding="utf-8")


def read_wpl(path: str | Path) -> WaypointFile:
    """Read any QGC WPL 110 file into local-metre items in a frame centred on its home row.

    Items without a position (take-off with lat = lon = 0, speed changes, return to launch) keep the
    previous position; take-off climbs over the home point. Altitudes are relative to home (frames 3 and 10
    as given, frame 0 minus home's altitude).

    Raises :class:`ScenarioError` of one line ``FILE: line N: column C (field): message`` (N the file's line) for
    a row that is not 12 fields, a field that is not a number (a whole number where MAVLink has one) or not
    finite, a latitude or longitude out of range or a position beyond :data:`mission.model.geodesy.MAX_RANGE_M`
    of home, an altitude beyond :data:`mission.model.limits.MAX_ALTITUDE` of home (home's own within
    [:data:`MIN_HOME_ALT`, :data:`MAX_HOME_ALT`]), a DO_CHANGE_SPEED speed above
    :data:`mission.model.limits.MAX_SPEED` (or below ``MIN_SPEED`` but above 0; 0, -1 and -2 change nothing)
    and a DO_SET_CAM_TRIGG_DIST distance outside [0, ``MAX_LENGTH``].
    """
    path = Path(path)
    text = read_text(path)  # a regular UTF-8 file of bounded size
    # lines end as in Python's universal newlines (pymavlink's reading: "\n", "\r\n" or "\r"), not also at
    # str.splitlines()'s form feeds and separators: a message's line number is the one an editor shows
    lines = re.split(r"\r\n|\r|\n", text.removeprefix("\ufeff"))
    if lines and lines[-1] == "":
        lines.pop()
    first = lines[0].strip() if lines else ""
    if first != HEADER:
        raise ScenarioError(str(path), "line 1", f"expected {HEADER!r} (a QGC WPL 110 file), got {short(first)}")
    rows: list[WaypointRow] = []
    for number, line in enumerate(lines[1:], start=2):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            rows.append(_row(path, number, stripped.split()))
    if not rows:
        raise ScenarioError(str(path), f"line {len(lines) + 1}", "no home row: the file has no row after its header")
    home_row = rows[0]
    home = Origin(lat=home_row.lat, lon=home_row.lon, alt=home_row.alt)
    items, x, y = [], 0.0, 0.0
    for row in rows[1:]:
        east, north = _check_item(path, row, home)
        if east is not None:
            x, y = east, north
        if row.command == Command.NAV_RETURN_TO_LAUNCH:
            x, y = 0.0, 0.0
        kind = {Command.NAV_TAKEOFF: "takeoff", Command.NAV_VTOL_TAKEOFF: "takeoff",
                Command.NAV_RETURN_TO_LAUNCH: "return", Command.NAV_LAND: "land",
                Command.NAV_VTOL_LAND: "land"}.get(row.command, "")
        items.append(MissionItem(command=row.command, x=x, y=y, z=_height(row, home), params=row.params, kind=kind))
    return WaypointFile(home=home, items=tuple(items), rows=tuple(rows))


def _where(number: int, column: int) -> str:
    return f"line {number}: column {column + 1} ({COLUMNS[column]})"


def _row(path: Path, number: int, fields: list[str]) -> WaypointRow:
    """The row of line ``number``: 12 fields, whole numbers where MAVLink has them, every number finite."""
    if len(fields) != len(COLUMNS):
        raise ScenarioError(str(path), f"line {number}", f"expected {len(COLUMNS)} fields ({' '.join(COLUMNS)}), "
                                                         f"got {len(fields)}")
    values = []
    for column, (name, text) in enumerate(zip(COLUMNS, fields)):
        if name in _INTEGERS:
            try:
                value = int(text)
            except ValueError:
                raise ScenarioError(str(path), _where(number, column),
                                    f"expected a whole number, got {short(text)}") from None
            if not 0 <= value <= _INTEGERS[name]:
                raise ScenarioError(str(path), _where(number, column),
                                    f"{value} out of range [0, {_INTEGERS[name]}]")
        else:
            try:
                value = float(text)
            except ValueError:
                raise ScenarioError(str(path), _where(number, column),
                                    f"expected a number, got {short(text)}") from None
            if not math.isfinite(value):
                raise ScenarioError(str(path), _where(number, column), f"{short(text)} is not finite")
        values.append(value)
    seq, current, frame, command, p1, p2, p3, p4, lat, lon, alt, autocontinue = values
    if not -90 <= lat <= 90:
        raise ScenarioError(str(path), _where(number, 8), f"{lat:g} out of range [-90, 90] degrees")
    if not -180 <= lon <= 180:
        raise ScenarioError(str(path), _where(number, 9), f"{lon:g} out of range [-180, 180] degrees")
    if not MIN_HOME_ALT <= alt <= MAX_HOME_ALT:
        raise ScenarioError(str(path), _where(number, 10), f"{alt:g} m out of range [{MIN_HOME_ALT:g}, "
                                                           f"{MAX_HOME_ALT:g}] m")
    return WaypointRow(line=number, seq=seq, current=current, frame=frame, command=command, params=(p1, p2, p3, p4),
                       lat=lat, lon=lon, alt=alt, autocontinue=autocontinue)


def _height(row: WaypointRow, home: Origin) -> float:
    """The row's altitude above home, m."""
    return float(row.alt - home.alt if row.frame in _ABSOLUTE_FRAMES else row.alt)


def _check_item(path: Path, row: WaypointRow, home: Origin) -> tuple[float | None, float | None]:
    """Refuse a mission item out of range (see :func:`read_wpl`); its local position around ``home``, or None
    for an item without one."""
    number = row.line
    if row.frame not in _POSITION_FRAMES and (row.command not in _POSITIONLESS or row.frame != _FRAME_MISSION):
        raise ScenarioError(str(path), _where(number, 2), f"frame {row.frame}: expected a global frame, 0 (altitude "
                                                          f"above sea level), 3 (above home) or 10 (above the "
                                                          f"ground), or their _INT twins 5, 6 and 11"
                                                          + (", or 2 (MAV_FRAME_MISSION)"
                                                             if row.command in _POSITIONLESS else ""))
    if row.command not in _POSITIONLESS:
        height = _height(row, home)
        if not -MAX_ALTITUDE <= height <= MAX_ALTITUDE:
            raise ScenarioError(str(path), _where(number, 10), f"{height:g} m above home out of range "
                                                               f"[{-MAX_ALTITUDE:g}, {MAX_ALTITUDE:g}] m")
    if row.command == Command.DO_CHANGE_SPEED:
        speed = row.params[1]
        if speed > MAX_SPEED or speed < _SPEED_KEEP or 0 < speed < MIN_SPEED:
            raise ScenarioError(str(path), f"{_where(number, 5)}, the speed", f"{speed:g} m/s out of range: "
                                f"[{MIN_SPEED:g}, {MAX_SPEED:g}] m/s, or 0, -1 (no change) or -2 (the default)")
    if row.command == Command.DO_SET_CAM_TRIGG_DIST and not 0 <= row.params[0] <= MAX_LENGTH:
        raise ScenarioError(str(path), f"{_where(number, 4)}, the trigger distance",
                            f"{row.params[0]:g} m out of range [0, {MAX_LENGTH:g}] m")
    if (row.lat == 0 and row.lon == 0) or row.command in _POSITIONLESS:
        return None, None
    distance = float(home.distance_to(row.lat, row.lon))
    if distance > MAX_RANGE_M:
        raise ScenarioError(str(path), f"line {number}: columns 9-10 (latitude, longitude)",
                            f"{distance / 1000:.1f} km from home (the first row), beyond {MAX_RANGE_M / 1000:g} km")
    east, north, _ = home.to_local(row.lat, row.lon, home.alt)
    return float(east), float(north)
