"""Fly a saved plan on autopilots: pre-flight checks, upload and verify, arm, monitor, recover, verify coverage.

The executor behind ``python -m mission fly`` (README, "Flying real vehicles"). :func:`fly` runs the phases in
turn, each moving vehicles along their life (:mod:`mission.fly.vehicle`, the one state machine); the MAVLink I/O
is :mod:`mission.fly.link`'s and the take-overs :mod:`mission.fly.recovery`'s. Times are the autopilots' own
clocks (``time_boot_ms``), from each vehicle's take-off command; the wall clock only bounds how long to wait
for a vehicle that says nothing (scaled by ``speedup`` for simulated vehicles).
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial

from mission.fly import link as ml
from mission.fly import swap, telemetry, terrain
from mission.fly.geofence import fence_up
from mission.fly.preflight import VehicleClock, last_text, preflight
from mission.fly.recovery import Takeovers, hand_out_before_takeoff, recover
from mission.fly.relaunch import relaunch, say_unflown
from mission.fly.report import briefing, flight_entry, operator_yes, print_table
from mission.fly.vehicle import Phase, Vehicle, simulated_end
from mission.formats.fence import fence_rows, fence_shapes
from mission.model.geodesy import Origin
from mission.model.scenario import Scenario, require_origin
from mission.stages.missions import UAVMission
from sim import COVERAGE_MIN
from sim.coverage import coverage_of

log = logging.getLogger(__name__)

#: the safety checks' defaults: a home within this of the scenario's base, m
HOME_RADIUS_M = 30.0
#: autopilot seconds without any message after which a vehicle is lost
LINK_TIMEOUT_S = 10.0
#: autopilot seconds a vehicle may take to become armable (EKF, GPS) before it is refused
PREFLIGHT_TIMEOUT_S = 90.0
#: the least wall time any of these waits lasts, s (a loaded machine may run a simulation slower than asked)
MIN_WALL_WAIT_S = 5.0
#: autopilot seconds past its swap time a vehicle whose link was lost in its battery swap may take to answer
SWAP_MARGIN_S = 300.0
#: the mode each airframe arms in before AUTO: one a pilot can take over in if AUTO is refused (a plane that
#: landed from a sortie stands in RTL, which ArduPlane does not arm in)
ARMING_MODE = {"multirotor": "GUIDED", "fixed_wing": "FBWA", "vtol": "QHOVER"}


@dataclass
class Options:
    """How to fly: the safety limits (autopilot seconds and metres), the simulated clock's ``speedup``,
    ``recover``, ``relaunch`` (work left to nobody in the air flown by vehicles landed, :mod:`mission.fly.relaunch`),
    ``yes`` (no confirmation), the planner the re-plans use, ``leave_airborne``: end once no
    vehicle flies its mission, not waiting for those out or back still in the air to land, and
    ``swap_margin_s``: how long past its ``swap_time`` a vehicle whose link was lost in its battery swap (powered
    off) may take to answer again before it is out (autopilot s, as wall time scaled by ``speedup``)."""

    home_radius_m: float = HOME_RADIUS_M
    link_timeout_s: float = LINK_TIMEOUT_S
    preflight_timeout_s: float = PREFLIGHT_TIMEOUT_S
    speedup: float = 1.0
    recover: bool = True
    relaunch: bool = True
    yes: bool = False
    planner: str = "best"
    seed: int = 0
    objective: str = "scanned"
    max_wall_s: float | None = None
    table: bool = True
    leave_airborne: bool = False
    swap_margin_s: float = SWAP_MARGIN_S

    def wall(self, autopilot_s: float) -> float:
        """Wall seconds to wait for ``autopilot_s`` of a vehicle's clock."""
        return max(autopilot_s / max(self.speedup, 1e-9), MIN_WALL_WAIT_S)


@dataclass
class FlightResult:
    """What :func:`fly` did: per vehicle its final state, the coverage of every region from the flown tracks,
    the recoveries, and the ``flight.json`` document."""

    vehicles: list
    coverage: dict
    recovered: list
    document: dict
    tracks: dict


@dataclass
class _Run:
    """What every phase of one flight reads: its inputs, the operator (``out``, ``ask``), the recording, the
    take-overs so far, and how to reach the vehicles again (``endpoints``, ``reconnect(endpoint, timeout_s=)``,
    the wall time of each one's next attempt in ``retry_at``)."""

    scenario: Scenario
    document: Mapping
    options: Options
    origin: Origin
    out: object
    ask: Callable
    recorder: object
    takeovers: Takeovers = field(default_factory=Takeovers)
    tlog_dir: object = None
    started_wall: float = 0.0  # wall s the first take-offs were commanded at
    endpoints: Mapping = field(default_factory=dict)
    reconnect: Callable = partial(ml.connect, retries=0)
    retry_at: dict = field(default_factory=dict)


def fly(scenario: Scenario, document: Mapping, missions: Sequence[UAVMission], endpoints: Mapping[str, ml.Endpoint],
        options: Options, *, recorder=None, tlog_dir=None, on_tick: Callable | None = None,
        out=None, ask=input, connect: Callable | None = None) -> FlightResult:
    """Fly ``missions`` (one per UAV of the plan; those with items and an endpoint fly) and return what happened.

    ``endpoints`` maps UAV ids to their links; ``recorder`` (:class:`viz.flight.FlightRecorder`) records live;
    ``tlog_dir`` receives one ``<uav>.tlog`` per vehicle; ``on_tick(vehicles)`` is called every monitor round
    (tests use it to fail a vehicle); ``out`` gets the progress lines (default: ``sys.stdout`` when called, not
    the one there was at import); ``ask`` asks the operator (skipped with ``options.yes``); ``connect(endpoint,
    timeout_s=...)`` opens a link (default :func:`mission.fly.link.connect`; tests give in-memory vehicles).
    """
    run = _Run(scenario, document, options, require_origin(scenario), sys.stdout if out is None else out, ask,
               recorder, tlog_dir=tlog_dir, endpoints=endpoints, **({"reconnect": connect} if connect else {}))
    started = time.monotonic()
    vehicles = _vehicles(run, missions)
    for v in vehicles:
        _guarded(run, v, _connect, endpoints[v.id], connect or ml.connect)
    for v in _in(vehicles, Phase.CONNECTED):
        _guarded(run, v, preflight)
    hand_out_before_takeoff(scenario, missions, endpoints, vehicles, options, run.origin,
                            run.takeovers, run.out)
    handled = {v.id for v in _in(vehicles, Phase.OUT)}  # their work was dealt with before take-off
    for v in _in(vehicles, Phase.CHECKED):
        _guarded(run, v, _upload)
    confirmed = _confirmed(run, _in(vehicles, Phase.UPLOADED))
    for v in confirmed:
        if v.start_delay_s > 0:
            print(f"{v.id}: held back {v.start_delay_s:g} s for separation (start_delay_s)", file=run.out)
            continue
        _guarded(run, v, _arm_and_start)
    # the held-back ones count their delays from the last take-off command of the others (they are armed one
    # after another, which a plan's take-offs at once do not allow for): never sooner than planned after any
    run.started_wall = time.monotonic()
    if recorder is not None:
        recorder.flying(vehicles)
    _monitor(run, vehicles, handled, on_tick, started)
    if options.table:
        print_table(vehicles, run.out)
    return _finish(run, vehicles)


def _in(vehicles: Sequence[Vehicle], phase: Phase) -> list[Vehicle]:
    return [v for v in vehicles if v.status is phase]


def _guarded(run: _Run, v: Vehicle, step: Callable, *args) -> None:
    """``step(run, v, *args)``, one step of ``v``'s life; a link that fails meanwhile (:class:`LinkLost`, any
    send or receive) marks ``v`` out as lost and hangs its link up, as a silent link does (in its battery swap:
    as expected, :func:`mission.fly.swap.power_off`)."""
    try:
        step(run, v, *args)
    except ml.LinkLost as exc:
        if v.status is Phase.SWAPPING:
            swap.power_off(run, v, exc)
        else:
            ml.lose_link(v, exc, run.out)


# -- before take-off ------------------------------------------------------------------------------------------

def _vehicles(run: _Run, missions: Sequence[UAVMission]) -> list[Vehicle]:
    """A vehicle per mission with an endpoint, its mission loaded, its start delay and the simulator's flight
    of it."""
    vehicles = []
    delays = {u["id"]: u.get("start_delay_s") for u in run.document.get("uavs", [])}
    for m in missions:
        if m.uav.id not in run.endpoints:
            if m.items:
                log.warning("%s has a mission but no --vehicle: its regions %s", m.uav.id,
                            "go to the others" if run.options.recover else "stay unflown (--no-recover)")
            continue
        v = Vehicle(uav=m.uav, url=run.endpoints[m.uav.id].url, mission=m, terrain=run.scenario.terrain,
                    start_delay_s=float(delays.get(m.uav.id) or 0.0), terrain_frame=terrain.in_frame(run.document))
        v.load_mission(run.origin)
        v.fence = fence_rows(fence_shapes(run.origin, run.scenario.airspace, m.uav.altitude))
        vehicles.append(v)
    if vehicles:
        from sim.run import simulate_missions

        flights = {f.uav: f for f in simulate_missions(run.scenario, [v.mission for v in vehicles],
                                                          coverage=False).flights}
        predicted = {u["id"]: u.get("finish_s") for u in run.document.get("uavs", [])}
        for v in vehicles:
            v.sim_flight = flights.get(v.id)
            v.predicted_s = predicted.get(v.id)
            v.simulated_s = (simulated_end(v.sim_flight, run.options.objective)
                             if v.sim_flight is not None and v.items else None)
    return vehicles


def _connect(run: _Run, v: Vehicle, endpoint: ml.Endpoint, connect: Callable) -> None:
    """Open ``v``'s link (its telemetry into ``v.link``, its messages into ``run.tlog_dir/<uav>.tlog``)."""
    options = run.options
    try:
        conn = connect(endpoint, timeout_s=options.wall(options.link_timeout_s))
    except ml.LinkError as exc:
        v.mark_out(f"no link: {exc}", run.out)
        return
    v.sysid = getattr(conn, "target_system", None)
    heartbeat = getattr(conn, "messages", {}).get("HEARTBEAT")
    v.link.vehicle_type = int(heartbeat.type) if heartbeat is not None else None
    telemetry.attach(run, v, conn)
    v.move(Phase.CONNECTED)


def _upload(run: _Run, v: Vehicle) -> None:
    """Upload and verify ``v``'s mission (landed at once with nothing to fly)."""
    if not v.items:
        v.move(Phase.LANDED, reason="nothing to fly")
        return
    try:
        ml.upload_verified(v.link.conn, v.rows)
    except ml.LinkLost:
        raise
    except ml.LinkError as exc:
        v.mark_out(f"upload failed: {exc}", run.out)
        return
    print(f"{v.id}: mission of {len(v.rows)} items uploaded and verified", file=run.out)
    if v.fence and not fence_up(run, v):
        return
    v.move(Phase.UPLOADED)


def _confirmed(run: _Run, uploaded: list[Vehicle]) -> list[Vehicle]:
    """The vehicles the operator lets fly (all with ``options.yes``; the others out, not to be recovered)."""
    if not uploaded or run.options.yes:
        return uploaded
    print(briefing(uploaded, run.document), file=run.out)
    if operator_yes(run, f"arm and fly {len(uploaded)} vehicle(s)? [y/N] "):
        return uploaded
    for v in uploaded:
        v.move(Phase.OUT, reason="not confirmed by the operator")
    print("not confirmed: nothing armed", file=run.out)
    return []


def _arm_and_start(run: _Run, v: Vehicle) -> None:
    """The mode it arms in (:data:`ARMING_MODE`), arm (retried while the autopilot is not ready), AUTO (a
    plane's take-off starts here), MISSION_START; marks ``v`` out otherwise."""
    conn, out, kind = v.link.conn, run.out, v.link.vehicle_type
    arming = ARMING_MODE[v.uav.airframe]
    if not ml.set_mode(conn, arming, vehicle_type=kind):
        v.mark_out(f"did not switch to {arming}", out)
        return
    clock = VehicleClock(v, run.options, 30.0)
    result = -1
    while not clock.expired():
        result = ml.command(conn, ml.CMD_COMPONENT_ARM_DISARM, 1.0)
        if result == 0:
            break
        time.sleep(0.2)
    if result != 0:
        said = f": {last_text(v)}" if v.link.texts else ""
        v.mark_out(f"did not arm (MAV_RESULT {result}){said}", out)
        return
    v.move(Phase.ARMED, sortie=v.sortie)
    if not ml.set_mode(conn, "AUTO", vehicle_type=kind):
        v.mark_out("did not switch to AUTO", out)
        return
    if v.t0_ms is None:
        v.t0_ms = v.link.clock_ms  # times are from the first take-off command, over all sorties
    v.takeoff_ms = v.link.clock_ms
    result = ml.command(conn, ml.CMD_MISSION_START, 0.0, 0.0)
    if result != 0:
        v.mark_out(f"MISSION_START refused (MAV_RESULT {result})", out)
        return
    v.move(Phase.FLYING, sortie=v.sortie)
    what = f"sortie {v.sortie} of {v.sorties}" if v.sortie else "mission"
    print(f"{v.id}: armed, AUTO, {what} started", file=out)


# -- in flight ------------------------------------------------------------------------------------------------

def _monitor(run: _Run, vehicles: Sequence[Vehicle], handled: set[str], on_tick: Callable | None,
             started: float) -> None:
    """Until no vehicle flies or swaps, nor (unless ``options.leave_airborne``) is out or back in the air on a
    link still open: read every link, move each vehicle on, recover the work of those newly out (not in
    ``handled``: ids; a vehicle back is never recovered twice), redraw the table."""
    options, out, last_table, waiting = run.options, run.out, 0.0, set()
    while any(_watched(v, options) or _held(v) for v in vehicles):
        for v in [v for v in vehicles if _held(v)]:
            if v.link.conn is not None:
                _guarded(run, v, _read)
            due = run.started_wall + v.start_delay_s / max(options.speedup, 1e-9)
            if v.status is Phase.UPLOADED and time.monotonic() >= due:
                _guarded(run, v, _arm_and_start)
        for v in _in(vehicles, Phase.SWAPPING):  # before the reads: an attempt waits, the others' links fill up
            if v.link.conn is None:
                _guarded(run, v, swap.reconnect)
        for v in vehicles:
            if v.link.conn is not None and v.status in (Phase.FLYING, Phase.SWAPPING, Phase.OUT, Phase.BACK):
                _guarded(run, v, _read)
        for v in vehicles:
            if v.status is Phase.FLYING:
                _guarded(run, v, _check)
            elif v.status is Phase.SWAPPING and v.link.conn is not None:
                _swapping(run, v)
            elif v.status is Phase.OUT and v.link.lost_wall is not None and v.link.last_wall > v.link.lost_wall:
                _back(run, v)
            elif v.status is Phase.BACK:
                _check_back(run, v)
        _say_waiting(run, vehicles, waiting)
        # a taker whose link fails while its amendment goes up is out in turn: its work is handed on at once
        while newly_out := [v for v in _in(vehicles, Phase.OUT) if v.state.at_ms is not None and v.id not in handled]:
            handled.update(v.id for v in newly_out)
            if options.recover:
                recover(run.scenario, newly_out, vehicles, options, run.origin, run.takeovers, out)
        if run.takeovers.waiting and options.recover and options.relaunch:
            relaunch(run, vehicles)
        if on_tick is not None:
            on_tick(vehicles)
        now = time.monotonic()
        if options.table and now - last_table >= (0.5 if getattr(out, "isatty", lambda: False)() else 5.0):
            print_table(vehicles, out)
            last_table = now
        if options.max_wall_s is not None and now - started > options.max_wall_s:
            for v in vehicles:
                if v.status in (Phase.FLYING, Phase.SWAPPING, Phase.BACK):
                    v.mark_out(f"still {v.status} after {options.max_wall_s:g} s wall (monitor stopped)", out)
            break
        time.sleep(0.02)
    say_unflown(run)
    for v in vehicles:
        if v.status in (Phase.OUT, Phase.BACK) and v.airborne:
            how = ("its link closed: it cannot be watched" if v.link.conn is None
                   else "left flying (--leave-airborne)" if options.leave_airborne
                   else "silent past the end of its mission: no longer waited for" if v.link.lost_wall is not None
                   else "the monitor stopped (its wall-time limit)")
            print(f"{v.id}: last heard armed in {v.link.mode} at item {v.link.seq}: {how}", file=out)


def _held(v: Vehicle) -> bool:
    """Whether ``v`` waits on the ground for its start delay (uploaded and confirmed, not armed yet)."""
    return v.status is Phase.UPLOADED and v.start_delay_s > 0  # arming moves it on, a refusal out


def _watched(v: Vehicle, options: Options) -> bool:
    """Whether the monitor goes on for ``v``: it flies or swaps, or it is out or back, in the air (armed when
    last heard) on a link still open, and ``options.leave_airborne`` is not set; one out for a silent link only
    while it could still be flying (:func:`_may_fly_on`)."""
    if v.status in (Phase.FLYING, Phase.SWAPPING):
        return True
    if options.leave_airborne or v.status not in (Phase.OUT, Phase.BACK) or v.link.conn is None or not v.airborne:
        return False
    return v.link.lost_wall is None or _may_fly_on(v, options)


def _may_fly_on(v: Vehicle, options: Options) -> bool:
    """Whether ``v``, silent since it went out, may still be in the air: its clock (at the rate it ran) has not
    passed the simulated landing of its mission, plus the link timeout, since it was last heard."""
    link = v.link
    silent_s = (time.monotonic() - link.lost_wall) * (link.clock_rate or options.speedup)
    landing = v.sim_start_s + simulated_end(v.sim_flight, "landed") if v.sim_flight is not None else 0.0
    lost_at = v.t(v.state.at_ms if v.state.at_ms is not None else -1) or 0.0
    return silent_s <= max(landing - lost_at, 0.0) + options.link_timeout_s


def _say_waiting(run: _Run, vehicles: Sequence[Vehicle], said: set[str]) -> None:
    """Once per vehicle, when it alone keeps ``fly`` going: that it waits for it to land, and how not to."""
    if any(v.status in (Phase.FLYING, Phase.SWAPPING) for v in vehicles):
        return
    for v in vehicles:
        if v.id not in said and _watched(v, run.options):
            said.add(v.id)
            print(f"waiting for {v.id} ({v.status}: {v.reason}) to land: it was armed in {v.link.mode} when last "
                  "heard (--leave-airborne ends the flight without waiting)", file=run.out)


def _back(run: _Run, v: Vehicle) -> None:
    """``v``, out with a lost link, is heard again: back, said (what it does, who flies its work), never
    commanded (it flies its own mission, or whatever its pilot or failsafe does), its work not given again."""
    link = v.link
    v.move(Phase.BACK, reason=v.reason, at_ms=v.state.at_ms)
    link.lost_wall = None
    doing = (f"flying its own mission in {link.mode}" if link.armed and link.mode == "AUTO" else
             f"in {link.mode}, {'armed' if link.armed else 'disarmed'}")
    taken = [f"{', '.join(r['regions'])} by {r['to']}" for r in run.takeovers.recovered if r["from"] == v.id]
    whose = f"its work is flown by the others ({'; '.join(taken)})" if taken else "nobody took its work"
    text = (f"{v.id} is back, {doing} at item {link.seq} of {len(v.rows) - 1} ({v.reason}); {whose}; "
            "it is not commanded")
    print(text, file=run.out)
    log.warning("%s", text)
    if run.recorder is not None and v.t() is not None:
        run.recorder.event(v.id, v.t(), text)


def _check_back(run: _Run, v: Vehicle) -> None:
    """A vehicle back: out again when its link is lost again, landed once it disarms."""
    if not telemetry.link_alive(v, run.options.link_timeout_s, run.options.speedup, run.out):
        return
    if not v.link.armed:
        v.landed_ms = v.link.clock_ms
        v.move(Phase.LANDED, reason=f"back after {v.reason}; landed by itself")
        print(f"{v.id}: landed and disarmed{'' if v.t() is None else f' at {v.t():.1f} s'} (back after it was "
              "out: its work was not given again)", file=run.out)


def _read(run: _Run, v: Vehicle) -> None:
    """Read ``v``'s link; one failing just after it was heard landed from its mission (disarmed, and powered off
    at once) lands it first: landed for good, or in its battery swap, which takes the loss as expected."""
    try:
        ml.drain(v.link.conn)
    except ml.LinkLost:
        if v.status is Phase.FLYING and _finished(v):
            _land(run, v, upload=False)
        raise


def _finished(v: Vehicle) -> bool:
    """Whether ``v`` was heard disarmed after it armed, at the end of its mission."""
    link, last = v.link, len(v.rows) - 1
    return not link.armed and link.ever_armed and (link.seq >= last or last in link.reached)


def _land(run: _Run, v: Vehicle, *, upload: bool = True) -> None:
    """``v`` landed at the end of its mission: its battery swap if sorties are left (``upload``: its next
    sortie's mission uploaded at once), landed for good otherwise."""
    v.landed_ms = v.link.clock_ms
    if v.queue:
        swap.end_sortie(run, v, upload=upload)
        return
    v.move(Phase.LANDED)
    print(f"{v.id}: landed and disarmed at {v.t():.1f} s", file=run.out)


def _check(run: _Run, v: Vehicle) -> None:
    """Landed (then its battery swap, if sorties are left), lost, or off its mission."""
    link, out, last = v.link, run.out, len(v.rows) - 1
    if not telemetry.link_alive(v, run.options.link_timeout_s, run.options.speedup, out):
        return
    if not link.armed and link.ever_armed:
        if _finished(v):
            _land(run, v)
        else:
            v.mark_out(f"disarmed at item {link.seq} of {last} before finishing", out)
        return
    if link.armed and link.mode != "AUTO":
        v.mark_out(f"left its mission: mode {link.mode} at item {link.seq} of {last}", out)


def _swapping(run: _Run, v: Vehicle) -> None:
    """A vehicle in its battery swap, linked: its link lost (silent, or closed by the vehicle) is a power-off
    (:func:`mission.fly.swap.power_off`); once its swap time has passed on its clock, its next sortie."""
    why = telemetry.silence(v.link, run.options.link_timeout_s, run.options.speedup)
    if why is not None:
        swap.power_off(run, v, why)
    elif v.state.reconnect_by is None and v.link.clock_ms >= v.state.until_ms:
        _guarded(run, v, _next_sortie)


def _next_sortie(run: _Run, v: Vehicle) -> None:
    """After the swap (confirmed by the operator unless ``options.yes``, or the re-launch of a vehicle without a
    battery to swap, confirmed already): arm ``v`` and start its next sortie."""
    asked = v.sortie == v.relaunch_sortie and v.uav.endurance is None
    if not run.options.yes and not asked and not operator_yes(
            run, f"{v.id}: battery swapped? arm and fly sortie {v.sortie} of {v.sorties} [y/N] "):
        v.mark_out(f"sortie {v.sortie} of {v.sorties} not confirmed by the operator", run.out)
        return
    _arm_and_start(run, v)


# -- the end --------------------------------------------------------------------------------------------------

def _finish(run: _Run, vehicles: Sequence[Vehicle]) -> FlightResult:
    """Read the links a last time and close them; the coverage of the flown tracks and ``flight.json``."""
    from mission.formats.flight_file import flight_document

    tracks, entries = {}, []
    for v in vehicles:
        if v.link.conn is not None:
            _guarded(run, v, _read)
        tracks[v.id] = v.track()
        if v.status is not Phase.OUT or not v.regions_done:
            v.regions_done = v.done_over_sorties()
        entries.append(flight_entry(v))
        ml.hang_up(v.link)
    widths = {u.id: u.scan_width for u in run.scenario.uavs}
    coverage = coverage_of(((tracks[v.id], widths[v.id]) for v in vehicles),
                           {r.id: r.polygon for r in run.scenario.regions})
    doc = flight_document(run.scenario.name, entries, coverage, run.takeovers.recovered, coverage_min=COVERAGE_MIN,
                          objective=str(run.document.get("objective", "scanned")))
    if run.recorder is not None:
        run.recorder.finish(tracks, doc)
    return FlightResult(vehicles=vehicles, coverage=coverage, recovered=run.takeovers.recovered, document=doc,
                        tracks=tracks)
