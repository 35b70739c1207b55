"""``python -m mission fly`` in wind on ArduPilot SITL (through ``MISSION_SITL`` and ``MISSION_SITL_PLANE`` only,
issue 30): a survey planned with the scenario's ``wind: {speed, from}`` is flown by SITL autopilots whose
simulated air is that same wind, and each UAV reaches its finish (a copter's last sweep point, the wing's run-out
after its last line) within 5 % of the plan's prediction, every region at least 99 % covered by the flown tracks.

The SITL wind (:func:`bench.sitl.wind_params`), read in ArduPilot's source:

- ``SIM_WIND_SPD`` m/s and ``SIM_WIND_DIR``, "Direction simulated wind is coming from" in true degrees
  (libraries/SITL/SITL.cpp, the parameter table): the meteorological convention of the scenario's ``from``.
  ``Aircraft::update_wind`` (libraries/SITL/SIM_Aircraft.cpp) builds the NED vector
  ``(cos DIR cos DIR_Z, sin DIR cos DIR_Z, sin DIR_Z) * SPD`` and negates it ("the AHRS wants wind with opposite
  sense"), and ``update_dynamics`` takes the airspeed as ``velocity_ef - wind_ef``: the air moves towards
  ``DIR + 180``, as :attr:`mission.model.wind.WindLayer.vector` has it.
- ``SIM_WIND_T``, the profile over height (libraries/AP_HAL_SITL/SITL_State.cpp, ``_simulator_servos``): 0
  (``WIND_TYPE_SQRT``, the default) scales the speed by ``sqrt(height / SIM_WIND_T_ALT)`` under
  ``SIM_WIND_T_ALT`` (60 m); 2 (``WIND_TYPE_COEF``) adds ``(height - SIM_WIND_T_ALT) * SIM_WIND_T_COEF``; 1
  (``WIND_TYPE_NO_LIMIT``) leaves it alone: the same wind at every height, the scenario's steady wind. (The issue
  guessed 1 = linear: it is 2.) The speed and direction in force follow the parameters through a low-pass of
  0.05 a step, starting 5 s after boot: settled long before a vehicle can arm.
- ``SIM_WIND_TURB`` 0: no random gusts (``update_wind`` adds them only when it is above 0); ``SIM_WIND_DIR_Z`` 0:
  a level wind (90 is a pure updraft).

The flights here do not use ``SIM_WIND_T`` 1: with it (8 m/s), both ArduCopter SITLs flew their missions, came
down at the base in their RTL and stood there armed in AUTO for over 5000 s, never seeing themselves landed, so
``fly`` never ended. The wind is ``SIM_WIND_T`` 0 with ``SIM_WIND_T_ALT`` 5: the full wind from 5 m up (every
transit and sweep line of these surveys, flown at 20-80 m), dying down to calm at the ground.

ArduCopter flies a mission's commanded speed over the ground, up to what its lean limit gives against the air; the
plan caps a leg's ground speed so that its airspeed stays within ``max_speed``. So a copter's ``max_speed`` here is
the top airspeed of the SITL airframe into the wind, measured: 10.5 m/s (default ``ANGLE_MAX``; on legs with the
wind 40 degrees or more off the nose it reaches 11.3, so the copters' lines run across the wind below it). Their
transits at ``max_speed`` are flown at that airspeed: where the wind matters most.

Measured (the copters in three runs at 100x, the wing at 50x): the copters 150.0-150.5 s against 145.6 s
predicted (+3.0-3.4 %) and 102.0 s against 100.2 s (+1.8-1.9 %), 99.56-99.69 % covered; the fixed wing with the
wind across its lines 365.5 s against 366.7 s (-0.3 %), 100 % covered; along its lines 413.4 s against 418.3 s
(-1.2 %), 100 % covered (:data:`ALONG_THE_LINES`). The wing's finish is its last line's run-out, as the plan's.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sitl
import yaml
from pymavlink import mavutil

from bench.sitl import wind_params
from mission.cli.main import main

ROOT = Path(__file__).resolve().parents[3]
COPTERS = ROOT / "tests" / "data" / "fly_wind.yaml"
WING = ROOT / "tests" / "data" / "fly_wing_wind.yaml"
BASE = (46.4925, 6.7340, 520.0)  # the scenarios' origin, where their base is
#: ArduPlane SITL keeps up at this speed-up on two cores (tests/mission/fly/test_fly_wing.py)
PLANE_SPEEDUP = 50
#: the targets of the issue's SITL sentence
TARGET_REL, TARGET_COVERAGE = 0.05, 0.99


def _wind(scenario: Path) -> tuple[float, float]:
    """The scenario's steady wind: (speed m/s, from degrees)."""
    wind = yaml.safe_load(scenario.read_text())["wind"]
    return float(wind["speed"]), float(wind["from"])


def _plan(scenario: Path, out: Path) -> dict:
    assert main(["plan", str(scenario), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return json.loads((out / "plan.json").read_text())


def _fly(folder: Path, vehicles: dict[str, str], speedup: int) -> subprocess.CompletedProcess:
    """``python -m mission fly FOLDER --yes`` with ``vehicles`` (UAV id -> URL), bounded in time."""
    args = [a for uav, url in vehicles.items() for a in ("--vehicle", f"{uav}={url}")]
    try:
        return subprocess.run([sys.executable, "-m", "mission", "fly", str(folder), "--yes", "--speedup",
                               str(speedup), *args], capture_output=True, text=True, cwd=ROOT, timeout=480,
                              env={**os.environ, "PYTHONPATH": str(ROOT)})
    except subprocess.TimeoutExpired as e:  # what it printed says where it stood
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else e.stdout or ""
        pytest.fail(f"fly did not end in {e.timeout:g} s: {out[-3000:]}")


def _airspeeds(tlog: Path, wind: tuple[float, float]) -> np.ndarray:
    """The horizontal airspeeds, m/s, of the flight in ``tlog`` while it is 5 m or more up: its ground velocity
    (``GLOBAL_POSITION_INT``) less the wind's."""
    speed, source = wind
    a = math.radians(source)
    east, north = -speed * math.sin(a), -speed * math.cos(a)
    log = mavutil.mavlink_connection(str(tlog))
    out = []
    try:
        while (msg := log.recv_match(type="GLOBAL_POSITION_INT")) is not None:
            if msg.relative_alt > 5_000:
                out.append(math.hypot(msg.vy / 100 - east, msg.vx / 100 - north))
    finally:
        log.close()
    return np.asarray(out)


def _measured(plan: dict, document: dict, folder: Path, wind: tuple[float, float]) -> str:
    """What was flown against what was planned, a line per UAV (printed, and in every assertion's message)."""
    predicted = {u["id"]: u["finish_s"] for u in plan["uavs"]}
    lines = []
    for uav in document["uavs"]:
        air = _airspeeds(folder / f"{uav['id']}.tlog", wind)
        error = 100 * (uav["finish_s"] / predicted[uav["id"]] - 1) if uav.get("finish_s") else math.nan
        coverage = ", ".join(f"{r} {document['coverage'][r]:.2%}" for r in uav["regions_done"])
        airspeed = (f"; airspeed 95th percentile {np.percentile(air, 95):.1f} m/s, max {air.max():.1f} m/s"
                    if len(air) else "")
        finish, landed = uav.get("finish_s") or math.nan, uav.get("landed_s") or math.nan
        lines.append(f"{uav['id']}: {uav['status']}, finish flown {finish:.1f} s, predicted "
                     f"{predicted[uav['id']]:.1f} s ({error:+.1f} %), landed {landed:.1f} s; coverage {coverage}"
                     f"{airspeed}")
    text = "\n".join(lines)
    print(text)
    return text


def _check(plan: dict, folder: Path, run: subprocess.CompletedProcess, wind: tuple[float, float]) -> None:
    """Every UAV landed, reached its finish within 5 % of the prediction, every region >= 99 % covered
    (exit 0); what was measured is printed first."""
    assert run.returncode in (0, 3) and (folder / "flight.json").exists(), run.stdout[-3000:] + run.stderr[-3000:]
    document = json.loads((folder / "flight.json").read_text())
    measured = _measured(plan, document, folder, wind)
    assert all(value >= TARGET_COVERAGE for value in document["coverage"].values()), measured
    predicted = {u["id"]: u["finish_s"] for u in plan["uavs"] if u["order"]}
    assert sorted(u["id"] for u in document["uavs"]) == sorted(predicted), measured
    for uav in document["uavs"]:
        assert uav["status"] == "landed" and uav["landed_s"] > uav["finish_s"], measured
        assert uav["predicted_s"] == pytest.approx(predicted[uav["id"]], abs=1e-3), measured
        assert uav["finish_s"] == pytest.approx(uav["predicted_s"], rel=TARGET_REL), measured
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]


def test_copters_in_an_8_m_s_sitl_wind_finish_within_5_percent_of_the_plan_made_for_it(tmp_path):
    """Two ArduCopter SITL quadcopters fly, through ``fly``, the plan made for ``wind: {speed: 8, from: 270}``,
    their SITL air blowing the same (``SIM_WIND_SPD`` 8, ``SIM_WIND_DIR`` 270, no turbulence): A's field lies
    upwind of the base (its transit out is flown at its top airspeed, a quarter of it over the ground: the wind
    makes its flight 60 % longer than in calm air), B's downwind; their lines run across the wind. Each lands,
    reaches its finish (its last sweep point) within 5 % of the predicted time, and every region is >= 99 % covered
    by the flown tracks (exit 0)."""
    binary = sitl.sitl_binary()
    wind = _wind(COPTERS)
    assert wind[0] == 8.0
    folder = tmp_path / "plan"
    plan = _plan(COPTERS, folder)
    flying = [u["id"] for u in plan["uavs"] if u["order"]]
    with sitl.started(binary, [BASE] * len(flying), params=wind_params(*wind)) as instances:
        run = _fly(folder, {uav: v.url for uav, v in zip(flying, instances)}, sitl.SPEEDUP)
    _check(plan, folder, run, wind)


#: the fixed wing's flights: the scenario's wind across its lines, and the same wind turned to blow along them.
#: Along them (wind 7 m/s from 90) the downwind lines' run-ins are as long as the model, turning at the SITL
#: plane's turn_efficiency 0.7, needs to settle on them (mission.stages.wing_turns.extra_run: 173 m more): they
#: cover the field. Shorter ones (the old fitted constant's lengths, on the plan of then) left SITL's field 92.7 %
#: (none), 97.3 % (68 m), 98.2 % (85 m) and 98.8 % (95 m) covered: the SITL wing overshoots its turn onto a downwind
#: line by about 45 m. Before the take-off and the turns
#: were calibrated (fly_wing_wind.yaml's sim: keys) and fly counted the run-out after the last line as the plan does,
#: the wing finished -4.3 % (389.5 s against 407.2 s): SITL climbed to 80 m in 11 s, the model in 23 s, and the
#: run-out (7-13 s) was in the prediction only.
ALONG_THE_LINES = pytest.param(90.0, id="along-its-lines")


@pytest.mark.parametrize("source", [pytest.param(None, id="across-its-lines"), ALONG_THE_LINES])
def test_a_fixed_wing_in_a_7_m_s_sitl_wind_finishes_within_5_percent_of_the_plan_made_for_it(tmp_path, source):
    """An ArduPlane SITL fixed wing flies, through ``fly``, the plan made for ``wind: {speed: 7, from: 0}``, its
    SITL air blowing the same (``SIM_WIND_SPD`` 7, ``SIM_WIND_DIR`` 0, no turbulence): it takes off from its
    runway into the wind (the plan's landing heading, by default into the wind), flies its lines across the wind
    crabbed into it, lands into the wind through its landing sequence and disarms; it reaches its finish (the run-out
    after its last line) within 5 % of the predicted time and its field is >= 99 % covered by the flown tracks
    (exit 0). The same with
    the wind from 90, along its lines (slow upwind, fast downwind, the turns drifting; :data:`ALONG_THE_LINES`)."""
    from mission.inputs.scenario_file import load_scenario
    from mission.stages.wing_missions import landing_heading

    binary = sitl.sitl_binary(sitl.ENV_PLANE)
    path = WING
    if source is not None:  # the same scenario, the wind turned
        document = yaml.safe_load(WING.read_text())
        document["wind"]["from"] = source
        path = tmp_path / WING.name
        path.write_text(yaml.safe_dump(document))
    wind = _wind(path)
    assert 6.0 <= wind[0] <= 8.0
    scenario = load_scenario(path)
    runway = (90.0 - math.degrees(landing_heading(scenario, scenario.uavs[0]))) % 360.0
    assert abs((runway - wind[1] + 180.0) % 360.0 - 180.0) < 1e-6  # into the wind
    folder = tmp_path / "plan"
    plan = _plan(path, folder)
    with sitl.started(binary, [BASE], speedup=PLANE_SPEEDUP, models=["plane"],
                      params={"RTL_AUTOLAND": 2, **wind_params(*wind)}, headings=[runway]) as (plane,):
        run = _fly(folder, {"Wing": plane.url}, PLANE_SPEEDUP)
    _check(plan, folder, run, wind)
