"""A planned mission written to its output folder, as ``plan`` writes it: ``plan.json``, the autopilot files
(with an origin), the pictures and the recording, all staged and renamed into place together
(:func:`mission.formats.output.staged_directory`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mission.model.scenario import Scenario
from mission.pipeline import MissionResult

PLAN_JSON = "plan.json"


@dataclass(frozen=True)
class Written:
    """The files :func:`write_plan_folder` wrote (paths in the output folder)."""

    plan: Path
    mission_files: tuple[Path, ...]
    pictures: tuple[Path, ...]
    recording: Path | None


def output_names(recording_name: str) -> list[str]:
    """The names of the whole-plan outputs, which must not replace an input of the same run."""
    return [PLAN_JSON, "mission.geojson", recording_name]


def check_plan_folder(folder: Path, scenario: Scenario) -> None:
    """Refuse, before any planning, a folder whose outputs would replace one of the scenario's own files (or
    whose manifest is not the tool's), a ``plan.json`` or ``mission.geojson`` there that the tool did not write,
    and UAV ids that would give two mission files the same name. (The stage's commit checks every file again.)"""
    from mission.export import check_file_stems
    from mission.formats.output import refuse_foreign, refuse_replacing_inputs
    from viz.viewer import RECORDING_NAME

    refuse_replacing_inputs(folder, output_names(RECORDING_NAME), scenario.files)
    refuse_foreign(folder, [PLAN_JSON] + (["mission.geojson"] if scenario.origin is not None else []))
    if scenario.origin is not None:
        check_file_stems(scenario)


def picture_mapper(function, items) -> list:
    """:func:`~mission.stages.workers.parallel_map` of the pictures (a few long tasks: one worker each)."""
    from mission.stages.workers import parallel_map

    return parallel_map(function, items, min_items=2, chunk=1)


def write_plan_folder(folder: Path, result: MissionResult, *, firmware: str = "px4", dji: bool = False,
                      recording: bool = True, pictures: bool = True) -> Written:
    """Write ``result`` into ``folder`` (checked first with :func:`check_plan_folder`); nothing of ``folder``
    changes if any write fails."""
    from mission.export import mission_files, planned_terrain_frame, write_files
    from mission.formats.output import staged_directory
    from viz.viewer import RECORDING_NAME

    scenario = result.scenario
    check_plan_folder(folder, scenario)
    files, drawn, rrd = [], [], None
    with staged_directory(folder, inputs=scenario.files) as staging:
        if scenario.origin is not None:
            frame = planned_terrain_frame(result.plan_file)
            files = write_files(staging, mission_files(scenario, result.missions, firmware=firmware, dji=dji,
                                                       terrain_frame=frame))
        if pictures:  # before the recording, whose library leaves threads running (no fork after them)
            from viz.pictures import predicted_phases, write_pictures

            drawn = write_pictures(staging, scenario, result.plan_file, result.missions, result.simulation,
                                   predicted_phases(result.problem, result.plan.routes), mapper=picture_mapper)
        if recording:
            from viz.recording import write_recording

            write_recording(staging / RECORDING_NAME, scenario, result.plan_file, result.missions,
                            result.simulation)
            rrd = folder / RECORDING_NAME
        result.plan_file.write(staging / PLAN_JSON)
    return Written(plan=folder / PLAN_JSON, mission_files=tuple(folder / p.name for p in files),
                   pictures=tuple(folder / p.name for p in drawn), recording=rrd)
