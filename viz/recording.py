"""Write a mission's Rerun recording (``.rrd``); :mod:`viz.viewer` opens it."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import rerun as rr

from mission.formats.output import write_checked
from mission.formats.plan_file import PlanFile, as_plan_file
from mission.model.scenario import Scenario
from viz.blueprint import default_blueprint
from viz.scene import log_scene, objective_of
from viz.timeline import DEFAULT_RATE_HZ, log_timeline
from viz.viewer import RECORDING_NAME, open_viewer, recording_path

__all__ = ["APPLICATION_ID", "RECORDING_NAME", "open_viewer", "recording_path", "write_recording"]

log = logging.getLogger(__name__)
APPLICATION_ID = "uav-survey"
#: seconds Rerun may take to encode the recording (in memory) before the write gives up rather than hang
ENCODE_TIMEOUT_S = 300.0


def write_recording(path: str | Path, scenario: Scenario, plan: PlanFile | Mapping, missions: Sequence, sim_result, *,
                    spawn: bool = False, rate_hz: float = DEFAULT_RATE_HZ) -> Path:
    """Write the recording of a planned and simulated mission to ``path`` (a ``.rrd`` file).

    Parameters
    ----------
    path
        file to write (replaced if it exists). Rerun encodes the recording in memory and it is written here,
        synced and checked whole: a write that fails or falls short is an
        :class:`~mission.formats.output.OutputError` naming ``path``.
    scenario, plan
        the scenario and its ``plan.json`` (planner, makespan, per-UAV orders): a :class:`PlanFile`, or its
        document.
    missions
        ``UAVMission`` per UAV (``mission.stages.missions.build_missions``): the planned paths.
    sim_result
        the simulator's ``SimResult`` (flights with tracks, coverage, makespan), or None for the static
        scene only.
    spawn
        open the Rerun viewer on the file once written.
    rate_hz
        track samples per second on the ``sim_time`` timeline.
    """
    path, plan = Path(path), as_plan_file(plan)
    rec = rr.RecordingStream(APPLICATION_ID, send_properties=True)
    duration = 0.0
    if sim_result is not None:
        duration = max([float(sim_result.makespan_s)] + [float(f.track.t[-1]) for f in sim_result.flights
                                                         if len(f.track.t)])
    stream = rec.binary_stream()  # encoded in memory and written here, so that every write is checked
    rec.send_blueprint(default_blueprint([u.id for u in scenario.uavs], duration,
                                         terrain=getattr(scenario, "terrain", None) is not None),
                       make_active=False, make_default=True)
    rec.send_recording_name(f"{scenario.name} ({plan.planner})")
    colors = log_scene(rec, scenario, plan, missions, sim_result)
    if sim_result is not None:
        log_timeline(rec, scenario, sim_result, colors, rate_hz, objective_of(plan))
    data = stream.read(flush=True, flush_timeout_sec=ENCODE_TIMEOUT_S) or b""
    rec.disconnect()
    data += stream.read(flush=False) or b""
    write_checked(path, data)
    log.info("wrote %s (%.0f kB)", path, path.stat().st_size / 1e3)
    if spawn:
        open_viewer(path)
    return path
