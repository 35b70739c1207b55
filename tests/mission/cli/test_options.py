"""Options that would do nothing, or hold a value no command can use, are refused with exit status 2 before any
work and nothing is written (the README's promise: an option that would do nothing is an error)."""

import pytest
from conftest import ROOT

from mission.cli.main import main

EXAMPLE = str(ROOT / "scenarios" / "example1.yaml")  # no origin: no autopilot files


def _refused(capsys, argv) -> str:
    """Run ``argv``; it must end with exit status 2 (argparse's SystemExit or main's return) and one line."""
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--waypoints", "x.waypoints", "--speed", "nan"], "simulate: argument --speed: must be a finite"),
    (["view", "out", "--port", "99999"], "view: argument --port: must lie in [1, 65535]"),
    (["export", "out", "--firmware", "inav"], "export: argument --firmware: invalid choice: 'inav'"),
    (["simulate", "--waypoints", "x.waypoints", "--sim", "accel"], "argument --sim: expected KEY=VALUE"),
    (["plan"], "plan: the following arguments are required: scenario"),
    (["bench", "peers", "--instances", "many"], "bench peers: argument --instances"),
])
def test_an_option_the_parser_refuses_is_one_line_naming_the_verb_and_its_help(capsys, argv, words):
    """What argparse itself refuses (a value its type refuses, a choice it lacks, a missing argument), in a verb
    or a benchmark, is one line like every other refusal (argparse printed its usage first, over several):
    ``error: python -m mission VERB: ...`` with where to find the options, exit 2."""
    line = _refused(capsys, argv)
    assert words in line and line.endswith(f"(see python -m mission {' '.join(argv[:2 if argv[0] == 'bench' else 1])}"
                                           " --help)"), line


@pytest.mark.parametrize("option", [["--firmware", "ardupilot"], ["--firmware", "px4"], ["--dji"]])
def test_plan_refuses_mission_file_options_for_a_scenario_without_origin(tmp_path, capsys, option):
    """``--firmware`` and ``--dji`` only shape autopilot files, which a scenario without an origin does not get."""
    line = _refused(capsys, ["plan", EXAMPLE, "--out", str(tmp_path / "out"), *option])
    assert option[0] in line and "origin" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv, words", [
    (["--seed", "-1"], "--seed"), (["--seed", "1.5"], "--seed"), (["--sweep-angle", "1000"], "[-360, 360]"),
    (["--sweep-angle", "-361"], "[-360, 360]"), (["--out", ""], "empty folder"), (["--out", " "], "empty folder"),
])
def test_plan_refuses_values_no_plan_can_use(tmp_path, capsys, monkeypatch, argv, words):
    """A negative or fractional seed (numpy's traceback before), a sweep angle beyond a scenario's own range,
    and an empty output folder (which meant the current one) are refused by the parser."""
    monkeypatch.chdir(tmp_path)
    line = _refused(capsys, ["plan", EXAMPLE, *argv])
    assert words in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, option", [
    (["--speed", "5"], "--speed"), (["--sim", "accel=2"], "--sim"), (["--airframe", "fixed_wing"], "--airframe"),
    (["--airframe", "multirotor"], "--airframe"), (["--heading", "90"], "--heading"),
])
def test_simulate_refuses_waypoint_options_for_a_saved_plan(planned_example1, capsys, argv, option):
    """``--speed``, ``--sim``, ``--airframe`` and ``--heading`` shape the flight of one ``--waypoints`` file; a
    saved plan flies its scenario's UAVs (``--airframe`` and ``--heading`` were silently ignored)."""
    line = _refused(capsys, ["simulate", str(planned_example1), *argv])
    assert option in line and "--waypoints" in line


@pytest.mark.parametrize("argv, option", [
    (["--scenario", EXAMPLE], "--scenario"), (["--strict"], "--strict"), (["--no-pictures"], "--no-pictures"),
])
def test_simulate_refuses_plan_options_with_a_waypoints_file(tmp_path, capsys, argv, option):
    """With ``--waypoints FILE`` there is no scenario, no coverage and no picture for these to change."""
    wpl = tmp_path / "m.waypoints"
    wpl.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t46.0\t6.0\t0\t1\n")
    line = _refused(capsys, ["simulate", "--waypoints", str(wpl), *argv])
    assert line.startswith(f"error: {option}")


def test_fly_refuses_no_pictures_without_refly(planned_example1, capsys):
    """``fly --no-pictures`` leaves out the re-fly plan's pictures: without ``--refly`` it would do nothing."""
    line = _refused(capsys, ["fly", str(planned_example1), "--vehicle", "U1=tcp:127.0.0.1:1", "--no-pictures"])
    assert "--no-pictures" in line and "--refly" in line


def test_fly_refuses_no_relaunch_without_recovery(planned_example1, capsys):
    """``fly --no-relaunch`` keeps landed vehicles from flying work left to nobody, which ``--no-recover`` never
    hands out: together the first would do nothing."""
    line = _refused(capsys, ["fly", str(planned_example1), "--vehicle", "U1=tcp:127.0.0.1:1", "--no-recover",
                             "--no-relaunch"])
    assert "--no-relaunch" in line and "--no-recover" in line


def test_fly_refuses_a_swap_margin_without_sorties(planned_example1, capsys):
    """``fly --swap-margin`` times a battery swap: for vehicles whose UAVs have no endurance it would do nothing,
    and it is refused before any link is opened (the vehicle's URL is never tried)."""
    line = _refused(capsys, ["fly", str(planned_example1), "--vehicle", "U1=tcp:127.0.0.1:1", "--swap-margin", "60"])
    assert line.startswith("error: --swap-margin:") and "endurance" in line


@pytest.mark.parametrize("argv, option, planner", [
    (["--planner", "sdf", "--seed", "3"], "--seed", "sdf"),
    (["--planner", "stca-na", "--seed", "0"], "--seed", "stca-na"),
    (["--planner", "exact", "--seed", "1"], "--seed", "exact"),
    (["--planner", "milp", "--param", "warm_start=none", "--seed", "1"], "--seed", "milp"),
    (["--planner", "sdf", "--costs", "paper", "--time-limit", "5"], "--time-limit", "sdf"),
    (["--planner", "stca-ne", "--costs", "paper", "--time-limit", "0"], "--time-limit", "stca-ne"),
])
def test_plan_refuses_a_seed_or_time_limit_the_planner_ignores(tmp_path, capsys, argv, option, planner):
    """A ``--seed`` given to a planner that draws no random number, and a ``--time-limit`` given to one that keeps
    no clock when nothing else is timed (paper costs), are refused naming the option and the planner."""
    line = _refused(capsys, ["plan", EXAMPLE, "--out", str(tmp_path / "out"), *argv])
    assert line.startswith(f"error: {option}:") and f"--planner {planner}" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv", [
    ["--planner", "sdf"], ["--planner", "exact", "--time-limit", "30"], ["--planner", "sdf", "--time-limit", "30"],
    ["--planner", "appa", "--seed", "2", "--time-limit", "30"],
])
def test_plan_takes_the_seed_and_time_limit_a_plan_uses(tmp_path, argv):
    """The default seed never counts as given; exact keeps a time limit, appa both; and with flight-time costs a
    time limit bounds the plan-and-correct rounds whatever the planner."""
    assert main(["plan", EXAMPLE, "--out", str(tmp_path / "out"), "--no-recording", "--no-pictures", *argv]) == 0


def test_the_planners_refused_a_seed_or_time_limit_really_ignore_it():
    """Every planner :func:`planner.registry.unused_inputs` says ignores the seed gives the same routes for
    every seed, and every one it says ignores the time limit the same routes with a limit of 0 s: the refusals
    never turn away an option that would change the plan."""
    from conftest import small_problem

    from planner import PLANNERS, solve
    from planner.registry import unused_inputs

    problem = small_problem(4, regions=7, uavs=2)
    for name in PLANNERS:
        params = {"warm_start": "none"} if name == "milp" else None
        unused = unused_inputs(name, params)
        if "seed" in unused:
            assert len({solve(problem, name, seed=s, params=params).routes for s in range(4)}) == 1, name
        if "time_limit" in unused:
            assert solve(problem, name, time_limit=0.0).routes == solve(problem, name).routes, name
    assert unused_inputs("best") == unused_inputs("appa") == unused_inputs("ga") == unused_inputs("milp") == set()


@pytest.mark.parametrize("option", [["--port", "9000"], ["--grpc-port", "9001"], ["--bind", "0.0.0.0"]])
def test_view_refuses_web_options_without_web(planned_example1, capsys, option):
    """The ports and the address are the web viewer's; the desktop viewer has none."""
    line = _refused(capsys, ["view", str(planned_example1), *option])
    assert option[0] in line and "--web" in line


def test_bench_help_lists_each_experiment_once(capsys):
    """``bench --help`` names every experiment once, in its list, not again in the description."""
    from bench.registry import EXPERIMENTS

    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    text = capsys.readouterr().out
    description, listing = text.split("positional arguments:")
    assert not any(e.summary in description.replace("\n", " ") for e in EXPERIMENTS.values())
    entries = [line.split()[0] for line in listing.splitlines() if line[:4] == "    " and line[4:5] not in " "]
    assert sorted(entries) == sorted(EXPERIMENTS)


@pytest.mark.parametrize("argv", [["bench", "scale", "--seed", "-2"], ["generate", "--regions", "3", "--uavs", "2",
                                                                         "--seed", "-2"]])
def test_every_seed_option_refuses_a_negative_seed(capsys, argv):
    """The benchmarks' and the generator's seeds are checked as the planner's are."""
    assert "--seed" in _refused(capsys, argv)


def test_time_limit_takes_seconds_or_none():
    """``--time-limit`` reads seconds >= 0, or ``none`` in any case (no clock, ``math.inf``), and refuses a
    negative or non-finite number."""
    import argparse
    import math

    from mission.cli.options import time_limit

    assert time_limit("2.5") == 2.5 and time_limit("0") == 0.0
    assert time_limit("none") == time_limit(" None ") == math.inf
    for text in ("-1", "inf", "nan", "soon"):
        with pytest.raises(argparse.ArgumentTypeError):
            time_limit(text)
