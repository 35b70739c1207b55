"""``bench sitl``: flying a mixed fleet on ArduPilot SITL needs each airframe's binary; without one it stops in one
line naming the option, before any SITL starts. (The flights themselves: tests/mission/fly/test_fly_wing.py.)"""

from __future__ import annotations

import pytest

from bench.registry import EXPERIMENTS
from mission.cli.main import main


@pytest.mark.parametrize("args, words", [
    (["--plane", "/nonexistent/arduplane"], ["--plane", "/nonexistent/arduplane is not an executable file"]),
    (["--plane", ""], ["--plane", "needed for Wing (a fixed_wing)"]),
])
def test_a_missing_sitl_binary_is_one_line_naming_its_option(args, words, capsys):
    """The mixed fleet's fixed wing needs ArduPlane: an empty or unusable ``--plane`` is refused (exit 2) in one
    line that names the option and the UAV or path, with no traceback."""
    assert "sitl" in EXPERIMENTS
    assert main(["bench", "sitl", "--copter", "/bin/true", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, (word, err)


@pytest.mark.parametrize("wind, words", [
    ("8", ["--wind", "expected SPEED,FROM"]),
    ("8,north", ["--wind", "expected SPEED,FROM"]),
    ("-1,250", ["--wind", "the speed is m/s >= 0"]),
    ("8,400", ["--wind", "the direction 0..360 degrees"]),
])
def test_a_bad_wind_is_one_line_naming_the_option(wind, words, capsys):
    """``bench sitl --wind SPEED,FROM`` refuses a value that is not a speed >= 0 and a direction in 0..360 (exit 2)
    in one line naming the option, before any SITL starts."""
    assert main(["bench", "sitl", "--copter", "/bin/true", "--plane", "/bin/true", f"--wind={wind}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, (word, err)


def test_the_wind_given_replaces_the_scenario_s_and_is_what_the_sitls_fly(tmp_path):
    """``--wind 8,250`` plans a copy of the scenario whose ``wind:`` is 8 m/s from 250 degrees (its own, and an
    older ``sim.wind``, replaced), and that wind is what every SITL gets:
    ``SIM_WIND_SPD`` 8, ``SIM_WIND_DIR`` 250 (the direction it blows from, as the scenario's), without gusts, the
    same from 5 m up; a scenario's wind in layers is refused, since a SITL flies one wind."""
    import yaml

    from bench.sitl import wind_params
    from bench.sitl_flights import DATA, _sitl_wind, parse_wind, scenario_in_wind
    from mission.errors import OptionError
    from mission.inputs.scenario_file import load_scenario

    source = tmp_path / "given" / "s.yaml"
    source.parent.mkdir()
    document = yaml.safe_load((DATA / "copter-wind-sitl.yaml").read_text())
    document["wind"] = {"speed": 3.0, "from": 10.0, "layers": [{"up_to": 10.0, "speed": 1.0, "from": 10.0}]}
    source.write_text(yaml.safe_dump(document))
    with pytest.raises(OptionError, match="layers"):
        _sitl_wind(load_scenario(source))
    copy = scenario_in_wind(source, parse_wind("8,250"), tmp_path)
    wind = _sitl_wind(load_scenario(copy))
    assert wind == (8.0, 250.0)
    params = wind_params(*wind)
    assert params["SIM_WIND_SPD"] == 8.0 and params["SIM_WIND_DIR"] == 250.0 and params["SIM_WIND_TURB"] == 0
    assert params["SIM_WIND_T"] == 0 and params["SIM_WIND_T_ALT"] == 5.0  # sqrt profile under 5 m only
    assert wind_params(8, 250, ground_layer=0)["SIM_WIND_T"] == 1  # the same at every height
