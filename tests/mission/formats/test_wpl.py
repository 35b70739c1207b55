"""The QGC WPL 110 reader (:func:`mission.formats.wpl.read_wpl`): it reads what pymavlink reads, and refuses a bad
field in one line naming the file, the file's line number and the column."""

from __future__ import annotations

from pathlib import Path

import pytest
from pymavlink import mavwp

from mission.cli.main import main
from mission.errors import ScenarioError
from mission.formats.wpl import read_wpl

CALIBRATION = Path(__file__).resolve().parents[2] / "data" / "calibration"
MEDIUM = CALIBRATION / "medium.waypoints"


def test_reads_what_pymavlink_reads():
    """Every row of a calibration file as pymavlink's MAVWPLoader reads it: command, frame, parameters, position
    and altitude; each row knows its line in the file."""
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(MEDIUM))
    rows = read_wpl(MEDIUM).rows
    assert len(rows) == count == 18
    for k, row in enumerate(rows):
        w = loader.wp(k)
        assert (row.command, row.frame, row.params, row.lat, row.lon, row.alt, row.autocontinue) == \
            (w.command, w.frame, (w.param1, w.param2, w.param3, w.param4), w.x, w.y, w.z, w.autocontinue)
        assert row.line == k + 2


def edited(tmp_path: Path, row: int, column: int, value: str) -> Path:
    """medium.waypoints with a comment line after the header (so row ``row`` is on line ``row + 3``) and field
    ``column`` (from 1) of row ``row`` (home is 0) replaced by ``value``."""
    lines = MEDIUM.read_text().splitlines()
    fields = lines[row + 1].split("\t")
    fields[column - 1] = value
    lines[row + 1] = "\t".join(fields)
    lines.insert(1, "# edited by hand")
    path = tmp_path / "edited.waypoints"
    path.write_text("\n".join(lines) + "\n")
    return path


#: (row, column from 1, the new value, what the one error line says after the file's name)
BAD_FIELDS = [
    (3, 10, "abc", "line 6: column 10 (longitude): expected a number, got 'abc'"),
    (3, 9, "nan", "line 6: column 9 (latitude): 'nan' is not finite"),
    (3, 9, "91", "line 6: column 9 (latitude): 91 out of range [-90, 90] degrees"),
    (3, 10, "-180.5", "line 6: column 10 (longitude): -180.5 out of range [-180, 180] degrees"),
    (3, 11, "inf", "line 6: column 11 (altitude): 'inf' is not finite"),
    (3, 11, "6000", "line 6: column 11 (altitude): 6000 m above home out of range [-5000, 5000] m"),
    (3, 11, "1e7", "line 6: column 11 (altitude): 1e+07 m out of range [-5000, 10000] m"),
    (0, 11, "20000", "line 3: column 11 (altitude): 20000 m out of range [-5000, 10000] m"),
    (2, 6, "1e9", "line 5: column 6 (param2), the speed: 1e+09 m/s out of range"),
    (2, 6, "0.01", "line 5: column 6 (param2), the speed: 0.01 m/s out of range"),
    (2, 6, "-7", "line 5: column 6 (param2), the speed: -7 m/s out of range"),
    (3, 5, "1e400", "line 6: column 5 (param1): '1e400' is not finite"),
    (3, 4, "16.5", "line 6: column 4 (command): expected a whole number, got '16.5'"),
    (3, 3, "300", "line 6: column 3 (frame): 300 out of range [0, 255]"),
    (3, 1, "-1", "line 6: column 1 (seq): -1 out of range [0, 65535]"),
    (3, 3, "1", "line 6: column 3 (frame): frame 1: expected a global frame, 0 (altitude above sea level), 3 (above "
                "home) or 10 (above the ground), or their _INT twins 5, 6 and 11"),
    (3, 3, "99", "line 6: column 3 (frame): frame 99: expected a global frame"),
    (3, 3, "2", "line 6: column 3 (frame): frame 2: expected a global frame"),
    (2, 3, "4", "line 5: column 3 (frame): frame 4: expected a global frame, 0 (altitude above sea level), 3 (above "
                "home) or 10 (above the ground), or their _INT twins 5, 6 and 11, or 2 (MAV_FRAME_MISSION)"),
    (3, 9, "-38.5", "line 6: columns 9-10 (latitude, longitude): 348.1 km from home (the first row), beyond 200 km"),
]


@pytest.mark.parametrize("row, column, value, words", BAD_FIELDS, ids=[f"{c[0]}-{c[1]}-{c[2]}" for c in BAD_FIELDS])
def test_a_bad_field_is_refused_naming_the_line_and_the_column(tmp_path, capsys, row, column, value, words):
    """A field that is not a number, not finite or out of range (latitude, longitude, an altitude beyond the
    scenario's altitude limit of home, a DO_CHANGE_SPEED above MAX_SPEED, a position beyond the local frame's
    200 km): simulate --waypoints exits 2 with one line ``FILE: line N: column C (field): ...``, N the file's own
    line (the comment line counted); read_wpl raises the same ScenarioError."""
    path = edited(tmp_path, row, column, value)
    assert main(["simulate", "--waypoints", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: {words}"), err
    with pytest.raises(ScenarioError) as error:
        read_wpl(path)
    assert str(error.value).startswith(f"{path}: {words}")


@pytest.mark.parametrize("text, words", [
    ("", "line 1: expected 'QGC WPL 110' (a QGC WPL 110 file), got ''"),
    ("QGC WPL 100\n", "line 1: expected 'QGC WPL 110' (a QGC WPL 110 file), got 'QGC WPL 100'"),
    ("QGC WPL 110\n# nothing\n", "line 3: no home row"),
    ("QGC WPL 110\n\n0\t1\t0\t16\t0\t0\t0\t0\t1\t2\n", "line 3: expected 12 fields"),
])
def test_a_file_that_is_not_a_mission_names_the_line(tmp_path, capsys, text, words):
    """No header, another version, no rows, a row of 10 fields: one line naming the file and the line."""
    path = tmp_path / "bad.waypoints"
    path.write_text(text)
    assert main(["simulate", "--waypoints", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: {words}"), err


def test_the_global_frames_and_the_mission_frame_of_a_command_are_read_as_mavlink_defines_them(tmp_path):
    """A waypoint in MAV_FRAME_GLOBAL_RELATIVE_ALT_INT (6) is at its altitude above home as in frame 3, one in
    MAV_FRAME_GLOBAL_INT (5) above sea level as in frame 0 (common.xml's MAV_FRAME); a DO_CHANGE_SPEED may be in
    MAV_FRAME_MISSION (2), the frame QGroundControl gives commands without a position."""
    relative = read_wpl(MEDIUM).items[2]
    assert read_wpl(edited(tmp_path, 3, 3, "6")).items[2].z == relative.z == 50.0
    home_alt = read_wpl(MEDIUM).home.alt
    assert read_wpl(edited(tmp_path, 3, 3, "5")).items[2].z == pytest.approx(50.0 - home_alt)
    assert read_wpl(edited(tmp_path, 2, 3, "2")).items[1].params == read_wpl(MEDIUM).items[1].params


def test_a_line_number_is_the_editors_whatever_a_comment_holds(tmp_path, capsys):
    """A comment holding a form feed, a vertical tab or a line separator (which ``str.splitlines`` would split
    at) is one line: a bad field further down is named on its own line; "\r\n" and "\r" end lines as pymavlink's
    universal newlines do."""
    for comment in ("# note\x0cmore", "#\x0b", "# \u2028 x"):
        lines = edited(tmp_path, 3, 10, "abc").read_text().splitlines()  # row 3 on line 6
        lines.insert(2, comment)  # row 3 now on line 7
        path = tmp_path / "comment.waypoints"
        path.write_text("\n".join(lines) + "\n")
        assert main(["simulate", "--waypoints", str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {path}: line 7: column 10 (longitude)"), (comment, err)
    for newline in ("\r\n", "\r"):
        path = tmp_path / "newlines.waypoints"
        path.write_bytes(MEDIUM.read_text().replace("\n", newline).encode())
        assert read_wpl(path).rows == read_wpl(MEDIUM).rows


def test_speeds_that_change_nothing_are_read(tmp_path):
    """DO_CHANGE_SPEED's 0, -1 (no change) and -2 (the default) are kept as they are."""
    for value in ("0", "-1", "-2"):
        items = read_wpl(edited(tmp_path, 2, 6, value)).items
        assert items[1].params[1] == float(value)
