"""The wind in the report: plan.json's ``wind`` block (layers, each UAV's wind, its finish in calm air and what the
wind costs against it), the console's wind lines, and ``simulate DIR --wind SPEED,FROM`` flying a saved plan in
another wind (and refusing a malformed one in one line)."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import shutil
from pathlib import Path

import pytest

from mission.cli.main import main
from mission.formats.plan_file import PlanFile
from mission.inputs.scenario_file import load_scenario
from sim.run import simulate_missions

CALIBRATION = Path(__file__).resolve().parents[1] / "data" / "calibration"

#: one multirotor flying a small field far to the west of the base, one a small field far to the east: with a
#: wind from the west (270), the first flies out into it (upwind), the second with it (downwind)
FLEET = """
name: {name}
base: [0.0, 0.0]
{wind}
uavs:
  - {{id: West, max_speed: 10.0, altitude: 40.0, scan_width: 20.0}}
  - {{id: East, max_speed: 10.0, altitude: 40.0, scan_width: 20.0}}
regions:
  - {{id: W, polygon: [[-640, -20], [-600, -20], [-600, 20], [-640, 20]], scan_speed: {{West: 6.0}}}}
  - {{id: E, polygon: [[600, -20], [640, -20], [640, 20], [600, 20]], scan_speed: {{East: 6.0}}}}
"""


def write_fleet(tmp_path: Path, wind: str = "", name: str = "fleet") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(FLEET.format(name=name, wind=wind), encoding="utf-8")
    return path


def plan(tmp_path: Path, scenario: Path, name: str = "out") -> Path:
    out = tmp_path / name
    assert main(["plan", str(scenario), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return out


@pytest.fixture(scope="module")
def windy(tmp_path_factory):
    """The fleet planned in ``wind: {speed: 8, from: 270}`` (the air moves east): its folder, scenario and what
    plan printed."""
    tmp = tmp_path_factory.mktemp("windy")
    scenario = write_fleet(tmp, "wind: {speed: 8, from: 270}")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        out = plan(tmp, scenario)
    return out, scenario, printed.getvalue()


def test_plan_json_wind_block_gives_the_layers_and_each_uavs_wind(windy):
    """With ``wind: {speed: 8, from: 270}`` plan.json's wind block gives the one layer as given (no ``up_to``
    for the top), every UAV's wind at its altitude, and each UAV's calm-air finish plus the difference is its
    finish in the sim block; the calm finish is the same missions flown with no wind; the block reads back
    typed."""
    out, scenario_path, _ = windy
    document = json.loads((out / "plan.json").read_text())
    block = document["wind"]
    assert block["source"] == "scenario"
    assert block["layers"] == [{"speed": 8.0, "from": 270.0}]
    assert [(u["uav"], u["speed"], u["from"]) for u in block["uavs"]] == [("West", 8.0, 270.0), ("East", 8.0, 270.0)]
    sim = {u["id"]: u["finish_s"] for u in document["sim"]["uavs"]}
    plan_file = PlanFile.read(out / "plan.json")
    scenario = load_scenario(scenario_path)
    from mission.export import replay_plan

    missions = replay_plan(plan_file, scenario, source=out / "plan.json")
    calm = {f.uav: f.finish_s for f in simulate_missions(dataclasses.replace(scenario, wind=None), missions).flights}
    for entry in block["uavs"]:
        assert entry["calm_finish_s"] == pytest.approx(calm[entry["uav"]], abs=1e-3)
        assert entry["calm_finish_s"] + entry["difference_s"] == pytest.approx(sim[entry["uav"]], abs=2e-3)
        assert entry["difference_pct"] == pytest.approx(100 * entry["difference_s"] / entry["calm_finish_s"],
                                                        abs=0.01)
    assert block["calm_makespan_s"] + block["difference_s"] == pytest.approx(document["sim"]["makespan_s"], abs=2e-3)
    assert plan_file.wind.uav("West").from_deg == 270.0 and plan_file.document() == document


def test_the_air_of_a_wind_from_270_moves_east(windy):
    """A wind from 270 degrees (west) is flown as air moving east: every UAV's simulated airframe carries
    (+8, 0) m/s."""
    _, scenario_path, _ = windy
    scenario = load_scenario(scenario_path)
    from sim.run import airframe_for

    for uav in scenario.uavs:
        east, north = airframe_for(scenario, uav).wind
        assert east == pytest.approx(8.0) and north == pytest.approx(0.0, abs=1e-9)


def test_a_uav_flying_upwind_loses_time_against_calm_air(windy):
    """The UAV whose field lies 600 m upwind (west, into a wind from 270: 2 m/s over the ground at its top speed)
    finishes later than in calm air: its difference is positive, and far larger than that of the UAV flying out
    downwind, whose commanded ground speed the wind cannot raise."""
    out, *_ = windy
    block = {u["uav"]: u for u in json.loads((out / "plan.json").read_text())["wind"]["uavs"]}
    assert block["West"]["difference_s"] > 30.0
    assert block["West"]["difference_s"] > 5 * abs(block["East"]["difference_s"])


def test_plan_prints_the_wind_and_what_it_costs_each_uav(windy):
    """plan prints the wind line ("wind 8 m/s from 270 deg (at every height)") and per UAV the time the wind
    costs against calm air, in s and %, as plan.json records it; no deprecation note for a ``wind:`` key."""
    out, _, printed = windy
    block = json.loads((out / "plan.json").read_text())["wind"]
    assert "wind 8 m/s from 270 deg (at every height)" in printed
    west = [line for line in printed.splitlines() if line.startswith("West ")][-1]  # the wind table's
    entry = block["uavs"][0]
    assert f"costs {entry['difference_s']:.1f} s ({entry['difference_pct']:+.1f}%)" in west
    assert "deprecated" not in printed


def test_sim_wind_is_reported_as_the_same_wind_with_its_deprecation_note(tmp_path, capsys):
    """A scenario with the older ``sim: {wind: [8, 0]}`` plans in the same wind (from 270), its block says it came
    from ``sim.wind`` and plan prints the deprecation note with the ``wind:`` to give instead."""
    out = plan(tmp_path, write_fleet(tmp_path, "sim: {wind: [8.0, 0.0]}"))
    printed = capsys.readouterr().out
    block = json.loads((out / "plan.json").read_text())["wind"]
    assert block["source"] == "sim.wind" and block["layers"] == [{"speed": 8.0, "from": 270.0}]
    assert "note: sim.wind is deprecated: give wind: {speed: 8, from: 270}" in printed


def test_without_wind_plan_json_has_no_wind_block(tmp_path, capsys):
    """In calm air (no ``wind:``) plan.json has no wind block and plan prints no wind line."""
    out = plan(tmp_path, write_fleet(tmp_path))
    assert "wind" not in json.loads((out / "plan.json").read_text())
    assert "wind " not in capsys.readouterr().out


def test_simulate_wind_flies_a_calm_plan_in_a_wind_and_back(tmp_path, capsys):
    """``simulate DIR --wind 6,270`` flies a calm-air plan in that wind: the sim block's upwind UAV finishes later,
    the wind block records the wind (source --wind) and its cost against calm air (the old sim block), and the
    console says so; ``simulate DIR`` without it flies the scenario's calm air again, to the old sim block, with
    no wind block."""
    out = plan(tmp_path, write_fleet(tmp_path))
    calm = json.loads((out / "plan.json").read_text())
    capsys.readouterr()
    assert main(["simulate", "--no-pictures", str(out), "--wind", "6,270"]) == 0
    printed = capsys.readouterr().out
    windy = json.loads((out / "plan.json").read_text())
    finish = {u["id"]: u["finish_s"] for u in windy["sim"]["uavs"]}
    calm_finish = {u["id"]: u["finish_s"] for u in calm["sim"]["uavs"]}
    assert finish["West"] > calm_finish["West"] + 30.0
    block = windy["wind"]
    assert block["source"] == "--wind" and block["layers"] == [{"speed": 6.0, "from": 270.0}]
    west = block["uavs"][0]
    assert west["calm_finish_s"] == pytest.approx(calm_finish["West"], abs=1e-3)
    assert west["difference_s"] == pytest.approx(finish["West"] - calm_finish["West"], abs=2e-3)
    assert "wind 6 m/s from 270 deg (at every height)" in printed
    assert "--wind 6,270: plan.json's sim and wind blocks are this flight's" in printed
    assert main(["simulate", "--no-pictures", str(out)]) == 0
    again = json.loads((out / "plan.json").read_text())
    assert again["sim"] == calm["sim"] and "wind" not in again


def test_simulate_wind_calm_over_a_windy_plan_records_calm_air(windy, tmp_path, capsys):
    """``--wind 0,0`` over a plan made in a wind flies it in calm air: the sim block's finishes are the wind
    block's calm ones of the plan, and the block says the air was calm (0 m/s, source --wind)."""
    folder = tmp_path / "copy"
    shutil.copytree(windy[0], folder)
    before = json.loads((folder / "plan.json").read_text())["wind"]
    assert main(["simulate", "--no-pictures", str(folder), "--wind", "0,0"]) == 0
    after = json.loads((folder / "plan.json").read_text())
    finish = {u["id"]: u["finish_s"] for u in after["sim"]["uavs"]}
    assert {u["uav"]: u["calm_finish_s"] for u in before["uavs"]} == pytest.approx(finish, abs=1e-3)
    assert after["wind"]["source"] == "--wind" and after["wind"]["layers"] == [{"speed": 0.0, "from": 0.0}]
    assert all(u["difference_s"] == 0 for u in after["wind"]["uavs"])
    assert "wind calm (0 m/s)" in capsys.readouterr().out


@pytest.mark.parametrize("value, words", [
    ("8", "expected SPEED,FROM"), ("8,250,3", "expected SPEED,FROM"), ("fast,250", "expected two numbers"),
    ("8,400", "must lie in [0, 360]"), ("-1,250", "the speed must lie in [0, 100]"), ("nan,0", "the speed"),
    ("10,90", "as strong as or stronger than West's"),
])
def test_simulate_refuses_a_bad_wind_in_one_line(tmp_path, capsys, value, words):
    """A malformed ``--wind`` (not two numbers, a direction outside [0, 360], a negative speed) or one a UAV
    cannot fly against is refused in one line, exit 2, and plan.json is left as it was."""
    out = plan(tmp_path, write_fleet(tmp_path))
    before = (out / "plan.json").read_bytes()
    capsys.readouterr()
    assert main(["simulate", "--no-pictures", str(out), f"--wind={value}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --wind: ") and words in err[0], err
    assert (out / "plan.json").read_bytes() == before


def test_simulate_waypoints_wind_is_the_sim_wind_vector(capsys):
    """``simulate --waypoints FILE --wind 5,270`` flies the file in air moving east at 5 m/s: the same times as
    ``--sim wind=5,0``, later than in calm air."""
    file = str(CALIBRATION / "medium.waypoints")

    def times(*extra) -> str:
        assert main(["simulate", "--waypoints", file, "--speed", "12", *extra]) == 0
        return capsys.readouterr().out.splitlines()[-1]

    windy, vector, calm = times("--wind", "5,270"), times("--sim", "wind=5,0"), times()
    assert windy == vector and windy != calm


@pytest.mark.parametrize("extra, words", [
    (["--airframe", "fixed_wing"], "in still air"),
    (["--sim", "wind=1,0"], "give the wind once"),
])
def test_simulate_waypoints_wind_refused_where_it_would_do_nothing(capsys, extra, words):
    """``--waypoints --wind`` with the fixed-wing model (which flies in still air) or with ``--sim wind`` too is
    refused in one line, exit 2."""
    assert main(["simulate", "--waypoints", str(CALIBRATION / "medium.waypoints"), "--wind", "5,270",
                 *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --wind: ") and words in err[0], err
