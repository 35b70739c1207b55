"""The cost tables' memory (mission.stages.memory), checked before they are built: a survey whose tables cannot
fit is refused in one line, not left to a MemoryError."""

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from mission.errors import ScenarioError
from mission.stages import memory

ROOT = Path(__file__).resolve().parents[3]


def test_a_table_is_uavs_times_nodes_squared_doubles():
    """A thousand regions x 50 UAVs: 50 x 1001 x 1001 times of 8 bytes (400.8 MB); 5000 x 100: 20 GB."""
    assert memory.table_bytes(50, 1000) == 50 * 1001 * 1001 * 8
    assert memory.table_bytes(100, 5000) == pytest.approx(20.0e9, rel=1e-3)


def _survey(uavs: int, regions: int):
    """What the check reads of a scenario: its fleet, its regions and its file."""
    return SimpleNamespace(uavs=[None] * uavs, regions=[None] * regions, source=Path("county.yaml"), name="county")


def test_tables_beyond_their_share_of_what_is_left_are_refused_naming_file_sizes_and_bound(monkeypatch):
    """With 1.1 GB left, two tables of 0.4 GB and the arrays beside them (0.85 GB, within the 0.88 GB share) pass;
    three are refused in one line naming the file and its regions, the counts, the size needed, what is left and
    what bounds it."""
    monkeypatch.setattr(memory, "available_bytes", lambda: (1.1e9, "the address-space limit (ulimit -v)"))
    memory.check_tables(_survey(50, 1000), 2, "the flight-time costs")
    with pytest.raises(ScenarioError) as caught:
        memory.check_tables(_survey(50, 1000), 3, "the flight-time costs")
    message = str(caught.value)
    assert message.startswith("county.yaml: regions: 1000 regions x 50 UAVs: the flight-time costs need about 1.3 GB "
                              "(3 tables of 50 x 1001 x 1001 times)")
    assert "the 80% a plan may use of the 1.1 GB left under the address-space limit (ulimit -v)" in message
    assert "\n" not in message


def test_a_cgroups_limit_less_its_use_beyond_inactive_page_cache_is_what_it_leaves(tmp_path):
    """A cgroup's memory limit bounds what is left, less its use beyond inactive page cache: v1's (whose "no limit"
    value bounds nothing), and v2's, where a parent's limit bounds a child without one."""
    group = tmp_path / "memory" / "box"
    group.mkdir(parents=True)
    (group / "memory.limit_in_bytes").write_text("2000000000\n")
    (group / "memory.usage_in_bytes").write_text("900000000\n")
    (group / "memory.stat").write_text("cache 700000000\ntotal_inactive_file 400000000\n")
    (tmp_path / "memory" / "memory.limit_in_bytes").write_text("9223372036854771712\n")
    (tmp_path / "memory" / "memory.usage_in_bytes").write_text("5000000000\n")
    assert memory._cgroup_left("4:memory:/box\n3:cpu:/\n0::/\n", tmp_path) == 2_000_000_000 - 500_000_000
    assert memory._cgroup_left("4:memory:/gone\n", tmp_path) is None  # the root's "no limit" only
    v2 = tmp_path / "v2"
    (v2 / "svc").mkdir(parents=True)
    (v2 / "svc" / "memory.max").write_text("max\n")
    (v2 / "svc" / "memory.current").write_text("100\n")
    (v2 / "memory.max").write_text("1000000000\n")
    (v2 / "memory.current").write_text("600000000\n")
    (v2 / "memory.stat").write_text("anon 1\ninactive_file 100000000\n")
    assert memory._cgroup_left("0::/svc\n", v2) == 1_000_000_000 - 500_000_000  # the parent's limit bounds it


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
              "size = memory._field(memory.Path('/proc/self/status'), 'VmSize')\n"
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
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "many.yaml: regions: 2000 regions x 4 UAVs: the paper's costs need about 320 MB" in lines[0]
    assert "Traceback" not in stderr and not out.exists()


@pytest.mark.parametrize("costs, wind, endurance, tables", [
    ("paper", False, False, 1), ("paper", False, True, 1), ("flight", False, False, 2), ("flight", True, False, 2),
    ("flight", False, True, 3), ("flight", True, True, 4)])
def test_a_plan_checks_its_tables_before_building_any(monkeypatch, costs, wind, endurance, tables):
    """``plan_mission`` checks the tables it will hold at once before any cost or problem is built (both fail the
    test if called first): the paper's one (with sorties too: the reach shares it); with flight-time costs the
    problem's and the arc matrices (in a wind too: the calm plan's model is dropped before this one's matrices),
    one more with sorties (a round's problem built while the last is held), one more again with sorties in a wind
    (this model's matrices are built for the sorties' reach before the calm plan)."""
    import mission.pipeline as pipeline
    import mission.stages.costs as costs_module
    from mission.inputs.scenario_file import parse_scenario
    from mission.model.scenario import Scenario

    class Checked(Exception):
        pass

    def check(scenario, count, what):
        raise Checked(len(scenario.uavs), len(scenario.regions), count)

    def built(*args, **kwargs):
        raise AssertionError("built before the check")

    uav = {"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25}
    if endurance:
        uav["endurance"] = 1500
    document = {"base": [0, 0], "uavs": [uav, {**uav, "id": "U2"}],
                "regions": [{"id": f"R{k}", "center": [200.0 * k, 100.0], "area": 2500,
                             "scan_speed": {"U1": 5, "U2": 5}} for k in range(3)]}
    if wind:
        document["sim"] = {"wind": [3.0, 1.0]}
    scenario = parse_scenario(document)
    monkeypatch.setattr(pipeline, "check_tables", check)
    monkeypatch.setattr(costs_module, "FlightCosts", built)
    monkeypatch.setattr(Scenario, "problem", built)
    with pytest.raises(Checked) as caught:
        pipeline.plan_mission(scenario, costs=costs, simulate=False)
    assert caught.value.args == (2, 3, tables)


def test_the_paper_problems_reach_shares_its_flight_table_instead_of_deriving_it_again():
    """Sorties' reach (``within_reach``) makes far pairs unscannable on the same flight table, shared, not derived
    a second time while the first is held (at 5000 regions that doubled the paper's costs)."""
    from mission.inputs.scenario_file import parse_scenario
    from planner.sorties import out_of_reach, within_reach

    uav = {"id": "U1", "max_speed": 12, "altitude": 45, "scan_width": 25, "endurance": 400}
    scenario = parse_scenario({"base": [0, 0], "uavs": [uav, {**uav, "id": "U2", "endurance": 4000}],
                               "regions": [{"id": "near", "center": [100.0, 0.0], "area": 2500,
                                            "scan_speed": {"U1": 5, "U2": 5}},
                                           {"id": "far", "center": [3000.0, 0.0], "area": 2500,
                                            "scan_speed": {"U1": 5, "U2": 5}}]})
    problem = scenario.problem(objective="landed")
    assert out_of_reach(problem).any()
    reached = within_reach(problem)
    assert reached is not problem and reached.flight_time is problem.flight_time


def test_a_survey_whose_tables_fit_the_address_space_plans_under_it(tmp_path):
    """The same survey under the process's size + 450 MB (its 320 MB within the 80 % share) is planned, built and
    simulated to the end: exit status 0 and its plan.json written, no MemoryError on the way."""
    out = tmp_path / "out"
    status, _, stderr, (left, _) = _plan_under_a_limit(tmp_path, 450, "--costs", "paper", "--planner", "sdf",
                                                       "--out", str(out), "--no-recording", "--no-pictures")
    assert left > 400 * 2**20
    assert status == 0, stderr
    assert (out / "plan.json").is_file()
