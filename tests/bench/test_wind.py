"""``bench wind``: plans knowing the wind against plans for calm air, both flown in that wind (issue 30)."""

from __future__ import annotations

from conftest import SCENARIOS

from mission.cli.main import main


def _rows(out: str) -> dict[str, list[str]]:
    return {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in out.splitlines() if line.startswith("| ") and not line.startswith("| scenario")}


def test_the_plan_knowing_the_wind_flies_no_later_than_the_calm_plan_that_covers_its_fields_in_it(capsys):
    """mixed-fleet.yaml (a fixed wing, a VTOL, two quadcopters) in its drawn wind: the calm plan covers its fields
    and keeps its reserves there, so it is an alternative, and the plan knowing the wind flies no later (knowing /
    calm <= 1), predicted within 2 % of its flight; exit 0."""
    assert main(["bench", "wind", "--scenario", str(SCENARIOS / "mixed-fleet.yaml"), "--count", "0"]) == 0
    out = capsys.readouterr().out
    cells = _rows(out)["mixed-fleet.yaml"]
    assert float(cells[8].rstrip("%")) >= 99.0 and cells[9] == "yes"
    assert float(cells[10]) <= 1.0
    assert abs(float(cells[6].rstrip("%"))) <= 2.0
    assert "where the calm plan is an alternative (0 under-covered or below a reserve" in out


def test_a_calm_plan_whose_batteries_land_below_their_reserve_in_the_wind_is_no_alternative(capsys):
    """With batteries (``--endurance``), the first generated survey's calm plan flown in its 9.1 m/s wind lands
    sorties below their reserve: the row says so, and the plan knowing the wind, which keeps every reserve with
    more sorties, is not held against it although it lands later (exit 0, where a slower plan than a flyable calm
    one fails the bench)."""
    assert main(["bench", "wind", "--count", "1", "--endurance"]) == 0
    out = capsys.readouterr().out
    cells = _rows(out)["fields-0"]
    assert cells[9] == "NO" and cells[12] == "yes"
    assert float(cells[10]) > 1.0
    assert "no calm plan is an alternative (1 under-covered or below a reserve" in out
