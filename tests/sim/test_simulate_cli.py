"""The simulator from the command line: plan adds "sim" to plan.json, simulate re-runs it, --strict, --waypoints;
simulate DIR refuses a .waypoints in DIR that is not the mission plan.json gives."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from pymavlink import mavwp

from mission.cli.main import main
from mission.cli.options import EXIT_UNDER_COVERED

CALIBRATION = Path(__file__).resolve().parents[1] / "data" / "calibration"
FARM = Path(__file__).resolve().parents[1] / "data" / "scenarios" / "small-farm.yaml"

FIELD = """
name: {name}
base: [-20.0, -20.0]
{sim}
uavs:
  - {{id: Q, max_speed: 10.0, altitude: 40.0, scan_width: 10.0}}
  - {{id: P, max_speed: 8.0, altitude: 30.0, scan_width: 14.0}}
regions:
  - {{id: F, polygon: [[0, 0], [80, 0], [80, 50], [0, 50]], scan_speed: {{Q: 6.0, P: 5.0}}}}
  - {{id: G, polygon: [[120, 0], [180, 0], [180, 30], [150, 30], [150, 80], [120, 80]], scan_speed: {{Q: 5.0}}}}
"""


def scenario(tmp_path: Path, sim: str = "", name: str = "field") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(FIELD.format(name=name, sim=sim), encoding="utf-8")
    return path


def test_plan_writes_sim_fields_and_simulate_reproduces_them(tmp_path, capsys):
    """plan adds "sim" (makespan, per-UAV events, coverage) to plan.json and prints predicted vs simulated
    time; with the default flight-time costs the prediction is the simulated makespan; simulate DIR re-flies
    the saved plan (its recorded patterns) to the same numbers."""
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", "--no-recording", str(scenario(tmp_path)), "--out", str(out),
                 "--strict"]) == 0
    printed = capsys.readouterr().out
    assert "simulated [min]" in printed and "difference" in printed
    document = json.loads((out / "plan.json").read_text())
    sim = document["sim"]
    assert set(sim["coverage"]) == {"F", "G"} and sim["under_covered"] == []
    assert [u["id"] for u in sim["uavs"]] == ["Q", "P"]
    assert sim["makespan_s"] == max(u["finish_s"] for u in sim["uavs"])
    flying = [u for u in sim["uavs"] if u["regions"]]
    assert flying and all(u["takeoff_s"] < u["finish_s"] < u["landed_s"] for u in flying)
    assert sim["makespan_s"] == pytest.approx(document["makespan_s"], abs=1e-3)
    assert main(["simulate", "--no-pictures", str(out)]) == 0
    assert json.loads((out / "plan.json").read_text())["sim"] == sim


def test_strict_exits_3_after_writing_when_under_covered(tmp_path, capsys):
    """An airframe that rounds corners very widely (tiny jerk) misses the ends of the sweeps: plan --strict
    writes plan.json, names the region on stderr and exits 3; without --strict it exits 0."""
    path = scenario(tmp_path, sim="sim: {jerk: 0.1, corner_blend: 30.0}", name="wide")
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", "--no-recording", str(path), "--out", str(out),
                 "--strict"]) == EXIT_UNDER_COVERED == 3
    assert "region F is only" in capsys.readouterr().err
    document = json.loads((out / "plan.json").read_text())
    assert "F" in document["sim"]["under_covered"]
    assert main(["plan", "--no-pictures", "--no-recording", str(path), "--out", str(out)]) == 0
    assert main(["simulate", "--no-pictures", str(out), "--strict"]) == 3


def test_simulate_waypoints_prints_every_item_time(capsys):
    """simulate --waypoints flies any QGC WPL 110 file and prints each item's time; the last line sums it up."""
    assert main(["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--speed", "12"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in lines if line.strip()[:1].isdigit()]
    assert [int(r[0]) for r in rows] == list(range(1, 18))
    assert rows[0][1] == "NAV_TAKEOFF" and rows[-1][1] == "NAV_RETURN_TO_LAUNCH"
    times = [float(r[2]) for r in rows]
    assert times == sorted(times) and "landed" in lines[-1]


@pytest.mark.parametrize("argv, message", [
    (["simulate"], "give DIR"),
    (["simulate", "--waypoints", "/nonexistent.waypoints"], "/nonexistent.waypoints: No such file"),
    (["simulate", "/nonexistent-dir"], "plan.json"),
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--sim", "accel=-1"], "--sim: accel: "),
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--sim", "acel=1"], "unknown field"),
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--sim", "wind=1"], "--sim: wind"),
    # a fixed wing's or VTOL's model values in the ranges a scenario's sim: has (disarm_delay=1e9 once grew past
    # 2.8 GB to a MemoryError)
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--airframe", "vtol", "--speed", "20",
      "--sim", "disarm_delay=1e9"], "--sim: disarm_delay: must be <= 10000"),
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--airframe", "vtol", "--speed", "20",
      "--sim", "hover_climb=1e-9"], "--sim: hover_climb: must be >= 0.1"),
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--airframe", "fixed_wing", "--speed", "20",
      "--sim", "roll_limit=0.001"], "--sim: roll_limit: must be >= 5"),
    # the top speed (the file's fastest DO_CHANGE_SPEED, 12 m/s) below a fixed wing's min_speed: named as such
    (["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--airframe", "fixed_wing", "--sim",
      "min_speed=14"], "the top speed 12 m/s is below the fixed wing's min_speed 14 m/s"),
])
def test_simulate_bad_input_is_one_line_exit_2(argv, message, capsys):
    """Missing or unreadable input: one error line naming it, exit status 2."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_fixed_wing_file_flown_past_the_simulators_longest_flight_is_one_line(monkeypatch, capsys):
    """A fixed-wing flight that goes on past :data:`sim.fixed_wing.MAX_FLIGHT_S` (48 h; lowered here to a minute, a
    file of 40 legs of 145 km took 18.7 s to get there) ends in one line naming the file, exit 2: once a
    ValueError traceback, as if a bug."""
    import sim.fixed_wing as fixed_wing

    monkeypatch.setattr(fixed_wing, "MAX_FLIGHT_S", 60.0)
    path = CALIBRATION / "medium.waypoints"
    assert main(["simulate", "--waypoints", str(path), "--airframe", "fixed_wing", "--speed", "20"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: the flight goes on past "), err


def test_bad_sim_parameter_in_scenario_is_exit_2(tmp_path, capsys):
    """A negative acceleration in the scenario's sim: is reported as file: sim.accel, exit 2, nothing written."""
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(scenario(tmp_path, sim="sim: {accel: -1}")), "--out", str(out)]) == 2
    assert "sim.accel" in capsys.readouterr().err and not out.exists()


@pytest.fixture(scope="module")
def farm(tmp_path_factory) -> Path:
    """The small farm (it has an origin) planned with appa: plan.json and Quad's and Wing's mission files."""
    out = tmp_path_factory.mktemp("farm") / "farm"
    assert main(["plan", "--no-pictures", "--no-recording", str(FARM), "--out", str(out), "--planner", "appa"]) == 0
    return out


def edit_waypoints(folder: Path, change) -> Path:
    """``folder/Quad.waypoints`` after ``change(lines)`` edits its list of lines."""
    path = folder / "Quad.waypoints"
    lines = path.read_text().splitlines()
    change(lines)
    path.write_text("\n".join(lines) + "\n")
    return path


def set_field(line: int, column: int, value: str):
    def change(lines):
        fields = lines[line - 1].split("\t")
        fields[column - 1] = value
        lines[line - 1] = "\t".join(fields)
    return change


@pytest.mark.parametrize("change, words", [
    (set_field(8, 9, "46.49353944"), "line 8: column 9 (latitude): 46.49353944 where the plan has 46.49343944"),
    (set_field(6, 6, "12.000000"), "line 6: column 6 (param2): 12 where the plan has 9"),
    (set_field(7, 11, "75.000000"), "line 7: column 11 (altitude): 75 m above home where the plan has 60 m"),
    (set_field(7, 4, "17"), "line 7: column 4 (command): command 17 where the plan has 16"),
    (set_field(7, 1, "9"), "line 7: column 1 (seq): 9 where the plan has 5"),
    (set_field(7, 2, "1"), "line 7: column 2 (current): 1 where the plan has 0"),
    (set_field(2, 3, "3"), "line 2: column 3 (frame): home in frame 3 where the plan has 0"),
    (lambda lines: lines.pop(8), "line 9: column 9 (latitude)"),
    (lambda lines: lines.pop(), "line 16: the file's last row, where the plan has 1 item(s) more "
                                "(the next: NAV_RETURN_TO_LAUNCH)"),
    (lambda lines: lines.append(lines[-2].replace("14\t", "16\t", 1)), "line 18: an item the plan does not have"),
    (set_field(8, 10, "abc"), "line 8: column 10 (longitude): expected a number, got 'abc'"),
])
def test_simulate_refuses_a_waypoints_file_that_is_not_the_plans_mission(farm, tmp_path, capsys, change, words):
    """A hand-edited DIR/Quad.waypoints (a moved waypoint, another speed, height or command, another sequence
    number or current flag or a home not in frame 0, a row removed or added, a field that is no number): simulate
    DIR reads it, exits 2 with one line naming the file and its first differing line and column, and writes
    nothing."""
    folder = tmp_path / "farm"
    shutil.copytree(farm, folder)
    path = edit_waypoints(folder, change)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    capsys.readouterr()
    assert main(["simulate", "--no-pictures", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: {words}"), err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_simulate_flies_mission_files_saved_again_or_missing(farm, tmp_path, capsys):
    """The plan's own files, Quad.waypoints saved again by pymavlink (6 decimals: within 11 cm) with a comment
    line, and a folder without Wing.waypoints: simulate DIR flies them (exit 0) to the recorded sim fields."""
    folder = tmp_path / "farm"
    shutil.copytree(farm, folder)
    sim = json.loads((farm / "plan.json").read_text())["sim"]
    loader = mavwp.MAVWPLoader()
    loader.load(str(folder / "Quad.waypoints"))
    loader.save(str(folder / "Quad.waypoints"))
    edit_waypoints(folder, lambda lines: lines.insert(3, "# checked by hand"))
    (folder / "Wing.waypoints").unlink()
    assert main(["simulate", "--no-pictures", str(folder)]) == 0
    assert json.loads((folder / "plan.json").read_text())["sim"] == sim


def test_after_a_sim_change_that_moves_the_items_export_then_simulate(tmp_path, capsys):
    """A slower acceleration in the scenario's sim: lengthens the automatic run-out, so the missions rebuilt from
    plan.json are no longer the .waypoints in DIR: simulate DIR refuses naming a file (nothing written); after
    export DIR rewrites them, simulate DIR flies them, slower than before."""
    scenario = tmp_path / "small-farm.yaml"
    scenario.write_text(FARM.read_text())
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", "--no-recording", str(scenario), "--planner", "appa", "--out", str(out)]) == 0
    before = json.loads((out / "plan.json").read_text())["sim"]["makespan_s"]
    scenario.write_text(scenario.read_text().replace("base: [0.0, 0.0]", "base: [0.0, 0.0]\nsim: {accel: 0.8}"))
    files = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert main(["simulate", "--no-pictures", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ".waypoints: line " in err[0] and "export DIR rewrites it" in err[0]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == files
    assert main(["export", str(out)]) == 0
    assert main(["simulate", "--no-pictures", str(out)]) == 0
    assert json.loads((out / "plan.json").read_text())["sim"]["makespan_s"] > before


def test_simulate_waypoints_flies_a_fixed_wing_file_as_the_plan_simulated_it(tmp_path, capsys):
    """``simulate --waypoints FILE --airframe fixed_wing`` with the UAV's wing keys and runway heading flies the
    fixed wing's exported .waypoints to the landing the plan's own simulation gives (within 0.5 s: the file
    keeps positions to 1e-8 degrees); as a multirotor the same file lands at another time."""
    scenario_path = Path(__file__).resolve().parents[1] / "data" / "fly_wing.yaml"
    out = tmp_path / "plan"
    assert main(["plan", str(scenario_path), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    landed = next(u["landed_s"] for u in json.loads((out / "plan.json").read_text())["sim"]["uavs"]
                  if u["id"] == "Wing")
    capsys.readouterr()
    wing = ["--sim", "min_speed=12", "--sim", "max_bank=35", "--sim", "l1_period=15", "--sim", "wp_radius=50",
            "--sim", "roll_limit=65", "--sim", "eas2tas=1.056", "--sim", "turn_efficiency=0.7", "--sim",
            "takeoff_climb=9.5", "--sim", "takeoff_speed=25.7", "--sim", "takeoff_accel=5"]
    assert main(["simulate", "--waypoints", str(out / "Wing.waypoints"), "--airframe", "fixed_wing",
                 "--heading", "90", "--speed", "22", *wing]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].endswith("top speed 22 m/s, fixed wing"), lines[0]
    assert float(lines[-1].split("landed ")[1].split(" s")[0]) == pytest.approx(landed, abs=0.5)
    assert main(["simulate", "--waypoints", str(out / "Wing.waypoints"), "--speed", "22"]) == 0
    copter = capsys.readouterr().out.strip().splitlines()[-1]
    assert abs(float(copter.split("landed ")[1].split(" s")[0]) - landed) > 10.0
