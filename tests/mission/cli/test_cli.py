"""The command line: plan.json's schema, the table, errors as one line with exit 2 and nothing written."""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import FARM, ROOT, SCENARIOS

from mission.cli.main import main
from mission.formats.output import MANIFEST_NAME, staged_directory
from mission.inputs.scenario_file import load_scenario
from planner import PLANNERS, Solution, makespan


def plan(tmp_path, scenario, *extra):
    out = tmp_path / "out"
    code = main(["plan", "--no-pictures", str(scenario), "--out", str(out), *extra])
    return code, out


def test_plan_writes_the_documented_schema(tmp_path, capsys):
    """plan.json has the contract's fields, and with --costs paper its times are the paper's model (the
    evaluator on the scenario's Eq. 1-2 problem)."""
    code, out = plan(tmp_path, SCENARIOS / "wetland.yaml", "--seed", "3", "--costs", "paper")
    assert code == 0
    document = json.loads((out / "plan.json").read_text())
    for key, kind in {"scenario": str, "planner": str, "seed": int, "runtime_s": float, "makespan_s": float,
                      "uavs": list}.items():
        assert isinstance(document[key], kind), key
    assert document["scenario"] == "wetland" and document["planner"] == "best" and document["seed"] == 3
    assert document["costs"] == "paper" and document["objective"] == "scanned"
    scenario = load_scenario(SCENARIOS / "wetland.yaml")
    assert [u["id"] for u in document["uavs"]] == [u.id for u in scenario.uavs]
    orders = [u["order"] for u in document["uavs"]]
    assert sorted(r for order in orders for r in order) == sorted(r.id for r in scenario.regions)
    index = {r.id: k for k, r in enumerate(scenario.regions)}
    routes = [[index[r] for r in order] for order in orders]
    assert document["makespan_s"] == pytest.approx(makespan(scenario.problem(), routes), abs=1e-3)
    assert document["makespan_s"] == pytest.approx(max(u["finish_s"] for u in document["uavs"]))
    printed = capsys.readouterr().out
    assert "makespan" in printed and all(u.id in printed for u in scenario.uavs)


@pytest.mark.parametrize("objective", ["scanned", "landed"])
def test_flight_costs_predict_the_simulated_times(tmp_path, objective):
    """The default --costs flight: plan.json's predicted makespan and every UAV's predicted finish are what
    the simulator flies (its finish, or with --objective landed its landing), on a scenario with turns,
    several fields per UAV and a turnaround (the small farm, every UAV turning 8 m outside its fields)."""
    farm = yaml.safe_load(FARM.read_text())
    for uav in farm["uavs"]:
        uav["turnaround"] = 8.0
    path = tmp_path / "farm-turnaround.yaml"
    path.write_text(yaml.safe_dump(farm))
    code, out = plan(tmp_path, path, "--objective", objective, "--no-recording")
    assert code == 0
    document = json.loads((out / "plan.json").read_text())
    assert any(len(u["order"]) > 1 for u in document["uavs"]), "a UAV flies several fields"
    assert document["costs"] == "flight" and document["objective"] == objective
    assert document["cost_rounds"]["rounds"] >= 1
    sim = document["sim"]
    assert document["makespan_s"] == pytest.approx(sim["makespan_s"], rel=0.02)
    key = "landed_s" if objective == "landed" else "finish_s"
    for planned, flown in zip(document["uavs"], sim["uavs"]):
        assert planned["finish_s"] == pytest.approx(flown[key] or 0.0, rel=0.03), planned["id"]
    assert all("pattern" in r for r in document["regions"])


def test_scenario_objective_is_overridden_by_the_command_line(tmp_path):
    """A scenario's objective: landed is planned as landed, and --objective scanned overrides it."""
    path = tmp_path / "landed.yaml"
    path.write_text((SCENARIOS / "example1.yaml").read_text() + "objective: landed\n")
    for extra, expected in (((), "landed"), (("--objective", "scanned"), "scanned")):
        code, out = plan(tmp_path, path, "--costs", "paper", "--no-recording", *extra)
        assert code == 0
        assert json.loads((out / "plan.json").read_text())["objective"] == expected


@pytest.mark.parametrize("args, words", [
    (["--costs", "ideal"], "--costs"),
    (["--objective", "done"], "--objective"),
])
def test_bad_costs_or_objective_option_exits_2(tmp_path, capsys, args, words):
    """An unknown --costs or --objective is refused by the parser: exit 2, its name in the message, nothing
    written."""
    with pytest.raises(SystemExit) as exc:
        plan(tmp_path, SCENARIOS / "example1.yaml", *args)
    assert exc.value.code == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_bad_scenario_objective_exits_2_naming_the_field(tmp_path, capsys):
    """objective: in a scenario other than scanned/landed: one line naming the file and the field, exit 2."""
    path = tmp_path / "bad.yaml"
    path.write_text((SCENARIOS / "example1.yaml").read_text() + "objective: soon\n")
    code, out = plan(tmp_path, path)
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "bad.yaml: objective:" in err
    assert not out.exists()


def test_plan_defaults_to_out_scenario_name(tmp_path, monkeypatch):
    """Without --out the plan goes to out/<scenario name>/plan.json under the working directory."""
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml")]) == 0
    assert json.loads((tmp_path / "out" / "example1" / "plan.json").read_text())["scenario"] == "example1"


def test_idle_uav_has_empty_order_and_finishes_at_zero(tmp_path):
    """A UAV that can scan nothing flies nothing: empty order, finish 0."""
    scenario = tmp_path / "idle.yaml"
    scenario.write_text(yaml.safe_dump({
        "uavs": [{"id": "A", "max_speed": 10, "altitude": 50, "scan_width": 20},
                 {"id": "B", "max_speed": 10, "altitude": 50, "scan_width": 20}],
        "regions": [{"id": "R1", "center": [100, 0], "area": 1e4, "scan_speed": {"A": 5}}]}))
    code, out = plan(tmp_path, scenario)
    assert code == 0
    uavs = json.loads((out / "plan.json").read_text())["uavs"]
    assert uavs[1] == {**uavs[1], "id": "B", "order": [], "finish_s": 0.0}


def test_same_seed_reproduces_the_plan(tmp_path):
    """Two runs with the same seed write the same orders, patterns and makespan (flight-time costs and their
    plan-and-correct rounds included)."""
    a = tmp_path / "a"
    b = tmp_path / "b"
    for out in (a, b):
        assert main(["plan", "--no-pictures", str(FARM), "--seed", "5", "--planner", "appa", "--no-recording",
                     "--out", str(out)]) == 0
    first, second = (json.loads((d / "plan.json").read_text()) for d in (a, b))
    assert first["uavs"] == second["uavs"] and first["makespan_s"] == second["makespan_s"]
    assert first["regions"] == second["regions"] and first["cost_rounds"] == second["cost_rounds"]


def test_bad_scenario_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys):
    """A bad scenario: exit 2, one line on stderr naming file and field, no output folder."""
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENARIOS / "orchards.yaml").read_text().replace("max_speed: 24.0", "max_speed: -24.0"))
    code, out = plan(tmp_path, bad)
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "bad.yaml" in err and "uavs[2].max_speed" in err
    assert "Traceback" not in err
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_bad_input_through_python_m_has_no_traceback(tmp_path):
    """The real entry point, `python -m mission`, also exits 2 without a traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("uavs: [{id: U1\n")
    result = subprocess.run([sys.executable, "-m", "mission", "plan", str(bad), "--out", str(tmp_path / "o")],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and "malformed YAML" in result.stderr
    assert not (tmp_path / "o").exists()


def test_unknown_planner_is_rejected_by_argparse(tmp_path, capsys):
    """--planner takes only registered names; argparse exits 2."""
    with pytest.raises(SystemExit) as info:
        main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--planner", "nope"])
    assert info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_planner_params_from_the_command_line(tmp_path, capsys):
    """--param KEY=VALUE reaches the planner; a key the chosen planner does not take (a typo, or another
    planner's parameter) and a bad value are refused in one line naming the parameter, listing the
    planner's parameters, exit 2 and nothing written."""
    code, out = plan(tmp_path, SCENARIOS / "example1.yaml", "--planner", "appa", "--param", "ants=3",
                     "--param", "generations=20", "--no-recording", "--costs", "paper")
    assert code == 0 and capsys.readouterr().err == ""
    assert json.loads((out / "plan.json").read_text())["planner"] == "appa"
    for planner, key, listed in [("appa", "antz", "ants, generations"), ("best", "ants", "iterations"),
                                 ("sdf", "ants", "takes no parameters"), ("exact", "gap", "takes no parameters")]:
        target = tmp_path / f"refused-{planner}"
        assert main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--planner", planner, "--param",
                     f"{key}=1",
                     "--out", str(target)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"error: --param {key}: planner '{planner}' has no parameter '{key}'"), err
        assert listed in err and len(err.splitlines()) == 1 and not target.exists()
    code, out = plan(tmp_path, SCENARIOS / "orchards.yaml", "--planner", "appa", "--param", "q0=2")
    assert code == 2 and "--param q0: must lie in [0, 1]" in capsys.readouterr().err


def test_the_planner_default_is_the_planners_packages(capsys):
    """`plan` without --planner uses planner.DEFAULT_PLANNER, and its help names it as the default."""
    from mission.cli.main import build_parser
    from planner import DEFAULT_PLANNER

    assert build_parser().parse_args(["plan", "any.yaml"]).planner == DEFAULT_PLANNER
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert f"(default: {DEFAULT_PLANNER}," in " ".join(capsys.readouterr().out.split())


def _verbs() -> list[list[str]]:
    """The program, every verb and every benchmark, as argument prefixes."""
    from bench.registry import EXPERIMENTS
    from mission.cli.main import build_parser

    (verbs,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return [[], *([v] for v in verbs.choices), *(["bench", k] for k in EXPERIMENTS)]


@pytest.mark.parametrize("verb", _verbs(), ids=lambda v: " ".join(v) or "program")
def test_help_explains_every_verb(verb, capsys):
    """`--help` works for the program, each verb and each benchmark, and shows a per cent as ``%``: argparse
    %-formats an option's help (a bare ``%`` there would crash it) but a description only when it holds
    ``%(prog)``, so an escaped ``%%`` in a description is printed as it is."""
    with pytest.raises(SystemExit) as info:
        main([*verb, "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "usage:" in out
    assert "%%" not in out


def test_generated_scenario_plans(tmp_path, capsys):
    """`generate` writes a scenario that loads and plans, with the requested sizes."""
    assert main(["generate", "--regions", "12", "--uavs", "3", "--seed", "4", "--unscannable", "0.2"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "gen.yaml"
    path.write_text(text)
    scenario = load_scenario(path)
    assert len(scenario.regions) == 12 and len(scenario.uavs) == 3
    # any planner and cost model: the point is the file (flight costs first search every pair's sweep direction)
    code, out = plan(tmp_path, path, "--no-recording", "--planner", "sdf", "--costs", "paper")
    assert code == 0 and (out / "plan.json").exists()


def test_generate_rejects_bad_options(capsys):
    """An impossible generator option is one line and exit 2."""
    assert main(["generate", "--regions", "5", "--uavs", "2", "--drag", "1.5"]) == 2
    assert "drag" in capsys.readouterr().err


def test_staged_directory_replaces_only_on_success(tmp_path):
    """A failure inside the stage leaves the old files untouched and no partial folder behind; a later
    success replaces only the tool's own files (the stale a.txt it wrote goes, the user's notes stay)."""
    target = tmp_path / "plan"
    with staged_directory(target) as stage:
        (stage / "a.txt").write_text("first")
    (target / "notes.txt").write_text("mine")
    with pytest.raises(RuntimeError):
        with staged_directory(target) as stage:
            (stage / "a.txt").write_text("half")
            raise RuntimeError("boom")
    assert (target / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]
    assert sorted(p.name for p in target.iterdir()) == [MANIFEST_NAME, "a.txt", "notes.txt"]
    with staged_directory(target) as stage:
        (stage / "b.txt").write_text("second")
    assert sorted(p.name for p in target.iterdir()) == [MANIFEST_NAME, "b.txt", "notes.txt"]
    assert (target / "notes.txt").read_text() == "mine"


def test_staged_directory_gets_the_usual_permissions(tmp_path):
    """The output folder is created with the umask's permissions, not mkdtemp's private 0700."""
    previous = os.umask(0o022)
    try:
        with staged_directory(tmp_path / "plan"):
            pass
    finally:
        os.umask(previous)
    assert (tmp_path / "plan").stat().st_mode & 0o777 == 0o755


def test_staged_directory_removes_the_parents_it_created_on_failure(tmp_path):
    """A failed stage under new folders leaves no empty out/ behind."""
    with pytest.raises(RuntimeError):
        with staged_directory(tmp_path / "out" / "deep" / "plan"):
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_output_piped_into_a_closed_reader_is_not_a_traceback(tmp_path):
    """`plan ... | head -1` exits cleanly: the plan is written and no BrokenPipeError traceback appears."""
    command = (f"{sys.executable} -m mission plan {SCENARIOS / 'example1.yaml'} --planner appa --no-recording "
               f"--no-pictures --out {tmp_path / 'o'} | head -1")
    result = subprocess.run(["bash", "-o", "pipefail", "-c", command], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr and len(result.stdout.splitlines()) == 1
    assert (tmp_path / "o" / "plan.json").exists()


@pytest.mark.parametrize("out", ["file", "unwritable"])
def test_unusable_output_folders_are_one_line_errors(tmp_path, monkeypatch, capsys, out):
    """--out naming a file or a place that cannot be created: exit 2, one line, and nothing is written or
    left behind."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("keep me")
    target = {"file": "file", "unwritable": "/proc/uav-survey-test/plan"}[out]
    before = sorted(p.name for p in tmp_path.iterdir())
    code = main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--planner", "appa", "--no-recording",
                 "--out", target])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "file").read_text() == "keep me"


@pytest.mark.parametrize("argv", [
    ["plan", str(SCENARIOS / "example1.yaml"), "--sweep-angle", "nan"],
    ["plan", str(SCENARIOS / "example1.yaml"), "--time-limit", "inf"],
    ["generate", "--regions", "3", "--uavs", "2", "--field-size", "nan"],
    ["generate", "--regions", "3", "--uavs", "2", "--width-range", "5", "inf"],
])
def test_non_finite_numbers_are_rejected(argv, tmp_path, monkeypatch, capsys):
    """NaN and infinity on the command line are refused by argparse (exit 2) before anything runs."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2 and "finite" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_the_working_folder_as_output_keeps_everything_else(tmp_path, monkeypatch):
    """--out . writes the tool's files beside what is there and touches nothing else."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("keep me")
    assert main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--planner", "appa", "--no-recording",
                 "--out", "."]) == 0
    assert (tmp_path / "file").read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST_NAME, "file", "plan.json"]


def _broken_planner(problem, *, rng, time_limit, params):
    """A planner with a bug: an index past the end of its regions."""
    return list(range(problem.num_regions))[problem.num_regions]


def _misreporting_planner(problem, *, rng, time_limit, params):
    """A planner with a bug: valid routes, but it reports 90 % of their makespan."""
    routes = (tuple(range(problem.num_regions)),) + ((),) * (problem.num_uavs - 1)
    return Solution(routes=routes, objective=makespan(problem, routes) * 0.9)


@pytest.mark.parametrize("planner, words", [(_broken_planner, "IndexError: list index out of range"),
                                            (_misreporting_planner, "reported makespan")])
def test_a_bug_in_a_planner_is_an_internal_error_with_a_traceback(tmp_path, monkeypatch, capsys, planner, words):
    """A fault injected into the registered `best` planner (an IndexError; a misreported makespan, which solve()
    catches as a ValueError) is reported as a bug: exit 1, the traceback and a line saying it is internal,
    never the one-line `error:` of bad input (exit 2); nothing is written."""
    monkeypatch.setitem(PLANNERS, "best", planner)
    code, out = plan(tmp_path, SCENARIOS / "example1.yaml", "--costs", "paper")
    err = capsys.readouterr().err
    assert code == 1
    assert "Traceback (most recent call last)" in err and words in err
    assert err.strip().splitlines()[-1].startswith("internal error (") and "please report" in err
    assert not err.startswith("error:") and not out.exists()


def test_help_imports_no_heavy_library():
    """`python -m mission --help` (and the parsers of every verb) import none of Rerun, PuLP, HiGHS,
    scipy.optimize, shapely, pandas or jsonschema: each verb imports what it needs when it runs."""
    heavy = ("rerun", "pulp", "highspy", "scipy.optimize", "shapely", "pandas", "jsonschema")
    code = ("import runpy, sys\n"
            "sys.argv = ['mission', '--help']\n"
            "try:\n    runpy.run_module('mission', run_name='__main__')\nexcept SystemExit as exit:\n"
            "    assert exit.code == 0, exit.code\n"
            f"print('loaded:', *(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert "usage: python -m mission" in done.stdout
    assert done.stderr.strip() == "loaded:"


def test_a_bad_mission_workers_is_refused_before_any_work(tmp_path, monkeypatch, capsys):
    """``MISSION_WORKERS`` that is not a whole number of at least 1: ``plan`` exits 2 with one line naming it,
    before planning, and writes nothing."""
    monkeypatch.setenv("MISSION_WORKERS", "lots")
    assert main(["plan", str(FARM), "--out", str(tmp_path / "o"), "--no-recording", "--no-pictures"]) == 2
    assert capsys.readouterr().err.strip() == ("error: MISSION_WORKERS='lots': expected a whole number of worker "
                                               "processes, at least 1 (1: none, all work in this process)")
    assert not (tmp_path / "o").exists()


def test_plan_with_a_time_limit_runs_a_search_per_core_and_its_plan_flies_as_predicted(tmp_path):
    """``plan --time-limit`` run as a user runs it (one thread, two workers allowed) on a generated 30-field survey:
    ``best`` runs two searches (``plan.json``'s ``best.workers`` 2, a makespan for each, the plan the lower one),
    the plan keeps its limit, flies in the simulator as predicted, and no fork outlives the command."""
    env = {**os.environ, "MISSION_WORKERS": "2"}
    scenario = tmp_path / "fields.yaml"
    subprocess.run([sys.executable, "-m", "mission", "generate", "--regions", "30", "--uavs", "4", "--seed", "7",
                    "--out", str(scenario)], cwd=ROOT, env=env, check=True, capture_output=True)
    out = tmp_path / "out"
    with open(tmp_path / "stdout.txt", "w") as stdout:  # a file, not a pipe: a fork left running would hold a pipe
        done = subprocess.run([sys.executable, "-m", "mission", "plan", str(scenario), "--out", str(out),
                               "--time-limit", "3", "--no-recording", "--no-pictures"], cwd=ROOT, env=env,
                              stdout=stdout, stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    document = json.loads((out / "plan.json").read_text())

    def found(node):
        if isinstance(node, dict):
            if "worker_makespans_s" in node:
                return node
            return next((f for f in map(found, node.values()) if f), None)
        return None

    info = found(document)
    assert info is not None and info["workers"] == 2 and len(info["worker_makespans_s"]) == 2
    assert document["runtime_s"] <= 1.05 * 3 + 0.5
    assert document["sim"]["makespan_s"] == pytest.approx(document["makespan_s"], rel=1e-3)
    assert not [p for p in Path("/proc").glob("[0-9]*") if str(scenario).encode() in _cmdline(p)]


def _cmdline(process: Path) -> bytes:
    """A process's command line (empty once it has gone)."""
    try:
        return (process / "cmdline").read_bytes()
    except OSError:
        return b""


def _anytime(document) -> list | None:
    """``best.anytime`` of a plan.json, wherever the plan's extras put it (None: the search kept no clock)."""
    if isinstance(document, dict):
        if "anytime" in document:
            return document["anytime"]
        return next((a for a in map(_anytime, document.values()) if a is not None), None)
    return None


def test_a_large_survey_without_a_time_limit_plans_under_the_default_one(tmp_path, monkeypatch, capsys):
    """``plan`` without ``--time-limit`` on a survey of ``LARGE_SURVEY_FIELDS`` fields or more (lowered here to the
    size of a generated 30-field survey, the limit to 2 s) plans under the default limit: it says so, ``best`` keeps
    a clock (plan.json's anytime curve) and the limit holds; ``--time-limit none`` keeps the search without a clock,
    whose plan is the one ``plan`` makes of a survey below the threshold."""
    import mission.pipeline

    survey = tmp_path / "fields.yaml"
    assert main(["generate", "--regions", "30", "--uavs", "4", "--seed", "7", "--out", str(survey)]) == 0
    below = plan(tmp_path / "below", survey, "--no-recording")[1]
    fields = 30
    monkeypatch.setattr(mission.pipeline, "LARGE_SURVEY_FIELDS", fields)
    monkeypatch.setattr(mission.pipeline, "LARGE_SURVEY_LIMIT_S", 2.0)
    capsys.readouterr()
    code, out = plan(tmp_path / "default", survey, "--no-recording")
    assert code == 0
    printed = capsys.readouterr().out
    assert f"note: {fields} fields: planned under a default --time-limit of 2 s" in printed
    document = json.loads((out / "plan.json").read_text())
    assert _anytime(document) and document["runtime_s"] <= 1.05 * 2 + 0.5
    code, out = plan(tmp_path / "none", survey, "--no-recording", "--time-limit", "none")
    assert code == 0 and "default --time-limit" not in capsys.readouterr().out
    unlimited = json.loads((out / "plan.json").read_text())
    assert _anytime(unlimited) is None
    assert [u["order"] for u in unlimited["uavs"]] == \
        [u["order"] for u in json.loads((below / "plan.json").read_text())["uavs"]]


def test_the_default_time_limit_starts_at_the_large_survey_size_and_only_for_best(tmp_path):
    """A generated survey of ``LARGE_SURVEY_FIELDS`` fields gets the default limit from ``best`` with the flight-time
    costs; one field fewer, another planner, or the paper's costs, gets none (no clock)."""
    from mission.model.choices import LARGE_SURVEY_FIELDS, LARGE_SURVEY_LIMIT_S
    from mission.pipeline import default_time_limit

    limits = {}
    for count in (LARGE_SURVEY_FIELDS - 1, LARGE_SURVEY_FIELDS):
        path = tmp_path / f"s{count}.yaml"
        assert main(["generate", "--regions", str(count), "--uavs", "2", "--seed", "1", "--out", str(path)]) == 0
        scenario = load_scenario(path)
        limits[count] = default_time_limit(scenario, "best")
        assert default_time_limit(scenario, "appa") is None and default_time_limit(scenario, "best", "paper") is None
    assert limits == {LARGE_SURVEY_FIELDS - 1: None, LARGE_SURVEY_FIELDS: LARGE_SURVEY_LIMIT_S}


def test_a_plan_refused_for_what_it_would_fly_names_its_scenario(tmp_path, capsys, monkeypatch):
    """A refusal the pipeline makes of the plan itself (here the terrain check's, raised by a stand-in) is one line
    naming the scenario file first, as every other refusal names its file (it named none); one that names its
    option (``--terrain-frame: ...``) is left as it is."""
    import mission.pipeline as pipeline
    from mission.errors import MissionError

    scenario = SCENARIOS / "example1.yaml"
    for message, shown in (("Wing's landing leg to item 5 passes 7.8 m above the ground: raise its altitude",
                            f"error: {scenario}: Wing's landing leg"),
                           ("--terrain-frame: the scenario has no terrain", "error: --terrain-frame: ")):
        def refuse(*args, message=message, **kwargs):
            raise MissionError(message)

        monkeypatch.setattr(pipeline, "plan_mission", refuse)
        assert main(["plan", str(scenario), "--out", str(tmp_path / "o"), "--no-recording", "--no-pictures"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(shown), err
        assert not (tmp_path / "o").exists()
