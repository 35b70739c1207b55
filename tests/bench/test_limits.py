"""``bench limits --plan``: the whole of ``plan`` timed against its limit, with where the time went."""

import argparse

from bench import limits


def test_the_plan_table_has_a_row_per_size_and_limit_with_its_parts(capsys):
    """On a small field scenario, ``--plan`` prints per limit the planning time, its parts (costs, search,
    exact timing, which add up to at most the planning time) and the whole run, and says whether the limit was
    kept."""
    parser = argparse.ArgumentParser()
    limits.add_arguments(parser)
    args = parser.parse_args(["--plan", "--sizes", "6x2", "--time-limits", "0.5,1"])
    assert limits.run(args) == 0
    rows = [line.split(" | ") for line in capsys.readouterr().out.splitlines() if line.startswith("| best")]
    assert [(r[1], r[2]) for r in rows] == [("6x2", "0.5"), ("6x2", "1")]
    for r in rows:
        planning, costs, search, timing, whole = map(float, r[3:8])
        assert costs + search + timing <= planning + 0.1 and planning <= whole
        assert r[9].rstrip(" |") in ("yes", "NO")
