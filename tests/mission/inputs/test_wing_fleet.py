"""A fleet's fixed wings and VTOLs in the scenario file: what is accepted, what is refused (one line naming the
file and field, exit 2, nothing written), and that a multirotor scenario reads as before."""

from __future__ import annotations

import pytest
import yaml
from conftest import SCENARIOS

from mission.cli.main import main
from mission.inputs.scenario_file import load_scenario, parse_scenario, scenario_document

WING = {"id": "W", "airframe": "fixed_wing", "max_speed": 24, "min_speed": 13, "altitude": 100, "scan_width": 80}
REGION = {"id": "R1", "polygon": [[200, 0], [800, 0], [800, 400], [200, 400]], "scan_speed": {"W": 20}}

CASES = [
    ("scan speed below min_speed", {"regions": [{**REGION, "scan_speed": {"W": 10}}]},
     ["regions[0].scan_speed.W", "min_speed"]),
    ("bank of 0", {"uavs": [{**WING, "max_bank": 0}]}, ["uavs[0].max_bank", "(0, 75)"]),
    ("bank of 80", {"uavs": [{**WING, "max_bank": 80}]}, ["uavs[0].max_bank", "(0, 75)"]),
    ("min_speed missing", {"uavs": [{k: v for k, v in WING.items() if k != "min_speed"}]},
     ["uavs[0].min_speed", "missing"]),
    ("min_speed above max_speed", {"uavs": [{**WING, "min_speed": 30}]}, ["uavs[0].min_speed", "max_speed"]),
    ("bank and radius", {"uavs": [{**WING, "max_bank": 30, "turn_radius": 80}]}, ["uavs[0].turn_radius", "not both"]),
    ("radius too wide to fly", {"uavs": [{**WING, "turn_radius": 5000}]}, ["uavs[0].turn_radius"]),
    ("unknown airframe", {"uavs": [{**WING, "airframe": "blimp"}]}, ["uavs[0].airframe", "fixed_wing"]),
    ("wing keys on a multirotor", {"uavs": [{"id": "W", "max_speed": 15, "altitude": 50, "scan_width": 20,
                                             "min_speed": 5}]}, ["uavs[0].min_speed", "fixed wing"]),
    ("dji for a fixed wing", {"uavs": [{**WING, "format": "dji"}]}, ["uavs[0].format", "multirotors only", "W"]),
    ("landing heading of 360", {"uavs": [{**WING, "landing_heading": 360}]}, ["uavs[0].landing_heading"]),
]


@pytest.mark.parametrize("case, changes, words", CASES, ids=[c[0] for c in CASES])
def test_bad_wing_values_end_in_one_line_naming_the_field(case, changes, words, tmp_path, capsys):
    """Each bad fixed-wing value: exit 2, one line naming the file and the field, nothing written."""
    path = tmp_path / "input.yaml"
    path.write_text(yaml.safe_dump({"uavs": [WING], "regions": [REGION], **changes}))
    assert main(["plan", str(path), "--no-pictures", "--no-recording", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert str(path) in err
    for word in words:
        assert word in err, (word, err)
    assert not (tmp_path / "o").exists()


def test_a_wing_reads_with_its_defaults_and_writes_back_to_an_equal_scenario():
    """max_bank defaults to 30 degrees, approach_distance to 300 m; the scenario document reads back equal."""
    scenario = parse_scenario({"uavs": [WING], "regions": [REGION]})
    wing = scenario.uavs[0]
    assert wing.airframe == "fixed_wing" and wing.wing.max_bank == 30.0 and wing.approach_distance == 300.0
    again = parse_scenario(scenario_document(scenario))
    assert again.uavs[0] == wing


def test_the_shipped_scenarios_without_airframes_are_multirotors():
    """Every UAV of the scenarios that name no airframe reads as a multirotor without a wing."""
    for path in SCENARIOS.glob("*.yaml"):
        if "airframe" in path.read_text():
            continue
        for uav in load_scenario(path).uavs:
            assert uav.airframe == "multirotor" and uav.wing is None and not uav.fixed_wing
