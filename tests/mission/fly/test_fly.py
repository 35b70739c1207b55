"""``python -m mission fly``: flights on ArduCopter SITL (through ``MISSION_SITL`` only); the refusals that need no
vehicle are in test_fly_refusals.py."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
import pytest
import shapely
import sitl
import yaml
from conftest import copy_plan

from mission.cli.main import main

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "tests" / "data" / "fly_sitl.yaml"
BASE = (46.4925, 6.7340, 520.0)  # the scenario's origin, where its base is


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> Path:
    """The tiny scenario planned once: a folder with plan.json and the mission files."""
    out = tmp_path_factory.mktemp("fly-plan")
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return out


@pytest.fixture(scope="module")
def planned_in_sorties(tmp_path_factory) -> Path:
    """The tiny scenario with A on a 120 s battery (10 s reserve, 20 s swap), planned once by APPA (and the
    documented splitting pass): A flies two sorties, B and C one flight each."""
    folder = tmp_path_factory.mktemp("fly-sorties")
    document = yaml.safe_load(SCENARIO.read_text())
    document["uavs"][0].update(endurance=120.0, reserve=10.0, swap_time=20.0)
    scenario = folder / "sorties.yaml"
    scenario.write_text(yaml.safe_dump(document))
    out = folder / "plan"
    assert main(["plan", str(scenario), "--out", str(out), "--planner", "appa", "--no-recording",
                 "--no-pictures"]) == 0
    plan = json.loads((out / "plan.json").read_text())
    assert [len(u["sorties"]) for u in plan["uavs"]] == [2, 1, 1]
    return out


def _fresh(planned: Path, tmp_path: Path) -> Path:
    """A copy of the planned folder, so each flight writes its own flight.json."""
    return copy_plan(planned, tmp_path / "plan")


@pytest.fixture(scope="module")
def fleet():
    """Three SITL copters at the base, shared by every test here that needs an autopilot, since each costs 42 s
    of its clock (and 2 s of CPU) before its EKF uses GPS and it can arm. A test takes them with :func:`_take`,
    which boots a fresh one for any that an earlier test left gone or armed; stopped after the module."""
    binary = sitl.sitl_binary()
    with sitl.started(binary, [BASE] * 3) as instances:
        yield binary, instances


def _take(fleet, speedup: int, count: int = 3) -> list[sitl.Instance]:
    """``count`` of the fleet's vehicles (those still running first), each disarmed at the base with its clock at
    ``speedup``. A fresh one is left waiting for the flight's connection (its clock starts then); one that has
    flown is resumed, checked and set to ``speedup``, and replaced by a fresh one if an earlier flight left it
    gone or armed."""
    binary, instances = fleet
    taken = []
    for k in sorted(range(len(instances)), key=lambda k: instances[k].process.poll() is not None)[:count]:
        instance = instances[k]
        if instance.flown or instance.speedup != speedup:
            instance.resume()
            if not sitl.standing(instance, speedup):
                sitl.remove(instance)
                instance = instances[k] = sitl.start(binary, instance.number, BASE, speedup=speedup)
        instance.flown = True
        taken.append(instance)
    return taken


def _fly(folder: Path, args: list[str], vehicles: dict[str, sitl.Instance], *, speedup: int = sitl.SPEEDUP,
         on_line=None) -> subprocess.CompletedProcess:
    """``python -m mission fly FOLDER --yes --speedup SPEEDUP ARGS``; each vehicle's simulator in ``vehicles``
    (UAV id -> instance) is paused once the command says that vehicle is done (landed for good, or refused
    before arming), so that the vehicles still flying get the machine's cores (a SITL costs as much CPU standing
    as flying); a paused one stays paused until the next flight takes it, unless work waits for a re-launch (then
    every one is resumed and none paused: a landed one may fly again). ``on_line(line)`` sees every line."""
    done = re.compile(r"^(\w+): (landed and disarmed|OUT: refused before arming)")
    command = [sys.executable, "-m", "mission", "fly", str(folder), "--yes", "--speedup", str(speedup), *args]
    with tempfile.TemporaryFile("w+") as err, subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=err, text=True, cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)}) as process:
        lines, watchdog, waits = [], threading.Timer(420, process.kill), False  # a hung flight fails, never blocks
        watchdog.start()
        try:
            for line in process.stdout:
                lines.append(line)
                if on_line is not None:
                    on_line(line)
                if "to be re-launched with" in line and not waits:
                    waits = True
                    for v in vehicles.values():
                        v.resume()
                match = done.match(line)
                if match and match.group(1) in vehicles and not waits:
                    vehicles[match.group(1)].pause()
            process.wait(timeout=60)
        finally:
            watchdog.cancel()
            if process.poll() is None:
                process.kill()
                process.wait()
        err.seek(0)
        return subprocess.CompletedProcess(command, process.returncode, "".join(lines), err.read())


def test_three_vehicles_fly_the_plan_end_to_end(planned_in_sorties, tmp_path, fleet):
    """Three SITL copters fly the three-UAV plan from the command line, A in two sorties: every mission uploads
    and verifies (A's second while it stands at the base after its first landing), A waits its 20 s battery
    swap and takes off again, every region is covered >= 99 % by the flown tracks, each UAV's flown landing is
    within 10 % of the simulated one (A's per sortie, take-off to landing: arming at a 100x speed-up takes
    simulated seconds the plan does not have), and flight.json, flight.rrd and one .tlog per vehicle are
    written (exit 0)."""
    vehicles = _take(fleet, sitl.SPEEDUP)
    folder = _fresh(planned_in_sorties, tmp_path)
    plan = json.loads((folder / "plan.json").read_text())
    args = [a for uav, v in zip("ABC", vehicles) for a in ("--vehicle", f"{uav}={v.url}")]
    run = _fly(folder, args, dict(zip("ABC", vehicles)))
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.count("uploaded and verified") == 4
    assert "A: sortie 1 of 2 landed" in run.stdout and "A: sortie 2 of 2: mission of" in run.stdout
    document = json.loads((folder / "flight.json").read_text())
    assert all(value >= 0.99 for value in document["coverage"].values()), document["coverage"]
    assert sorted(document["coverage"]) == ["F1", "F2", "F3", "F4", "F5"]
    assert document["objective"] == "landed"  # a UAV on a battery: the plan times the landings
    simulated = {u["id"]: u for u in plan["sim"]["uavs"]}
    for uav in document["uavs"]:
        assert uav["status"] == "landed"
        assert uav["landed_s"] > uav["finish_s"]
        assert uav["simulated_s"] == pytest.approx(simulated[uav["id"]]["landed_s"], abs=1e-3)
        if uav["id"] != "A":
            assert uav["landed_s"] == pytest.approx(uav["simulated_s"], rel=0.10), uav
            continue
        first, second = uav["sorties"]
        assert second["takeoff_s"] - first["landed_s"] >= 20.0 - 0.5
        assert uav["landed_s"] == second["landed_s"]
        sim_first, sim_second = simulated["A"]["sorties"]
        assert first["flight_s"] == pytest.approx(sim_first["flight_s"], rel=0.10), (uav, sim_first)
        assert second["flight_s"] == pytest.approx(sim_second["flight_s"], rel=0.10), (uav, sim_second)
    done = sorted(r for uav in document["uavs"] for r in uav["regions_done"])
    assert done == ["F1", "F2", "F3", "F4", "F5"]
    assert document["recovered"] == []
    for uav in "ABC":
        assert (folder / f"{uav}.tlog").stat().st_size > 10_000
    assert (folder / "flight.rrd").stat().st_size > 10_000


#: the recovery flight's speed-up: its test acts on what the monitor has seen, and on a loaded machine the
#: monitor reads a vehicle flat out at 100x seconds late (its vehicles tens of seconds further on than it knows);
#: at 10x the vehicles leave it the CPU to keep up
RECOVERY_SPEEDUP = 10


def test_vehicle_stopped_mid_survey_is_recovered(planned, tmp_path, fleet):
    """One vehicle is killed 6 m before the end of the first sweep line of its first region: it is marked out
    (link lost), the others take over the rest of that region (that line's last metres too) and its other region
    in flight, and every region still ends >= 99 % covered, each taker's flown finish within 10 % of its amended
    mission's simulated one. (Recovery once dropped the unflown end of a line as a strip too thin to fly: this
    region then ended 96.8-97.4 % covered.)"""
    from mission.export import replay_plan
    from mission.fly.executor import Options, fly
    from mission.fly.link import parse_endpoint
    from mission.formats.plan_file import read_plan_json
    from mission.inputs.scenario_file import load_scenario

    vehicles = _take(fleet, RECOVERY_SPEEDUP)
    scenario = load_scenario(SCENARIO)
    document = read_plan_json(planned / "plan.json")
    missions = replay_plan(document, scenario)
    victim = next(m for m in missions if len(m.passes) == 2)  # a UAV with two regions
    index = [m.uav.id for m in missions].index(victim.uav.id)
    instances = {m.uav.id: v for m, v in zip(missions, vehicles)}
    endpoints = {uav: parse_endpoint(v.url) for uav, v in instances.items()}
    sweeps = [k + 1 for k, item in enumerate(victim.items) if item.kind == "sweep"
              and item.region == victim.passes[0].region]
    end = victim.items[sweeps[0] - 1]  # the first line's end
    killed = []

    # as early as there is something flown to take over from (on a loaded machine the monitor sees the vehicles
    # seconds late, and a later kill could find the others already on their way home), and where the rest is
    # hardest: the last metres of a line must be flown again (or past them, if the monitor saw none of them;
    # "at least" its index: ArduCopter reports a waypoint followed by a DO command under the command's index)
    def kill_near_the_end_of_the_first_line(state):
        v = next(s for s in state if s.id == victim.uav.id)
        link = v.link
        close = link.seq == sweeps[0] and link.local is not None and math.dist(link.local[:2], (end.x, end.y)) < 6.0
        if not killed and v.status == "flying" and (close or max(link.reached, default=0) >= sweeps[0]):
            vehicles[index].stop()
            killed.append(v.t())
        for s in state:
            if s.status == "landed":  # done: its simulator's CPU goes to those still flying
                instances[s.id].pause()

    result = fly(scenario, document, missions, endpoints, Options(speedup=RECOVERY_SPEEDUP, yes=True, table=False),
                 tlog_dir=tmp_path, on_tick=kill_near_the_end_of_the_first_line)
    assert killed
    out = {u["id"]: u for u in result.document["uavs"]}
    assert out[victim.uav.id]["status"] == "out" and "link lost" in out[victim.uav.id]["reason"]
    assert victim.passes[0].region not in out[victim.uav.id]["regions_done"]
    taken = [r for rec in result.document["recovered"] for r in rec["regions"]]
    assert result.document["recovered"] and all(rec["from"] == victim.uav.id for rec in result.document["recovered"])
    assert victim.passes[1].region in taken
    assert any(r.startswith(victim.passes[0].region + "~") or r == victim.passes[0].region for r in taken)
    # on failure, what a diagnosis needs: each vehicle's end, what it did and who took what
    said = (result.coverage, [{k: u.get(k) for k in ("id", "status", "reason", "landed_s", "regions_done")}
                              for u in result.document["uavs"]], result.document["recovered"],
            {uid: max(np.diff(track.t), default=0.0) for uid, track in result.tracks.items()})  # telemetry gaps, s
    assert all(value >= 0.99 for value in result.coverage.values()), said
    assert all(u["status"] == "landed" for uid, u in out.items() if uid != victim.uav.id), said
    for uid, u in out.items():  # the takers' flown finish against the simulator's flight of their amended mission
        assert uid == victim.uav.id or u["finish_s"] == pytest.approx(u["simulated_s"], rel=0.10), said


@pytest.mark.parametrize("moment", ["upload", "flight"])
def test_a_vehicle_whose_link_is_reset_is_lost_and_fly_ends_normally(planned, tmp_path, fleet, moment):
    """The command line flies the plan, one vehicle through a TCP relay that resets ``fly``'s connection
    (``Connection reset by peer``) and kills its SITL process: as its mission upload begins, or a few seconds into
    its mission. ``fly`` marks it out as a lost link, the others fly its work, and
    it ends with flight.json written and exit 0 or 3 (issue 31: the reset during the upload escaped, and ``fly``
    ended with exit 2 as if its input were bad; in flight it was taken for a silent link)."""
    vehicles = _take(fleet, RECOVERY_SPEEDUP)
    folder = _fresh(planned, tmp_path)
    plan = json.loads((folder / "plan.json").read_text())
    victim = next(u["id"] for u in plan["uavs"] if len(u["order"]) == 2)
    instances = dict(zip("ABC", vehicles))
    relay = sitl.ResettingProxy(instances[victim].url, reset_on=44 if moment == "upload" else None,
                                on_fire=instances[victim].stop)

    def reset_and_kill():
        relay.reset()
        instances[victim].stop()

    killer = threading.Timer(3.0, reset_and_kill)  # 30 s of its clock at 10x: in its first region

    def kill_once_it_flies(line):
        if moment == "flight" and line.startswith(f"{victim}: armed, AUTO"):
            killer.start()

    urls = {uav: relay.url if uav == victim else v.url for uav, v in instances.items()}
    args = [a for uav, url in urls.items() for a in ("--vehicle", f"{uav}={url}")]
    try:
        run = _fly(folder, args, instances, speedup=RECOVERY_SPEEDUP, on_line=kill_once_it_flies)
    finally:
        killer.cancel()
        relay.close()
    said = run.stdout[-3000:] + run.stderr[-3000:]
    assert run.returncode in (0, 3) and "Traceback" not in run.stderr, said
    document = json.loads((folder / "flight.json").read_text())
    entry = next(u for u in document["uavs"] if u["id"] == victim)
    assert entry["status"] == "out" and entry["reason"].startswith("link lost"), said
    if moment == "upload":
        assert entry["reason"] == "link lost (Connection reset by peer)" and entry["landed_s"] is None, said
    else:
        assert instances[victim].process.poll() is not None, said  # it was killed
    assert any(r["from"] == victim for r in document["recovered"]), said


def test_a_taker_whose_link_is_reset_during_its_amendment_is_lost_and_its_work_handed_on(planned, tmp_path, fleet):
    """One vehicle is killed a few seconds into its mission; the others reach ``fly`` through relays that reset
    the link at the start of their second upload (the amendment in flight, ``MISSION_COUNT``) and kill that
    taker's SITL process. A taker lost while
    its amendment goes up is out as a lost link, what it was given goes on to whoever is left (or is said to be
    left to nobody), and ``fly`` ends normally: exit 0 or 3, flight.json naming every vehicle, no traceback
    (issue 31: a reset during an amendment was never flown)."""
    vehicles = _take(fleet, RECOVERY_SPEEDUP)
    folder = _fresh(planned, tmp_path)
    plan = json.loads((folder / "plan.json").read_text())
    victim = next(u["id"] for u in plan["uavs"] if len(u["order"]) == 2)
    instances = dict(zip("ABC", vehicles))
    relays = {uav: sitl.ResettingProxy(v.url, reset_on=44, nth=2, on_fire=v.stop) for uav, v in instances.items()
              if uav != victim}
    killer = threading.Timer(3.0, instances[victim].stop)  # 30 s of its clock at 10x: in its first region

    def kill_once_it_flies(line):
        if line.startswith(f"{victim}: armed, AUTO"):
            killer.start()

    urls = {uav: relays[uav].url if uav in relays else v.url for uav, v in instances.items()}
    args = [a for uav, url in urls.items() for a in ("--vehicle", f"{uav}={url}")]
    try:
        run = _fly(folder, args, instances, speedup=RECOVERY_SPEEDUP, on_line=kill_once_it_flies)
    finally:
        killer.cancel()
        for relay in relays.values():
            relay.close()
    said = run.stdout[-4000:] + run.stderr[-3000:]
    assert run.returncode in (0, 3) and "Traceback" not in run.stderr, said
    document = json.loads((folder / "flight.json").read_text())
    out = {u["id"]: u for u in document["uavs"]}
    assert sorted(out) == ["A", "B", "C"], said
    assert out[victim]["status"] == "out" and out[victim]["reason"].startswith("link lost"), said
    reset = [uav for uav, relay in relays.items() if relay.fired]
    assert reset, said  # some taker's amendment went up through its relay
    for uav in reset:
        assert out[uav]["status"] == "out" and out[uav]["reason"] == "link lost (Connection reset by peer)", said
    others = [uav for uav in relays if uav not in reset]
    assert any(r["from"] == victim for r in document["recovered"]) or "nobody left" in run.stdout, said
    if others:
        assert all(out[uav]["status"] in ("landed", "out") for uav in others), said


def _swap_flight(folder: Path, instances: dict, margin: float, on_line):
    """Fly ``folder`` on ``instances`` with ``--swap-margin margin``, ``on_line`` seeing every line: (the run, the
    end of what it said, flight.json or {} without one, its UAVs by id)."""
    args = [a for uav, v in instances.items() for a in ("--vehicle", f"{uav}={v.url}")]
    run = _fly(folder, [*args, "--swap-margin", f"{margin:g}"], instances, speedup=RECOVERY_SPEEDUP, on_line=on_line)
    flight = folder / "flight.json"
    document = json.loads(flight.read_text()) if flight.exists() else {}
    return run, run.stdout[-4000:] + run.stderr[-3000:], document, {u["id"]: u for u in document.get("uavs", [])}


def test_a_vehicle_killed_in_its_battery_swap_is_out_and_its_unflown_work_flown_by_a_re_launch(planned_in_sorties,
                                                                                                 tmp_path, fleet):
    """A (two sorties) has its SITL killed as it lands from its first sortie, in its battery swap: its link is
    taken for the swap's power-off, it does not answer again within the swap margin (``--swap-margin 5``), and it
    is out. Its second sortie's field goes to whoever can still take it; B and C, on their way home, cannot, so
    the first of them to land is re-launched for it, flies it and lands: exit 0, every region >= 99 % covered,
    flight.json with A's flown first sortie, B and C landed, no traceback. (Issue 31: a vehicle lost in its swap was
    never flown against an autopilot; without re-launches its field ended under-covered, exit 3.)"""
    vehicles = _take(fleet, RECOVERY_SPEEDUP)
    folder = _fresh(planned_in_sorties, tmp_path)
    instances = dict(zip("ABC", vehicles))
    killed = []

    def kill_when_it_lands(line):
        if not killed and line.startswith("A: sortie 1 of 2 landed"):
            instances["A"].stop()
            killed.append(line)

    run, said, document, out = _swap_flight(folder, instances, 5, kill_when_it_lands)
    assert killed, said
    assert run.returncode == 0 and "Traceback" not in run.stderr, said
    assert "A: link lost in its battery swap" in run.stdout and "A: OUT: not back within" in run.stdout, said
    assert out["A"]["status"] == "out" and out["A"]["sorties"][0]["landed_s"] is not None, said
    assert any(r["from"] == "A" for r in document["recovered"]), said
    if "nobody left to take" in run.stdout:
        assert any(r.get("relaunched") for r in document["recovered"]) and "re-launched for" in run.stdout, said
    assert all(out[uav]["status"] == "landed" for uav in "BC"), said
    assert all(value >= 0.99 for value in document["coverage"].values()), (document["coverage"], said)


def test_a_vehicle_power_cycled_in_its_swap_is_reconnected_and_flies_its_next_sortie(planned_in_sorties, tmp_path,
                                                                                      fleet):
    """A's SITL is killed as it lands from its first sortie (the airframe off) and started again on the same port
    and system id, its clock from zero: ``fly`` takes the lost link for the swap's power-off, reconnects, checks A
    again, uploads its second sortie and flies it. Exit 0, all landed, every region >= 99 % covered."""
    binary, pool = fleet
    vehicles = _take(fleet, RECOVERY_SPEEDUP)
    folder = _fresh(planned_in_sorties, tmp_path)
    instances = dict(zip("ABC", vehicles))
    cycled = []

    def power_cycle_when_it_lands(line):  # fly's output waits meanwhile: a few lines at most
        if not cycled and line.startswith("A: sortie 1 of 2 landed"):
            off = instances["A"]
            sitl.remove(off)
            on = sitl.start(binary, off.number, BASE, speedup=RECOVERY_SPEEDUP)
            on.flown = True
            pool[pool.index(off)] = instances["A"] = on  # the fleet stops it after the module
            cycled.append(line)

    run, said, document, out = _swap_flight(folder, instances, 120, power_cycle_when_it_lands)
    assert cycled, said
    assert run.returncode == 0 and "Traceback" not in run.stderr, said
    assert "A: link lost in its battery swap" in run.stdout and "A: reconnected after its link" in run.stdout, said
    assert all(u["status"] == "landed" for u in out.values()) and not document["recovered"], said
    assert len(out["A"]["sorties"]) == 2 and all(s["landed_s"] is not None for s in out["A"]["sorties"]), out["A"]
    assert all(value >= 0.99 for value in document["coverage"].values()), document["coverage"]


def test_rejected_upload_is_reported_with_its_ack_code(fleet):
    """A mission the autopilot refuses (a latitude of 95 degrees) ends the upload with the autopilot's
    MAV_MISSION_RESULT code and name."""
    from mission.fly import link as ml
    (vehicle,) = _take(fleet, sitl.SPEEDUP, count=1)
    conn = ml.connect(ml.parse_endpoint(vehicle.url), timeout_s=30)
    ml.request_streams(conn)
    booted = ml.wait_for(conn, ["SYSTEM_TIME"], 60, lambda m: m.time_boot_ms > 10_000)  # its mission store is up
    assert booted is not None
    rows = [(0, 1, 0, 16, (0.0,) * 4, *BASE), (1, 0, 3, 22, (0.0,) * 4, 0.0, 0.0, 30.0),
            (2, 0, 3, 16, (0.0,) * 4, 95.0, 6.734, 30.0)]
    with pytest.raises(ml.UploadRejected) as info:
        ml.upload_mission(conn, rows)
    conn.close()
    assert info.value.code == 10 and "MAV_MISSION_INVALID_PARAM5_X" in str(info.value)


@pytest.fixture(scope="module")
def planned_far(tmp_path_factory) -> Path:
    """The tiny scenario with its origin (its base) 0.01 degrees of latitude (1.1 km) south of where the fleet
    stands, planned once."""
    folder = tmp_path_factory.mktemp("fly-far")
    document = yaml.safe_load(SCENARIO.read_text())
    document["origin"]["lat"] = BASE[0] - 0.01
    scenario = folder / "far.yaml"
    scenario.write_text(yaml.safe_dump(document))
    out = folder / "plan"
    assert main(["plan", str(scenario), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return out


def test_far_vehicle_refused_and_unflown_regions_end_incomplete_with_a_refly_plan(planned_far, tmp_path, fleet,
                                                                                 capsys, caplog):
    """B's autopilot stands 1.1 km from the plan's base: it is refused before arming, naming the distance, and
    never armed. A and C have no vehicle, and --no-recover keeps every region unflown (nobody flies here: the
    other flight tests fly): the survey ends incomplete (exit 3), flight.json lists every region as
    under-covered and --refly writes a plan of exactly those gaps, whole regions, into DIR/refly (without its
    pictures: --no-pictures)."""
    (vehicle,) = _take(fleet, sitl.SPEEDUP, count=1)
    folder = _fresh(planned_far, tmp_path)
    code = main(["fly", str(folder), "--yes", "--speedup", str(sitl.SPEEDUP), "--vehicle", f"B={vehicle.url}",
                 "--no-recover", "--refly", "--no-pictures"])
    out = capsys.readouterr().out
    assert code == 3, out[-3000:] + caplog.text[-3000:]
    assert "B: OUT: refused before arming: home 111" in out
    assert "armed" not in out.replace("refused before arming", "")
    assert "A has a mission but no --vehicle: its regions stay unflown (--no-recover)" in caplog.text
    document = json.loads((folder / "flight.json").read_text())
    b = next(u for u in document["uavs"] if u["id"] == "B")
    assert b["status"] == "out" and b["landed_s"] is None and b["regions_done"] == []
    assert all(value == 0.0 for value in document["coverage"].values()), document["coverage"]
    assert sorted(document["under_covered"]) == ["F1", "F2", "F3", "F4", "F5"]
    assert document["recovered"] == []
    plan = json.loads((folder / "refly" / "plan.json").read_text())
    assert not list((folder / "refly").glob("*.png"))  # --no-pictures
    gaps = sorted(r for u in plan["uavs"] for r in u["order"])
    assert gaps == [f"F{k}~gap1" for k in range(1, 6)]
    scenario = yaml.safe_load((folder / "refly" / "refly.yaml").read_text())
    original = {r["id"]: r for r in yaml.safe_load(SCENARIO.read_text())["regions"]}
    for region in scenario["regions"]:  # an unseen region's gap is the whole region
        ring = original[region["id"].removesuffix("~gap1")]["polygon"]
        assert shapely.Polygon(region["polygon"]).symmetric_difference(shapely.Polygon(ring)).area < 1.0, region


def test_an_interrupted_flight_keeps_its_telemetry_in_the_recording(planned, tmp_path, monkeypatch, capsys):
    """Ctrl-C while the fleet flies: exit 130, and flight.rrd holds the samples that came before it, also those
    the recorder was still holding for its next batch."""
    from rerun.chunk import RrdReader

    import mission.fly.executor

    def interrupted(scenario, document, missions, endpoints, options, *, recorder, **kwargs):
        for k in range(3):
            recorder.position("A", float(k), (float(k), 0.0, 15.0), 8.0, "scanning", "AUTO")
        raise KeyboardInterrupt

    monkeypatch.setattr(mission.fly.executor, "fly", interrupted)
    folder = _fresh(planned, tmp_path)
    assert main(["fly", str(folder), "--vehicle", "A=tcp:127.0.0.1:1", "--yes"]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "interrupted"
    chunks = RrdReader(folder / "flight.rrd").stream()
    times = [t for chunk in chunks if chunk.entity_path.lstrip("/") == "world/flown/A"
             for batch in [chunk.to_record_batch()] if "flight_time" in batch.schema.names
             for t in batch.column("flight_time").cast("int64").to_numpy() / 1e9]
    assert sorted(times) == [0.0, 1.0, 2.0]
    assert not (folder / "flight.json").exists()
