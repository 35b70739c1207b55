"""``python -m mission fly``: the refusals that need no vehicle (bad ``--vehicle`` values, a UAV given twice, a
``--vehicles`` file that is not a mapping): one line, exit 2, nothing flown or written."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import copy_plan

from mission.cli.main import main

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "tests" / "data" / "fly_sitl.yaml"


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> Path:
    """The SITL flights' tiny scenario planned once: a folder with plan.json and the mission files."""
    out = tmp_path_factory.mktemp("fly-plan")
    assert main(["plan", str(SCENARIO), "--out", str(out), "--planner", "appa", "--no-recording",
                 "--no-pictures"]) == 0
    return out


def _fresh(planned: Path, tmp_path: Path) -> Path:
    """A copy of the planned folder, so each flight writes its own flight.json."""
    return copy_plan(planned, tmp_path / "plan")


@pytest.mark.parametrize("value, message", [
    ("A", "expected UAV=URL"), ("Z=tcp:127.0.0.1:5760", "'Z' is not a UAV of the plan"),
    ("A=tcp:127.0.0.1:70000", "port 70000 out of range"), ("A=http://vehicle", "expected tcp:HOST:PORT")])
def test_bad_vehicle_values_are_refused(planned, tmp_path, capsys, value, message):
    """A bad --vehicle value gets one error line naming the option, exit 2, and nothing is flown or written."""
    folder = _fresh(planned, tmp_path)
    before = sorted(p.name for p in folder.iterdir())
    assert main(["fly", str(folder), "--vehicle", value, "--yes"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --vehicle: ") and message in err[0]
    assert sorted(p.name for p in folder.iterdir()) == before


def test_same_uav_twice_is_refused(planned, tmp_path, capsys):
    """Two links for one UAV are refused before anything connects."""
    folder = _fresh(planned, tmp_path)
    assert main(["fly", str(folder), "--vehicle", "A=tcp:127.0.0.1:5760", "--vehicle", "A=tcp:127.0.0.1:5770"]) == 2
    assert "A given twice" in capsys.readouterr().err


def test_vehicles_file_must_map_uavs_to_urls(planned, tmp_path, capsys):
    """A --vehicles file that is not a 'vehicles:' mapping is refused in one line naming the file, exit 2."""
    folder = _fresh(planned, tmp_path)
    bad = tmp_path / "fleet.yaml"
    bad.write_text("vehicles: [A, B]\n")
    assert main(["fly", str(folder), "--vehicles", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {bad}: vehicles: expected a mapping")
    bad.write_text("vehicles: {A: 'tcp:127.0.0.1:1'}\nextra: 1\n")
    assert main(["fly", str(folder), "--vehicles", str(bad)]) == 2
