"""One vehicle's MAVLink link: connect, the mission protocol (upload, download, verify), commands, telemetry.

Works on any object shaped like a pymavlink ``mavfile`` (``mav.<message>_send(...)``,
``recv_match(type=..., blocking=..., timeout=...)``, ``target_system``, ``target_component``), so the protocol
logic is tested with a fake connection. The mission protocol follows mavlink.io "Mission Protocol": upload is
``MISSION_CLEAR_ALL`` (acked), ``MISSION_COUNT``, then one ``MISSION_ITEM_INT`` per ``MISSION_REQUEST_INT`` (or
``MISSION_REQUEST``) until ``MISSION_ACK``; download is ``MISSION_REQUEST_LIST``, ``MISSION_COUNT``, one
``MISSION_REQUEST_INT`` per item, and a final ``MISSION_ACK``. Lost messages are re-sent after a timeout, a few
times. Rows are those of :func:`mission.formats.wpl.wpl_rows`: exactly what the exported ``.waypoints`` holds.

A vehicle's telemetry arrives through the hook :func:`listen` installs
(:func:`mission.fly.telemetry.message_hook`), whatever the code is waiting for, so no message is lost to a
protocol exchange. What to do about a :class:`LinkError` or a silent link
(:func:`mission.fly.telemetry.silence`) is the executor's decision.

Every operation on a link, send or receive, raises :class:`LinkLost` (a :class:`LinkError`) when the link itself
fails: a TCP connection reset or closed by the vehicle, a serial device unplugged, a UDP peer refusing, any
``OSError`` of the transport. It is never an ``OSError`` that escapes to the caller as if a file were bad.
"""

from __future__ import annotations

import logging
import math
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import wraps

from pymavlink import mavutil

from mission.fly.tlog import TelemetryLog
from mission.fly.vehicle import LinkState, Vehicle
from sim.items import Command

log = logging.getLogger(__name__)

#: MAV_MISSION_RESULT names (mavlink common.xml), for reports
MISSION_RESULTS = {0: "MAV_MISSION_ACCEPTED", 1: "MAV_MISSION_ERROR", 2: "MAV_MISSION_UNSUPPORTED_FRAME",
                   3: "MAV_MISSION_UNSUPPORTED", 4: "MAV_MISSION_NO_SPACE", 5: "MAV_MISSION_INVALID",
                   6: "MAV_MISSION_INVALID_PARAM1", 7: "MAV_MISSION_INVALID_PARAM2",
                   8: "MAV_MISSION_INVALID_PARAM3", 9: "MAV_MISSION_INVALID_PARAM4",
                   10: "MAV_MISSION_INVALID_PARAM5_X", 11: "MAV_MISSION_INVALID_PARAM6_Y",
                   12: "MAV_MISSION_INVALID_PARAM7", 13: "MAV_MISSION_INVALID_SEQUENCE",
                   14: "MAV_MISSION_DENIED", 15: "MAV_MISSION_OPERATION_CANCELLED"}
MISSION_ACCEPTED = 0
#: MAV_MISSION_INVALID_SEQUENCE: an item the autopilot did not ask for (a duplicate answer to a re-request)
MISSION_INVALID_SEQUENCE = 13
MISSION_TYPE_MISSION = 0
MISSION_TYPE_FENCE = 1
#: MAV_CMD numbers of the commands sent here
CMD_COMPONENT_ARM_DISARM = 400
CMD_MISSION_START = 300
CMD_SET_MESSAGE_INTERVAL = 511
CMD_REQUEST_MESSAGE = 512
MSG_HOME_POSITION = 242
#: MAV_MODE_FLAG_SAFETY_ARMED, MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
ARMED_FLAG = 128
CUSTOM_MODE_FLAG = 1
#: MAV_TYPE_QUADROTOR: the type assumed before a vehicle's heartbeat says which it is
MAV_TYPE_QUADROTOR = 2
#: the MAV_TYPEs ArduPlane flies (a fixed wing, and every VTOL type; ArduPlane reports a QuadPlane as 1 too)
PLANE_TYPES = frozenset({1, 19, 20, 21, 22, 23, 24, 25})
#: ArduCopter custom modes (pymavlink's table for a quadrotor)
COPTER_MODES = mavutil.mode_mapping_bynumber(MAV_TYPE_QUADROTOR)
MODE_NUMBERS = {name: number for number, name in COPTER_MODES.items()}


def modes_of(vehicle_type: int | None) -> dict[int, str]:
    """Custom mode numbers to names of an ArduPilot vehicle of ``MAV_TYPE`` ``vehicle_type`` (pymavlink's
    tables: ArduPlane's for a fixed wing or VTOL, ArduCopter's otherwise)."""
    return (mavutil.mode_mapping_bynumber(vehicle_type) if vehicle_type in PLANE_TYPES else None) or COPTER_MODES


_POSITIONED = {Command.NAV_WAYPOINT, Command.NAV_LAND}
#: frames compared as equal (the ``_INT`` variants mean the same)
_SAME_FRAME = {5: 0, 6: 3, 11: 10}
#: DO_CHANGE_SPEED: only the speed type and speed are stored by every autopilot (the throttle may come back as
#: the current setting), so only those are compared
_COMPARED_PARAMS = {int(Command.DO_CHANGE_SPEED): (0, 1), int(Command.NAV_TAKEOFF): (), int(Command.NAV_WAYPOINT): (0,),
                    int(Command.NAV_RETURN_TO_LAUNCH): (), int(Command.DO_SET_CAM_TRIGG_DIST): (0,),
                    # ArduPlane answers NAV_LAND's param4 (the yaw, unused by a plane) with 1 for the 0 sent
                    int(Command.NAV_LAND): (0, 1, 2)}

Row = tuple  # (seq, current, frame, command, (p1, p2, p3, p4), lat deg, lon deg, alt m)


class LinkError(Exception):
    """The vehicle did not answer, or answered wrongly; ``str()`` says what and why."""


class LinkLost(LinkError):
    """The link itself failed (reset, closed, unplugged, refused): the vehicle is as lost as a silent one."""


def lost_link(exc: OSError) -> LinkLost:
    """The :class:`LinkLost` of a transport's ``exc``, saying what the system said (``Connection reset by peer``)."""
    return LinkLost(exc.strerror or str(exc) or type(exc).__name__)


def link_operation(operation: Callable) -> Callable:
    """``operation`` on a connection (its first argument) with every ``OSError`` of the transport, and a
    connection its vehicle closed, raised as :class:`LinkLost`."""

    @wraps(operation)
    def guarded(conn, *args, **kwargs):
        try:
            return operation(conn, *args, **kwargs)
        except OSError as exc:
            raise lost_link(exc) from None

    return guarded


def _closed_check(conn) -> None:
    if getattr(conn, "peer_closed", False):
        raise LinkLost("the vehicle closed the connection")


class UploadRejected(LinkError):
    """The autopilot refused the mission with a ``MISSION_ACK``; ``code`` is its MAV_MISSION_RESULT."""

    def __init__(self, code: int, stage: str):
        self.code, self.name = int(code), MISSION_RESULTS.get(int(code), f"MAV_MISSION_RESULT {code}")
        super().__init__(f"mission rejected by the autopilot at {stage}: {self.name} ({self.code})")


@dataclass(frozen=True)
class Endpoint:
    """A parsed ``--vehicle`` URL: ``device`` and ``baud`` as pymavlink's ``mavlink_connection`` takes them."""

    url: str
    device: str
    baud: int | None = None


_NETWORK = re.compile(r"^(tcp|tcpin|udp|udpin|udpout|udpbcast):([^:\s]*):(\d+)$")
_SERIAL = re.compile(r"^(/dev/[^\s,:]+|COM\d+)(?:[,:](\d+))?$")
#: baud rates serial telemetry radios and autopilots use
BAUDS = (9600, 19200, 38400, 57600, 111100, 115200, 230400, 460800, 500000, 921600, 1500000)


def parse_endpoint(url: str) -> Endpoint:
    """Check a vehicle URL: ``tcp:HOST:PORT``, ``tcpin:``, ``udp:``, ``udpin:``, ``udpout:``, ``udpbcast:`` with a port
    1..65535, or a serial device ``/dev/ttyX[,BAUD]`` (``COMn`` on Windows; default 57600 baud); raises
    ``ValueError`` with the reason."""
    m = _NETWORK.match(url)
    if m:
        scheme, host, port = m.group(1), m.group(2), int(m.group(3))
        if not 1 <= port <= 65535:
            raise ValueError(f"port {port} out of range 1..65535")
        if not host and scheme in ("tcp", "udpout", "udpbcast"):
            raise ValueError(f"{scheme}: needs a host, e.g. {scheme}:127.0.0.1:{port}")
        return Endpoint(url=url, device=url)
    m = _SERIAL.match(url)
    if m:
        baud = int(m.group(2)) if m.group(2) else 57600
        if baud not in BAUDS:
            raise ValueError(f"baud rate {baud} is not one of {', '.join(map(str, BAUDS))}")
        return Endpoint(url=url, device=m.group(1), baud=baud)
    raise ValueError("expected tcp:HOST:PORT, udpin:ADDRESS:PORT (or tcpin/udp/udpout/udpbcast) or a serial "
                     "device /dev/ttyX[,BAUD]")


def connect(endpoint: Endpoint, *, timeout_s: float = 10.0, source_system: int = 245, retries: int = 3):
    """Open ``endpoint`` with pymavlink and wait for a vehicle's heartbeat (wall ``timeout_s``); raises
    :class:`LinkError`. The connection's target is the first autopilot heard. ``retries``: how many more times
    (a second apart) a refused TCP connection is tried."""

    kwargs = {"source_system": source_system, "autoreconnect": False, "retries": retries}
    if endpoint.baud is not None:
        kwargs["baud"] = endpoint.baud
    try:
        conn = mavutil.mavlink_connection(endpoint.device, **kwargs)
    except OSError as exc:
        raise LinkError(f"{endpoint.url}: cannot connect ({exc.strerror or exc})") from None
    except ImportError as exc:  # pyserial, a dependency, missing from this environment
        raise LinkError(f"{endpoint.url}: cannot connect: a serial link needs {exc.name or 'pyserial'} "
                        f"(pip install pyserial)") from None
    if isinstance(conn, mavutil.mavtcp):
        # pymavlink prints a line on every read once the peer has closed the socket; note it instead
        def closed():
            conn.peer_closed = True

        conn.peer_closed = False
        conn.handle_eof = conn.handle_disconnect = closed
    try:
        heartbeat = wait_for(conn, ["HEARTBEAT"], timeout_s,
                             lambda m: m.get_srcComponent() == 1 and getattr(m, "type", 0) != 6)  # 6: a GCS
    except LinkLost as exc:
        close(conn)
        raise LinkError(f"{endpoint.url}: link lost before a heartbeat ({exc})") from None
    if heartbeat is None:
        conn.close()
        raise LinkError(f"{endpoint.url}: no heartbeat within {timeout_s:g} s")
    conn.target_system, conn.target_component = heartbeat.get_srcSystem(), heartbeat.get_srcComponent()
    return conn


@link_operation
def wait_for(conn, types: Sequence[str], timeout_s: float, accept=None):
    """The next message of one of ``types`` from the target (accepted by ``accept(msg)`` if given) within wall
    ``timeout_s``, else None. Messages of other types pass through the connection's hooks (telemetry)."""
    deadline = time.monotonic() + timeout_s
    while True:
        _closed_check(conn)
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        msg = conn.recv_match(type=list(types), blocking=True, timeout=min(left, 0.5))
        if msg is None:
            continue
        target = getattr(conn, "target_system", 0)
        if target and msg.get_srcSystem() != target:
            continue
        if accept is None or accept(msg):
            return msg


def targets(conn) -> tuple[int, int]:
    """The vehicle's (system, component) ids, as every message to it starts."""
    return conn.target_system, conn.target_component


def _send_item(conn, row: Row, mission_type: int = 0) -> None:
    seq, current, frame, command, params, lat, lon, alt = row
    conn.mav.mission_item_int_send(*targets(conn), seq, frame, command, current, 1, *params,
                                   int(round(lat * 1e7)), int(round(lon * 1e7)), float(alt), mission_type)


@link_operation
def clear_mission(conn, *, timeout_s: float = 2.0, retries: int = 5, mission_type: int = 0) -> None:
    """``MISSION_CLEAR_ALL`` (of ``mission_type``: 0 the mission, 1 the fence) until acked; raises
    :class:`UploadRejected` on a refusal, :class:`LinkError`."""
    for _ in range(retries):
        conn.mav.mission_clear_all_send(*targets(conn), mission_type)
        ack = wait_for(conn, ["MISSION_ACK"], timeout_s, _of_type(mission_type))
        if ack is not None:
            if ack.type != MISSION_ACCEPTED:
                raise UploadRejected(ack.type, "clear")
            return
    raise LinkError(f"no MISSION_ACK to MISSION_CLEAR_ALL after {retries} tries")


def _of_type(mission_type: int) -> Callable:
    """Whether a message belongs to the transfer of ``mission_type`` (a MAVLink 1 message: the mission)."""
    return lambda msg: getattr(msg, "mission_type", MISSION_TYPE_MISSION) == mission_type


@link_operation
def upload_mission(conn, rows: Sequence[Row], *, clear: bool = True, timeout_s: float = 2.0,
                   retries: int = 5, mission_type: int = 0) -> int:
    """Upload ``rows`` (seq 0..n-1) with the mission protocol (``mission_type`` 0: the mission, 1: the fence);
    returns the number of items sent (re-sends included). Raises :class:`UploadRejected` with the autopilot's ack
    code, or :class:`LinkError` when it stops answering after ``retries`` re-sends of one step (wall
    ``timeout_s`` each)."""
    ours = _of_type(mission_type)
    rows = list(rows)
    if [r[0] for r in rows] != list(range(len(rows))):
        raise ValueError("rows must be numbered 0..n-1")
    if clear:
        clear_mission(conn, timeout_s=timeout_s, retries=retries, mission_type=mission_type)
    conn.mav.mission_count_send(*targets(conn), len(rows), mission_type)
    sent, misses, last, out_of_sequence = 0, 0, None, 0
    while True:
        msg = wait_for(conn, ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], timeout_s, ours)
        if msg is None:
            misses += 1
            if misses > retries:
                raise LinkError(f"upload stalled after item {last}: no request or ack after {retries} re-sends")
            if last is None:
                conn.mav.mission_count_send(*targets(conn), len(rows), mission_type)
            else:
                _send_item(conn, rows[last], mission_type)
            continue
        misses = 0
        if msg.get_type() == "MISSION_ACK":
            if msg.type == MISSION_INVALID_SEQUENCE and out_of_sequence < len(rows) + retries:
                # a request repeated by the autopilot (its own timeout, a slow link) was answered twice, or the
                # ack is a late one of an earlier transfer: the autopilot asks again for the item it wants
                out_of_sequence += 1
                continue
            if msg.type != MISSION_ACCEPTED:
                raise UploadRejected(msg.type, f"item {last}" if last is not None else "count")
            if last == len(rows) - 1 or not rows:
                return sent
            continue  # a stale ack (of the clear, say) before the items: wait for the requests
        if not 0 <= msg.seq < len(rows):
            raise LinkError(f"the autopilot requested item {msg.seq} of {len(rows)}")
        _send_item(conn, rows[msg.seq], mission_type)
        sent += 1
        last = msg.seq


@link_operation
def download_mission(conn, *, timeout_s: float = 2.0, retries: int = 5, mission_type: int = 0) -> list[Row]:
    """The vehicle's mission (``mission_type`` 1: its fence), item by item (``MISSION_REQUEST_INT``), as rows;
    raises :class:`LinkError`."""
    ours = _of_type(mission_type)
    count = None
    for _ in range(retries):
        conn.mav.mission_request_list_send(*targets(conn), mission_type)
        msg = wait_for(conn, ["MISSION_COUNT"], timeout_s, ours)
        if msg is not None:
            count = msg.count
            break
    if count is None:
        raise LinkError(f"no MISSION_COUNT after {retries} MISSION_REQUEST_LIST")
    rows = []
    for seq in range(count):
        for _ in range(retries):
            conn.mav.mission_request_int_send(*targets(conn), seq, mission_type)
            msg = wait_for(conn, ["MISSION_ITEM_INT"], timeout_s, lambda m, s=seq: m.seq == s and ours(m))
            if msg is not None:
                rows.append((msg.seq, msg.current, msg.frame, msg.command,
                             (msg.param1, msg.param2, msg.param3, msg.param4), msg.x / 1e7, msg.y / 1e7, msg.z))
                break
        else:
            raise LinkError(f"no MISSION_ITEM_INT {seq} of {count} after {retries} requests")
    conn.mav.mission_ack_send(*targets(conn), MISSION_ACCEPTED, mission_type)
    return rows


def compare_missions(sent: Sequence[Row], got: Sequence[Row]) -> list[str]:
    """The differences between an uploaded mission and the one downloaded back, one line each (empty: the
    same). Row 0 (home) is the autopilot's own and not compared; positions to 1e-7 degrees and 1 cm, the
    parameters that every ArduPilot stores to 1e-4 relative."""
    problems = []
    if len(sent) != len(got):
        problems.append(f"{len(got)} items on the vehicle, {len(sent)} sent")
    for a, b in zip(sent[1:], got[1:]):
        seq = a[0]
        if a[3] != b[3]:
            problems.append(f"item {seq}: command {b[3]}, sent {a[3]}")
            continue
        if a[3] in _POSITIONED:
            if _SAME_FRAME.get(a[2], a[2]) != _SAME_FRAME.get(b[2], b[2]):
                problems.append(f"item {seq}: frame {b[2]}, sent {a[2]}")
            if abs(a[5] - b[5]) > 1.5e-7 or abs(a[6] - b[6]) > 1.5e-7:
                problems.append(f"item {seq}: at {b[5]:.7f}, {b[6]:.7f}, sent {a[5]:.7f}, {a[6]:.7f}")
        if a[3] in _POSITIONED or a[3] == Command.NAV_TAKEOFF:
            if abs(a[7] - b[7]) > 0.01:
                problems.append(f"item {seq}: altitude {b[7]:.2f} m, sent {a[7]:.2f} m")
        for k in _COMPARED_PARAMS.get(a[3], (0, 1, 2, 3)):
            if not math.isclose(a[4][k], b[4][k], rel_tol=1e-4, abs_tol=1e-4):
                problems.append(f"item {seq}: param{k + 1} {b[4][k]:g}, sent {a[4][k]:g}")
    return problems


@link_operation
def command(conn, number: int, *params: float, timeout_s: float = 2.0, retries: int = 3) -> int:
    """Send ``COMMAND_LONG`` ``number`` until a ``COMMAND_ACK`` for it arrives; its MAV_RESULT (0 accepted),
    or -1 when none came."""
    p = list(params) + [0.0] * (7 - len(params))
    for attempt in range(retries):
        conn.mav.command_long_send(*targets(conn), number, attempt, *p)
        ack = wait_for(conn, ["COMMAND_ACK"], timeout_s, lambda m: m.command == number)
        if ack is not None:
            return int(ack.result)
    return -1


@link_operation
def set_mode(conn, mode: str, *, vehicle_type: int | None = MAV_TYPE_QUADROTOR, timeout_s: float = 2.0,
             retries: int = 3) -> bool:
    """Switch to flight mode ``mode`` (``SET_MODE``; the mode numbers of ``vehicle_type``'s firmware,
    :func:`modes_of`); True once a heartbeat shows it."""
    number = next(n for n, name in modes_of(vehicle_type).items() if name == mode)
    for _ in range(retries):
        conn.mav.set_mode_send(conn.target_system, CUSTOM_MODE_FLAG, number)
        beat = wait_for(conn, ["HEARTBEAT"], timeout_s,
                        lambda m: m.get_srcComponent() == conn.target_component and m.custom_mode == number)
        if beat is not None:
            return True
    return False


#: message ids (mavlink common.xml) the monitor reads, and their rate relative to the position's
TELEMETRY = {"GLOBAL_POSITION_INT": (33, 1.0), "MISSION_CURRENT": (42, 0.5), "SYS_STATUS": (1, 0.2),
             "GPS_RAW_INT": (24, 0.2), "SYSTEM_TIME": (2, 0.2), "HOME_POSITION": (242, 0.1)}
ATTITUDE = (30, 1.0)
FENCE_STATUS = (162, 0.5)


@link_operation
def request_streams(conn, position_hz: float = 5.0, *, attitude: bool = False, fence: bool = False) -> None:
    """Ask for exactly the telemetry the monitor reads (``SET_MESSAGE_INTERVAL``), the position at
    ``position_hz`` of the autopilot's clock, the rest slower, after stopping the default streams (so a
    simulated vehicle at a high speed-up does not flood the link); ``attitude``: ``ATTITUDE`` at the position's
    rate too (a fixed wing's bank tells where its camera looks); ``fence``: ``FENCE_STATUS`` (its breaches)."""
    conn.mav.request_data_stream_send(*targets(conn), 0, 0, 0)  # MAV_DATA_STREAM_ALL off
    for msg_id, share in [*TELEMETRY.values(), *([ATTITUDE] if attitude else []), *([FENCE_STATUS] if fence else [])]:
        interval_us = 1e6 / max(position_hz * share, 0.05)
        command(conn, CMD_SET_MESSAGE_INTERVAL, float(msg_id), float(interval_us), timeout_s=1.0, retries=2)


def mode_name(heartbeat) -> str:
    """The mode name of a ``HEARTBEAT`` (ArduPlane's or ArduCopter's, by its ``type``)."""
    return modes_of(int(heartbeat.type)).get(int(heartbeat.custom_mode), f"MODE{heartbeat.custom_mode}")


def is_armed(heartbeat) -> bool:
    return bool(heartbeat.base_mode & ARMED_FLAG)


# -- one vehicle's link: listening and its mission -------------------------------------------------------------


@link_operation
def listen(conn, hook: Callable, *, tlog: str | None = None, append: bool = False, position_hz: float = 5.0,
           attitude: bool = False, fence: bool = False, on_tlog_failure: Callable | None = None) -> None:
    """Save every message of ``conn`` to the file ``tlog`` (if given; ``append``: after what it holds, as for a
    vehicle's new connection; a failed write stops it, :class:`TelemetryLog`), pass each to ``hook(conn, msg)``,
    and ask for the telemetry the monitor reads (:func:`request_streams`)."""
    if tlog is not None:
        conn.logfile = TelemetryLog(tlog, "ab" if append else "wb", on_tlog_failure)
    conn.message_hooks.append(hook)
    request_streams(conn, position_hz=position_hz, attitude=attitude, fence=fence)


@link_operation
def drain(conn, limit: int = 500) -> None:
    """Read what ``conn`` has received (at most ``limit`` messages) through its hooks, without waiting; raises
    :class:`LinkLost` when the link failed."""
    for _ in range(limit):
        if conn.recv_match(blocking=False) is None:
            break
    _closed_check(conn)


def close(conn) -> None:
    """Close ``conn`` and its tlog."""
    for f in (getattr(conn, "logfile", None), getattr(conn, "logfile_raw", None)):
        if f is not None:
            f.close()
    try:
        conn.close()
    except OSError:
        pass


@link_operation
def hang_up(link: LinkState) -> None:
    """Close ``link``'s connection and forget it (a lost link is never read or commanded again)."""
    if link.conn is not None:
        close(link.conn)
    link.conn = None


def lose_link(v: Vehicle, why, out) -> None:
    """``v``'s link is lost (``why``): out, unless it already is, and its connection closed."""
    v.lose(str(why), out)
    hang_up(v.link)


@link_operation
def upload_verified(conn, rows: Sequence[Row], *, clear: bool = True) -> None:
    """Upload ``rows`` and download them back item by item; raises :class:`LinkError` on a difference. In
    flight give ``clear=False`` (ArduPilot refuses to clear a mission it is flying): the count replaces it."""
    upload_mission(conn, rows, clear=clear)
    problems = compare_missions(rows, download_mission(conn))
    if problems:
        raise LinkError(f"verification failed: {'; '.join(problems[:3])}")


@link_operation
def terrain_check(conn, lat: int, lon: int) -> None:
    """Ask whether the vehicle holds terrain at ``lat``, ``lon`` (degrees x 1e7; ``TERRAIN_CHECK``)."""
    conn.mav.terrain_check_send(lat, lon)


@link_operation
def set_current(conn, seq: int) -> None:
    """Make row ``seq`` the mission item the vehicle flies to (``MISSION_SET_CURRENT``)."""
    conn.mav.mission_set_current_send(*targets(conn), seq)
