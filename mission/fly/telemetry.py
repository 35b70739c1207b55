"""A vehicle's telemetry: the connection hook that writes its :class:`~mission.fly.vehicle.LinkState` (and the
flight's recording) from every message, whatever the code is waiting for, the rate its clock runs at, and when
its silence means the link is lost."""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

from mission.fly.link import is_armed, listen, lose_link, mode_name
from mission.fly.vehicle import LEG_STATE, LinkState, Phase, Vehicle

log = logging.getLogger(__name__)

#: the least wall time of silence before a link counts as lost, s, whatever its clock's rate
MIN_SILENCE_WALL_S = 1.0
#: wall seconds over which a vehicle's clock rate (autopilot s per wall s) is measured
RATE_WINDOW_S = 1.0


def message_hook(vehicle: Vehicle, origin, recorder) -> Callable:
    """The connection hook: every message from the vehicle updates its :class:`LinkState` (its mission's track
    while it flies it in AUTO) and the recording (``recorder``, :class:`viz.flight.FlightRecorder`, or None)."""
    link = vehicle.link

    def hook(conn, msg):
        if getattr(conn, "target_system", 0) and msg.get_srcSystem() != conn.target_system:
            return
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        link.last_wall = time.monotonic()
        if hasattr(msg, "time_boot_ms"):
            if link.rebooted_ms is not None:  # the first time heard on a new connection (LinkState.relinked)
                link.clock_offset_ms, link.rebooted_ms = link.rebooted_ms - int(msg.time_boot_ms), None
            link.clock_ms = int(msg.time_boot_ms) + link.clock_offset_ms
            measure_rate(link)
        if kind == "HEARTBEAT" and msg.get_srcComponent() == 1:
            link.mode, link.armed, link.vehicle_type = mode_name(msg), is_armed(msg), int(msg.type)
            link.ever_armed |= link.armed
        elif kind == "GLOBAL_POSITION_INT":
            link.position = (msg.lat / 1e7, msg.lon / 1e7, msg.relative_alt / 1000.0)
            link.speed = math.sqrt(msg.vx ** 2 + msg.vy ** 2 + msg.vz ** 2) / 100.0
            link.course = math.atan2(msg.vx, msg.vy) if math.hypot(msg.vx, msg.vy) > 100 else link.course
            link.velocity, link.position_ms = (msg.vy / 100.0, msg.vx / 100.0), link.clock_ms
            x, y, _ = origin.to_local(msg.lat / 1e7, msg.lon / 1e7)
            link.local = (float(x), float(y), msg.relative_alt / 1000.0)
            t = vehicle.t()
            if t is not None and vehicle.status in (Phase.FLYING, Phase.BACK) and link.mode == "AUTO":
                if vehicle.status is Phase.BACK and link.samples and link.samples[-1][0] <= vehicle.t(
                        vehicle.state.at_ms if vehicle.state.at_ms is not None else -1):
                    # back after a silence: what it saw meanwhile is unknown, so the track breaks (camera off
                    # from where it was last heard to where it is now) instead of a swath across the gap
                    link.samples += [(*link.samples[-1][:5], 0, 0.0), (t, *link.local, link.speed, 0, 0.0)]
                link.samples.append((t, *link.local, link.speed, link.seq, link.roll))
                if recorder is not None:
                    item = vehicle.items[link.seq - 1] if 1 <= link.seq <= len(vehicle.items) else None
                    recorder.position(vehicle.id, t, link.local, link.speed,
                                      LEG_STATE.get(item.kind, "") if item else "", link.mode)
        elif kind == "FENCE_STATUS":
            if int(msg.breach_count) > link.fence_breaches:
                text = f"{vehicle.id}: FENCE BREACH {int(msg.breach_count)} (FENCE_STATUS type {int(msg.breach_type)})"
                log.warning("%s", text)
                if recorder is not None and vehicle.t() is not None:
                    recorder.event(vehicle.id, vehicle.t(), text)
            link.fence_breaches = max(link.fence_breaches, int(msg.breach_count))
        elif kind == "ATTITUDE":
            link.roll, link.yaw = math.degrees(msg.roll), math.degrees(getattr(msg, "yaw", 0.0)) % 360.0
        elif kind == "MISSION_CURRENT":
            link.seq = int(msg.seq)
        elif kind == "MISSION_ITEM_REACHED":
            link.reached.add(int(msg.seq))
            # the autopilot heads for the next navigation item at once; MISSION_CURRENT says so only at its
            # stream rate, which would file up to a second of the new leg's samples under the old one
            link.seq = vehicle.next_nav_seq(int(msg.seq))
            _leg_boundary(vehicle)
            if link.clock_ms is not None:
                link.reached_ms.setdefault(int(msg.seq), link.clock_ms)
        elif kind == "GPS_RAW_INT":
            link.fix = int(msg.fix_type)
        elif kind == "SYS_STATUS":
            link.health = int(msg.onboard_control_sensors_health)
            link.battery = None if msg.battery_remaining < 0 else float(msg.battery_remaining)
        elif kind == "HOME_POSITION":
            link.home = (msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000.0)
        elif kind == "STATUSTEXT":
            text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
            text = text.rstrip("\x00")
            link.texts.append(text)
            if text.startswith(("PreArm:", "Arm:")):
                link.prearm.append(text)
            log.info("%s: %s", vehicle.id, text)
            if recorder is not None and vehicle.t() is not None:
                recorder.event(vehicle.id, vehicle.t(), text)

    return hook


def _leg_boundary(v: Vehicle) -> None:
    """For a fixed wing or VTOL, a track sample where it is as it reaches an item, its last position moved on
    by its velocity to now (at most a second): its new leg starts there, not at the next position sample (up
    to a sample's flight later: at 20 m/s and 4 Hz, 5 m of every sweep line's ends left out of the coverage).
    Only for an aircraft that flies through its waypoints at a steady speed: a multirotor stops at them."""
    link, t = v.link, v.t()
    if not v.uav.fixed_wing or t is None or not link.samples or t <= link.samples[-1][0] \
            or v.status not in (Phase.FLYING, Phase.BACK) or link.mode != "AUTO" \
            or link.local is None or link.position_ms is None or link.clock_ms is None:
        return
    dt = min(max((link.clock_ms - link.position_ms) / 1000.0, 0.0), 1.0)
    x, y, z = link.local
    link.samples.append((t, x + link.velocity[0] * dt, y + link.velocity[1] * dt, z, link.speed, link.seq,
                         link.roll))


def attach(run, v: Vehicle, conn, *, append: bool = False) -> None:
    """Make ``conn`` ``v``'s link: its telemetry into ``v.link`` (and ``run.recorder``), its messages into
    ``run.tlog_dir/<uav>.tlog`` (``append``: after those of its earlier connections; a failed write stops the
    log, said on ``run.out``, and never loses the link), its streams asked for."""
    from mission.export import file_stem

    v.link.conn, v.link.last_wall = conn, time.monotonic()
    tlog = None if run.tlog_dir is None else str(run.tlog_dir / f"{file_stem(v.id)}.tlog")
    def stopped(path: str, why: str) -> None:
        print(f"{v.id}: its telemetry log {path} stopped: {why} (the flight goes on; the log ends here)", file=run.out)

    listen(conn, message_hook(v, run.origin, run.recorder), tlog=tlog, append=append,
              position_hz=float(min(max(200.0 / run.options.speedup, 2.0), 10.0)), attitude=v.uav.fixed_wing,
              fence=bool(v.fence), on_tlog_failure=stopped)


def measure_rate(link: LinkState) -> None:
    """Update ``link.clock_rate`` from its clock's advance over the last :data:`RATE_WINDOW_S` of wall time."""
    if link.rate_mark is None or link.clock_ms < link.rate_mark[1]:  # first message, or the vehicle rebooted
        link.rate_mark = (link.last_wall, link.clock_ms)
    elif link.last_wall - link.rate_mark[0] >= RATE_WINDOW_S:
        link.clock_rate = (link.clock_ms - link.rate_mark[1]) / 1000.0 / (link.last_wall - link.rate_mark[0])
        link.rate_mark = (link.last_wall, link.clock_ms)


def silence(link: LinkState, timeout_s: float, speedup: float) -> str | None:
    """Why ``link`` counts as lost, or None: its TCP connection closed by the vehicle, or nothing heard for
    ``timeout_s`` of the vehicle's clock (the wall time of silence times the rate its clock ran at before,
    ``speedup`` until measured; at least :data:`MIN_SILENCE_WALL_S` of wall time)."""
    silent = time.monotonic() - link.last_wall
    rate = link.clock_rate if link.clock_rate else speedup
    if getattr(link.conn, "peer_closed", False):
        return "the vehicle closed the connection"
    if silent > MIN_SILENCE_WALL_S and silent * rate > timeout_s:
        return f"nothing heard for {timeout_s:g} s"
    return None


def link_alive(v: Vehicle, timeout_s: float, speedup: float, out) -> bool:
    """Whether ``v`` was heard within ``timeout_s`` on its own clock and its connection is open (:func:`silence`);
    marks it out otherwise, closing a connection its vehicle closed (a silent one is read on: the vehicle may come
    back)."""
    why = silence(v.link, timeout_s, speedup)
    if why is None:
        return True
    if getattr(v.link.conn, "peer_closed", False):
        lose_link(v, why, out)
    else:  # a silent link may come back (a radio back in range): it is read on, never commanded
        v.lose(why, out)
        v.link.lost_wall = time.monotonic()
    return False
