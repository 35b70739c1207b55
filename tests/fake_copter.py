"""An in-memory ArduCopter for the executor's tests: it speaks the MAVLink the executor uses (heartbeats,
telemetry, the mission protocol, arming, modes) and flies its mission on a simulated clock ``SPEEDUP`` times
faster than the wall clock; options make it refuse to arm, fail pre-arm checks or leave its mission, and
:class:`DyingLinkCopter`'s link fails. :func:`fly_fakes` flies a plan on a fleet of them through the executor."""

from __future__ import annotations

import io
import math
import struct
import time
from collections import deque
from collections.abc import Callable
from types import SimpleNamespace

import pyproj
from mission_server import MissionServer

from mission.fly import link as ml
from mission.fly.executor import Options, fly
from mission.fly.link import Endpoint
from mission.fly.preflight import PREARM_BIT
from sim.items import NAV_COMMANDS, Command

SCENARIO = "tests/data/fly_small.yaml"
HOME = (46.4925, 6.7340, 520.0)  # the fly_small scenario's origin, where its base is
#: the vehicles' clocks run this many times faster than the wall clock (as the SITL tests' --speedup)
SPEEDUP = 100.0
_GEOD = pyproj.Geod(ellps="WGS84")
_MODES = ml.MODE_NUMBERS


class Message(SimpleNamespace):
    def get_type(self):
        return self.kind

    def get_srcSystem(self):
        return self.src

    def get_srcComponent(self):
        return 1


def _f32(value: float) -> float:
    """``value`` as MAVLink carries a float (IEEE single)."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


class FakeCopter(MissionServer):
    """An ArduCopter-like vehicle in memory, shaped like a pymavlink connection (``mav.<message>_send``,
    ``recv_match``, ``message_hooks``). Its clock is the wall clock times ``speedup`` (paused when nobody reads from
    it, see ``_catch_up``); on every ``recv_match`` it
    first catches up to now in steps of ``DT`` s, flying its mission (take-off, waypoints at the commanded
    speed, RTL and landing) and queueing the telemetry it would have sent at those instants (HEARTBEAT with its
    custom mode, GLOBAL_POSITION_INT, MISSION_CURRENT, MISSION_ITEM_REACHED, SYS_STATUS, GPS_RAW_INT,
    SYSTEM_TIME, HOME_POSITION, STATUSTEXT), so the track it reports does not depend on how busy the machine is.

    ``rtl_after``: the mission item after whose reaching it switches to RTL (a failsafe), ``rtl_at_s``: the time
    of its clock after its mission started (``started_t``) when it does; ``refuse_arm``: the
    PreArm text it answers every arming command with (MAV_RESULT_FAILED), its SYS_STATUS pre-arm bit then clear
    unless ``prearm_bit`` is set again; ``boot_text``: a text it repeats until armed. ``uploads`` records every mission
    stored (rows), with the vehicle's clock, s, and whether it was flying then."""

    DT = 0.1
    MAX_WALL_S = 0.05
    CLIMB = 3.0  # m/s up and down

    def __init__(self, sysid: int, *, speedup: float = SPEEDUP, rtl_after: int | None = None,
                 rtl_at_s: float | None = None, refuse_arm: str | None = None):
        self.sysid, self.speedup, self.rtl_after, self.refuse_arm = sysid, speedup, rtl_after, refuse_arm
        self.rtl_at_s, self.started_t = rtl_at_s, None
        self.target_system = self.target_component = 0
        self.mav, self.message_hooks, self.queue = self, [], deque()
        self.wall, self.t, self.until = time.monotonic(), 12.0, 12.0  # booted 12 s ago
        self.lat, self.lon, self.alt = HOME[0], HOME[1], 0.0  # alt: above home, m
        self.velocity = (0.0, 0.0, 0.0)
        self.mode, self.armed, self.ever_armed = "STABILIZE", False, False
        self.stored, self.pending, self.expect, self.uploads = [], [], 0, []
        # (its clock s, the item asked for, the item it flew to then, whether that item's row was replaced since)
        self.set_currents, self.loaded = [], None
        self.fence, self.params = [], {"FENCE_ENABLE": 0.0, "FENCE_TYPE": 7.0, "FENCE_ALT_MAX": 100.0,
                                       "FENCE_ACTION": 1.0}  # ArduCopter's defaults
        self.current, self.running, self.target, self.landing, self.speed = 0, False, None, False, 5.0
        self.intervals = {0: 1.0, 33: 0.5, 42: 1.0, 1: 2.0, 24: 2.0, 2: 2.0, 242: 5.0}  # msg id: s (0: heartbeat)
        self.due = dict.fromkeys(self.intervals, 0.0)
        self.armings, self.rtl_t = 0, None
        self.prearm_bit = refuse_arm is None  # SYS_STATUS's pre-arm bit: its pre-arm checks pass
        self.boot_text = None  # a STATUSTEXT it repeats every 5 s before it is armed (ArduPilot's PreArm texts)
        self.said_at = 0.0

    # -- what the ground station reads ----------------------------------------------------------------------
    def recv_match(self, type=None, blocking=False, timeout=None):
        types = [type] if isinstance(type, str) else type
        deadline = time.monotonic() + (timeout or 0.0)
        while True:
            self._catch_up()
            while self.queue:
                msg = self.queue.popleft()
                for hook in list(self.message_hooks):
                    hook(self, msg)
                if types is None or msg.kind in types:
                    return msg
            if not blocking or time.monotonic() >= deadline:
                return None
            time.sleep(0.002)

    def close(self):
        pass

    def connection(self):
        """What connecting to it hands out: itself (:class:`PowerCycledCopter` a new one after a reboot)."""
        return self

    def _say(self, kind, **fields):
        self.queue.append(Message(kind=kind, src=self.sysid, **fields))

    def _ms(self) -> int:
        return int(self.t * 1000)

    def _text(self, text, severity=4):
        self._say("STATUSTEXT", severity=severity, text=text)

    # -- its world ------------------------------------------------------------------------------------------
    def skip(self, seconds: float) -> None:
        """Let ``seconds`` of its clock pass (flying on) before it next answers."""
        self.until += seconds

    def _catch_up(self):
        wall = time.monotonic()
        # a vehicle nobody reads from for a while (a loaded machine, a long re-plan) pauses: at most MAX_WALL_S
        # of wall time passes between two reads, so what it does in a test does not depend on the machine's load
        self.until += min(wall - self.wall, self.MAX_WALL_S) * self.speedup
        self.wall = wall
        while self.t + self.DT <= self.until:
            self.t += self.DT
            self._fly(self.DT)
            self._telemetry()
            if self.boot_text and not self.armed and self.t - self.said_at >= 5.0:
                self.said_at = self.t
                self._text(self.boot_text, 3)

    def _telemetry(self):
        for msg_id, interval in self.intervals.items():
            if self.t + 1e-9 < self.due[msg_id]:
                continue
            self.due[msg_id] = self.t + interval
            self._send(msg_id)

    def _send(self, msg_id):
        if msg_id == 0:
            base = ml.CUSTOM_MODE_FLAG | (ml.ARMED_FLAG if self.armed else 0)
            self._say("HEARTBEAT", type=2, base_mode=base, custom_mode=_MODES[self.mode], system_status=4)
        elif msg_id == 33:
            vx, vy, vz = self.velocity
            self._say("GLOBAL_POSITION_INT", time_boot_ms=self._ms(), lat=round(self.lat * 1e7),
                      lon=round(self.lon * 1e7), alt=round((HOME[2] + self.alt) * 1000),
                      relative_alt=round(self.alt * 1000), vx=round(vy * 100), vy=round(vx * 100),
                      vz=round(-vz * 100), hdg=0)
        elif msg_id == 42:
            self._say("MISSION_CURRENT", seq=self.current)
        elif msg_id == 1:
            self._say("SYS_STATUS", onboard_control_sensors_health=PREARM_BIT if self.prearm_bit else 0,
                      battery_remaining=80)
        elif msg_id == 24:
            self._say("GPS_RAW_INT", fix_type=3, satellites_visible=12)
        elif msg_id == 2:
            self._say("SYSTEM_TIME", time_boot_ms=self._ms(), time_unix_usec=0)
        elif msg_id == 242:
            self._say("HOME_POSITION", latitude=round(HOME[0] * 1e7), longitude=round(HOME[1] * 1e7),
                      altitude=round(HOME[2] * 1000))

    def _begin(self, seq):
        """Start item ``seq``: DO items take effect at once, the next NAV item becomes the target."""
        while 1 <= seq < len(self.stored) and self.stored[seq][3] not in NAV_COMMANDS:
            row = self.stored[seq]
            if row[3] == Command.DO_CHANGE_SPEED and row[4][1] > 0:
                self.speed = row[4][1]
            seq += 1
        if seq >= len(self.stored):
            self.running = False
            return
        self.current, row, self.landing = seq, self.stored[seq], False
        self.loaded = row  # what it flies until restarted, whatever a new upload puts at its index
        if row[3] == 22:
            self.target = (self.lat, self.lon, row[7])
        elif row[3] == 16:
            self.target = (row[5], row[6], row[7])
        else:  # RTL, LAND
            self._return_home()

    def _return_home(self):
        self.target, self.landing = (HOME[0], HOME[1], max(self.alt, 15.0)), True

    def _fly(self, dt):
        if self.rtl_at_s is not None and self.rtl_t is None and self.running and self.mode == "AUTO" \
                and self.t - self.started_t >= self.rtl_at_s:
            self.failsafe()
        if not self.armed or self.target is None or self.mode not in ("AUTO", "RTL"):
            self.velocity = (0.0, 0.0, 0.0)
            return
        lat, lon, alt = self.target
        azimuth, _, flat = _GEOD.inv(self.lon, self.lat, lon, lat)
        up = alt - self.alt
        if flat < 0.05 and abs(up) < 0.05:
            self._arrive()
            return
        step = min(flat, self.speed * dt)
        lon2, lat2, _ = _GEOD.fwd(self.lon, self.lat, azimuth, step)
        climb = max(-self.CLIMB * dt, min(self.CLIMB * dt, up)) if flat < 0.05 else up * step / max(flat, 1e-9)
        rad = math.radians(azimuth)
        self.velocity = (step / dt * math.sin(rad), step / dt * math.cos(rad), climb / dt)  # east, north, up
        self.lat, self.lon, self.alt = lat2, lon2, self.alt + climb

    def _arrive(self):
        if self.landing:
            if self.alt > 0.05:
                self.target = (self.lat, self.lon, 0.0)
                return
            self.alt, self.armed, self.target, self.running = 0.0, False, None, False
            self._text("Disarming motors", 6)
            return
        self._say("MISSION_ITEM_REACHED", seq=self.current)
        if self.current == self.rtl_after:
            self.failsafe()
            return
        self._begin(self.current + 1)

    def failsafe(self):
        """Switch to RTL (a battery failsafe): fly home and land."""
        self.mode, self.rtl_t = "RTL", self.t
        self._text("Battery failsafe: RTL", 2)
        self._return_home()
        self._send(0)

    # -- its mission store: mission_server.MissionServer, items as MAVLink carries them ---------------------
    def _row(self, seq, frame, command, params, x, y, z):
        return (seq, 0, frame, command, tuple(_f32(v) for v in params), x / 1e7, y / 1e7, _f32(z))

    def _stored(self):
        self.uploads.append(SimpleNamespace(rows=self.stored, t=self.t, flying=self.running))

    def mission_set_current_send(self, ts, tc, seq):
        replaced = self.loaded is not None and (self.current >= len(self.stored)
                                                or self.stored[self.current] != self.loaded)
        self.set_currents.append((self.t, seq, self.current, replaced))
        if self.running and self.mode == "AUTO":
            self._begin(seq)

    # -- modes and commands -----------------------------------------------------------------------------------
    def request_data_stream_send(self, *args):
        pass

    def set_mode_send(self, target, base_mode, custom_mode):
        self.mode = ml.COPTER_MODES[custom_mode]
        self._send(0)

    def command_long_send(self, ts, tc, command, confirmation, p1, p2, p3, p4, p5, p6, p7):
        result = 0
        if command == ml.CMD_SET_MESSAGE_INTERVAL:
            self.intervals[int(p1)] = p2 / 1e6
            self.due.setdefault(int(p1), 0.0)
        elif command == ml.CMD_REQUEST_MESSAGE:
            self._send(int(p1))
        elif command == ml.CMD_COMPONENT_ARM_DISARM and p1 == 1:
            self.armings += 1
            if self.refuse_arm:
                self._text(self.refuse_arm, 3)
                result = 4  # MAV_RESULT_FAILED
            elif self.mode not in ("GUIDED", "AUTO"):
                result = 4
            else:
                self.armed = self.ever_armed = True
        elif command == ml.CMD_MISSION_START:
            if self.armed and self.mode == "AUTO" and len(self.stored) > 1:
                self.running = True
                self.started_t = self.t if self.started_t is None else self.started_t
                self._begin(1)
            else:
                result = 4
        else:
            result = 3  # MAV_RESULT_UNSUPPORTED
        self._say("COMMAND_ACK", command=command, result=result)




class DyingLinkCopter(FakeCopter):
    """A FakeCopter whose link fails the first time ``dies(copter, operation)`` says so (``operation``: the name
    of the send called, ``"mission_count_send"``, ..., or ``"recv_match"``): that call and every send or receive
    after it raise a new ``error`` (``ConnectionResetError(104, "Connection reset by peer")``: a TCP link reset,
    a broken pipe, an unplugged serial device's ``OSError``); the link never comes back. ``died``: the operation
    and the vehicle's clock, s, when it failed."""

    def __init__(self, sysid: int, *, error: OSError, dies: Callable, **kwargs):
        super().__init__(sysid, **kwargs)
        self.error, self.dies, self.died = error, dies, None

    def __getattribute__(self, name):
        attr = super().__getattribute__(name)
        if name.startswith("_") or not (name.endswith("_send") or name == "recv_match"):
            return attr

        def call(*args, **kwargs):
            if self.died is None and self.dies(self, name):
                self.died = (name, self.t)
            if self.died is not None:
                raise type(self.error)(*self.error.args)
            return attr(*args, **kwargs)

        return call

    def connection(self):
        if self.died is not None:  # a dead link: nobody answers a new connection either
            raise ml.LinkError("no heartbeat")
        return self


class PowerCycledCopter(FakeCopter):
    """A FakeCopter that loses power ``off_after_s`` of its clock after it lands and disarms (its battery taken
    out), or when ``powers_off(copter)`` says so: from then its link is dead (``off="reset"``: every send and
    receive raises ``ConnectionResetError``, a TCP reset; ``"silent"``: nothing arrives, sends vanish, a UDP
    link) and nothing answers a new connection until ``back_after_s`` wall seconds later (None: never), when
    :meth:`connection` hands out ``reborn``, a new one of the same system id booted afresh (its mission store
    empty, its clock from 12 s), which powers off again after its own landing. ``off_wall``: the wall time it
    went off; ``connects``: how many connections were asked of it (through its first one)."""

    def __init__(self, sysid: int, *, back_after_s: float | None, off: str = "reset", off_after_s: float = 2.0,
                 powers_off: Callable | None = None, **kwargs):
        super().__init__(sysid, **kwargs)
        self.back_after_s, self.off, self.off_after_s, self.powers_off = back_after_s, off, off_after_s, powers_off
        self.kwargs, self.landed_t, self.off_wall, self.reborn, self.connects = kwargs, None, None, None, 0

    def _arrive(self):
        super()._arrive()
        if self.ever_armed and not self.armed and self.landed_t is None:
            self.landed_t = self.t

    def _catch_up(self):
        if self.off_wall is not None:
            return
        super()._catch_up()
        due = self.powers_off(self) if self.powers_off else (
            self.landed_t is not None and self.t - self.landed_t >= self.off_after_s)
        if due:
            self.off_wall, self.armed = time.monotonic(), False

    def __getattribute__(self, name):
        attr = super().__getattribute__(name)
        if name.startswith("_") or not (name.endswith("_send") or name == "recv_match"):
            return attr

        def call(*args, **kwargs):
            if self.off_wall is not None and (name != "recv_match" or not self.queue):  # what it sent arrives
                if self.off == "reset":
                    raise ConnectionResetError(104, "Connection reset by peer")
                return None
            return attr(*args, **kwargs)

        return call

    def connection(self):
        self.connects += 1
        if self.reborn is not None:
            return self.reborn.connection()
        if self.off_wall is None:
            return self
        if self.back_after_s is None or time.monotonic() - self.off_wall < self.back_after_s:
            raise ml.LinkError("no heartbeat")
        self.reborn = PowerCycledCopter(self.sysid, back_after_s=self.back_after_s, off=self.off,
                                        off_after_s=self.off_after_s, powers_off=self.powers_off, **self.kwargs)
        return self.reborn


def plan_small(regions: dict | None = None, **uav_changes):
    """The tiny three-copter scenario (its UAVs changed by ``uav_changes``, e.g. batteries, its regions by
    ``regions``, e.g. ``{"crosshatch": True}``) planned by APPA (fast: the re-plans use it too, and the vehicles
    fly on while they run): (scenario, plan document, missions)."""
    import dataclasses

    from mission.inputs.scenario_file import load_scenario
    from mission.pipeline import plan_mission

    scenario = load_scenario(SCENARIO)
    if uav_changes:
        uavs = tuple(dataclasses.replace(u, **uav_changes) for u in scenario.uavs)
        scenario = dataclasses.replace(scenario, uavs=uavs)
    if regions:
        scenario = dataclasses.replace(scenario, regions=tuple(dataclasses.replace(r, **regions)
                                                               for r in scenario.regions))
    result = plan_mission(scenario, planner="appa")
    return result.scenario, result.document, result.missions


def fly_fakes(planned, fakes: dict, on_tick=None, ask=input, **options):
    """Fly the plan ``planned`` on ``fakes`` (UAV id: FakeCopter) through the executor's ``connect`` seam
    (each connection asked of a fake gets its :meth:`FakeCopter.connection`), the operator answering ``ask``
    (with ``yes=False``): (FlightResult, what it printed)."""
    scenario, document, missions = planned
    endpoints = {uav: Endpoint(url=f"fake:{uav}", device=f"fake:{uav}") for uav in fakes}
    by_url = {f"fake:{uav}": fake for uav, fake in fakes.items()}

    def connect(endpoint, timeout_s):
        fake = by_url[endpoint.url].connection()
        fake.target_system, fake.target_component = fake.sysid, 1
        return fake

    out = io.StringIO()
    settings = {"speedup": SPEEDUP, "yes": True, "table": False, "max_wall_s": 60.0, "planner": "appa"} | options
    result = fly(scenario, document, missions, endpoints, Options(**settings), out=out, connect=connect,
                 on_tick=on_tick, ask=ask)
    return result, out.getvalue()


def fleet(missions, victim=None, kind=None, **failing) -> dict:
    """One FakeCopter per mission (system ids 1, 2, ...), ``victim``'s of class ``kind`` (default FakeCopter)
    built with ``failing`` (``rtl_after=``, ``refuse_arm=``, ...)."""
    return {m.uav.id: ((kind or FakeCopter)(k + 1, **failing) if m is victim else FakeCopter(k + 1))
            for k, m in enumerate(missions)}


def victim_of(missions):
    """The UAV with two regions and the item (row seq) halfway through the sweeps of its first."""
    victim = next(m for m in missions if len(m.passes) == 2)
    sweeps = [k + 1 for k, item in enumerate(victim.items) if item.kind == "sweep"
              and item.region == victim.passes[0].region]
    return victim, sweeps[len(sweeps) // 2]


class SilentCopter(FakeCopter):
    """A FakeCopter whose radio is out of range from ``silent[0]`` to ``silent[1]`` s of its clock after its
    mission started (``math.inf``: for good): it flies on, but nothing it says arrives meanwhile. ``sent``
    lists every send it was given, as (the name, its clock s, whether it was out of range)."""

    def __init__(self, sysid: int, *, silent: tuple[float, float], **kwargs):
        super().__init__(sysid, **kwargs)
        self.silent, self.sent = silent, []

    def out_of_range(self) -> bool:
        return self.started_t is not None and self.silent[0] <= self.t - self.started_t < self.silent[1]

    def _say(self, kind, **fields):
        if not self.out_of_range():
            super()._say(kind, **fields)

    def __getattribute__(self, name):
        attr = super().__getattribute__(name)
        if name.startswith("_") or not name.endswith("_send"):
            return attr

        def call(*args, **kwargs):
            self.sent.append((name, self.t, self.out_of_range()))
            return attr(*args, **kwargs)

        return call
