"""``plan.json`` as :class:`PlanFile`: every shipped scenario's file reads back to the same document and the same
bytes, the typed object is the one the pipeline made, the dict API writes what the typed one writes, and errors
name the file and the field."""

from __future__ import annotations

import dataclasses
import json

import pytest
from conftest import FARM, SCENARIOS

from mission.errors import PlanFileError
from mission.formats.plan_file import (
    PlanFile,
    RegionPlan,
    UAVPlan,
    add_missions,
    plan_document,
    read_plan_json,
    sim_document,
    write_plan_json,
)
from mission.inputs.scenario_file import load_scenario
from mission.pipeline import plan_mission


@pytest.fixture(scope="module")
def farm_plan(tmp_path_factory):
    """The small farm planned and simulated (appa, flight costs), and its written plan.json."""
    result = plan_mission(load_scenario(FARM), planner="appa")
    path = tmp_path_factory.mktemp("farm") / "plan.json"
    write_plan_json(path, result.document)
    return result, path


@pytest.mark.parametrize("name", sorted(p.stem for p in SCENARIOS.glob("*.yaml")))
def test_every_shipped_scenarios_plan_json_round_trips(name, tmp_path):
    """Each shipped scenario, planned as ``plan`` plans it: its plan.json read as a PlanFile gives back the same
    document (every field, in the same order) and rewrites the same bytes; the PlanFile read is the one the
    pipeline made, and it fits its scenario (what plan writes, export, simulate and fly accept)."""
    result = plan_mission(load_scenario(SCENARIOS / f"{name}.yaml"))
    path = tmp_path / "plan.json"
    write_plan_json(path, result.document)
    document = json.loads(path.read_text())
    plan = PlanFile.read(path)
    assert plan.document() == document
    assert list(plan.document()) == list(document)
    assert plan == result.plan_file
    plan.check_scenario(result.scenario, source=path)
    again = tmp_path / "again.json"
    plan.write(again)
    assert again.read_bytes() == path.read_bytes()
    assert PlanFile.from_document(document).document() == document


def test_the_typed_plan_holds_every_field(farm_plan):
    """The farm's PlanFile: the planner's fields, its extras, per UAV and region the mission layer's fields, and
    the simulation, typed (tuples for lists, dataclasses for parts)."""
    result, path = farm_plan
    plan = PlanFile.read(path)
    assert plan.planner == "appa" and plan.costs == "flight" and plan.objective == "scanned"
    assert plan.makespan_s == result.document["makespan_s"]
    assert plan.cost_rounds.rounds == len(plan.cost_rounds.predicted_s) >= 1
    assert [u.id for u in plan.uavs] == [u.id for u in result.scenario.uavs]
    assert all(isinstance(u, UAVPlan) and isinstance(u.order, tuple) and u.waypoints > 0 for u in plan.uavs)
    assert all(isinstance(r, RegionPlan) and len(r.entry) == 2 for r in plan.regions)
    assert plan.owners() == {rid: u.id for u in plan.uavs for rid in u.order}
    assert set(plan.sim.coverage) == {r.id for r in result.scenario.regions}
    assert plan.sim.uav(plan.uavs[0].id).distance_m > 0
    assert plan.scenario_file == str(FARM.resolve())


def test_the_dict_api_writes_what_the_typed_one_writes(farm_plan):
    """plan_document + add_missions + sim_document (the dict API the command line still calls) build the same
    document as PlanFile.of_plan -> with_missions -> with_sim."""
    result, _ = farm_plan
    document = plan_document(result.scenario, result.plan, costs="flight", objective="scanned",
                             rounds=result.rounds.document())
    add_missions(document, result.scenario, result.missions,
                 patterns={r.id: r.pattern for r in result.plan_file.regions if r.pattern is not None})
    document["sim"] = sim_document(result.simulation, objective="scanned")
    assert json.dumps(document) == json.dumps(result.document)


def test_unknown_fields_are_kept_in_place():
    """A top-level field the format does not name (a planner's extras, or one added by hand) is kept, where
    it was: between status and uavs."""
    document = {"scenario": "s", "planner": "milp", "status": "optimal", "milp": {"gap": 0.0}, "note": [1, 2],
                "uavs": [{"id": "A", "order": ["R"]}]}
    plan = PlanFile.from_document(document)
    assert plan.extras == {"milp": {"gap": 0.0}, "note": [1, 2]}
    assert json.dumps(plan.document()) == json.dumps(document)


def test_schema_errors_name_the_file_and_the_field_as_before(farm_plan, tmp_path):
    """A sweep angle that is not a number is refused by the schema, the message naming the file and the field
    exactly as read_plan_json names them; PlanFile.read raises the same error."""
    _, path = farm_plan
    document = json.loads(path.read_text())
    document["regions"][2]["sweep_angle_deg"] = "north"
    broken = tmp_path / "plan.json"
    broken.write_text(json.dumps(document))
    with pytest.raises(PlanFileError) as dict_api:
        read_plan_json(broken)
    with pytest.raises(PlanFileError) as typed:
        PlanFile.read(broken)
    expected = f"{broken}: regions[2].sweep_angle_deg: expected a number, got str"
    assert str(typed.value) == str(dict_api.value) == expected


def test_a_missing_field_is_named(farm_plan, tmp_path):
    """A simulated UAV without its id (the sim block is in the schema too) is a PlanFileError naming the file
    and sim.uavs[0].id, not a KeyError."""
    _, path = farm_plan
    document = json.loads(path.read_text())
    del document["sim"]["uavs"][0]["id"]
    broken = tmp_path / "plan.json"
    broken.write_text(json.dumps(document))
    with pytest.raises(PlanFileError, match=r"plan\.json: sim\.uavs\[0\]\.id: missing"):
        PlanFile.read(broken)


@pytest.mark.parametrize("field, value, words", [
    ("makespan_s", -1, "makespan_s: -1 out of range (must be >= 0)"),
    ("seed", -2, "seed: -2 out of range (must be >= 0)"),
    ("runtime_s", "NaN", "runtime_s: expected a finite number, got a non-finite number (NaN)"),
    ("note", [1, "-Infinity"], "note[1]: expected a finite number, got a non-finite number (-Infinity)"),
    ("makespan_s", "1e400", "makespan_s: expected a finite number, got a number out of range (1e400)"),
    ("seed", "9" * 5000, "seed: expected a finite number, got a whole number of 5000 digits"),
])
def test_negative_and_non_finite_numbers_are_refused_naming_the_field(farm_plan, tmp_path, field, value, words):
    """A negative time or seed, and a NaN or Infinity anywhere (even in a field the format does not name), a
    number beyond a float's range (``1e400``, which Python reads as inf) and a whole number longer than any float
    (Python refuses to read one of over 4300 digits: a ValueError) are refused on read, naming the file and the
    field."""
    _, path = farm_plan
    text = json.dumps({**json.loads(path.read_text()), field: value})
    broken = tmp_path / "plan.json"
    for literal in ("NaN", "-Infinity", "1e400", "9" * 5000):
        text = text.replace(f'"{literal}"', literal)
    broken.write_text(text)
    with pytest.raises(PlanFileError) as error:
        PlanFile.read(broken)
    assert str(error.value) == f"{broken}: {words}"


def test_a_plan_is_checked_against_its_scenario_naming_the_field(farm_plan):
    """check_scenario names the first field that does not fit: a UAV the scenario lacks, a region in two orders,
    a region given to a UAV that cannot scan it (the farm's west field has no scan speed for Wing)."""
    result, path = farm_plan
    plan = PlanFile.read(path)
    plan.check_scenario(result.scenario, source=path)
    ids = [u.id for u in plan.uavs]
    renamed = dataclasses.replace(plan, uavs=(dataclasses.replace(plan.uavs[0], id="Ghost"), *plan.uavs[1:]))
    with pytest.raises(PlanFileError, match=r"plan\.json: uavs\[0\]\.id: 'Ghost' is not a UAV of the scenario"):
        renamed.check_scenario(result.scenario, source=path)
    swapped = dataclasses.replace(plan, uavs=tuple(reversed(plan.uavs)))
    with pytest.raises(PlanFileError, match=rf"uavs\[0\]\.id: '{ids[1]}', where the scenario has '{ids[0]}'"):
        swapped.check_scenario(result.scenario, source=path)
    everything = tuple(r.id for r in result.scenario.regions)
    wing = ids.index("Wing")
    greedy = dataclasses.replace(plan, uavs=tuple(dataclasses.replace(u, order=everything if k == wing else ())
                                                  for k, u in enumerate(plan.uavs)), regions=None, sim=None)
    west = everything.index("west")
    with pytest.raises(PlanFileError, match=rf"uavs\[{wing}\]\.order\[{west}\]: Wing cannot scan west"):
        greedy.check_scenario(result.scenario, source=path)


def test_the_mission_files_record_is_typed_optional_and_written_last():
    """``mission_files`` (the firmware and --dji of the mission files) reads as a MissionFilesRecord and is
    written back where it was, after every older field; a plan.json without it reads as before (None)."""
    from mission.formats.plan_file import MissionFilesRecord

    document = {"scenario": "s", "uavs": [{"id": "A", "order": ["R"]}],
                "mission_files": {"firmware": "ardupilot", "dji": True}}
    plan = PlanFile.from_document(document)
    assert plan.mission_files == MissionFilesRecord(firmware="ardupilot", dji=True) and plan.extras == {}
    assert json.dumps(plan.document()) == json.dumps(document)
    del document["mission_files"]
    assert PlanFile.from_document(document).mission_files is None
