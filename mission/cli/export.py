"""``python -m mission export DIR``: rewrite the mission files of a saved plan."""

from __future__ import annotations

from pathlib import Path

from mission.cli.options import add_terrain_frame_option, check_dji, check_terrain_frame, saved_plan, uninterrupted
from mission.model.choices import FIRMWARE


def _is_mission_file(name: str) -> bool:
    """The files ``export`` writes and replaces: ``<uav>.waypoints``, ``<uav>.plan``, ``<uav>.kmz``,
    ``mission.geojson``."""
    return name.endswith((".waypoints", ".plan", ".kmz")) or name == "mission.geojson"


def add_export_parser(verbs) -> None:
    p = verbs.add_parser("export", help="rewrite the mission files of a saved DIR/plan.json",
                         description="Rebuild the missions of DIR/plan.json (its orders and sweep angles) and "
                                     "write DIR/<uav>.waypoints, DIR/<uav>.plan and DIR/mission.geojson.")
    p.add_argument("directory", type=Path, metavar="DIR", help="folder holding plan.json")
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario YAML file (default: the scenario_file recorded in plan.json)")
    p.add_argument("--firmware", choices=sorted(FIRMWARE), default="px4",
                   help="autopilot the QGroundControl .plan files are marked for (default px4)")
    p.add_argument("--dji", action="store_true",
                   help="also write every UAV's DJI Pilot 2 mission, <uav>.kmz (WPML; default: only for UAVs "
                        "marked format: dji)")
    add_terrain_frame_option(p)
    p.set_defaults(run=run_export)


def run_export(args) -> int:
    with uninterrupted():
        from mission.export import mission_files, planned_terrain_frame, replay_plan, write_files
        from mission.formats.output import staged_directory

    path, plan, scenario = saved_plan(args)
    check_dji(args, scenario)
    check_terrain_frame(args, scenario)
    # the frame plan.json records (terrain.frame), unless --terrain-frame asks for the terrain frame
    terrain_frame = args.terrain_frame or (scenario.terrain is not None and planned_terrain_frame(plan, source=path))
    files = mission_files(scenario, replay_plan(plan, scenario, source=path), firmware=args.firmware,
                          dji=args.dji, terrain_frame=terrain_frame)
    with staged_directory(args.directory, replaces=_is_mission_file, inputs=scenario.files) as staging:
        names = [p.name for p in write_files(staging, files)]
    for name in names:
        print(f"wrote {args.directory / name}")
    return 0
