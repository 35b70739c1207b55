"""A vehicle of a flight: its life as one state machine, and its link's view apart from the executor's decisions.

A vehicle's life, one :class:`Phase` at a time (README, "Flying real vehicles")::

    waiting -> connected -> checked -> uploaded -> armed -> flying sortie k -> landed
                               |                      ^            |             |
                               v                      |            v             v
                             landed                   +-------- swapping (the battery swap, then sortie k+1;
                        (nothing to fly)                          |   ^  from landed: re-launched for work
                                                                  |   |  left to nobody)
                                                                  +---+ its link lost in the swap (powered
                                                                        off), and back on a new connection
    every phase but landed -> out (with its reason) -> back (its lost link heard again) -> landed, or out again
    landed is final but for a re-launch; out and back are never commanded again

:data:`TRANSITIONS` is that diagram and :func:`transition` the one place a phase changes: a step not in it
raises :class:`IllegalTransition`. A :class:`Vehicle` holds its :class:`State` and what the executor decided
(its mission, sorties and times); its :class:`LinkState` holds what its link said (the connection and the
latest telemetry), which only :func:`mission.fly.telemetry.message_hook` writes.
"""

from __future__ import annotations

import enum
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mission.formats.wpl import wpl_rows
from mission.model.scenario import UAV
from mission.stages.missions import UAVMission
from sim.flight import Track
from sim.items import MissionItem
from sim.wing import LEVEL_BANK_DEG

#: MAVLink's navigation commands are numbered below it, DO and condition commands above
MAV_CMD_NAV_LAST = 95
#: the track state of a sample by the kind of the item flown (:class:`sim.flight.Track`)
LEG_STATE = {"takeoff": "takeoff", "transit": "transit", "sweep": "scanning", "turn": "turn", "return": "returning",
             "wing_turn": "turning", "land": "landing"}


class Phase(enum.StrEnum):
    """Where a vehicle is in its life; equal to its name (``Phase.OUT == "out"``)."""

    WAITING = "waiting"  # not connected yet
    CONNECTED = "connected"  # heartbeat heard, telemetry asked for
    CHECKED = "checked"  # passed the pre-flight checks
    UPLOADED = "uploaded"  # its mission uploaded and verified
    ARMED = "armed"  # armed for sortie k, its mission not started yet
    FLYING = "flying"  # flying sortie k (0: a plan without sorties) in AUTO
    SWAPPING = "swapping"  # landed from sortie k-1, its sortie k uploaded, the battery swap under way (its link
    # may be down meanwhile: powered off while the battery is out, reconnected, checked and given sortie k again)
    LANDED = "landed"  # landed and disarmed (or had nothing to fly): for good, unless re-launched
    OUT = "out"  # dropped out: never commanded again
    BACK = "back"  # out with a lost link, heard again: flies on by itself, never commanded, its work not re-given


#: every legal step of a vehicle's life
TRANSITIONS: dict[Phase, frozenset[Phase]] = {
    Phase.WAITING: frozenset({Phase.CONNECTED, Phase.OUT}),
    Phase.CONNECTED: frozenset({Phase.CHECKED, Phase.OUT}),
    Phase.CHECKED: frozenset({Phase.UPLOADED, Phase.LANDED, Phase.OUT}),
    Phase.UPLOADED: frozenset({Phase.ARMED, Phase.OUT}),
    Phase.ARMED: frozenset({Phase.FLYING, Phase.OUT}),
    Phase.FLYING: frozenset({Phase.SWAPPING, Phase.LANDED, Phase.OUT}),
    Phase.SWAPPING: frozenset({Phase.ARMED, Phase.SWAPPING, Phase.OUT}),
    Phase.LANDED: frozenset({Phase.SWAPPING}),  # re-launched (mission.fly.recovery: work left to nobody)
    Phase.OUT: frozenset({Phase.BACK}),
    Phase.BACK: frozenset({Phase.LANDED, Phase.OUT}),
}
#: the data each phase holds (:class:`State`'s fields), and the data it must be given
DATA: dict[Phase, frozenset[str]] = {
    Phase.ARMED: frozenset({"sortie"}), Phase.FLYING: frozenset({"sortie"}),
    Phase.SWAPPING: frozenset({"sortie", "until_ms", "reason", "reconnect_by"}), Phase.LANDED: frozenset({"reason"}),
    Phase.OUT: frozenset({"reason", "at_ms"}), Phase.BACK: frozenset({"reason", "at_ms"}),
}
REQUIRED: dict[Phase, frozenset[str]] = {Phase.SWAPPING: frozenset({"until_ms"}), Phase.OUT: frozenset({"reason"}),
                                         Phase.BACK: frozenset({"reason"})}


class IllegalTransition(Exception):
    """A step :data:`TRANSITIONS` does not have, or data its phase does not hold; ``str()`` says which."""


@dataclass(frozen=True)
class State:
    """A phase and its data: ``sortie`` (armed, flying, swapping: the sortie, 1-based; 0 a plan without
    sorties), ``until_ms`` (swapping: the vehicle's clock when the swap ends, ms), ``reason`` (out: why;
    landed: set when it had nothing to fly, or landed after coming back; back: why it was out; swapping: why its
    link is down), ``reconnect_by`` (swapping with its link down: the wall time, ``time.monotonic()`` s, by which
    it must answer again on a new connection, else it is out; None while linked), ``at_ms`` (out,
    back: the vehicle's clock when it went out, ms; -1 before its clock was heard, None when it was not an event
    of the vehicle, as the operator's no)."""

    phase: Phase = Phase.WAITING
    sortie: int = 0
    until_ms: int | None = None
    reason: str = ""
    at_ms: int | None = None
    reconnect_by: float | None = None


def transition(state: State, phase: Phase, **data) -> State:
    """The state after ``state`` steps to ``phase`` holding ``data`` (:data:`DATA`); raises
    :class:`IllegalTransition` for a step not in :data:`TRANSITIONS`, or data missing or foreign to ``phase``."""
    if phase not in TRANSITIONS[state.phase]:
        legal = ", ".join(p for p in Phase if p in TRANSITIONS[state.phase]) or "none, it is final"
        raise IllegalTransition(f"{state.phase} -> {phase} is not a step of a vehicle's life "
                                f"(from {state.phase}: {legal})")
    foreign = sorted(set(data) - DATA.get(phase, frozenset()))
    missing = sorted(REQUIRED.get(phase, frozenset()) - set(data))
    problems = [f"{phase} holds no {', '.join(foreign)}"] if foreign else []
    problems += [f"{phase} needs {', '.join(missing)}"] if missing else []
    if problems:
        raise IllegalTransition(f"{state.phase} -> {phase}: {'; '.join(problems)}")
    return State(phase, **data)


@dataclass
class LinkState:
    """What a vehicle's link holds: the connection, and the latest of what its telemetry said (times on its
    clock, ms; positions lat/lon degrees and m above home, local m)."""

    conn: object = None
    mode: str = "?"
    armed: bool = False
    ever_armed: bool = False  # armed since this sortie's mission was loaded
    clock_ms: int | None = None
    clock_offset_ms: int = 0  # added to its time_boot_ms: its times go on over a reboot (a power-cycled swap)
    rebooted_ms: int | None = None  # a new connection's next time_boot_ms is taken to be this (then None)
    seq: int = 0  # the mission item it flies towards
    reached: set = field(default_factory=set)
    reached_ms: dict = field(default_factory=dict)  # item seq: when it was first reached
    fix: int = 0
    health: int | None = None
    battery: float | None = None  # per cent
    home: tuple | None = None  # lat, lon, alt
    position: tuple | None = None  # lat, lon, rel alt
    local: tuple | None = None  # x, y, z local m
    speed: float = 0.0  # m/s
    velocity: tuple = (0.0, 0.0)  # east, north m/s, at position_ms
    position_ms: int | None = None  # its clock when its position (local, velocity) was last heard
    course: float | None = None  # rad counter-clockwise from east, of its ground velocity (None: standing)
    roll: float = 0.0  # deg, right wing down positive (ATTITUDE, asked of fixed wings and VTOLs)
    yaw: float | None = None  # deg clockwise from north, where its nose points (ATTITUDE)
    vehicle_type: int | None = None  # its autopilot's MAV_TYPE, from its heartbeat
    texts: deque = field(default_factory=lambda: deque(maxlen=3))
    prearm: deque = field(default_factory=lambda: deque(maxlen=1))  # the last PreArm:/Arm: text
    last_wall: float = 0.0  # wall s (time.monotonic) of its last message
    lost_wall: float | None = None  # wall s it was marked out for silence (heard after it: it is back)
    clock_rate: float | None = None  # autopilot s per wall s, as measured (a simulation's real speed-up)
    rate_mark: tuple | None = None  # (wall s, clock ms) the next measure of the rate starts from
    samples: list = field(default_factory=list)  # its mission's track: (t s, x, y, z, speed, seq, roll deg)
    fence_breaches: int = 0  # FENCE_STATUS breach_count, the most it said

    def relinked(self, now_wall: float, speedup: float) -> LinkState:
        """The state of a new connection to the same vehicle, not yet open (after its link was lost in a battery
        swap, perhaps powered off): nothing it said before is kept but its clock's rate (its clock unknown until
        heard), and its clock goes on from where it was last heard plus the wall time since at that rate
        (``speedup`` until measured; a rebooted autopilot's ``time_boot_ms`` starts again near 0; one merely
        unheard goes on as it was)."""
        rate = self.clock_rate or speedup
        estimate = None if self.clock_ms is None else self.clock_ms + round(1000 * rate * (now_wall - self.last_wall))
        return LinkState(conn=None, clock_offset_ms=self.clock_offset_ms,
                         rebooted_ms=estimate, last_wall=now_wall, clock_rate=self.clock_rate)

    def new_sortie(self) -> None:
        """Forget the last sortie's progress and track (its mission replaced on the ground)."""
        self.samples, self.reached, self.reached_ms = [], set(), {}
        self.seq, self.ever_armed = 0, False


@dataclass(frozen=True)
class FlownSortie:
    """A sortie a vehicle finished: its track, the regions it holds and those it completed, its times (the
    vehicle's clock, ms)."""

    track: Track
    regions: tuple[str, ...]
    done: tuple[str, ...]
    takeoff_ms: int | None
    landed_ms: int | None


@dataclass
class Vehicle:
    """One UAV of the flight: its :class:`State`, its mission (items and the wire rows of
    :func:`mission.formats.wpl.wpl_rows`), its sorties, its times on its own clock (ms) and what the simulator
    and the plan expect of it (s); ``link`` is what its link said."""

    uav: UAV
    url: str
    mission: UAVMission | None
    sysid: int | None = None  # the system id it answered with first (a new connection must find the same)
    rows: list = field(default_factory=list)
    items: list = field(default_factory=list)
    state: State = field(default_factory=State)
    link: LinkState = field(default_factory=LinkState)
    t0_ms: int | None = None  # the first take-off command: time 0 of all its times
    takeoff_ms: int | None = None  # this sortie's take-off command
    landed_ms: int | None = None
    sortie: int = 0  # the sortie whose mission is loaded, 1-based (0: a plan without sorties)
    queue: list = field(default_factory=list)  # the sorties' missions still to fly after this one
    flown: list = field(default_factory=list)  # the finished sorties, FlownSortie
    regions_done: list = field(default_factory=list)
    sim_flight: object = None  # the simulator's flight of its mission (item times), or None
    start_delay_s: float = 0.0  # held back this long after the fleet's first take-off, for separation (plan.json)
    fence: list = field(default_factory=list)  # its geofence's rows (mission.formats.fence.fence_rows), to upload
    fence_params: dict = field(default_factory=dict)  # the fence parameters it changed: name -> [before, after]
    predicted_s: float | None = None  # the plan's predicted and simulated finish of this mission
    simulated_s: float | None = None
    terrain: object = None  # the scenario's Terrain (mission.model.terrain), or None: its rows' altitudes over it
    terrain_frame: bool = False  # its rows above the ground (frame 10, served terrain), not AMSL (plan.json)
    sim_start_s: float = 0.0  # when its sim_flight starts on its clock, s (a re-launch's: after its first flights)
    added_sorties: int = 0  # sorties its re-launches added to its plan's
    relaunch_sortie: int | None = None  # the sortie its last re-launch began with
    relaunched_for: tuple[str, ...] = ()  # the regions of its last re-launch

    @property
    def id(self) -> str:
        return self.uav.id

    @property
    def status(self) -> Phase:
        """Its phase (equal to the phase's name: ``v.status == "out"``)."""
        return self.state.phase

    @property
    def reason(self) -> str:
        """Why it is out (or landed with nothing to fly); empty otherwise."""
        return self.state.reason

    def move(self, phase: Phase, **data) -> None:
        """Step to ``phase`` holding ``data`` (:func:`transition`); an illegal step raises naming the vehicle."""
        try:
            self.state = transition(self.state, phase, **data)
        except IllegalTransition as exc:
            raise IllegalTransition(f"{self.id}: {exc}") from None

    def mark_out(self, reason: str, out) -> None:
        """Step out for ``reason`` at its clock now, and say so on ``out``."""
        self.move(Phase.OUT, reason=reason, at_ms=self.link.clock_ms if self.link.clock_ms is not None else -1)
        print(f"{self.id}: OUT: {reason}", file=out)

    def lose(self, why: str, out) -> None:
        """Its link is lost (``why``: silent, reset, closed, unplugged): out as ``link lost (why)`` unless it is
        out or landed already (a vehicle back goes out again, keeping when it first went out)."""
        if self.status is Phase.BACK:
            self.move(Phase.OUT, reason=f"link lost again ({why}) after {self.reason}", at_ms=self.state.at_ms)
            print(f"{self.id}: OUT again: link lost ({why})", file=out)
        elif self.status not in (Phase.OUT, Phase.LANDED):
            self.mark_out(f"link lost ({why})", out)

    @property
    def airborne(self) -> bool:
        """Whether it was armed when last heard (in the air, or about to be)."""
        return self.link.armed and self.status is not Phase.LANDED

    @property
    def level_bank(self) -> float | None:
        """The bank, degrees, from which a fixed wing's or VTOL's camera looks off its strip (None: a
        multirotor's gimbal holds it level)."""
        return LEVEL_BANK_DEG if self.uav.fixed_wing else None

    def banked_line_s(self) -> float:
        """Seconds of its mission's sweep lines it flew banked :attr:`level_bank` or more (its camera off the
        strip), from its telemetry over all its sorties."""
        track = self.track()
        banked = (track.state[:-1] == "turning") & (track.region[:-1] != "")  # a sweep leg's sample, banked
        return float(np.diff(track.t)[banked].sum())

    def t(self, ms: int | None = None) -> float | None:
        """Seconds since its first take-off command on its own clock (``ms`` default: now)."""
        ms = self.link.clock_ms if ms is None else ms
        return None if ms is None or self.t0_ms is None else (ms - self.t0_ms) / 1000.0

    def set_items(self, items: Sequence[MissionItem], origin) -> None:
        self.items = list(items)
        self.rows = wpl_rows(origin, self.items, home=self.mission.home, terrain=self.terrain,
                             terrain_frame=self.terrain_frame)

    def load_mission(self, origin) -> None:
        """Its mission's items, or in a plan of several sorties the first sortie's, the others queued."""
        sorties = [s.mission for s in self.mission.sorties] if len(self.mission.sorties) > 1 else []
        self.set_items(sorties[0].items if sorties else self.mission.items, origin)
        self.sortie, self.queue = (1, sorties[1:]) if sorties else (0, [])

    @property
    def sorties(self) -> int:
        """How many sorties its plan and its re-launches have (0: one flight, no sorties)."""
        return max(len(self.mission.sorties), 1) + self.added_sorties if self.sortie else 0

    def relaunch(self, missions: Sequence[UAVMission], origin, regions: Sequence[str]) -> None:
        """Load ``missions`` (the sorties of a re-launch for ``regions``, flown from its base) after the flight
        it landed from, which is kept as a sortie flown (a plan without sorties: its one flight is sortie 1)."""
        self.sortie = self.sortie or 1
        self.added_sorties += len(missions)
        self.relaunched_for = tuple(regions)
        self.queue = list(missions)
        self.end_sortie(origin)
        self.relaunch_sortie = self.sortie

    def last_scan_seq(self) -> int | None:
        """The row of the last navigation item of a region, or None: its reaching is the UAV's finish, as the
        simulator's (:func:`sim.flight.finish_time`) and so the plan's. That is the last sweep point, or the
        run-out after the last line: a fixed wing's or VTOL's, or a multirotor's with a ``turnaround``."""
        scans = [k + 1 for k, item in enumerate(self.items)
                 if item.region and int(item.command) < MAV_CMD_NAV_LAST]
        return scans[-1] if scans else None

    def next_nav_seq(self, seq: int) -> int:
        """The row of the first navigation item after row ``seq`` (the one flown once ``seq`` is reached; DO
        items between them run at once), or ``seq + 1`` past the end."""
        for k in range(seq + 1, len(self.items) + 1):
            if int(self.items[k - 1].command) < MAV_CMD_NAV_LAST:
                return k
        return seq + 1

    def region_of(self, seq: int) -> str | None:
        return self.items[seq - 1].region if 1 <= seq <= len(self.items) else None

    def done_regions(self) -> list[str]:
        """Regions of the mission loaded now whose last sweep or turn waypoint it has reached (none before it
        takes off: what the autopilot says is current then belongs to an earlier mission)."""
        if self.takeoff_ms is None:
            return []
        reached = max(max(self.link.reached, default=0), self.link.seq - 1)
        done = []
        for region in item_regions(self.items):
            scans = [k + 1 for k, i in enumerate(self.items) if i.region == region and i.kind in ("sweep", "turn")]
            if scans and reached >= scans[-1]:
                done.append(region)
        return done

    def done_over_sorties(self) -> list[str]:
        """Regions it has completely flown, over all its sorties: a region split across sorties once every
        sortie holding a part of it has flown its part (sorties not flown yet count as not done)."""
        sorties = [(f.regions, f.done) for f in self.flown]
        sorties.append((item_regions(self.items), tuple(self.done_regions())))  # the one loaded now
        sorties += [(item_regions(m.items), ()) for m in self.queue]
        regions = dict.fromkeys(r for held, _ in sorties for r in held)
        return [r for r in regions if all(r in done for held, done in sorties if r in held)]

    def track(self) -> Track:
        """Its flown track over all its sorties (local m, autopilot s) with the state of the leg each sample
        was on."""
        tracks = [f.track for f in self.flown] + [track_of(self.link.samples, self.items, self.level_bank)]
        if len(tracks) == 1:
            return tracks[0]
        return Track(*(np.concatenate([getattr(t, name) for t in tracks]) for name in
                       ("t", "x", "y", "z", "speed", "state", "region")))

    def end_sortie(self, origin) -> None:
        """Keep the sortie it landed from (:class:`FlownSortie`) and load the next one's mission."""
        self.flown.append(FlownSortie(track_of(self.link.samples, self.items, self.level_bank),
                                      item_regions(self.items),
                                      tuple(self.done_regions()), self.takeoff_ms, self.landed_ms))
        self.set_items(self.queue.pop(0).items, origin)
        self.sortie += 1
        self.link.new_sortie()
        self.takeoff_ms = None


def item_regions(items: Sequence[MissionItem]) -> tuple[str, ...]:
    """The regions ``items`` fly, in their order."""
    return tuple(dict.fromkeys(i.region for i in items if i.region))


def track_of(samples: Sequence[tuple], items: Sequence[MissionItem], level_bank: float | None = None) -> Track:
    """The track of telemetry ``samples`` ``(t s, x, y, z, speed, seq, roll deg)`` flying ``items``; with
    ``level_bank`` (degrees) a sweep sample banked that much or more is ``"turning"``, its camera off the strip,
    as the fixed-wing simulator counts it (:mod:`sim.fixed_wing`)."""
    if not samples:
        empty = np.zeros(0)
        return Track(empty, empty, empty, empty, empty, np.zeros(0, dtype="<U10"), np.zeros(0, dtype="<U64"))
    s = np.asarray([row[:5] for row in samples], float)
    state, region = [], []
    for row in samples:
        seq = row[5]
        item = items[seq - 1] if 1 <= seq <= len(items) else None
        leg = LEG_STATE.get(item.kind, "transit") if item else "takeoff"
        if leg == "scanning" and level_bank is not None and abs(row[6]) >= level_bank:
            leg = "turning"
        state.append(leg)
        region.append(item.region or "" if item and item.kind in ("sweep", "turn") else "")
    return Track(s[:, 0], s[:, 1], s[:, 2], s[:, 3], s[:, 4], np.asarray(state), np.asarray(region, dtype=object))


def simulated_end(flight, objective: str) -> float:
    """When the simulated ``flight`` ends by the plan's ``objective``, s: its landing for ``landed``, its last
    sweep point otherwise (what the plan's ``finish_s``, the predicted time, counts too)."""
    return float(flight.landed_s if objective == "landed" else flight.finish_s)
