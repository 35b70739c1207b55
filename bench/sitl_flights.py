"""Flown against predicted: each scenario planned, simulated and flown through ``fly`` on ArduPilot SITL.

Every UAV gets one SITL autopilot at the scenario's base, by its airframe (:data:`bench.sitl.MODELS`): ArduCopter
for a multirotor, ArduPlane for a fixed wing, ArduPlane's QuadPlane for a VTOL, each with its shipped default
parameters (``copter.parm``, ``plane.parm``, ``quadplane.parm`` beside the binary) and, for a plane, ``RTL_AUTOLAND
2`` (which a mission with a landing sequence needs to arm); a fixed wing points along its runway (its landing
heading). ``python -m mission plan`` writes the missions, ``python -m mission fly --yes`` flies them at
``--speedup``. Per UAV the table gives the predicted, simulated and flown times of the plan's objective (its last
sweep point; its last landing for a plan in sorties) and of its landing, the flown time's error against the
prediction, the seconds of its lines flown banked (fixed wings and VTOLs), and the coverage of its regions from the
flown tracks. The default scenario, ``bench/data/mixed-sitl.yaml``, is a mixed fleet whose aircraft are these SITL
airframes.

In wind (issue 30): ``--wind SPEED,FROM`` plans each scenario with ``wind: {speed: SPEED, from: FROM}`` (m/s, and
the degrees clockwise from north it blows from) in place of its own, and sets every SITL's air to that wind
(:func:`bench.sitl.wind_params`: ``SIM_WIND_SPD``, ``SIM_WIND_DIR``, the same from 5 m up, no gusts); without it
a scenario's own steady ``wind:`` is set in its SITLs. ``bench/data/copter-wind-sitl.yaml`` is a copter fleet in an
8 m/s wind.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from bench.experiment import Experiment, markdown
from mission.errors import MissionError, OptionError

DATA = Path(__file__).resolve().parent / "data"
#: the targets of a fixed wing's or VTOL's flight (issue 27): its finish (the run-out after its last line) within
#: 5 % of the predicted time, every region at least 99 % covered
TARGET_ERROR_PCT, TARGET_COVERAGE = 5.0, 0.99
#: what a plane needs beyond its defaults to arm a mission with a landing sequence
PLANE_PARAMS = {"RTL_AUTOLAND": 2}
#: a flight that takes longer than this, wall s, is stopped (its SITLs too)
FLIGHT_TIMEOUT_S = 1800


def add_arguments(parser) -> None:
    parser.add_argument("scenarios", type=Path, nargs="*", default=[DATA / "mixed-sitl.yaml"], metavar="FILE",
                        help="scenarios to fly (default bench/data/mixed-sitl.yaml); each needs an origin")
    parser.add_argument("--copter", default=os.environ.get("MISSION_SITL"), metavar="PATH",
                        help="the ArduCopter SITL binary (default $MISSION_SITL)")
    parser.add_argument("--plane", default=os.environ.get("MISSION_SITL_PLANE"), metavar="PATH",
                        help="the ArduPlane SITL binary, for fixed wings and VTOLs (default $MISSION_SITL_PLANE)")
    parser.add_argument("--keep", type=Path, default=None, metavar="DIR",
                        help="keep each flight's folder (plan, mission files, flight.json, tlogs) in DIR/<scenario>")
    parser.add_argument("--speedup", type=int, default=30, metavar="K",
                        help="the SITLs' speed-up (default 30: four SITLs keep up on two cores)")
    parser.add_argument("--wind", default=None, metavar="SPEED,FROM",
                        help="plan each scenario in a steady wind of SPEED m/s blowing from FROM degrees (clockwise "
                             "from north), in place of its own wind, and fly the SITLs in it (SIM_WIND_SPD, "
                             "SIM_WIND_DIR); without it a scenario's own steady wind is set in the SITLs")


def parse_wind(text: str | None) -> tuple[float, float] | None:
    """``--wind SPEED,FROM``: (m/s, degrees it blows from), or an :class:`OptionError` naming the option."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        speed, source = (float(v) for v in parts)
    except ValueError:
        raise OptionError("--wind", f"expected SPEED,FROM (m/s, degrees it blows from), got {text!r}") from None
    if not (math.isfinite(speed) and math.isfinite(source)) or speed < 0 or not 0 <= source <= 360:
        raise OptionError("--wind", f"{text!r}: the speed is m/s >= 0, the direction 0..360 degrees")
    return speed, source % 360.0


#: the scenario keys that name a file, read relative to the scenario's folder
FILE_KEYS = ("regions_geojson", "regions_kml")


def scenario_in_wind(path: Path, wind: tuple[float, float], folder: Path) -> Path:
    """A copy of the scenario ``path`` in ``folder`` whose ``wind:`` is the steady ``wind`` (speed, from) in place of
    its own (and of the older ``sim.wind``); the files it names are given by their absolute paths."""
    document = yaml.safe_load(path.read_text())
    document["wind"] = {"speed": wind[0], "from": wind[1]}
    document.get("sim", {}).pop("wind", None)
    for uav in document.get("uavs", []):
        if isinstance(uav, dict) and isinstance(uav.get("sim"), dict):
            uav["sim"].pop("wind", None)
    for key in FILE_KEYS:
        if isinstance(document.get(key), str):
            document[key] = str((path.parent / document[key]).resolve())
    if isinstance(document.get("terrain"), dict) and isinstance(document["terrain"].get("dem"), str):
        document["terrain"]["dem"] = str((path.parent / document["terrain"]["dem"]).resolve())
    copy = folder / path.name
    copy.write_text(yaml.safe_dump(document, sort_keys=False))
    return copy


def _sitl_wind(scenario) -> tuple[float, float] | None:
    """The steady wind (speed, from) a scenario's SITLs fly in: its own ``wind:``, None for calm air; a wind in
    layers is refused (a SITL has one wind at every height)."""
    wind = getattr(scenario, "wind", None)
    if wind is None or wind.calm:
        return None
    if len(wind.layers) > 1:
        raise OptionError("--wind", f"{scenario.name}: its wind has {len(wind.layers)} layers, and a SITL flies one "
                                    "steady wind: give --wind SPEED,FROM")
    return wind.layers[0].speed, wind.layers[0].from_deg


def _binaries(args, scenario) -> dict[str, str]:
    """The SITL binary of each airframe the scenario flies; an :class:`OptionError` for one not given."""
    need = {"multirotor": ("--copter", args.copter), "fixed_wing": ("--plane", args.plane),
            "vtol": ("--plane", args.plane)}
    out = {}
    for uav in scenario.uavs:
        option, path = need[uav.airframe]
        if not path:
            raise OptionError(option, f"needed for {uav.id} (a {uav.airframe}): the SITL binary's path")
        if not os.access(path, os.X_OK):
            raise OptionError(option, f"{path} is not an executable file")
        out[uav.airframe] = path
    return out


def _mission(*args: str, timeout: float) -> subprocess.CompletedProcess:
    root = Path(__file__).resolve().parent.parent
    return subprocess.run([sys.executable, "-m", "mission", *args], capture_output=True, text=True, cwd=root,
                          timeout=timeout, env={**os.environ, "PYTHONPATH": str(root)})


def fly_scenario(path: Path, args) -> list[dict]:
    """Plan ``path``, fly it on one SITL per UAV with work, and return a row per UAV flown."""
    from bench import sitl
    from mission.inputs.scenario_file import load_scenario
    from mission.model.scenario import require_origin
    from mission.stages.wing_missions import landing_heading

    with tempfile.TemporaryDirectory(prefix="bench-sitl-") as work:
        given = parse_wind(getattr(args, "wind", None))
        planned_from = path if given is None else scenario_in_wind(path, given, Path(work))
        scenario = load_scenario(planned_from)
        origin = require_origin(scenario)
        binaries = _binaries(args, scenario)
        wind = _sitl_wind(scenario)
        home = tuple(float(v) for v in origin.to_geodetic(*scenario.base, 0.0))
        folder = Path(work) / "plan"
        planned = _mission("plan", str(planned_from), "--out", str(folder), "--no-recording", "--no-pictures",
                           timeout=600)
        if planned.returncode != 0:
            raise MissionError(f"{path}: plan failed: {planned.stderr.strip()[-300:]}")
        plan = json.loads((folder / "plan.json").read_text())
        orders = {u["id"]: u["order"] for u in plan["uavs"]}
        flying = [u for u in scenario.uavs if orders.get(u.id)]
        vehicles, instances = {}, []
        numbers = sitl.free_instance_numbers(len(flying))
        try:
            for n, uav in zip(numbers, flying):
                model = sitl.MODELS[uav.airframe]
                # a fixed wing stands on its runway, pointing along its take-off (landing) heading
                runway = (90.0 - math.degrees(landing_heading(scenario, uav))) % 360.0 if uav.fixed_wing else 0.0
                params = {**({} if model == "+" else PLANE_PARAMS), **(sitl.wind_params(*wind) if wind else {})}
                instance = sitl.start(binaries[uav.airframe], n, home, speedup=args.speedup, model=model,
                                      params=params or None, heading=runway)
                instances.append(instance)
                vehicles[uav.id] = instance.url
            started = time.perf_counter()
            flown = _mission("fly", str(folder), "--yes", "--speedup", str(args.speedup),
                             *(a for uav, url in vehicles.items() for a in ("--vehicle", f"{uav}={url}")),
                             timeout=FLIGHT_TIMEOUT_S)
            wall = time.perf_counter() - started
        finally:
            for instance in instances:
                sitl.remove(instance)
        if flown.returncode not in (0, 3) or not (folder / "flight.json").exists():
            raise MissionError(f"{path}: fly failed (exit {flown.returncode}): {flown.stderr.strip()[-300:]}")
        flight = json.loads((folder / "flight.json").read_text())
        if args.keep is not None:
            import shutil

            shutil.copytree(folder, args.keep / scenario.name, dirs_exist_ok=True)
    simulated = {u["id"]: u for u in plan["sim"]["uavs"]}
    rows = []
    for entry in flight["uavs"]:
        uav = next(u for u in scenario.uavs if u.id == entry["id"])
        sim = simulated.get(uav.id, {})
        # the plan's predicted time is its objective's: the finish (the last sweep point; a wing's run-out after its
        # last line), or (with sorties) the last landing
        event = "landed_s" if flight.get("objective") == "landed" else "finish_s"
        predicted, finish = entry.get("predicted_s"), entry[event]
        rows.append({"scenario": scenario.name, "uav": uav.id, "airframe": uav.airframe, "status": entry["status"],
                     "wind": "calm" if wind is None else f"{wind[0]:g} m/s from {wind[1]:g}",
                     "objective": flight.get("objective", "scanned"),
                     "predicted_s": predicted, "simulated_s": sim.get(event), "flown_s": finish,
                     "error_pct": None if predicted is None or finish is None else 100 * (finish / predicted - 1),
                     "simulated_landed_s": sim.get("landed_s"), "flown_landed_s": entry["landed_s"],
                     "banked_line_s": entry.get("banked_line_s"),
                     "coverage": min((flight["coverage"][r] for r in entry["regions_done"]), default=None),
                     "wall_s": wall, "reason": entry.get("reason", "")})
    return rows


def _s(value, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _pct(value) -> str:
    return "-" if value is None else f"{value:+.1f} %"


def run(args) -> int:
    parse_wind(args.wind)  # a bad --wind stops before any SITL starts
    rows = []
    for path in args.scenarios:
        rows += fly_scenario(path, args)
        print(f"{path}: flown in {rows[-1]['wall_s']:.0f} s wall" if rows else f"{path}: nothing flew",
              file=sys.stderr)
    head = ["scenario", "UAV", "airframe", "wind", "status", "objective", "predicted s", "simulated s", "SITL s",
            "SITL vs predicted",
            "simulated landing s", "SITL landing s", "lines banked s", "coverage"]
    lines = [markdown(head, [[str(r[key]) for key in ("scenario", "uav", "airframe", "wind", "status", "objective")]
                             + [_s(r["predicted_s"]), _s(r["simulated_s"]), _s(r["flown_s"]), _pct(r["error_pct"]),
                                _s(r["simulated_landed_s"]), _s(r["flown_landed_s"]), _s(r["banked_line_s"]),
                                "-" if r["coverage"] is None else format(r["coverage"], ".1%")] for r in rows])]
    ok = True
    for airframe in ("multirotor", "fixed_wing", "vtol"):
        errors = [abs(r["error_pct"]) for r in rows if r["airframe"] == airframe and r["error_pct"] is not None]
        if errors:
            lines.append(f"{airframe}: {len(errors)} flown, |SITL - predicted| mean {np.mean(errors):.1f} %, "
                         f"max {max(errors):.1f} % (target {TARGET_ERROR_PCT:g} %)")
            ok &= max(errors) <= TARGET_ERROR_PCT
    ok &= all(r["status"] == "landed" and (r["coverage"] or 0) >= TARGET_COVERAGE for r in rows)
    lines += [f"{r['uav']}: {r['reason']}" for r in rows if r["reason"]]
    print("\n".join(lines))
    return 0 if ok and rows else 1


EXPERIMENT = Experiment(summary="flown on ArduPilot SITL: predicted vs simulated vs flown times of a mixed fleet",
                        add_arguments=add_arguments, run=run)
