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
