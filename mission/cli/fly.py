"""``python -m mission fly DIR --vehicle UAV=URL ...``: the command line of :mod:`mission.fly.executor`.

Imports nothing heavy at load time, like the other verbs, so ``--help`` stays fast.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mission.cli.options import positive, saved_plan, uninterrupted
from mission.errors import OptionError, ScenarioError
from planner import DEFAULT_PLANNER

#: exit status when the survey ended incomplete (a region under 99 % covered by the flown tracks)
EXIT_INCOMPLETE = 3
FLIGHT_JSON = "flight.json"
FLIGHT_RRD = "flight.rrd"


def add_fly_parser(verbs) -> None:
    p = verbs.add_parser(
        "fly", help="fly a saved plan (DIR/plan.json) on MAVLink autopilots, monitor, recover, verify coverage",
        description="Connect to one autopilot per UAV (pymavlink URLs), check each (heartbeat, pre-arm checks, 3-D "
                    "GPS fix, home near the scenario's base), upload its mission and verify it by downloading it "
                    "back, ask for confirmation, arm and start AUTO, then monitor every vehicle until it has "
                    "landed and disarmed. A vehicle that does not arm, loses its link or leaves its mission is "
                    "marked out and its unfinished work re-planned onto the others. Writes DIR/flight.json, "
                    "DIR/flight.rrd and DIR/<uav>.tlog. Exit status 0 when every region is covered >= 99 % by the "
                    f"flown tracks, {EXIT_INCOMPLETE} when the survey ended incomplete, 2 for bad input.")
    p.add_argument("directory", type=Path, metavar="DIR", help="folder holding plan.json (from `plan`)")
    p.add_argument("--vehicle", action="append", default=[], metavar="UAV=URL",
                   help="a UAV of the plan and its link: tcp:HOST:PORT, udpin:0.0.0.0:14550, /dev/ttyUSB0,57600 "
                        "(repeatable)")
    p.add_argument("--vehicles", type=Path, default=None, metavar="FILE",
                   help="YAML file with a mapping 'vehicles: {UAV: URL, ...}' (with or instead of --vehicle)")
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario YAML file (default: the scenario_file recorded in plan.json)")
    p.add_argument("--yes", action="store_true", help="do not ask for confirmation before arming")
    p.add_argument("--speedup", type=positive, default=1.0, metavar="K",
                   help="simulated vehicles run K times faster than the wall clock (scales the waits; times are "
                        "always the autopilots' own)")
    p.add_argument("--no-recover", action="store_true", help="only report a vehicle that drops out")
    p.add_argument("--no-relaunch", action="store_true",
                   help="keep landed vehicles on the ground: work a vehicle out left to nobody in the air stays "
                        "unflown (by default a vehicle landed from its mission is re-launched for it)")
    p.add_argument("--swap-margin", type=positive, default=None, metavar="S",
                   help="how long past its swap_time a vehicle that powered off for its battery swap may take to "
                        "answer again on its link, autopilot seconds (default 300)")
    p.add_argument("--leave-airborne", action="store_true",
                   help="end once no vehicle flies its mission, without waiting for vehicles marked out (or back) "
                        "that are still in the air to land")
    p.add_argument("--home-radius", type=positive, default=30.0, metavar="M",
                   help="refuse a vehicle whose home is farther than this from the scenario's base (default 30 m)")
    p.add_argument("--link-timeout", type=positive, default=10.0, metavar="S",
                   help="a vehicle silent this long (autopilot seconds) is lost (default 10)")
    p.add_argument("--refly", action="store_true",
                   help="write a plan for the under-covered gaps into DIR/refly/ (plan.json, mission files, pictures)")
    p.add_argument("--no-pictures", dest="pictures", action="store_false",
                   help="with --refly: leave out the refly plan's pictures (overview and timeline)")
    p.add_argument("--spawn", action="store_true", help="also stream the recording to a live Rerun viewer")
    p.set_defaults(run=run_fly)


def parse_vehicles(values, uav_ids, source: str = "--vehicle") -> dict:
    """``{uav id: Endpoint}`` from ``UAV=URL`` texts (or ``(uav, url)`` pairs); raises :class:`OptionError`."""
    from mission.fly.link import parse_endpoint

    endpoints, urls = {}, {}
    for value in values:
        if isinstance(value, str):
            uav, sep, url = value.partition("=")
            if not sep or not uav.strip() or not url.strip():
                raise OptionError(source, f"expected UAV=URL, got {value!r}")
        else:
            uav, url = value
        uav, url = str(uav).strip(), str(url).strip()
        if uav not in uav_ids:
            raise OptionError(source, f"{uav!r} is not a UAV of the plan (its UAVs: {', '.join(uav_ids)})")
        if uav in endpoints:
            raise OptionError(source, f"{uav} given twice")
        try:
            endpoint = parse_endpoint(url)
        except ValueError as exc:
            raise OptionError(source, f"{uav}={url}: {exc}") from None
        if url in urls:
            raise OptionError(source, f"{uav} and {urls[url]} both at {url}")
        endpoints[uav], urls[url] = endpoint, uav
    return endpoints


def _vehicles_file(path: Path) -> list:
    import yaml

    from mission.inputs.files import read_text

    try:
        document = yaml.safe_load(read_text(path))
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), "", f"not valid YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(document, dict) or set(document) != {"vehicles"} or not isinstance(document["vehicles"], dict):
        raise ScenarioError(str(path), "vehicles", "expected a mapping 'vehicles: {UAV: URL, ...}' and nothing else")
    pairs = []
    for uav, url in document["vehicles"].items():
        if not isinstance(url, str):
            raise ScenarioError(str(path), f"vehicles: {uav}", "expected a URL string")
        pairs.append((uav, url))
    return pairs


def run_fly(args) -> int:
    if not args.pictures and not args.refly:
        raise OptionError("--no-pictures", "only with --refly (fly draws no pictures of its own)")
    if args.no_relaunch and args.no_recover:
        raise OptionError("--no-relaunch", "does nothing with --no-recover (nothing is re-launched without recovery)")
    with uninterrupted():
        from mission.export import check_mission_files, file_stem, replay_plan
        from mission.fly.executor import Options, fly
        from mission.formats.flight_file import write_flight_json
        from mission.formats.output import no_file, record_live, refuse_foreign, staged_directory

    if args.spawn:
        from viz.viewer import require_display

        require_display("--spawn", "fly without it and watch with `python -m mission view DIR/flight.rrd --web`")
    path, plan, scenario = saved_plan(args)
    document = plan.document()  # the executor reads the plan as its document
    uav_ids = [u.id for u in scenario.uavs]
    values = list(args.vehicle)
    source = "--vehicle"
    if args.vehicles is not None:
        pairs = _vehicles_file(args.vehicles)
        given = {v.partition("=")[0].strip() for v in values}
        values += [p for p in pairs if str(p[0]) not in given]
        source = "--vehicle" if args.vehicle else str(args.vehicles)
    if not values:
        raise OptionError("--vehicle", "give at least one UAV=URL (or --vehicles FILE)")
    endpoints = parse_vehicles(values, uav_ids, source)
    if args.swap_margin is not None and not any(u.endurance is not None for u in scenario.uavs if u.id in endpoints):
        raise OptionError("--swap-margin", "no UAV flown here has an endurance, so no vehicle swaps its battery")
    for u in scenario.uavs:
        if u.id in endpoints and u.format == "dji":
            print(f"note: {u.id} is a DJI drone (format: dji), which does not speak MAVLink: DJI Pilot 2 flies its "
                  f".kmz; fly flies the MAVLink autopilot at {endpoints[u.id].url} as {u.id}", file=sys.stderr)
    from mission.model.scenario import require_origin

    require_origin(scenario)
    missions = replay_plan(plan, scenario, source=path)
    check_mission_files(args.directory, scenario, missions)  # what it uploads is what DIR holds
    options = Options(home_radius_m=args.home_radius, link_timeout_s=args.link_timeout, speedup=args.speedup,
                      recover=not args.no_recover, relaunch=not args.no_relaunch, yes=args.yes,
                      planner=plan.planner or DEFAULT_PLANNER, seed=int(plan.seed or 0),
                      objective=plan.objective or "scanned",
                      leave_airborne=args.leave_airborne,
                      **({"swap_margin_s": args.swap_margin} if args.swap_margin is not None else {}))
    # the recording and the telemetry logs are written as they come, into DIR itself: never over a user's file,
    # and listed in the manifest before they are written into, so that an interrupted flight can be flown again
    live = [FLIGHT_RRD, *(f"{file_stem(uav)}.tlog" for uav in endpoints)]
    # what it writes after the flight is refused now if it would replace a user's file: never after flying
    refuse_foreign(args.directory, [FLIGHT_JSON])
    if args.refly:
        refuse_foreign(args.directory / "refly", ["plan.json"])
    record_live(args.directory, live)
    recorder = _recorder(args, scenario, plan, missions)
    try:
        result = fly(scenario, document, missions, endpoints, options, recorder=recorder, tlog_dir=args.directory)
    except BaseException:  # Ctrl-C, SIGTERM or a bug: the recording keeps the telemetry up to then
        if recorder is not None:
            recorder.flush()
        raise
    with staged_directory(args.directory, replaces=no_file, inputs=scenario.files, adopted=live) as staging:
        write_flight_json(staging / FLIGHT_JSON, result.document)
    print(_summary(result.document))
    print(f"wrote {args.directory / FLIGHT_JSON}")
    if recorder is not None:
        recorder.check()  # a recording Rerun could not write whole: one line naming it, after flight.json
    if args.refly and result.document["under_covered"]:
        from mission.fly.refly import write_refly

        for written in write_refly(args.directory / "refly", scenario, result, options, pictures=args.pictures):
            print(f"wrote {written}")
    return 0 if result.document["complete"] else EXIT_INCOMPLETE


def _recorder(args, scenario, plan, missions):
    try:
        from viz.flight import FlightRecorder
    except ImportError:  # pragma: no cover - rerun is a dependency
        return None
    return FlightRecorder(args.directory / FLIGHT_RRD, scenario, plan, missions, spawn=args.spawn)


def _summary(document: dict) -> str:
    lines = [f"{'UAV':<10} {'status':<7} {'finish s':>9} {'simulated':>9} {'predicted':>9} {'landed s':>9}  regions"]
    for u in document["uavs"]:
        def s(v):
            return "-" if v is None else f"{v:.1f}"
        lines.append(f"{u['id']:<10} {u['status']:<7} {s(u['finish_s']):>9} {s(u.get('simulated_s')):>9} "
                     f"{s(u.get('predicted_s')):>9} {s(u['landed_s']):>9}  {', '.join(u['regions_done'])}"
                     + (f"  ({u['reason']})" if u.get("reason") else ""))
    event = "landing" if document.get("objective") == "landed" else "finish"
    lines.append(f"(simulated, predicted: the plan's {event}; finish s: the last sweep point reached, for a fixed "
                 "wing or VTOL the run-out after its last line)")
    cov = ", ".join(f"{rid} {v:.1%}" for rid, v in document["coverage"].items())
    lines.append(f"coverage from the flown tracks: {cov}")
    for r in document["recovered"]:
        lines.append(f"recovered: {r['from']} -> {r['to']}: {', '.join(r['regions'])} at {r['at_s']} s")
    if document["under_covered"]:
        lines.append(f"under-covered (< {document['coverage_min']:.0%}): {', '.join(document['under_covered'])}")
    return "\n".join(lines)
