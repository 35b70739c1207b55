"""The peers benchmark: OR-Tools' routes are valid plans, the table prints, a missing OR-Tools is said, and
``--param PEER.KEY=VALUE`` is checked before any work and reaches the planners' solves and OR-Tools' search."""

import argparse

import pytest
from conftest import peers_args, small_problem

import planner
from bench import peers
from bench.registry import EXPERIMENTS
from mission.cli.main import main
from mission.errors import OptionError
from planner import normalise_routes

TINY = ["--sizes", "6x2", "--instances", "1", "--time-limits", "0.2", "--milp-max", "0"]
"""A run of one 6-region instance, one budget, no MILP."""


def _parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    peers.add_arguments(parser)
    return parser.parse_args(argv)


def test_ortools_routes_are_a_valid_plan_respecting_v_zero():
    """OR-Tools' routes cover every region once and never give a region to a UAV with V_ij = 0."""
    problem = small_problem(3, regions=9, uavs=3, unscannable=0.4)
    assert (~problem.can_scan).any()
    # guided local search runs to the limit; its first solution takes milliseconds, even on a loaded machine
    routes = peers.ortools_routes(problem, 1.0)
    assert routes is not None, "OR-Tools found no routes in 1 s"
    assert normalise_routes(problem, routes) == routes


def test_peers_prints_one_row_per_size_and_budget(capsys, fake_clock):
    """A tiny run prints the header and one row per (size, budget), with the optimum known at 6 regions (best's
    budgets on a fake clock: the same run on any machine)."""
    assert "peers" in EXPERIMENTS
    assert peers.run(peers_args(sizes="6x2", instances=1, time_limits="0.1,0.2", milp_max=0)) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in lines if line.strip().startswith("6x2")]
    assert [row[1] for row in rows] == ["0.1", "0.2"]
    assert all(row[2] == "1" for row in rows)  # optimum known (exact)
    assert all(row[3] in ("0", "1") for row in rows)  # best found it or not
    assert all(float(row[5]) >= 0 for row in rows)  # deviation of best is never negative


def test_peers_says_when_ortools_is_missing(capsys, monkeypatch, fake_clock):
    """Without OR-Tools the run still prints its table and says clearly that OR-Tools is not installed."""
    monkeypatch.setattr(peers, "ortools_available", lambda: False)
    assert peers.run(peers_args(sizes="5x2", instances=1, time_limits="0.1", milp_max=0)) == 0
    out = capsys.readouterr().out
    assert "OR-Tools is NOT installed" in out
    assert any(line.strip().startswith("5x2") for line in out.splitlines())


def test_param_items_are_split_per_peer_and_ortools_options_cast():
    """``--param PEER.KEY=VALUE`` items are parsed by plan's KEY=VALUE type: planner values are kept as the strings
    plan passes, OR-Tools' are cast (enum names in any case, the coefficient an int), the last of a repeated key
    wins, and the header items list what was given."""
    args = _parse(["--param", "best.patience=7", "--param", "appa.ants=3", "--param", "best.patience=9",
                   "--param", "ortools.metaheuristic=tabu_search", "--param", "ortools.span_coefficient=0",
                   "--param", "ortools.first_solution=SAVINGS"])
    params = peers.parse_peer_params(args.param)
    assert params.planners == {"best": {"patience": "9"}, "appa": {"ants": "3"}}
    assert params.of("best") == {"patience": "9"} and params.of("exact") is None
    assert params.ortools == peers.OrtoolsParams(first_solution="SAVINGS", metaheuristic="TABU_SEARCH",
                                                 span_coefficient=0)
    assert params.given == ("best.patience=9", "appa.ants=3", "ortools.metaheuristic=TABU_SEARCH",
                            "ortools.span_coefficient=0", "ortools.first_solution=SAVINGS")
    assert params.label("best") == " (patience=9)" and params.label("milp") == ""
    default = peers.parse_peer_params([])
    assert default.planners == {} and default.given == () and default.ortools == peers.OrtoolsParams()


@pytest.mark.parametrize(("item", "option", "why"), [
    ("ga.population=5", "--param ga.population", "PEER one of best, appa, exact, milp, ortools"),
    ("patience=5", "--param patience", "PEER.KEY=VALUE"),
    ("best.=5", "--param best.", "PEER.KEY=VALUE"),
    ("best.nope=1", "--param best.nope", "planner 'best' has no parameter 'nope'"),
    ("appa.ants=x", "--param appa.ants", "expected int, got 'x'"),
    ("appa.rho=7", "--param appa.rho", "must lie in"),
    ("exact.x=1", "--param exact.x", "it takes no parameters"),
    ("ortools.first_solution=NOPE", "--param ortools.first_solution", "not an OR-Tools FirstSolutionStrategy"),
    ("ortools.first_solution=SWEEP", "--param ortools.first_solution", "needs a sweep arranger"),
    ("ortools.metaheuristic=ANNEALING", "--param ortools.metaheuristic", "LocalSearchMetaheuristic name"),
    ("ortools.span_coefficient=1.5", "--param ortools.span_coefficient", "expected int"),
    ("ortools.span_coefficient=-1", "--param ortools.span_coefficient", "must lie in [0, "),
    ("ortools.colour=red", "--param ortools.colour", "unknown parameter; valid: first_solution"),
])
def test_a_bad_peer_key_or_value_is_an_option_error_naming_it(item, option, why):
    """A peer that is not run, a key the peer does not take or a value out of its type or range is refused with
    one line naming ``--param PEER.KEY`` (the planners' through plan's own check, so the messages are plan's)."""
    with pytest.raises(OptionError) as caught:
        peers.parse_peer_params(_parse(["--param", item]).param)
    assert caught.value.option == option
    assert why in caught.value.message
    assert "\n" not in str(caught.value)


def test_bad_param_exits_2_in_one_line_before_any_work(capsys, monkeypatch):
    """From the command line a bad ``--param`` exits 2 with one error line and nothing planned or printed, as does
    a parameter of a peer the run never runs (milp with --milp-max 0, exact with no size within its limit)."""
    def no_work(*args, **kwargs):
        raise AssertionError("a solver ran before the options were checked")

    monkeypatch.setattr(planner, "solve", no_work)
    monkeypatch.setattr(peers, "ortools_routes", no_work)
    for extra, why in ((["--param", "best.patience=-3"], "--param best.patience: "),
                       (["--param", "milp.gap=0.1"], "--param milp.gap: milp does not run (--milp-max 0)"),
                       (["--sizes", "20x4", "--param", "exact.x=1"], "--param exact.x: exact does not run")):
        assert main(["bench", "peers", *TINY, *extra]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert captured.err.count("\n") == 1 and captured.err.startswith(f"error: {why}")


def test_planner_params_reach_every_solve_of_that_planner_only(capsys, monkeypatch, fake_clock):
    """``best.KEY`` reaches every ``solve`` of ``best`` (the budget runs and the reference runs of seed 1000 + i),
    ``appa.KEY`` appa's, as the same strings ``plan --param`` passes; exact is solved without parameters; the
    header line lists them."""
    calls = []
    real_solve = planner.solve

    def spy(problem, method, **kwargs):
        calls.append((method, kwargs.get("seed"), kwargs.get("params")))
        return real_solve(problem, method, **kwargs)

    monkeypatch.setattr(planner, "solve", spy)
    monkeypatch.setattr(peers, "ortools_available", lambda: False)
    args = _parse([*TINY, "--reference-limit", "0.05", "--reference-seeds", "1",
                   "--param", "best.patience=7", "--param", "appa.generations=3"])
    assert peers.run(args) == 0
    by_method = {}
    for method, seed, params in calls:
        by_method.setdefault(method, []).append((seed, params))
    assert by_method["best"] == [(1000, {"patience": "7"}), (0, {"patience": "7"})]
    assert by_method["appa"] == [(0, {"generations": "3"})]
    assert by_method["exact"] == [(0, None)]
    header = capsys.readouterr().out.splitlines()[0]
    assert header.endswith(", params best.patience=7 appa.generations=3")


def test_appa_params_change_its_plan(capsys, fake_clock):
    """A planner parameter is not only passed but used: appa limited to one ant and one generation plans the
    instance differently (its deviation from the optimum changes) from appa's defaults."""
    def dev_appa(extra):
        assert peers.run(_parse([*TINY, "--sizes", "10x3", *extra])) == 0
        row = next(line.split() for line in capsys.readouterr().out.splitlines() if line.strip().startswith("10x3"))
        return float(row[4])

    assert dev_appa(["--param", "appa.ants=1", "--param", "appa.generations=1"]) > dev_appa([])


def test_ortools_options_reach_the_routing_parameters(capsys, monkeypatch, fake_clock):
    """``ortools.first_solution``, ``.metaheuristic`` and ``.span_coefficient`` are what OR-Tools' routing model is
    given (read back from the search parameters and the time dimension at solve time), and without them the
    defaults: path-cheapest-arc, guided local search, 100; the header is unchanged without ``--param``."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    seen = []
    real = pywrapcp.RoutingModel.SolveWithParameters

    def spy(self, search, *rest):
        seen.append((search.first_solution_strategy, search.local_search_metaheuristic,
                     self.GetDimensionOrDie("time").global_span_cost_coefficient()))
        return real(self, search, *rest)

    monkeypatch.setattr(pywrapcp.RoutingModel, "SolveWithParameters", spy)
    first, meta = routing_enums_pb2.FirstSolutionStrategy, routing_enums_pb2.LocalSearchMetaheuristic
    assert peers.run(_parse([*TINY, "--param", "ortools.first_solution=savings", "--param",
                             "ortools.metaheuristic=TABU_SEARCH", "--param", "ortools.span_coefficient=7"])) == 0
    assert seen == [(first.SAVINGS, meta.TABU_SEARCH, 7)]
    out = capsys.readouterr().out
    assert out.splitlines()[0].endswith(
        ", params ortools.first_solution=SAVINGS ortools.metaheuristic=TABU_SEARCH ortools.span_coefficient=7")
    assert any(line.strip().startswith("6x2") for line in out.splitlines())
    seen.clear()
    assert peers.run(_parse(TINY)) == 0
    assert seen == [(first.PATH_CHEAPEST_ARC, meta.GUIDED_LOCAL_SEARCH, 100)]
    assert capsys.readouterr().out.splitlines()[0] == (
        "peers: 1 instances per size, u=0.02, d=0.9, unscannable=0.0, grid seed 0")


def test_ortools_limit_gives_ortools_its_own_budget(capsys, monkeypatch, fake_clock):
    """``--ortools-limit`` runs OR-Tools at that budget whatever best's (best at 2 s against OR-Tools at 120 s),
    once per instance for every budget of best's, and the table says which budget its ratios are against."""
    seen = []
    real = peers.ortools_routes

    def spy(problem, seconds, options=None):
        seen.append(seconds)
        return real(problem, 0.2, options)

    monkeypatch.setattr(peers, "ortools_routes", spy)
    assert peers.run(peers_args(sizes="5x2", instances=1, time_limits="0.1,0.2", milp_max=0, ortools_limit=7.0)) == 0
    assert seen == [7.0]
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.split()[:1] == ["5x2"]]
    assert [row[1] for row in rows] == ["0.1", "0.2"] and rows[0][11] == rows[1][11]  # the one run's seconds
    assert "OR-Tools' at 7 s" in out


@pytest.mark.parametrize("experiment", ["peers", "scale", "limits"])
def test_a_size_whose_tables_cannot_fit_is_refused_in_one_line_before_any_instance(capsys, monkeypatch, experiment):
    """``--sizes`` with an instance whose cost tables would not fit in memory (5000 x 100: 20 GB a table, here
    against 8 GB left) exits 2 with one line naming the size and the memory, before any instance is drawn or
    planned (without the check the draw raises MemoryError or is killed)."""
    from mission.stages import memory
    from planner import instances

    def no_work(*args, **kwargs):
        raise AssertionError("an instance was drawn before the sizes were checked")

    monkeypatch.setattr(memory, "available_bytes", lambda: (8e9, "the machine's available memory"))
    monkeypatch.setattr(instances, "random_instance", no_work)
    assert main(["bench", experiment, "--sizes", "20x4,5000x100"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert captured.err.startswith("error: --sizes: 5000 regions x 100 UAVs: ") and "8.0 GB left" in captured.err
