"""``bench terrain``: hilly scenarios planned and simulated, against the same surveys over flat ground."""

from __future__ import annotations

from conftest import SCENARIOS

from mission.cli.main import main


def test_bench_terrain_prints_the_prediction_coverage_and_heights_of_each_hilly_scenario(capsys):
    """One generated hilly scenario and the shipped one: a row each, the prediction within 2 % of the simulation,
    the sweeps within [0, 5] m over the altitude above the ground, the transits over the clearance, and the
    generated one's flat twin ending no later than over the hills."""
    assert main(["bench", "terrain", "--scenario", str(SCENARIOS / "hills.yaml"), "--count", "1",
                 "--time-limit", "0.5"]) == 0
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in capsys.readouterr().out.splitlines() if line.startswith("| hills")}
    assert set(rows) == {"hills.yaml", "hills-0"}
    for cells in rows.values():
        assert abs(float(cells[5].rstrip("%"))) <= 2.0
        low, high = (float(v) for v in cells[7].split(".."))
        assert 0.0 <= low + 1e-9 and high <= 5.0 + 1e-9
        assert float(cells[8]) >= 0.0
    assert float(rows["hills-0"][10]) >= 1.0
