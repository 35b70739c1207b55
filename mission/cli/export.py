"""``python -m mission export DIR``: rewrite the mission files of a saved plan."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mission.cli.options import add_terrain_frame_option, check_dji, check_terrain_frame, saved_plan, uninterrupted
from mission.errors import OptionError, PlanFileError
from mission.model.choices import FIRMWARE


def _is_mission_file(name: str) -> bool:
    """The files ``export`` writes and replaces: ``<uav>.waypoints``, ``<uav>.plan``, ``<uav>.kmz``,
    ``mission.geojson``."""
    return name.endswith((".waypoints", ".plan", ".kmz")) or name == "mission.geojson"


def add_export_parser(verbs) -> None:
    p = verbs.add_parser("export", help="rewrite the mission files of a saved DIR/plan.json",
                         description="Rebuild the missions of DIR/plan.json (its orders and sweep angles) and "
                                     "write DIR/<uav>.waypoints, DIR/<uav>.plan, DIR/<uav>.kmz and "
                                     "DIR/mission.geojson as plan wrote them (its --firmware and --dji, which "
                                     "plan.json records), or as the options below ask.")
    p.add_argument("directory", type=Path, metavar="DIR", help="folder holding plan.json")
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario YAML file (default: the scenario_file recorded in plan.json)")
    p.add_argument("--firmware", choices=sorted(FIRMWARE), default=None,
                   help="autopilot the QGroundControl .plan files are marked for (default: plan's, px4 for a "
                        "plan.json that does not record it)")
    p.add_argument("--dji", action=argparse.BooleanOptionalAction, default=None,
                   help="also write the DJI Pilot 2 mission, <uav>.kmz (WPML), of every multirotor with a DJI "
                        "camera preset, or with --no-dji only of the UAVs marked format: dji (default: as plan "
                        "wrote them)")
    add_terrain_frame_option(p)
    p.set_defaults(run=run_export)


def run_export(args) -> int:
    with uninterrupted():
        from mission.export import mission_files, planned_terrain_frame, replay_plan, write_files
        from mission.formats.output import staged_directory
        from mission.formats.plan_file import DEFAULT_MISSION_FILES
        from mission.model.scenario import require_origin

    path, plan, scenario = saved_plan(args)
    require_origin(scenario)
    # what plan wrote (plan.json's mission_files), unless an option asks otherwise
    recorded = plan.mission_files or DEFAULT_MISSION_FILES
    firmware = args.firmware if args.firmware is not None else recorded.firmware
    dji = args.dji if args.dji is not None else recorded.dji
    try:
        dji_note = check_dji(dji, scenario)
    except OptionError as exc:
        if args.dji is not None:
            raise
        raise PlanFileError(path, "mission_files.dji", f"{exc.message} (the scenario changed since plan --dji: "
                                                       "give export --no-dji)") from None
    check_terrain_frame(args, scenario)
    # the frame plan.json records (terrain.frame), unless --terrain-frame asks for the terrain frame
    terrain_frame = args.terrain_frame or (scenario.terrain is not None and planned_terrain_frame(plan, source=path))
    files = mission_files(scenario, replay_plan(plan, scenario, source=path), firmware=firmware, dji=dji,
                          terrain_frame=terrain_frame)
    with staged_directory(args.directory, replaces=_is_mission_file, inputs=scenario.files) as staging:
        names = [p.name for p in write_files(staging, files)]
    for name in names:
        print(f"wrote {args.directory / name}")
    if dji_note:
        print(dji_note, file=sys.stderr)
    return 0
