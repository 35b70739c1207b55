"""``export DIR`` rewrites the mission files byte for byte as ``plan`` wrote them: plan.json records the
``--firmware`` and ``--dji`` they were written with (``mission_files``), an older plan.json without it exports as
px4 without ``--dji``, and the options still override what it records."""

import json

import pytest
import yaml

from mission.cli.main import main

MANIFEST = ".uav-mission-manifest.json"
ORIGIN = {"lat": 44.99, "lon": 4.87, "alt": 110.0}
#: a Mavic 3M not marked format: dji (a KMZ only with --dji) and a second one marked
SCENARIO = {"name": "record", "origin": ORIGIN, "survey": {"gsd": 1.5, "side_overlap": 0.65, "front_overlap": 0.8},
            "uavs": [{"id": "M3M", "max_speed": 12.0, "camera": "mavic3m-rgb"},
                     {"id": "Marked", "max_speed": 12.0, "camera": "mavic3m-rgb", "format": "dji"}],
            "regions": [{"id": "A", "polygon": [[200, 100], [600, 100], [600, 400], [200, 400]],
                         "scan_speed": {"M3M": 10.0}},
                        {"id": "C", "polygon": [[-300, 300], [-100, 300], [-100, 450], [-300, 450]],
                         "scan_speed": {"Marked": 8.0}}]}


def snapshot(folder):
    """Name -> bytes of every file in ``folder`` but the manifest (which records each file's inode and time)."""
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file() and p.name != MANIFEST}


def firmware_types(folder):
    """``firmwareType`` of every ``.plan`` file in ``folder``."""
    return {json.loads(p.read_text())["mission"]["firmwareType"] for p in folder.glob("*.plan")}


@pytest.fixture
def planned(tmp_path):
    """The scenario planned with ``--firmware ardupilot --dji`` (sdf, no pictures or recording): its folder."""
    path = tmp_path / "record.yaml"
    path.write_text(yaml.safe_dump(SCENARIO, sort_keys=False))
    out = tmp_path / "out"
    assert main(["plan", str(path), "--planner", "sdf", "--firmware", "ardupilot", "--dji", "--no-recording",
                 "--no-pictures", "--out", str(out)]) == 0
    return out


def test_plan_records_its_firmware_and_dji_in_plan_json(planned):
    """plan.json's ``mission_files`` holds the firmware and --dji the files were written with."""
    assert json.loads((planned / "plan.json").read_text())["mission_files"] == {"firmware": "ardupilot", "dji": True}
    assert (planned / "M3M.kmz").exists() and firmware_types(planned) == {3}


def test_export_without_options_rewrites_every_file_byte_for_byte(planned):
    """After ``plan --firmware ardupilot --dji``, a plain ``export DIR`` leaves every file byte-identical (it
    wrote the .plan files as PX4 and removed M3M.kmz as stale)."""
    before = snapshot(planned)
    assert main(["export", str(planned)]) == 0
    assert snapshot(planned) == before


def test_a_plan_json_without_the_record_exports_px4_without_dji(planned):
    """A plan.json written before ``mission_files`` was recorded still loads, and exports as it always did:
    .plan files for PX4, no KMZ for a UAV not marked format: dji."""
    path = planned / "plan.json"
    document = json.loads(path.read_text())
    del document["mission_files"]
    path.write_text(json.dumps(document, indent=1) + "\n")
    assert main(["export", str(planned)]) == 0
    assert firmware_types(planned) == {12} and not (planned / "M3M.kmz").exists()
    assert (planned / "Marked.kmz").exists()


def test_export_options_override_what_plan_json_records(planned):
    """``--firmware px4 --no-dji`` writes PX4 files without the KMZ; ``--firmware ardupilot --dji`` then gives
    back the files plan wrote; plan.json itself is never changed by export."""
    before = snapshot(planned)
    assert main(["export", str(planned), "--firmware", "px4", "--no-dji"]) == 0
    assert firmware_types(planned) == {12} and not (planned / "M3M.kmz").exists()
    assert (planned / "plan.json").read_bytes() == before["plan.json"]
    assert main(["export", str(planned), "--firmware", "ardupilot", "--dji"]) == 0
    assert snapshot(planned) == before


def test_a_malformed_record_is_refused_naming_the_field(planned, capsys):
    """A ``mission_files.firmware`` that is no firmware: one line naming plan.json and the field, exit 2, nothing
    written."""
    path = planned / "plan.json"
    document = json.loads(path.read_text())
    document["mission_files"]["firmware"] = "betaflight"
    path.write_text(json.dumps(document, indent=1) + "\n")
    before = snapshot(planned)
    capsys.readouterr()
    assert main(["export", str(planned)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert f"{path}: mission_files.firmware" in line and "betaflight" in line
    assert snapshot(planned) == before


def test_a_recorded_dji_no_uav_can_fly_any_more_names_plan_json(planned, capsys):
    """plan --dji recorded, then the scenario's DJI cameras replaced: a plain export names plan.json's
    mission_files.dji and export --no-dji (not an option the user never gave); --no-dji then exports."""
    scenario = planned.parent / "record.yaml"
    document = yaml.safe_load(scenario.read_text())
    del document["uavs"][1]["format"]
    for uav in document["uavs"]:
        uav["camera"] = "sony-a6000-16mm"
    scenario.write_text(yaml.safe_dump(document, sort_keys=False))
    capsys.readouterr()
    assert main(["export", str(planned)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert f"{planned / 'plan.json'}: mission_files.dji" in line and "--no-dji" in line
    assert main(["export", str(planned), "--no-dji"]) == 0
    assert not list(planned.glob("*.kmz"))
