"""``python -m mission fly`` with no-fly zones on ArduCopter SITL (through ``MISSION_SITL`` only): each copter's
geofence is uploaded, verified and enabled before it arms, and the copters fly round the zones with no breach."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
import sitl
from pymavlink import mavutil

from mission.cli.main import main
from mission.inputs.scenario_file import load_scenario

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "tests" / "data" / "fly_airspace.yaml"
BASE = (46.4925, 6.7340, 520.0)
#: slow enough that arming one vehicle after another takes few of their seconds (their take-offs are apart by the
#: plan's delay plus that), and that two SITLs keep it on a loaded machine: at 20x, beside the other tests, they
#: ran at 12.2x and 13.0x, their worlds no longer on one clock (the held-back copter 80 of its seconds behind the
#: other after 100 s of wall time), and came 9 m close
SPEEDUP = 5
#: how far below SPEEDUP a SITL's clock may run and still show the speedup applied, as a share: beside the other
#: tests on two cores two SITLs at 5x ran at 3.9x and 4.1x
RATE_TOLERANCE = 0.5
#: how far apart the two SITLs' clocks may drift over their common flight, vehicle s: the receive stamps of a loaded
#: machine move it by about 4 s (3.7 s in that run); the worlds that fell off one clock at 20x drifted 80 s
CLOCK_DRIFT_S = 8.0


def _positions(tlog: Path, origin) -> np.ndarray:
    """``[k, 5]`` the airborne positions (above 1 m) of the flight in ``tlog``: wall time it was received (s),
    local x, y, height (m), the vehicle's clock (s)."""
    log = mavutil.mavlink_connection(str(tlog))
    try:
        out = []
        while (msg := log.recv_match(type="GLOBAL_POSITION_INT")) is not None:
            if msg.relative_alt > 1000:
                x, y, _ = origin.to_local(msg.lat / 1e7, msg.lon / 1e7)
                out.append((msg._timestamp, float(x), float(y), msg.relative_alt / 1000, msg.time_boot_ms / 1000))
        return np.array(out)
    finally:
        log.close()


def test_copters_fly_round_the_zones_with_their_geofences_enabled_and_keep_apart(tmp_path):
    """Two SITL copters at one altitude fly the plan of fields beyond a shed: each uploads and verifies its fence
    (the shed's polygon and a mast's circle), has FENCE_ENABLE 1, FENCE_TYPE 5 and FENCE_ALT_MAX 60 set
    (flight.json lists what changed), reports no breach, and no telemetry point of either is inside a zone; A,
    held back by the plan, takes off after B, and away from the base the two never come within 20 m across
    (their positions on the receiving wall clock, the two SITLs' clocks kept together); every field is covered
    >= 99 % and each copter finishes within 10 % of the predicted time (exit 0)."""
    binary = sitl.sitl_binary()
    out = tmp_path / "plan"
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    with sitl.started(binary, [BASE, BASE], speedup=SPEEDUP) as (a, b):
        run = subprocess.run([sys.executable, "-m", "mission", "fly", str(out), "--yes", "--speedup", str(SPEEDUP),
                              "--vehicle", f"A={a.url}", "--vehicle", f"B={b.url}"], capture_output=True, text=True,
                             cwd=ROOT, timeout=420, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.count("fence of 5 items uploaded and verified, enabled") == 2, run.stdout[-3000:]
    plan = json.loads((out / "plan.json").read_text())
    held = {u["id"]: u["start_delay_s"] for u in plan["uavs"] if u.get("start_delay_s")}
    assert list(held) == ["A"] and f"A: held back {held['A']:g} s for separation" in run.stdout, run.stdout[-3000:]
    document = json.loads((out / "flight.json").read_text())
    assert all(value >= 0.99 for value in document["coverage"].values()), document["coverage"]
    scenario = load_scenario(SCENARIO)
    zones = [z.polygon for z in scenario.airspace.zones]
    for uav in document["uavs"]:
        fence = uav["fence"]
        assert fence["items"] == 5 and fence["breaches"] == 0, uav
        assert fence["params"]["FENCE_ENABLE"][1] == 1 and fence["params"].get("FENCE_TYPE", [5, 5])[1] == 5
        assert fence["params"].get("FENCE_ALT_MAX", [60, 60])[1] == 60
        assert uav["finish_s"] == pytest.approx(uav["predicted_s"], rel=0.10), uav
        track = _positions(out / f"{uav['id']}.tlog", scenario.origin)
        points = shapely.points(track[:, 1:3])
        assert len(points) > 100
        assert not any(shapely.contains(zone, points).any() for zone in zones), uav["id"]
    a, b = (_positions(out / f"{uav}.tlog", scenario.origin) for uav in "AB")
    rates = [(t[-1, 4] - t[0, 4]) / (t[-1, 0] - t[0, 0]) for t in (a, b)]  # their clocks' s per wall s
    assert min(rates) >= (1 - RATE_TOLERANCE) * SPEEDUP, f"the SITLs ran at {rates}, not {SPEEDUP}x"
    assert a[0, 0] > b[0, 0]  # A, held back, leaves the ground after B
    clock = np.arange(max(a[0, 0], b[0, 0]), min(a[-1, 0], b[-1, 0]), 0.01)
    offset = np.interp(clock, a[:, 0], a[:, 4]) - np.interp(clock, b[:, 0], b[:, 4])  # A's clock less B's, s
    assert np.ptp(offset) <= CLOCK_DRIFT_S, f"the SITLs' clocks drifted {np.ptp(offset):.1f} s apart: not one world"
    pa, pb = (np.column_stack([np.interp(clock, t[:, 0], t[:, k]) for k in (1, 2)]) for t in (a, b))
    away = (np.hypot(*pa.T) > 20.0) & (np.hypot(*pb.T) > 20.0)
    assert np.hypot(*(pa - pb).T)[away].min() >= 20.0 - 2.0
