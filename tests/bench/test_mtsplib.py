"""The mTSPLib benchmark: the shipped TSPLIB files read as published, the lower bound, the table, bad files."""

import numpy as np
import pytest

from bench.mtsplib import DATA, lower_bound, mtsp_problem, read_best_known
from bench.registry import EXPERIMENTS
from bench.tsplib import read_tsplib
from mission.cli.main import main
from mission.errors import ScenarioError
from planner import solve

TINY = "\n".join(["NAME : tiny", "TYPE : TSP", "DIMENSION : 7", "EDGE_WEIGHT_TYPE : EUC_2D", "NODE_COORD_SECTION",
                  "1 0 0", "2 10 0", "3 10 10", "4 0 10", "5 -5 3", "6 3 -8", "7 30 0", "EOF", ""])


@pytest.mark.parametrize("name, size, first", [("eil51", 51, (37, 52)), ("berlin52", 52, (565, 575)),
                                               ("eil76", 76, (22, 22)), ("rat99", 99, (6, 4))])
def test_shipped_instances_read_with_their_size_and_depot(name, size, first):
    """Every shipped mTSPLib file reads to its TSPLIB dimension with node 1 (the depot) first."""
    read_name, coords = read_tsplib(DATA / f"{name}.tsp")
    assert read_name == name
    assert coords.shape == (size, 2)
    assert tuple(coords[0]) == first


def test_lower_bound_is_twice_the_farthest_city_and_holds_for_plans():
    """The bound is twice the depot's distance to its farthest city (berlin52: node 52 at 1220.46, so 2440.92)
    and no closed-tour plan goes below it."""
    _, coords = read_tsplib(DATA / "berlin52.tsp")
    assert lower_bound(coords) == pytest.approx(2 * np.hypot(1740 - 565, 245 - 575))
    assert round(lower_bound(coords), 2) == 2440.92
    problem = mtsp_problem(coords[:12], 3)
    assert solve(problem, "exact").makespan >= lower_bound(coords[:12]) - 1e-9


def test_mtsp_problem_is_closed_tours_of_zero_scan_time():
    """A salesman's time is his closed tour's Euclidean length, unrounded."""
    coords = np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]])
    plan = solve(mtsp_problem(coords, 2), "exact")
    assert plan.makespan == pytest.approx(20.0)  # (6, 8) is 10 away: there and back, (3, 4) on the way or not


def test_best_known_values_have_a_status_and_respect_the_bound():
    """All 16 rows have a best-known value with a status, none below the instance's lower bound, and those said
    to be optimal by the bound equal it."""
    known = read_best_known(DATA / "best_known.csv")
    assert len(known) == 16
    for (name, m), (value, status) in known.items():
        assert status in ("optimal", "published", "achieved") and value is not None, (name, m)
        bound = round(lower_bound(read_tsplib(DATA / f"{name}.tsp")[1]), 2)
        assert value >= bound - 1e-9, (name, m)
        if m == 7 and name != "rat99":
            assert value == pytest.approx(bound, abs=0.01), (name, m)  # 2 x the farthest city: optimal


def test_bench_mtsplib_prints_value_best_known_and_gap(tmp_path, capsys, fake_clock):
    """On a folder with one file and a best-known value the table has one row per m with value >= bound and
    the gap to the best-known value (best's --time-limit on a fake clock: the same run on any machine)."""
    assert "mtsplib" in EXPERIMENTS
    (tmp_path / "tiny.tsp").write_text(TINY)
    (tmp_path / "best_known.csv").write_text("instance,salesmen,best_known,source,status\ntiny,2,60.0,test,test\n")
    assert main(["bench", "mtsplib", str(tmp_path), "--time-limit", "0.2", "--salesmen", "2,3"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.strip().startswith("tiny")]
    assert [row[1] for row in rows] == ["2", "3"]
    assert all(float(row[2]) >= 60.0 - 1e-6 for row in rows)  # 60 = 2 x 30, the farthest city's round trip
    assert rows[0][3] == "60.0" and float(rows[0][5]) >= 0
    assert rows[1][3] == "-"


@pytest.mark.parametrize("text, field", [
    ("NAME : x\nNODE_COORD_SECTION\n1 0 0\n2 1 x\n", "line 4"),
    ("NAME : x\nEDGE_WEIGHT_TYPE : GEO\nNODE_COORD_SECTION\n1 0 0\n2 1 1\n", "EDGE_WEIGHT_TYPE"),
    ("NAME : x\nDIMENSION : 5\nNODE_COORD_SECTION\n1 0 0\n2 1 1\n", "DIMENSION"),
    ("NAME : x\nNODE_COORD_SECTION\n1 0 0\n3 1 1\n", "line 4"),
])
def test_bad_tsplib_files_are_refused_naming_the_field(tmp_path, text, field, capsys):
    """A malformed file is one line ``error: FILE: FIELD: message``, exit 2, before any planning."""
    path = tmp_path / "bad.tsp"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=field):
        read_tsplib(path)
    assert main(["bench", "mtsplib", str(tmp_path), "--time-limit", "0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: {field}:")


def test_bench_mtsplib_writes_tours_anyone_can_check_against_the_value(tmp_path, capsys, fake_clock):
    """``--tours FILE.json`` holds every row's tours as TSPLIB node numbers, each from node 1 back to it, every
    other node once; the longest one's length recomputed from the file's coordinates is the row's value, and a
    value under its best-known is flagged."""
    import json

    (tmp_path / "tiny.tsp").write_text(TINY)
    (tmp_path / "best_known.csv").write_text("instance,salesmen,best_known,source,status\ntiny,2,61.0,test,test\n")
    out = tmp_path / "tours.json"
    assert main(["bench", "mtsplib", str(tmp_path), "--time-limit", "0.2", "--salesmen", "2,3", "--tours",
                 str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    _, coords = read_tsplib(tmp_path / "tiny.tsp")
    rows = json.loads(out.read_text())["rows"]
    assert [(r["instance"], r["salesmen"]) for r in rows] == [("tiny", 2), ("tiny", 3)]
    for row in rows:
        assert len(row["tours"]) == row["salesmen"]
        assert all(t[0] == 1 and t[-1] == 1 for t in row["tours"])
        assert sorted(n for t in row["tours"] for n in t[1:-1]) == list(range(2, 8))
        lengths = [sum(float(np.linalg.norm(coords[b - 1] - coords[a - 1])) for a, b in zip(t, t[1:]))
                   for t in row["tours"]]
        assert max(lengths) == pytest.approx(row["value"], rel=1e-9)
    assert rows[0]["below_best_known"] == (rows[0]["value"] < 61.0)  # 60 is optimal: 2 x the farthest city
    assert rows[1]["best_known"] is None and not rows[1]["below_best_known"]


def test_bench_mtsplib_refuses_a_bad_planner_parameter_before_any_work(tmp_path, capsys):
    """``--param population=-5`` (below -1) is one line naming the parameter, exit 2, and no table."""
    (tmp_path / "tiny.tsp").write_text(TINY)
    assert main(["bench", "mtsplib", str(tmp_path), "--param", "population=-5"]) == 2
    captured = capsys.readouterr()
    assert "--param population" in captured.err and "tiny" not in captured.out


def test_the_shipped_tours_below_best_known_values_are_what_they_claim():
    """``bench/data/mtsplib/below_best_known.json`` (written by ``bench mtsplib --tours``, the rows whose value came out
    under its best-known): every row's tours are closed tours from node 1 visiting every other city of its
    instance once, the longest one's length from the TSPLIB coordinates is the row's value, and that value is under
    the row's best-known value in ``best_known.csv`` and not under the lower bound."""
    import json

    known = read_best_known(DATA / "best_known.csv")
    rows = json.loads((DATA / "below_best_known.json").read_text())["rows"]
    assert rows
    for row in rows:
        _, coords = read_tsplib(DATA / f"{row['instance']}.tsp")
        tours = row["tours"]
        assert len(tours) == row["salesmen"] and all(t[0] == 1 and t[-1] == 1 for t in tours)
        assert sorted(n for t in tours for n in t[1:-1]) == list(range(2, len(coords) + 1))
        longest = max(sum(float(np.linalg.norm(coords[b - 1] - coords[a - 1])) for a, b in zip(t, t[1:]))
                      for t in tours)
        assert longest == pytest.approx(row["value"], rel=1e-12)
        assert lower_bound(coords) <= longest < known[(row["instance"], row["salesmen"])][0]


def test_bench_mtsplib_seeds_give_each_row_its_mean_and_worst_gap(tmp_path, capsys, fake_clock):
    """``--seeds 3`` runs every row with seeds 5, 6 and 7: the row's value and gap are the means of the three
    runs written to ``--tours`` (one entry per seed), its worst gap their largest, and the summary's worst run
    names that row and seed."""
    import json

    (tmp_path / "tiny.tsp").write_text(TINY)
    (tmp_path / "best_known.csv").write_text("instance,salesmen,best_known,source,status\ntiny,2,59.0,test,test\n")
    out = tmp_path / "tours.json"
    assert main(["bench", "mtsplib", str(tmp_path), "--time-limit", "0.2", "--salesmen", "2", "--seed", "5",
                 "--seeds", "3", "--tours", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    runs = json.loads(out.read_text())["rows"]
    assert [(r["salesmen"], r["seed"]) for r in runs] == [(2, 5), (2, 6), (2, 7)]
    gaps = [100 * (r["value"] - 59.0) / 59.0 for r in runs]
    row = next(line.split() for line in lines if line.strip().startswith("tiny"))
    assert float(row[2]) == pytest.approx(np.mean([r["value"] for r in runs]), abs=0.01)
    assert float(row[5]) == pytest.approx(np.mean(gaps), abs=0.01)
    assert float(row[6]) == pytest.approx(max(gaps), abs=0.01)
    assert any(line.startswith("mean gap") and "(3 runs of 3 seeds)" in line for line in lines)
    seed = runs[int(np.argmax(gaps))]["seed"]
    assert f"worst run {max(gaps):+.2f} % (tiny m=2, seed {seed})" in lines


@pytest.mark.parametrize("argv, message", [(["--seeds", "0"], "--seeds: expected 1 to 100"),
                                           (["--seed", str(2**63 - 1), "--seeds", "2"], "--seeds: the last seed")])
def test_bench_mtsplib_refuses_seeds_out_of_range_before_any_work(tmp_path, capsys, argv, message):
    """No seed at all, or seeds running past the largest seed, is one line naming ``--seeds``, exit 2, no table."""
    (tmp_path / "tiny.tsp").write_text(TINY)
    assert main(["bench", "mtsplib", str(tmp_path), *argv]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"error: {message}") and "tiny" not in captured.out
