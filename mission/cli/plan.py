"""``python -m mission plan SCENARIO``: plan, build, simulate and write everything into the output folder."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

from mission.cli.options import (
    EXIT_UNDER_COVERED,
    add_pictures_option,
    add_terrain_frame_option,
    check_dji,
    check_planner,
    check_terrain_frame,
    coverage_status,
    folder,
    key_value,
    seed,
    sweep_angle,
    time_limit,
    uninterrupted,
)
from mission.errors import MissionError, OptionError, OutputError, ScenarioError
from mission.model.choices import COST_MODELS, FIRMWARE, LARGE_SURVEY_FIELDS, LARGE_SURVEY_LIMIT_S, OBJECTIVES
from mission.model.limits import safe_component
from planner import DEFAULT_PLANNER, PLANNERS
from sim import COVERAGE_MIN


def add_plan_parser(verbs) -> None:
    p = verbs.add_parser("plan", help="plan a scenario and write DIR/plan.json",
                         description="Assign the scenario's regions to UAVs and order them so the survey ends "
                                     "as early as possible; print a per-UAV table and write DIR/plan.json.")
    p.add_argument("scenario", type=Path, help="scenario YAML file")
    p.add_argument("--planner", default=DEFAULT_PLANNER, choices=sorted(PLANNERS),
                   help=f"planning algorithm (default: {DEFAULT_PLANNER}, APPA improved by local search; appa: the "
                        "paper's ant colony system; exact: proved optimum up to 14 regions)")
    p.add_argument("--seed", type=seed, default=None,
                   help="random seed of the planners that draw random numbers (appa, ga, best, milp's warm start); "
                        "without a time limit the same seed gives the same plan (default 0)")
    p.add_argument("--time-limit", type=time_limit, default=None, metavar="S",
                   help="wall-clock limit for planning, seconds, flight-time costs included, or none (default: "
                        f"none, where best runs a fixed number of perturbations, so a seed reproduces its plan; "
                        f"{LARGE_SURVEY_LIMIT_S:g} s for best with --costs flight on {LARGE_SURVEY_FIELDS} fields or "
                        f"more, where that search takes minutes: none keeps it)")
    p.add_argument("--param", type=key_value, action="append", default=[], metavar="KEY=VALUE",
                   help="planner parameter, repeatable, e.g. --param ants=20 --param generations=500")
    p.add_argument("--costs", choices=COST_MODELS, default="flight",
                   help="flight: the times the airframes fly (take-off, turns, speed changes, entries and exits, "
                        "as the simulator flies them; default); paper: the paper's Eq. 1-2 (A / (V W) per region, "
                        "centre to centre at Vmax)")
    p.add_argument("--objective", choices=OBJECTIVES, default=None,
                   help="scanned: the survey ends at the last sweep (the paper's); landed: when every UAV is back "
                        "home and disarmed (default: the scenario's objective, else scanned)")
    p.add_argument("--solver", choices=("cbc", "highs"), default=None,
                   help="with --planner milp: the MILP solver, CBC (bundled with PuLP, the default) or HiGHS")
    p.add_argument("--out", type=folder, default=None, metavar="DIR",
                   help="output folder (default: out/<scenario name>/)")
    p.add_argument("--sweep-angle", type=sweep_angle, default=None, metavar="DEG",
                   help="fix every region's sweep direction, degrees counter-clockwise from east "
                        "(default: per region and UAV, the direction that covers it fastest)")
    p.add_argument("--firmware", choices=sorted(FIRMWARE), default=None,
                   help="autopilot the QGroundControl .plan files are marked for (default px4; plan.json records "
                        "it, and export DIR writes the same)")
    p.add_argument("--dji", action="store_true",
                   help="also write the DJI Pilot 2 mission, <uav>.kmz (WPML), of every multirotor with a DJI camera "
                        "preset, and say which UAVs get none and why (default: only for UAVs marked format: dji; "
                        "plan.json records it)")
    add_terrain_frame_option(p)
    p.add_argument("--strict", action="store_true",
                   help=f"exit with status {EXIT_UNDER_COVERED} (after writing everything) when the simulated "
                        f"flights cover a region less than {COVERAGE_MIN * 100:.0f}%%")
    p.add_argument("--no-recording", dest="recording", action="store_false",
                   help="do not write DIR/recording.rrd (the Rerun recording of the plan and the simulated flights)")
    p.add_argument("--spawn", action="store_true",
                   help="open the recording in the Rerun viewer once everything is written")
    add_pictures_option(p)
    p.set_defaults(run=run_plan)


def run_plan(args) -> int:
    with uninterrupted():
        from mission.inputs.scenario_file import load_scenario
        from viz.viewer import RECORDING_NAME, open_viewer, require_display

    if args.spawn and not args.recording:
        raise OptionError("--spawn", "there is nothing to open with --no-recording")
    if args.spawn:
        require_display("--spawn", "plan without it, then watch in a browser with `python -m mission view DIR --web`")
    params = dict(args.param)
    if args.solver is not None:
        if args.planner != "milp":
            raise OptionError("--solver", f"only --planner milp uses a solver (got --planner {args.planner})")
        params["solver"] = args.solver
    asked = None if args.time_limit is None or math.isinf(args.time_limit) else args.time_limit
    check_planner(args.planner, params, seed=args.seed, time_limit=asked, costs=args.costs)
    scenario = load_scenario(args.scenario)
    check_planner(args.planner, params, scenario)
    if scenario.sorties and args.objective not in (None, "landed"):
        raise OptionError("--objective", f"{args.objective}: a scenario with endurances is planned to the last "
                                         "landing (landed)")
    if scenario.origin is None:
        for option, given in (("--firmware", args.firmware is not None), ("--dji", args.dji),
                              ("--terrain-frame", args.terrain_frame)):
            if given:
                raise OptionError(option, "the scenario has no origin, so no autopilot files are written (give it "
                                          "origin: {lat, lon, alt})")
    dji_note = check_dji(args.dji, scenario)
    check_terrain_frame(args, scenario)
    out = args.out if args.out is not None else Path("out") / safe_component(scenario.name)
    if out.exists() and not out.is_dir():
        raise OptionError("--out", f"{out}: the output folder is an existing file")
    # the input is good: now the heavy modules (sweeps, costs, solvers, the recording)
    with uninterrupted():
        from mission.cli.report import airspace_table, plan_table, sim_table, terrain_table, wind_table
        from mission.formats.plan_file import DEFAULT_MISSION_FILES, MissionFilesRecord
        from mission.inputs.wind import deprecation_note
        from mission.pipeline import default_time_limit, plan_mission
        from mission.plan_folder import check_plan_folder, write_plan_folder
        from mission.stages.workers import cores
        if args.recording:
            import viz.recording  # noqa: F401  (imported here, where Ctrl-C waits)
        if args.pictures:
            import viz.pictures  # noqa: F401

    check_plan_folder(out, scenario)
    cores()  # a bad MISSION_WORKERS is refused before any work
    limit = default_time_limit(scenario, args.planner, args.costs) if args.time_limit is None else asked
    try:
        result = plan_mission(scenario, planner=args.planner, costs=args.costs, objective=args.objective,
                              seed=args.seed if args.seed is not None else 0, time_limit=limit,
                              params=params or None, sweep_angle=args.sweep_angle, terrain_frame=args.terrain_frame)
    except MissionError as exc:
        # a plan refused for what it would fly (the ground, the fence, the zones, another UAV) names its scenario
        # as every other refusal names its file, option or field
        if isinstance(exc, (ScenarioError, OutputError, OptionError)) or str(exc).startswith("--"):
            raise
        raise MissionError(f"{args.scenario}: {exc}") from None
    simulated = result.simulation
    firmware = args.firmware or DEFAULT_MISSION_FILES.firmware
    if scenario.origin is not None:  # recorded, so that export DIR writes the same files again
        record = MissionFilesRecord(firmware=firmware, dji=args.dji)
        result = dataclasses.replace(result, plan_file=dataclasses.replace(result.plan_file, mission_files=record))
    files = write_plan_folder(out, result, firmware=firmware, dji=args.dji, recording=args.recording,
                              pictures=args.pictures)
    written, pictures = files.mission_files, files.pictures
    print(plan_table(result.plan_file))
    if args.time_limit is None and limit is not None:
        print(f"note: {len(scenario.regions)} fields: planned under a default --time-limit of {limit:g} s "
              f"(--time-limit none: the search without a clock, which a seed reproduces, and minutes at this size)")
    over = time_limit_note(result, limit)
    if over:
        print(over)
    print()
    print(sim_table(result.plan_file))
    if result.plan_file.airspace is not None:
        print()
        print(airspace_table(result.plan_file))
    if result.plan_file.terrain is not None:
        print()
        print(terrain_table(result.plan_file))
    if result.plan_file.wind is not None:
        print()
        print(wind_table(result.plan_file))
        for line in camera_in_wind(result):
            print(line)
    note = deprecation_note(scenario.wind)
    if note:
        print(note)
    if scenario.origin is not None:
        kinds = ".waypoints, .plan, .kmz" if any(p.suffix == ".kmz" for p in written) else ".waypoints, .plan"
        if any(p.name.endswith(".fence.waypoints") for p in written):
            kinds += ", .fence.waypoints"
        if any(p.suffix == ".kmz" for p in written) and scenario.airspace is not None and scenario.airspace.zones:
            print("note: DJI WPML (.kmz) has no geofences: load the zones into DJI Pilot 2 as custom no-fly areas "
                  "(mission.geojson holds them)")
        print(f"wrote {len(written)} mission files to {out}/ ({kinds}, mission.geojson)")
        if dji_note:
            print(dji_note, file=sys.stderr)
    else:
        print("no autopilot files: the scenario needs an origin: {lat, lon, alt} to write them")
    print(f"wrote {out / 'plan.json'}")
    if pictures:
        print(f"wrote {', '.join(str(out / p.name) for p in pictures)}")
    if args.recording:
        print(f"wrote {out / RECORDING_NAME} (open it with: rerun {out / RECORDING_NAME})")
        if args.spawn:
            open_viewer(out / RECORDING_NAME)
    return coverage_status(simulated, args.strict)


def camera_in_wind(result) -> list[str]:
    """Per fixed wing and region, where its downwind lines were slowed so as not to outrun its camera."""
    from mission.stages.wind_lines import camera_reason, describe_lowered, wing_line_speeds
    from sim.run import airframe_for

    out = []
    for m in result.missions:
        if not m.uav.fixed_wing:
            continue
        wind = airframe_for(result.scenario, m.uav).wind
        for p in m.passes:
            slowed = wing_line_speeds(m.uav, p.lines, p.scan_speed, wind)
            line = describe_lowered(m.uav.id, p.region, slowed, camera_reason(m.uav)) if slowed else None
            if line:
                out.append(line)
    return out


def time_limit_note(result, limit: float | None) -> str | None:
    """A note when planning took longer than ``--time-limit`` (beyond 5 % and half a second): where the time went,
    the parts no search can skip first; and when the sweep direction search was made coarser to fit the limit."""
    from mission.stages.direction_search import FULL_SEARCH
    from planner.registry import kept_limit

    rounds = result.rounds
    if limit is None or rounds is None:
        return None
    fields = len(result.scenario.regions)
    search = rounds.search
    orders = f", timing only {search.orders} flying orders of each field," if search.orders else ""
    if search.candidates == 1:
        how = (f"tried only the candidate direction of lowest bound (every candidate and {FULL_SEARCH.refine} of the "
               f"best refined without a limit)")
    else:
        tried = f"tried only the {search.candidates} candidate directions of lowest bound and " \
            if search.candidates else ""
        how = (f"{tried}refined {search.refine} of its best candidate directions ({FULL_SEARCH.refine} and every "
               f"candidate without a limit)")
    coarse = f"the sweep direction search {how}{orders} to time {fields} fields' sweeps exactly in it" \
        if search != FULL_SEARCH else ""
    if rounds.calm_untimed:
        untimed = "the plan for calm air was left out: its exact timing in the wind would have ended past the limit"
        coarse = f"{coarse}; {untimed}" if coarse else untimed
    if kept_limit(result.plan.runtime, limit):
        return f"note: --time-limit {limit:g} s: {coarse}" if coarse else None
    calm = " (with the plan for calm air)" if result.scenario.windy else ""
    return (f"note: --time-limit {limit:g} s: planning took {result.plan.runtime:.1f} s: building the flight-time "
            f"costs of {fields} fields for {len(result.scenario.uavs)} UAVs{calm} took "
            f"{rounds.costs_s:.1f} s and timing the plans' sweeps exactly {rounds.timing_s:.1f} s (no search skips "
            f"them), the search {rounds.search_s:.1f} s" + (f"; {coarse}" if coarse else ""))
