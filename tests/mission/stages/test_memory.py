"""The cost tables' memory (mission.stages.memory), checked before they are built: a survey whose tables cannot
fit is refused in one line, not left to a MemoryError."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from mission.errors import MissionError
from mission.stages import memory

ROOT = Path(__file__).resolve().parents[3]


def test_a_table_is_uavs_times_nodes_squared_doubles():
    """A thousand regions x 50 UAVs: 50 x 1001 x 1001 times of 8 bytes (400.8 MB); 5000 x 100: 20 GB."""
    assert memory.table_bytes(50, 1000) == 50 * 1001 * 1001 * 8
    assert memory.table_bytes(100, 5000) == pytest.approx(20.0e9, rel=1e-3)


def test_tables_beyond_their_share_of_what_is_left_are_refused_naming_sizes_and_bound(monkeypatch):
    """With 1.1 GB left, two tables of 0.4 GB (0.8 GB, within the 0.88 GB share) pass; three are refused, the
    message giving the counts, the size needed, what is left and what bounds it."""
    monkeypatch.setattr(memory, "available_bytes", lambda: (1.1e9, "the address-space limit (ulimit -v)"))
    memory.check_tables(50, 1000, 2, "the flight-time costs")
    with pytest.raises(MissionError) as caught:
        memory.check_tables(50, 1000, 3, "the flight-time costs")
    message = str(caught.value)
    assert message.startswith("1000 regions x 50 UAVs: the flight-time costs need about 1.2 GB (3 tables")
    assert "1.1 GB left under the address-space limit (ulimit -v)" in message and "\n" not in message


def _plan_under_a_limit(tmp_path, extra_mb: int, *args: str):
    """``plan`` of 2000 point regions x 4 UAVs (paper costs: a 128 MB table) in a fresh process whose address space
    is limited to its size after its imports plus ``extra_mb``; the exit status, stdout, stderr and the limit's
    own report of what is left."""
    regions = [{"id": f"R{k}", "center": [30.0 * (k % 50), 30.0 * (k // 50)], "area": 400.0,
                "scan_speed": {f"U{i}": 5.0 for i in range(1, 5)}} for k in range(2000)]
    scenario = {"base": [0, 0], "uavs": [{"id": f"U{i}", "max_speed": 12, "altitude": 50, "scan_width": 20}
                                         for i in range(1, 5)], "regions": regions}
    path = tmp_path / "many.yaml"
    path.write_text(yaml.safe_dump(scenario))
    script = ("import json, resource, sys\n"
              "import mission.cli.main, mission.pipeline, mission.stages.memory as memory\n"
              "size = memory._status('VmSize')\n"
              f"limit = size + {extra_mb} * 2**20\n"
              "resource.setrlimit(resource.RLIMIT_AS, (limit, resource.getrlimit(resource.RLIMIT_AS)[1]))\n"
              "print(json.dumps(memory.available_bytes()), file=sys.stderr, flush=True)\n"
              f"sys.exit(mission.cli.main.main({json.dumps(['plan', str(path), *args])}))\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                         cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)})
    report, _, stderr = run.stderr.partition("\n")
    return run.returncode, run.stdout, stderr, json.loads(report)


def test_a_survey_whose_table_cannot_fit_the_address_space_is_refused_in_one_line_and_writes_nothing(tmp_path):
    """Under ``ulimit -v`` at the process's size + 100 MB, ``plan --costs paper`` of 2000 regions x 4 UAVs (a 128 MB
    table) ends with exit status 2 and one line naming the sizes and the limit, no traceback, no output folder
    (without the check the table's allocation raises a MemoryError: a traceback, exit status 1)."""
    out = tmp_path / "out"
    status, stdout, stderr, (left, bound) = _plan_under_a_limit(tmp_path, 100, "--costs", "paper", "--out", str(out),
                                                                "--no-recording", "--no-pictures")
    assert bound == "the address-space limit (ulimit -v)" and 0 < left <= 100 * 2**20
    assert status == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "2000 regions x 4 UAVs: the paper's costs need about 0.1 GB" in lines[0]
    assert "Traceback" not in stderr and not out.exists()


@pytest.mark.parametrize("costs, wind, endurance, tables", [
    ("paper", False, False, 1), ("flight", False, False, 2), ("flight", True, False, 4), ("flight", False, True, 3)])
def test_a_plan_checks_its_tables_before_building_any(monkeypatch, costs, wind, endurance, tables):
    """``plan_mission`` checks, before any cost is built, the tables it will hold: the paper's one; with flight-time
    costs the problem's and the arc matrices, twice in a wind (the calm plan's model too), one more with sorties
    (a round's problem built while the last is held)."""
    import mission.pipeline as pipeline
    from mission.inputs.scenario_file import parse_scenario

    class Checked(Exception):
        pass

    def check(uavs, regions, count, what):
        raise Checked(uavs, regions, count)

    uav = {"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25}
    if endurance:
        uav["endurance"] = 1500
    document = {"base": [0, 0], "uavs": [uav, {**uav, "id": "U2"}],
                "regions": [{"id": f"R{k}", "center": [200.0 * k, 100.0], "area": 2500,
                             "scan_speed": {"U1": 5, "U2": 5}} for k in range(3)]}
    if wind:
        document["sim"] = {"wind": [3.0, 1.0]}
    monkeypatch.setattr(pipeline, "check_tables", check)
    with pytest.raises(Checked) as caught:
        pipeline.plan_mission(parse_scenario(document), costs=costs, simulate=False)
    assert caught.value.args == (2, 3, tables)
