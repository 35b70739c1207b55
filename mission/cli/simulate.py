"""``python -m mission simulate``: fly a saved plan, or one QGC WPL 110 file, through the simulator."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from mission.cli.options import (
    EXIT_UNDER_COVERED,
    add_pictures_option,
    coverage_status,
    finite,
    key_value,
    saved_plan,
    uninterrupted,
    wind_option,
)
from mission.errors import MissionError, OptionError
from sim import COVERAGE_MIN


def add_simulate_parser(verbs) -> None:
    p = verbs.add_parser(
        "simulate", help="fly a saved plan (DIR/plan.json) or any QGC WPL 110 file through the simulator",
        description="Fly the missions of DIR/plan.json through the kinematic models (multirotors: ArduCopter-like "
                    "defaults and the scenario's sim: parameters; fixed wings and VTOLs: ArduPlane-like), print "
                    "model time vs simulated time and coverage, and update the plan.json 'sim' fields; a "
                    "DIR/<uav>.waypoints that is not the mission plan.json gives is refused, naming its first "
                    "differing line. With --waypoints FILE, fly one QGC WPL 110 mission (Mission Planner, "
                    "QGroundControl, ours; a multirotor's, or with --airframe a fixed wing's or VTOL's) and print the "
                    "time each item is reached. Exit "
                    f"status {EXIT_UNDER_COVERED} with --strict when a region is covered less than {COVERAGE_MIN:.0%}.")
    p.add_argument("directory", type=Path, nargs="?", metavar="DIR", help="folder holding plan.json")
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario YAML file (default: the scenario_file recorded in plan.json)")
    p.add_argument("--waypoints", type=Path, default=None, metavar="FILE",
                   help="fly this QGC WPL 110 file instead of a saved plan")
    p.add_argument("--speed", type=finite, default=None, metavar="M/S",
                   help="with --waypoints: the UAV's top speed, also its speed until the first DO_CHANGE_SPEED "
                        "(default: the fastest DO_CHANGE_SPEED in the file, at least WPNAV_SPEED 10 m/s)")
    p.add_argument("--sim", type=key_value, action="append", default=[], metavar="KEY=VALUE",
                   help="with --waypoints: airframe parameter, repeatable, e.g. --sim accel=2 --sim corner_blend=0 "
                        "(a fixed wing's: --sim min_speed=12 --sim l1_period=15 ...)")
    p.add_argument("--airframe", choices=("multirotor", "fixed_wing", "vtol"), default=None,
                   help="with --waypoints: fly the file as this airframe (default multirotor; fixed_wing and vtol: "
                        "the fixed-wing model, ArduPlane-like)")
    p.add_argument("--heading", type=finite, default=None, metavar="DEG",
                   help="with --waypoints and a fixed wing: the way it points on the ground, degrees clockwise from "
                        "north (default: towards the file's first waypoint)")
    p.add_argument("--wind", default=None, metavar="SPEED,FROM",
                   help="fly in this wind instead of the scenario's: SPEED m/s blowing from FROM degrees clockwise "
                        "from north, the same at every height (0,0: calm air), e.g. to see what a calm-air plan "
                        "costs on a windy day; plan.json's sim and wind blocks then record this flight (simulate "
                        "DIR without --wind flies the scenario's wind again). With --waypoints FILE (a multirotor's): "
                        "the file flown in that wind, as --sim wind=EAST,NORTH would")
    p.add_argument("--strict", action="store_true",
                   help=f"exit with status {EXIT_UNDER_COVERED} (after writing) when a region is under-covered")
    add_pictures_option(p)
    p.set_defaults(run=run_simulate)


def run_simulate(args) -> int:
    wind = wind_option(args.wind) if args.wind is not None else None
    if args.waypoints is not None:
        if args.directory is not None:
            raise OptionError("simulate", "give DIR or --waypoints FILE, not both")
        args.airframe = args.airframe or "multirotor"
        for option, given, why in (("--no-pictures", not args.pictures, "--waypoints draws no pictures"),
                                   ("--scenario", args.scenario is not None, "--waypoints flies the file alone"),
                                   ("--strict", args.strict, "--waypoints measures no coverage"),
                                   ("--heading", args.heading is not None and args.airframe == "multirotor",
                                    "--heading is a fixed wing's (--airframe fixed_wing or vtol)"),
                                   ("--wind", wind is not None and args.airframe != "multirotor",
                                    "--waypoints flies a fixed wing's or VTOL's file in still air (--airframe "
                                    "multirotor flies a file in a wind)"),
                                   ("--wind", wind is not None and any(key == "wind" for key, _ in args.sim),
                                    "give the wind once: --wind SPEED,FROM or --sim wind=EAST,NORTH")):
            if given:
                raise OptionError(option, why)
        return _simulate_waypoints(args, wind)
    if args.directory is None:
        raise OptionError("simulate", "give DIR (a plan folder) or --waypoints FILE")
    for option, given in (("--speed", args.speed is not None), ("--sim", bool(args.sim)),
                          ("--airframe", args.airframe is not None), ("--heading", args.heading is not None)):
        if given:
            raise OptionError(option, "only with --waypoints FILE (a saved plan flies with its scenario's UAVs "
                                      "and sim: values)")
    with uninterrupted():
        from mission.cli.report import sim_table, wind_table
        from mission.export import check_mission_files, replay_plan
        from mission.formats.output import no_file, staged_directory
        from mission.formats.plan_wind import wind_words
        from mission.plan_folder import picture_mapper
        from mission.stages.workers import cores, parallel_map
        from sim.run import simulate_missions
        from viz.recording import write_recording
        from viz.viewer import RECORDING_NAME

    cores()  # a bad MISSION_WORKERS is refused before any work
    path, plan, scenario = saved_plan(args)
    missions = replay_plan(plan, scenario, source=path)
    check_mission_files(args.directory, scenario, missions)  # the .waypoints in DIR are what it flies
    flown = _in_wind(scenario, wind)  # the scenario in the wind it is flown in: --wind, or its own
    simulated = simulate_missions(flown, missions, mapper=parallel_map)
    plan = plan.with_sim(simulated, objective=plan.objective or "scanned")
    if flown.wind is not None:  # the same missions in calm air: what the wind costs or saves
        calm = simulated if flown.wind.calm else simulate_missions(flown.in_calm_air(), missions,
                                                                   mapper=parallel_map, coverage=False)
        plan = plan.with_wind(flown, simulated, calm, source="--wind" if wind is not None else None)
    else:
        plan = dataclasses.replace(plan, wind=None)
    if scenario.terrain is not None:  # the heights above the ground of this flight
        from mission.export import planned_terrain_frame
        from mission.pipeline import terrain_block
        from mission.stages.flight_checks import check_terrain

        plan = dataclasses.replace(plan, terrain=terrain_block(flown, check_terrain(scenario, missions), simulated,
                                                               terrain_frame=planned_terrain_frame(plan, source=path)))
    recording = path.with_name(RECORDING_NAME)
    written = [path]
    with staged_directory(args.directory, replaces=no_file, inputs=scenario.files) as staging:
        if args.pictures:  # before the recording, whose library leaves threads running (no fork after them)
            with uninterrupted():
                from viz.pictures import write_pictures
            written += [path.with_name(p.name) for p in write_pictures(staging, flown, plan, missions,
                                                                       simulated, mapper=picture_mapper)]
        if recording.exists():
            write_recording(staging / RECORDING_NAME, flown, plan, missions, simulated)
            written.append(recording)
        plan.write(staging / path.name)
    print(sim_table(plan))
    if plan.wind is not None:
        print()
        print(wind_table(plan))
    if wind is not None:
        own = wind_words(scenario.wind.layers) if scenario.wind is not None else "calm air"
        print(f"--wind {args.wind}: {path.name}'s sim and wind blocks are this flight's, not the scenario's wind "
              f"({own}), which simulate without --wind flies again")
    for final in written:
        print(f"wrote {final}")
    return coverage_status(simulated, args.strict)


def _in_wind(scenario, wind: tuple[float, float] | None):
    """``scenario`` in the steady ``--wind`` (speed m/s, degrees it blows from; None: its own wind), checked
    against every UAV as a scenario's ``wind:`` is (an :class:`OptionError` naming the UAV); ``--wind 0,0`` over
    a calm scenario is the scenario itself."""
    if wind is None or (wind[0] == 0 and scenario.wind is None):
        return scenario
    from mission.errors import ScenarioError
    from mission.inputs.reader import Reader
    from mission.inputs.wind import check_wind
    from mission.model.wind import Wind

    steady = Wind.steady(*wind)
    try:
        check_wind(Reader("--wind"), steady, scenario.uavs, scenario.regions)
    except ScenarioError as exc:
        raise OptionError("--wind", exc.message) from None
    return dataclasses.replace(scenario, wind=steady)


def _simulate_waypoints(args, wind: tuple[float, float] | None = None) -> int:
    with uninterrupted():
        import numpy as np

        from mission.formats.wpl import read_wpl
        from mission.inputs.reader import parse_sim_options
        from sim.airframe import Airframe
        from sim.flight import fly
        from sim.items import Command

    mission = read_wpl(args.waypoints)
    given = {}
    for key, text in args.sim:
        try:
            given[key] = [float(v) for v in text.split(",")] if key == "wind" else float(text)
        except ValueError:
            raise OptionError(f"--sim {key}", f"expected a number, got {text[:60]!r}") from None
    if wind is not None:
        from mission.model.wind import Wind

        given["wind"] = list(Wind.steady(*wind).at(0.0))
    speeds = [item.params[1] for item in mission.items if item.command == Command.DO_CHANGE_SPEED]
    top = args.speed if args.speed is not None else max([10.0, *speeds])
    if not 0 < top <= 100:
        source = "--speed" if args.speed is not None else f"{args.waypoints}: DO_CHANGE_SPEED"
        raise MissionError(f"{source}: the top speed must lie in (0, 100] m/s, got {top:g}")
    if args.airframe != "multirotor":
        flight = _fly_wing_file(args, mission.items, given, top)
    else:
        airframe = Airframe(**parse_sim_options(given, "--sim"))
        wind = math.hypot(*airframe.wind)
        if wind >= top:
            raise OptionError("--sim wind" if args.wind is None else "--wind",
                              f"{wind:g} m/s is as strong as or stronger than the top speed {top:g} m/s")
        flight = fly(mission.items, airframe, max_speed=top)
    print(f"{args.waypoints}: {len(mission.items)} items, home {mission.home.lat:.7f}, {mission.home.lon:.7f}, "
          f"top speed {top:g} m/s, {args.airframe.replace('_', ' ')}")
    print(f"{'seq':>4}  {'command':<22}  {'reached [s]':>11}  {'leg [s]':>8}")
    previous = 0.0
    for seq, (item, t) in enumerate(zip(mission.items, flight.item_times), start=1):
        name = Command(item.command).name if item.command in Command._value2member_map_ else str(item.command)
        leg = "" if not item.is_nav or not np.isfinite(t) else f"{t - previous:8.2f}"
        print(f"{seq:>4}  {name:<22}  {t:>11.2f}  {leg:>8}")
        if item.is_nav and np.isfinite(t):
            previous = t
    print(f"take-off at altitude {flight.takeoff_s:.1f} s, last waypoint {flight.finish_s:.1f} s, "
          f"landed {flight.landed_s:.1f} s, {flight.distance_m / 1000:.2f} km flown")
    return 0


def _fly_wing_file(args, items, given: dict, top: float):
    """``items`` (local m from the file's home) flown by the fixed-wing model with the ``--sim`` keys of
    :class:`sim.wing.Wing`, standing at ``--heading`` (default: towards the first waypoint)."""
    from mission.inputs.reader import Reader
    from mission.inputs.uavs import parse_wing_sim
    from sim.fixed_wing import FlightTooLong, fly_wing
    from sim.items import Command
    from sim.wing import WING_FIELDS, Wing

    unknown = sorted(set(given) - set(WING_FIELDS) - {"max_speed"})
    if unknown:
        raise OptionError(f"--sim {unknown[0]}", f"not a fixed-wing parameter (one of {', '.join(WING_FIELDS)})")
    values = parse_wing_sim(Reader("--sim"), {k: v for k, v in given.items() if k != "max_speed"}, "")
    least = values.get("min_speed", Wing.min_speed)
    if least > top:
        source = "--speed" if args.speed is not None else f"{args.waypoints}: its fastest DO_CHANGE_SPEED (or 10 m/s)"
        raise MissionError(f"{source}: the top speed {top:g} m/s is below the fixed wing's min_speed {least:g} m/s "
                           f"(give --speed, or --sim min_speed=...)")
    try:
        wing = Wing(**{"max_speed": top, **values})
    except (TypeError, ValueError) as exc:
        raise OptionError("--sim", str(exc)) from None
    if args.heading is not None:
        heading = math.radians(90.0 - args.heading)
    else:
        first = next((i for i in items if i.command == Command.NAV_WAYPOINT and math.hypot(i.x, i.y) > 1.0), None)
        heading = math.atan2(first.y, first.x) if first is not None else math.pi / 2
    try:
        return fly_wing(items, wing, speed=top, home=(0.0, 0.0), heading=heading)
    except FlightTooLong as exc:
        raise MissionError(f"{args.waypoints}: {exc}") from None
