"""``bench scale``: the anytime columns read best's curve, and ``--plot`` draws it."""

from __future__ import annotations

import numpy as np

from bench.scale import anytime_at
from mission.cli.main import main


def test_anytime_at_is_the_best_found_by_then_and_the_first_before_any():
    """At a time between two improvements the earlier one's makespan holds; before the first point, the first."""
    curve = np.array([[0.5, 100.0], [1.0, 90.0], [3.0, 80.0]])
    assert anytime_at(curve, 2.0) == 90.0 and anytime_at(curve, 3.0) == 80.0 and anytime_at(curve, 0.1) == 100.0


def test_bench_scale_prints_the_anytime_columns_and_plots_the_curves(tmp_path, capsys):
    """A tiny run prints one row per size with its @10 % and @50 % ratios (at least 1: never better than the end)
    and writes the PNG of the curves."""
    plot = tmp_path / "anytime.png"
    assert main(["bench", "scale", "--sizes", "20x3,30x4", "--time-limit", "0.3", "--plot", str(plot)]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.strip().startswith(("20x3", "30x4"))]
    assert len(rows) == 2
    for row in rows:
        assert float(row[7]) >= float(row[8]) >= 1.0 - 1e-9
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
