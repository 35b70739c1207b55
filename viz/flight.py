"""The live recording of a real flight (``python -m mission fly``): the plan's scene, then every vehicle's flown
track, camera footprint and state as telemetry arrives, on the ``flight_time`` timeline (autopilot seconds
since each vehicle's take-off command), into ``DIR/flight.rrd`` and, with ``spawn``, a live viewer.

Reuses :func:`viz.scene.log_scene` for the plan (regions, planned paths); the flown part lives under
``world/flown/<uav>`` so plan and flight show side by side.
"""

from __future__ import annotations

import logging
import threading
import time
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mission.errors import OutputError
from mission.formats.flight_file import FlightFile, as_flight_file
from mission.formats.plan_file import PlanFile
from viz import terrain as draped
from viz.recording import APPLICATION_ID
from viz.scene import SUMMARY, WORLD, entity, log_scene

log = logging.getLogger(__name__)

TIMELINE = "flight_time"
FLOWN = "world/flown"
EVENTS = "flight_events"
#: log a vehicle's position at most this often, autopilot s (the tlog keeps every message)
MIN_DT_S = 0.2
#: wall seconds the samples are held before they are sent in one batch: a simulated fleet at 100x sends
#: hundreds of samples a second, and one log call per sample cost the monitor half its CPU
FLUSH_WALL_S = 0.5
#: what the recorder holds per UAV until the next batch: sample times, positions, labels, speeds, and the times
#: and segments of the trail and the ground footprint
HELD = ("t", "xyz", "label", "speed", "trail_t", "trail", "ground_t", "ground")
SPEED = "flight/speed"
#: over a terrain: each vehicle's flown height above the ground, m, one entity per UAV under it
HEIGHT_ABOVE_GROUND = "flight/height_above_ground"
#: wall seconds the recording may take to be flushed and closed before it is reported incomplete
CLOSE_TIMEOUT_S = 60.0
FLIGHT_SUMMARY = "flight_summary"


def flight_blueprint(uav_ids: Sequence[str], *, terrain: bool = False) -> rrb.Blueprint:
    """The flight's layout, as the plan's (:func:`viz.blueprint.default_blueprint`): the 3D scene with the plan
    and the flown tracks large, the vehicles' speeds over the whole flight beside it (with ``terrain``, their
    heights above the ground under it), and the flight's and the plan's summaries and the events in tabs below.
    The time panel follows the telemetry as it arrives."""
    so_far = rrb.VisibleTimeRanges(timeline=TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                   end=rrb.TimeRangeBoundary.cursor_relative())
    whole = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                 end=rrb.TimeRangeBoundary.infinite())
    scene = rrb.Spatial3DView(origin=WORLD, name="plan and flight (local ENU m)",
                              overrides={f"{FLOWN}/{entity(uid)}/{part}": so_far
                                         for uid in uav_ids for part in ("trail", "footprint")})
    speeds = rrb.TimeSeriesView(origin=SPEED, name="flown speed (m/s)", time_ranges=whole)
    if terrain:
        speeds = rrb.Vertical(speeds, rrb.TimeSeriesView(origin=HEIGHT_ABOVE_GROUND, name="height above ground (m)",
                                                         time_ranges=whole))
    tabs = rrb.Tabs(rrb.TextDocumentView(origin=FLIGHT_SUMMARY, name="flight summary"),
                    rrb.TextLogView(origin=EVENTS, name="events"),
                    rrb.TextDocumentView(origin=SUMMARY, name="plan summary"))
    panel = rrb.TimePanel(state="expanded", timeline=TIMELINE)
    return rrb.Blueprint(rrb.Vertical(rrb.Horizontal(scene, speeds, column_shares=[3, 2]), tabs, row_shares=[5, 2]),
                         rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"), panel)


class FlightRecorder:
    """A Rerun recording fed while the fleet flies (``plan``: the flown :class:`PlanFile`, or its ``plan.json``
    document); :meth:`finish` adds the whole tracks and the result."""

    def __init__(self, path: str | Path, scenario, plan: PlanFile | Mapping, missions: Sequence, *,
                 spawn: bool = False):
        self.path = Path(path)
        #: why the file is not a complete recording (an :class:`OutputError`), once :meth:`finish` checked it
        self.problem: OutputError | None = None
        self.rec = rr.RecordingStream(APPLICATION_ID, send_properties=True)
        #: the ground under the flight (a :class:`mission.model.terrain.Terrain`), or None over a flat world
        self.terrain = getattr(scenario, "terrain", None)
        blueprint = flight_blueprint([u.id for u in scenario.uavs], terrain=self.terrain is not None)
        try:
            if spawn:
                self.rec.spawn(connect=False)
                self.rec.set_sinks(rr.FileSink(str(self.path)), rr.GrpcSink())
                self.rec.send_blueprint(blueprint, make_active=True, make_default=True)
            else:
                self.rec.save(self.path, default_blueprint=blueprint)
        except RuntimeError as exc:
            if "os error" not in str(exc):
                raise
            raise OutputError(self.path, f"cannot be written ({' '.join(str(exc).split())})") from None
        self.rec.send_recording_name(f"{scenario.name} (flown)")
        self.widths = {u.id: u.scan_width for u in scenario.uavs}
        self.colors = log_scene(self.rec, scenario, plan, missions)
        self.last: dict[str, float] = {}
        self.held: dict[str, dict[str, list]] = {}  # per UAV, the samples not sent yet
        self.sent_wall = time.monotonic()

    def flying(self, vehicles) -> None:
        """Log each vehicle's static styling once it flies."""
        for v in vehicles:
            path = f"{FLOWN}/{entity(v.id)}"
            color = self.colors.get(v.id)
            self.rec.log(path, rr.Points3D.from_fields(colors=color, radii=rr.Radius.ui_points(7.0),
                                                       show_labels=True), static=True)
            self.rec.log(f"{path}/trail", rr.LineStrips3D.from_fields(colors=color, radii=rr.Radius.ui_points(1.5)),
                         static=True)
            self.rec.log(f"{path}/footprint", rr.LineStrips3D.from_fields(
                colors=color, radii=self.widths.get(v.id, 1.0) / 2), static=True)

    def position(self, uav: str, t: float, xyz, speed: float, state: str, mode: str) -> None:
        """One telemetry sample: position (local m), speed m/s, leg state and flight mode at ``t`` s. Samples
        are held and sent in one batch per vehicle every :data:`FLUSH_WALL_S` of wall time."""
        if t - self.last.get(uav, -1e9) < MIN_DT_S:
            return
        previous = self.last.get(f"{uav}:xyz")
        self.last[uav] = t
        self.last[f"{uav}:xyz"] = xyz
        held = self.held.get(uav)
        if held is None:
            held = self.held[uav] = {name: [] for name in HELD}
        held["t"].append(t)
        held["xyz"].append(xyz)
        held["label"].append(f"{uav}: {mode} {state} {speed:.1f} m/s")
        held["speed"].append(speed)
        if previous is not None:
            held["trail_t"].append(t)
            held["trail"].append([previous, xyz])
            if state in ("scanning", "turn"):
                held["ground_t"].append(t)
                held["ground"].append([[previous[0], previous[1], 0.3], [xyz[0], xyz[1], 0.3]])
        if time.monotonic() - self.sent_wall >= FLUSH_WALL_S:
            self.flush()

    def flush(self) -> None:
        """Send the held samples: each vehicle's positions, trail and footprint segments and speeds (over a
        terrain, its heights above the ground, and its footprint on the ground) as columns on the flight
        timeline (one call per entity, not one per sample)."""
        self.sent_wall = time.monotonic()
        for uav, held in self.held.items():
            path = f"{FLOWN}/{entity(uav)}"
            if held["t"]:
                self._send(path, held["t"], rr.Points3D.columns(positions=held["xyz"], labels=held["label"]))
                self._send(f"{SPEED}/{entity(uav)}", held["t"], rr.Scalars.columns(scalars=held["speed"]))
                if self.terrain is not None:
                    xyz = np.asarray(held["xyz"], float)
                    height = self.terrain.above_ground(xyz[:, 0], xyz[:, 1], xyz[:, 2])
                    self._send(f"{HEIGHT_ABOVE_GROUND}/{entity(uav)}", held["t"],
                               rr.Scalars.columns(scalars=np.asarray(height, float)))
            if held["trail_t"]:
                self._send(f"{path}/trail", held["trail_t"], rr.LineStrips3D.columns(strips=held["trail"]))
            if held["ground_t"]:
                ground = held["ground"]
                if self.terrain is not None:
                    ground = np.asarray(ground, float)
                    ground[..., 2] = draped.ground_z(self.terrain, ground[..., 0], ground[..., 1]) \
                        + draped.SWATH_LIFT_M
                self._send(f"{path}/footprint", held["ground_t"], rr.LineStrips3D.columns(strips=ground))
            for values in held.values():
                values.clear()

    def _send(self, path: str, times: list, columns) -> None:
        self.rec.send_columns(path, indexes=[rr.TimeColumn(TIMELINE, duration=times)], columns=columns)

    def event(self, uav: str, t: float, text: str) -> None:
        self.rec.set_time(TIMELINE, duration=t)
        self.rec.log(EVENTS, rr.TextLog(f"{uav}: {text}"))

    def finish(self, tracks: Mapping, flight: FlightFile | Mapping) -> None:
        """The whole flown tracks (static) and the coverage of every region (``flight``: the
        :class:`FlightFile`, or its ``flight.json`` document), then close the file."""
        flight = as_flight_file(flight)
        self.flush()
        for uav, track in tracks.items():
            if len(track.t) >= 2:
                xyz = np.column_stack([track.x, track.y, track.z])
                self.rec.log(f"{FLOWN}/{entity(uav)}/track", rr.LineStrips3D([xyz], colors=self.colors.get(uav),
                                                                           radii=rr.Radius.ui_points(1.0)),
                             static=True)
        lines = ["# Flight", "", "| UAV | status | finish s | simulated s | landed s |", "|---|---|---|---|---|"]
        for u in flight.uavs:
            lines.append(f"| {u.id} | {u.status} | {u.finish_s} | {u.simulated_s} | {u.landed_s} |")
        lines += ["", "| region | coverage |", "|---|---|"]
        lines += [f"| {rid} | {value:.2%} |" for rid, value in flight.coverage.items()]
        self.rec.log(FLIGHT_SUMMARY, rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN),
                     static=True)
        self.close()

    def close(self) -> None:
        """Flush and close the file, in at most :data:`CLOSE_TIMEOUT_S`, and read it back: a file Rerun could not
        write whole (it only logs a failed write) or not within the time is kept in :attr:`problem`."""
        done = threading.Event()
        failure: list[BaseException] = []

        def close() -> None:
            try:
                self.rec.flush(timeout_sec=CLOSE_TIMEOUT_S)
                self.rec.disconnect()
            except Exception as exc:  # noqa: BLE001 - a failed flush is a failed write, reported below
                failure.append(exc)
            finally:
                done.set()

        threading.Thread(target=close, name="flight-recording-close", daemon=True).start()
        if not done.wait(CLOSE_TIMEOUT_S + 5):
            self.problem = OutputError(self.path, f"not written within {CLOSE_TIMEOUT_S:.0f} s; it is incomplete")
        elif failure:
            self.problem = OutputError(self.path, f"cannot be written ({' '.join(str(failure[0]).split())})")
        else:
            self.problem = recording_problem(self.path)
        if self.problem is None:
            log.info("wrote %s", self.path)

    def check(self) -> None:
        """Raise :attr:`problem` (an :class:`OutputError` naming the file), if the recording is incomplete."""
        if self.problem is not None:
            raise self.problem


def recording_problem(path: Path) -> OutputError | None:
    """Why the ``.rrd`` file at ``path`` is not complete (None if it is): read back with
    :class:`rerun.chunk.RrdReader`, a file without its footer (cut short) or that cannot be read is one."""
    from rerun.chunk import RrdReader

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            RrdReader(path).store()
    except (OSError, RuntimeError, ValueError) as exc:
        return OutputError(path, f"was not written whole ({' '.join(str(exc).split()[:12])})")
    return None
