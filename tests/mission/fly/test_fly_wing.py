"""``python -m mission fly`` on ArduPlane SITL (through ``MISSION_SITL_PLANE`` only): a fixed wing and a QuadPlane
VTOL fly their survey as planned, and an autopilot that would not fly the airframe as planned is refused before
arming."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import sitl
from conftest import copy_plan
from pymavlink import mavutil

from mission.cli.main import main

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "tests" / "data" / "fly_wing.yaml"
BASE = (46.4925, 6.7340, 520.0)  # the scenario's origin, where its base is
#: ArduPlane SITL keeps up at this speed-up on two cores with two aircraft flying
SPEEDUP = 50
#: what a fixed-wing operator sets for a mission with a landing sequence (README, "Flying real vehicles")
LANDING_PARAMS = {"RTL_AUTOLAND": 2}
#: where the SITL aircraft point: the fixed wing on its runway, along the scenario's landing_heading (90)
HEADINGS = [90.0, 0.0]


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> Path:
    """The two-aircraft scenario planned once: plan.json and the mission files."""
    out = tmp_path_factory.mktemp("fly-wing-plan")
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return out


def _fly(planned: Path, tmp_path: Path, vehicles: dict[str, str]) -> tuple[subprocess.CompletedProcess, Path]:
    """``python -m mission fly`` of a copy of ``planned`` with ``vehicles`` (UAV id -> URL), bounded in time."""
    folder = copy_plan(planned, tmp_path / "plan")
    args = [a for uav, url in vehicles.items() for a in ("--vehicle", f"{uav}={url}")]
    run = subprocess.run([sys.executable, "-m", "mission", "fly", str(folder), "--yes", "--speedup", str(SPEEDUP),
                          *args], capture_output=True, text=True, cwd=ROOT, timeout=420,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    return run, folder


def _distance_at_20_m(tlog: Path) -> float:
    """How far from the base, m, the flight in ``tlog`` first is 20 m up (a VTOL climbs over its spot; a fixed
    wing has flown its ground roll and climb-out)."""
    from mission.model.geodesy import geodesic_distance_m

    log = mavutil.mavlink_connection(str(tlog))
    try:
        while (msg := log.recv_match(type="GLOBAL_POSITION_INT")) is not None:
            if msg.relative_alt > 20_000:
                return geodesic_distance_m(msg.lat / 1e7, msg.lon / 1e7, BASE[0], BASE[1])
        return math.inf
    finally:
        log.close()


def test_a_fixed_wing_and_a_vtol_fly_their_survey_on_arduplane(planned, tmp_path):
    """An ArduPlane SITL fixed wing and a QuadPlane SITL VTOL fly the plan from the command line: each passes
    the airframe checks, uploads and verifies its mission, arms, takes off (the VTOL vertically, the wing down
    its runway), flies its lines, lands through its landing sequence and disarms; each region is >= 99 % covered
    by the flown tracks, each aircraft reaches its finish (the run-out after its last line) within 5 % of the
    predicted time, and no sweep line is flown banked for more than 1 % of its time (exit 0)."""
    binary = sitl.sitl_binary(sitl.ENV_PLANE)
    plan = json.loads((planned / "plan.json").read_text())
    with sitl.started(binary, [BASE, BASE], speedup=SPEEDUP, models=["plane", "quadplane"],
                      params=LANDING_PARAMS, headings=HEADINGS) as (plane, quadplane):
        run, folder = _fly(planned, tmp_path, {"Wing": plane.url, "VTOL": quadplane.url})
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.count("uploaded and verified") == 2, run.stdout[-3000:]
    assert "warning" not in run.stdout  # the scenario's sim: keys are these airframes' parameters
    document = json.loads((folder / "flight.json").read_text())
    assert document["coverage"] == pytest.approx({"east": 1.0, "west": 1.0}, abs=0.01), document["coverage"]
    predicted = {u["id"]: u["finish_s"] for u in plan["uavs"]}
    for uav in document["uavs"]:
        assert uav["status"] == "landed" and uav["landed_s"] > uav["finish_s"], uav
        assert uav["predicted_s"] == pytest.approx(predicted[uav["id"]], abs=1e-3)
        assert uav["finish_s"] == pytest.approx(uav["predicted_s"], rel=0.05), uav
        assert uav["banked_line_s"] <= 0.01 * uav["finish_s"], uav
        assert uav["regions_done"] == {"Wing": ["east"], "VTOL": ["west"]}[uav["id"]]
    assert _distance_at_20_m(folder / "VTOL.tlog") < 10.0
    assert 50.0 < _distance_at_20_m(folder / "Wing.tlog") < 1000.0


def test_an_autopilot_that_would_not_fly_the_airframe_as_planned_is_refused_before_arming(planned, tmp_path):
    """The fixed wing given a QuadPlane (``Q_ENABLE`` 1) and the VTOL given a plane without lift motors are both
    refused before arming, each with its reason; so is the fixed wing on a plane whose ``RTL_AUTOLAND`` is 0
    (ArduPlane would not arm its mission with ``DO_LAND_START``) and which points north, not along its planned
    runway (east). Nothing flies: the survey ends incomplete (exit 3) and flight.json says why."""
    binary = sitl.sitl_binary(sitl.ENV_PLANE)
    with sitl.started(binary, [BASE, BASE], speedup=SPEEDUP, models=["quadplane", "plane"]) as (quadplane, plane):
        swapped, folder = _fly(planned, tmp_path / "swapped", {"Wing": quadplane.url, "VTOL": plane.url})
        unset, again = _fly(planned, tmp_path / "unset", {"Wing": plane.url})
    assert swapped.returncode == 3, swapped.stdout[-3000:] + swapped.stderr[-3000:]
    reasons = {u["id"]: u["reason"] for u in json.loads((folder / "flight.json").read_text())["uavs"]}
    assert "Q_ENABLE is 1" in reasons["Wing"] and "refused before arming" in reasons["Wing"], reasons
    assert "Q_ENABLE is not 1" in reasons["VTOL"], reasons
    assert "armed" not in swapped.stdout.replace("before arming", "")
    assert unset.returncode == 3, unset.stdout[-3000:] + unset.stderr[-3000:]
    wing = next(u for u in json.loads((again / "flight.json").read_text())["uavs"] if u["id"] == "Wing")
    assert "RTL_AUTOLAND is 0" in wing["reason"] and "take-off is planned along 90 deg" in wing["reason"], wing


@pytest.fixture(scope="module")
def planned_both(tmp_path_factory) -> Path:
    """The two-aircraft scenario with either aircraft able to scan either field, planned once: the wing flies
    east, the VTOL west."""
    import yaml

    folder = tmp_path_factory.mktemp("fly-wing-both")
    document = yaml.safe_load(SCENARIO.read_text())
    for region in document["regions"]:
        region["scan_speed"] = {"Wing": 20.0, "VTOL": 21.0}
    scenario = folder / "both.yaml"
    scenario.write_text(yaml.safe_dump(document))
    out = folder / "plan"
    assert main(["plan", str(scenario), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    orders = {u["id"]: u["order"] for u in json.loads((out / "plan.json").read_text())["uavs"]}
    assert orders == {"Wing": ["east"], "VTOL": ["west"]}, orders
    return out


#: the recovery flight's speed-up: the take-over is planned while both aircraft fly on
RECOVERY_SPEEDUP = 20


def test_a_fixed_wing_takes_over_a_lost_vtol_s_field_with_a_mission_amended_in_flight(planned_both, tmp_path):
    """The QuadPlane's SITL is killed while it surveys its field: it is marked out as a lost link, and the
    fixed wing, flying on (it cannot stop), is given the rest of that field in a mission amended and uploaded in
    flight; it flies its own field, then the rest of the other from where its own ends, lands through its
    planned landing sequence, and both fields end >= 99 % covered by the flown tracks (exit 0), its flown finish
    within 10 % of the simulator's flight of its amended mission."""
    import threading

    binary = sitl.sitl_binary(sitl.ENV_PLANE)
    folder = copy_plan(planned_both, tmp_path / "plan")
    with sitl.started(binary, [BASE, BASE], speedup=RECOVERY_SPEEDUP, models=["plane", "quadplane"],
                      params=LANDING_PARAMS, headings=HEADINGS) as (plane, quadplane):
        command = [sys.executable, "-m", "mission", "fly", str(folder), "--yes", "--speedup", str(RECOVERY_SPEEDUP),
                   "--vehicle", f"Wing={plane.url}", "--vehicle", f"VTOL={quadplane.url}"]
        with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                              env={**os.environ, "PYTHONPATH": str(ROOT)}) as process:
            lines, watchdog = [], threading.Timer(420, process.kill)
            watchdog.start()
            try:
                for line in process.stdout:
                    lines.append(line)
                    if line.startswith("VTOL: armed, AUTO"):
                        # about 150 s into its mission: its field's lines begin at about 60 s
                        threading.Timer(150 / RECOVERY_SPEEDUP, quadplane.stop).start()
                process.wait(timeout=60)
                err = process.stderr.read()
            finally:
                watchdog.cancel()
                if process.poll() is None:
                    process.kill()
    out = "".join(lines)
    assert process.returncode == 0, out[-3000:] + err[-3000:]
    assert "VTOL: OUT: link lost" in out, out[-3000:]
    assert "RECOVERY: Wing takes west" in out and "amended mission of" in out, out[-3000:]
    document = json.loads((folder / "flight.json").read_text())
    assert all(value >= 0.99 for value in document["coverage"].values()), document["coverage"]
    wing = next(u for u in document["uavs"] if u["id"] == "Wing")
    assert wing["status"] == "landed" and "east" in wing["regions_done"], wing
    assert wing["finish_s"] == pytest.approx(wing["simulated_s"], rel=0.10), wing  # its amended mission's
    assert document["recovered"] and document["recovered"][0]["to"] == "Wing"
