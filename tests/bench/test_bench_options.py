"""A benchmark's bad option is one line before any work (exit 2), and a benchmark never writes over a file: the
probe of every benchmark's options found tracebacks for sizes of 0, a user's file overwritten by ``--plot`` and
``--csv``, and a million salesmen taking 22 GB."""

from __future__ import annotations

import pytest

from mission.cli.main import main


def _one_line(capsys, argv, words) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and words in err[0], err
    return err[0]


@pytest.mark.parametrize("argv, words", [
    (["bench", "appa", "--sizes", "0"], "--sizes: expected region counts from 1"),
    (["bench", "appa", "--sizes", "abc"], "--sizes: expected comma-separated region counts"),
    (["bench", "appa", "--uavs", "0"], "--uavs: expected 1 to 200 UAVs"),
    (["bench", "appa", "--instances", "0"], "--instances: expected at least 1"),
    (["bench", "appa", "--area-ratio", "nan"], "every number must be finite"),
    (["bench", "milp", "--sizes", "5", "--time-limit", "-5"], "--time-limit: expected positive seconds"),
    (["bench", "peers", "--sizes", "0x0"], "--sizes: expected at least one region and one UAV"),
    (["bench", "scale", "--sizes", "0x0"], "--sizes: expected at least one region and one UAV"),
    (["bench", "peers", "--sizes", "5x2", "--time-limits", "nan"], "--time-limits: expected seconds in (0, 3600]"),
    (["bench", "peers", "--sizes", "5x2", "--time-limits", "inf"], "--time-limits: expected seconds in (0, 3600]"),
    (["bench", "peers", "--sizes", "5x2", "--ortools-limit", "1e9"], "--ortools-limit: expected seconds"),
    (["bench", "mtsplib", "--instances", "eil51", "--salesmen", "1000000"], "--salesmen: expected integers from 1"),
    (["bench", "regions", "--methods", "appa", "--sizes", "5", "--jobs", "100000"], "--jobs from 1 to 64"),
])
def test_a_benchmarks_bad_option_is_one_line_before_any_work(capsys, argv, words):
    """Sizes of 0 or not numbers, no UAV or instance, a generator value NaN, a negative time limit, a million
    salesmen, 100,000 worker processes: one line naming the option, exit 2 (tracebacks, 22 GB, thousands of
    orphaned workers before)."""
    _one_line(capsys, argv, words)


def test_bench_plot_and_csv_never_write_over_a_file(tmp_path, capsys):
    """``bench scale --plot`` and ``bench flight-costs --csv`` naming a user's existing file are refused before the
    run, and the file is as it was (both overwrote it); a --plot without a picture suffix is refused (it wrote
    noext.png and said it wrote noext)."""
    mine = tmp_path / "mine.png"
    mine.write_bytes(b"my picture")
    _one_line(capsys, ["bench", "scale", "--sizes", "5x2", "--time-limit", "0.1", "--plot", str(mine)],
              f"--plot: {mine}: exists")
    _one_line(capsys, ["bench", "scale", "--sizes", "5x2", "--time-limit", "0.1", "--plot", str(tmp_path / "noext")],
              "--plot: expected a file name ending in .png")
    table = tmp_path / "mine.csv"
    table.write_text("my table\n")
    _one_line(capsys, ["bench", "flight-costs", "--count", "0", "--csv", str(table)], f"--csv: {table}: exists")
    assert mine.read_bytes() == b"my picture" and table.read_text() == "my table\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.csv", "mine.png"]


def test_bench_scale_plot_is_written_whole_as_a_new_file(tmp_path, capsys):
    """``--plot FILE.png`` of a quick run writes a PNG there (and nothing beside it)."""
    picture = tmp_path / "curves.png"
    assert main(["bench", "scale", "--sizes", "5x2", "--time-limit", "0.2", "--plot", str(picture)]) == 0
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["curves.png"]


def test_bench_regions_replaces_its_own_tables_and_never_a_users(tmp_path, capsys):
    """``bench regions --out DIR`` writes its table and figure through the folder's manifest: run again, it
    replaces them; a user's own ``regions.md`` there is refused before any run, in one line, and left as it was
    (it was overwritten)."""
    argv = ["bench", "regions", "--methods", "appa", "--sizes", "5", "--instances", "1"]
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 0
    assert main([*argv, "--out", str(out)]) == 0
    assert {"regions.md", "fig4_regions.png", "results.csv"} <= {p.name for p in out.iterdir()}
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "regions.md").write_text("my notes\n")
    capsys.readouterr()
    _one_line(capsys, [*argv, "--out", str(theirs)], "regions.md: exists and was not written by this tool")
    assert (theirs / "regions.md").read_text() == "my notes\n" and [p.name for p in theirs.iterdir()] == ["regions.md"]
