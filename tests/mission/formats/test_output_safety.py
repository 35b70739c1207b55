"""Output folders: plan, export and simulate write only their own files, atomically, and never touch
anything else; names from a scenario never leave out/; a failure or Ctrl-C halfway leaves the old files."""

from __future__ import annotations

import json
import os
import shutil
import warnings
from pathlib import Path

import pytest
import yaml
from conftest import FARM, SCENARIOS, TEST_SCENARIOS

import viz.recording
from mission.cli.main import main
from mission.errors import MissionError
from mission.formats.output import MANIFEST_NAME, read_manifest, staged_directory
from mission.model.limits import safe_component

DATA = TEST_SCENARIOS


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> bytes)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def user_files(folder: Path) -> dict[str, bytes]:
    """Put a user's files into ``folder`` and return their snapshot."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "thesis.docx").write_bytes(b"PK\x03\x04 thesis")
    (folder / "photos").mkdir(exist_ok=True)
    (folder / "photos" / "img1.jpg").write_bytes(b"\xff\xd8 photo")
    (folder / "notes.txt").write_text("field notes\n")
    (folder / "Other.waypoints").write_text("QGC WPL 110\n")  # looks like ours, but the tool did not write it
    return snapshot(folder)


def plan(out: Path, scenario: Path = FARM, *extra: str) -> int:
    return main(["plan", "--no-pictures", str(scenario), "--planner", "sdf", "--no-recording", "--out", str(out),
                 *extra])


def test_user_files_survive_plan_export_and_simulate(tmp_path):
    """A user's files in DIR stay byte for byte through plan, re-plan, export and simulate."""
    out = tmp_path / "out"
    mine = user_files(out)
    assert plan(out) == 0
    assert plan(out, FARM, "--costs", "paper") == 0
    assert main(["export", str(out), "--firmware", "ardupilot"]) == 0
    assert main(["simulate", str(out)]) == 0
    after = snapshot(out)
    assert {k: after[k] for k in mine} == mine
    written = set(read_manifest(out))
    assert "plan.json" in written and "Quad.waypoints" in written and "Other.waypoints" not in written
    assert set(after) == {*mine, *written, MANIFEST_NAME}


def test_output_into_the_scenarios_own_folder_keeps_the_scenario(tmp_path):
    """plan data/in.yaml --out data keeps in.yaml, its GeoJSON and the notes beside it."""
    data = tmp_path / "data"
    data.mkdir()
    for name in ("small-farm-gis.yaml", "small-farm.geojson"):
        shutil.copy(DATA / name, data / name)
    (data / "notes.txt").write_text("keep")
    before = snapshot(data)
    assert plan(data, data / "small-farm-gis.yaml") == 0
    after = snapshot(data)
    assert {k: after[k] for k in before} == before
    assert "plan.json" in after and "mission.geojson" in after


def test_an_output_file_may_not_replace_an_input(tmp_path, capsys):
    """A scenario whose regions_geojson is DIR/mission.geojson is refused rather than overwritten."""
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(DATA / "small-farm.geojson", data / "mission.geojson")
    text = (DATA / "small-farm-gis.yaml").read_text().replace("small-farm.geojson", "mission.geojson")
    (data / "s.yaml").write_text(text)
    before = snapshot(data)
    assert plan(data, data / "s.yaml") == 2
    err = capsys.readouterr().err
    assert "mission.geojson" in err and "input" in err and len(err.strip().splitlines()) == 1
    assert snapshot(data) == before


@pytest.mark.parametrize("name", ["../../../X", "/tmp/uav-survey-absolute-name", "..", "a/b\\c", "." * 5])
def test_scenario_names_stay_inside_out(name, tmp_path, monkeypatch):
    """The default folder out/<name> is one safe component of name: nothing is written outside out/."""
    work = tmp_path / "deep" / "work"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    scenario = work / "s.yaml"
    document = yaml.safe_load((SCENARIOS / "example1.yaml").read_text())
    scenario.write_text(yaml.safe_dump({**document, "name": name}))
    assert main(["plan", "--no-pictures", str(scenario), "--planner", "sdf", "--no-recording"]) == 0
    assert sorted(p.name for p in work.iterdir()) == ["out", "s.yaml"]
    (folder,) = (work / "out").iterdir()
    assert folder.name == safe_component(name) and not folder.name.startswith(".")
    assert (folder / "plan.json").exists()
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file() and work not in p.parents) == []
    assert not Path("/tmp/uav-survey-absolute-name").exists()


def test_safe_component_is_one_bounded_name():
    """safe_component gives one name without separators, leading dots or control characters, at most 64 long."""
    for name in ["../../../X", "/etc/passwd", "a\x00b", "..", "", "x" * 500, "Weinberg-Süd"]:
        component = safe_component(name)
        assert component and "/" not in component and "\x00" not in component and not component.startswith(".")
        assert len(component) <= 64 and Path(component).name == component
    assert safe_component("Weinberg-Süd") == "Weinberg-Süd"


def _two_uav_scenario(path: Path, b_flies: bool) -> Path:
    speeds = {"A": 5, "B": 5} if b_flies else {"A": 5}
    path.write_text(yaml.safe_dump({
        "name": "two", "origin": {"lat": 46.0, "lon": 6.0, "alt": 400.0},
        "uavs": [{"id": "A", "max_speed": 10, "altitude": 50, "scan_width": 20},
                 {"id": "B", "max_speed": 10, "altitude": 50, "scan_width": 20}],
        "regions": [{"id": "R1", "center": [200, 0], "area": 2e4, "scan_speed": speeds},
                    {"id": "R2", "center": [-200, 0], "area": 2e4, "scan_speed": speeds}]}))
    return path


def test_replan_removes_only_stale_files_the_tool_wrote(tmp_path):
    """When UAV B no longer flies, re-planning removes B.waypoints and B.plan (listed in the manifest) but
    not the user's C.waypoints or notes."""
    out = tmp_path / "out"
    assert plan(out, _two_uav_scenario(tmp_path / "s.yaml", b_flies=True), "--planner", "exact") == 0
    assert (out / "B.waypoints").exists()
    (out / "C.waypoints").write_text("user's own mission\n")
    (out / "notes.txt").write_text("keep")
    assert plan(out, _two_uav_scenario(tmp_path / "s.yaml", b_flies=False)) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([MANIFEST_NAME, "A.plan", "A.waypoints", "C.waypoints", "mission.geojson", "notes.txt",
                            "plan.json"])
    assert (out / "C.waypoints").read_text() == "user's own mission\n"


def test_a_tampered_manifest_removes_nothing_outside_the_folder(tmp_path):
    """Manifest entries that are not plain file names (../x, /abs) are ignored, so nothing outside DIR goes."""
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (out / MANIFEST_NAME).write_text(json.dumps({"tool": "uav-survey",
                                                "files": ["../victim.txt", str(victim), "..", "."]}))
    with staged_directory(out) as stage:
        (stage / "plan.json").write_text("{}")
    assert victim.read_text() == "keep"
    assert read_manifest(out) == ["plan.json"]


@pytest.mark.parametrize("error", [RuntimeError("disk full"), KeyboardInterrupt()])
def test_a_failure_halfway_leaves_the_previous_files(error, tmp_path, monkeypatch, capsys):
    """An exception (or Ctrl-C) while the recording is written: every earlier file is as it was, no staged
    file remains; Ctrl-C exits 130 with one line, the unexpected exception is a bug (exit 1, traceback)."""
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(FARM), "--planner", "sdf", "--out", str(out)]) == 0
    user_files(out)
    before = snapshot(out)

    def broken_recording(path, *args, **kwargs):
        Path(path).write_bytes(b"half a recording")
        raise error

    monkeypatch.setattr(viz.recording, "write_recording", broken_recording)
    capsys.readouterr()
    if isinstance(error, KeyboardInterrupt):
        assert main(["plan", "--no-pictures", str(FARM), "--planner", "appa", "--out", str(out)]) == 130
        assert capsys.readouterr().err == "interrupted\n"
    else:
        assert main(["plan", "--no-pictures", str(FARM), "--planner", "appa", "--out", str(out)]) == 1
        err = capsys.readouterr().err
        assert "Traceback" in err and "RuntimeError: disk full" in err and "internal error" in err
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_read_only_output_folder_is_one_line_and_moves_nothing(tmp_path, monkeypatch, capsys):
    """DIR that cannot be written into: exit 2, one line naming DIR, its files stay where they are.

    The folder is made read-only, and (since root ignores permissions) creating anything inside it is also
    made to fail as a read-only file system would."""
    out = tmp_path / "out"
    assert plan(out) == 0
    before = snapshot(out)
    real_mkdir = os.mkdir

    def read_only_mkdir(path, *args, **kwargs):
        if Path(path).parent == out:
            raise PermissionError(13, "Permission denied", str(path))
        return real_mkdir(path, *args, **kwargs)

    out.chmod(0o555)
    monkeypatch.setattr(os, "mkdir", read_only_mkdir)
    try:
        assert plan(out) == 2
    finally:
        out.chmod(0o755)
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and str(out) in err and "Permission denied" in err
    assert snapshot(out) == before
    assert not [p for p in out.iterdir() if p.name.endswith(".partial")]


def test_a_folder_where_an_output_file_goes_is_refused(tmp_path, capsys):
    """DIR/plan.json being a folder: refused in one line before any file is replaced."""
    out = tmp_path / "out"
    (out / "plan.json").mkdir(parents=True)
    (out / "plan.json" / "keep").write_text("x")
    assert plan(out) == 2
    assert "plan.json: is a folder" in capsys.readouterr().err
    assert (out / "plan.json" / "keep").read_text() == "x"
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]


def test_fly_refuses_to_log_over_a_users_file(tmp_path, capsys):
    """fly writes flight.rrd and <uav>.tlog into DIR as telemetry arrives: a user's file of that name (not in
    the manifest) is refused in one line, exit 2, before any vehicle is contacted, and stays as it was."""
    out = tmp_path / "out"
    assert plan(out) == 0
    (out / "Quad.tlog").write_bytes(b"someone else's flight log")
    capsys.readouterr()
    assert main(["fly", str(out), "--vehicle", "Quad=tcp:127.0.0.1:9", "--yes"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Quad.tlog" in err and "not written by this tool" in err
    assert (out / "Quad.tlog").read_bytes() == b"someone else's flight log"
    assert not (out / "flight.json").exists() and not (out / "flight.rrd").exists()


def test_files_written_in_place_join_the_manifest(tmp_path):
    """Files a run records live (created and listed before they are written, as fly's logs) and adopts are
    listed in the manifest, so a later refuse_foreign accepts them as the tool's own; a file the tool did not
    write, and names that are not plain file names, are not adopted."""
    from mission.formats.output import record_live, refuse_foreign

    out = tmp_path / "out"
    out.mkdir()
    (out / "A.tlog").write_bytes(b"log")
    with pytest.raises(MissionError, match="not written by this tool"):
        refuse_foreign(out, ["A.tlog"])
    record_live(out, ["B.tlog"])
    (out / "B.tlog").write_bytes(b"log")
    with staged_directory(out, adopted=["A.tlog", "B.tlog", "../x", "missing.rrd"]) as stage:
        (stage / "flight.json").write_text("{}")
    assert read_manifest(out) == ["B.tlog", "flight.json"]
    refuse_foreign(out, ["B.tlog", "flight.json", "flight.rrd"])
    with pytest.raises(MissionError, match="not written by this tool"):
        refuse_foreign(out, ["A.tlog"])


def test_a_run_never_removes_its_own_input_as_stale(tmp_path):
    """A scenario the tool once wrote into DIR (refly.yaml, listed in the manifest) and now plans into DIR is
    an input: the re-plan does not remove it as a stale file of the earlier run."""
    out = tmp_path / "refly"
    with staged_directory(out) as stage:
        shutil.copy(FARM, stage / "refly.yaml")
    assert read_manifest(out) == ["refly.yaml"]
    assert plan(out, out / "refly.yaml") == 0
    assert (out / "refly.yaml").read_bytes() == FARM.read_bytes()
    assert "refly.yaml" in read_manifest(out)


def test_a_scenario_named_as_the_manifest_is_refused_and_kept(tmp_path, capsys):
    """A scenario called .uav-mission-manifest.json in the --out folder: refused in one line naming it, exit 2,
    and kept byte for byte (plan destroyed it, exit 0)."""
    out = tmp_path / "out"
    out.mkdir()
    shutil.copy(FARM, out / MANIFEST_NAME)
    before = snapshot(out)
    assert plan(out, out / MANIFEST_NAME) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and MANIFEST_NAME in err
    assert snapshot(out) == before


def test_a_manifest_that_is_not_the_tools_is_refused(tmp_path, capsys):
    """A file of the manifest's name that the tool did not write (a user's JSON, a YAML) is never replaced:
    exit 2, one line naming it; nor may the output folder itself take the manifest's name."""
    out = tmp_path / "out"
    out.mkdir()
    (out / MANIFEST_NAME).write_text('{"mine": true}\n')
    assert plan(out) == 2
    assert f"{out / MANIFEST_NAME}: exists and is not this tool's manifest" in capsys.readouterr().err
    assert (out / MANIFEST_NAME).read_text() == '{"mine": true}\n'
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST_NAME]
    assert plan(tmp_path / MANIFEST_NAME) == 2
    assert "may not have the name of the tool's own files" in capsys.readouterr().err
    assert not (tmp_path / MANIFEST_NAME).exists()


@pytest.mark.parametrize("name", ["overview.png", "Quad.waypoints", "plan.json"])
def test_a_users_file_of_one_of_the_tools_names_is_refused(name, tmp_path, capsys):
    """The user's own overview.png, Quad.waypoints or plan.json in --out (the tool never wrote it): exit 2,
    one line naming it, and it stays as it was, with nothing else written (plan overwrote it)."""
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_bytes(b"the user's own file")
    assert main(["plan", str(FARM), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [f"error: {out / name}: exists and was not written by this tool (or was changed "
                                "since); move it or use another folder"]
    assert sorted(p.name for p in out.iterdir()) == [name]
    assert (out / name).read_bytes() == b"the user's own file"


def test_a_file_changed_since_the_tool_wrote_it_is_neither_replaced_nor_removed(tmp_path, capsys):
    """Quad.waypoints edited by hand after plan wrote it: a re-plan that would rewrite it is refused (exit 2,
    naming it); one where it is stale (Quad no longer flies) leaves it in place with a warning naming it."""
    out = tmp_path / "out"
    _two_uav_scenario(tmp_path / "s.yaml", b_flies=True)
    assert main(["plan", "--no-pictures", str(tmp_path / "s.yaml"), "--planner", "exact", "--no-recording",
                 "--out", str(out)]) == 0
    (out / "B.waypoints").write_text("QGC WPL 110\nmy edits\n")
    capsys.readouterr()
    assert main(["plan", "--no-pictures", str(tmp_path / "s.yaml"), "--planner", "exact", "--no-recording",
                 "--out", str(out)]) == 2
    assert f"{out / 'B.waypoints'}: exists and was not written by this tool" in capsys.readouterr().err
    assert (out / "B.waypoints").read_text() == "QGC WPL 110\nmy edits\n"
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert plan(out, _two_uav_scenario(tmp_path / "s.yaml", b_flies=False)) == 0
    assert (f"warning: {out / 'B.waypoints'}: no longer written, but left in place: it is not as this tool wrote "
            "it") in capsys.readouterr().err
    assert (out / "B.waypoints").read_text() == "QGC WPL 110\nmy edits\n"
    assert not (out / "B.plan").exists()
    assert "B.waypoints" not in read_manifest(out)


def test_a_hand_edited_manifest_deletes_nothing_the_tool_did_not_write(tmp_path, capsys):
    """notes.txt added by hand to the manifest's list (without an identity, or old.txt with a made-up one) is
    not removed by a re-plan (old.txt is reported left in place)."""
    out = tmp_path / "out"
    assert plan(out) == 0
    (out / "notes.txt").write_text("field notes\n")
    (out / "old.txt").write_text("old notes\n")
    document = json.loads((out / MANIFEST_NAME).read_text())
    document["files"] += ["notes.txt", "old.txt"]
    document["written"]["old.txt"] = {"size": 10, "mtime_ns": 0, "ino": 1, "dev": 1, "sha256": "0" * 64}
    (out / MANIFEST_NAME).write_text(json.dumps(document))
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert plan(out) == 0
    assert f"{out / 'old.txt'}: no longer written, but left in place" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "field notes\n"
    assert (out / "old.txt").read_text() == "old notes\n"
    assert "notes.txt" not in read_manifest(out)


def test_a_copied_output_folder_is_still_the_tools(tmp_path):
    """A folder copied elsewhere (new inodes, same contents) can be re-planned: the manifest matches files by
    their contents, not only where they are stored."""
    out = tmp_path / "out"
    assert plan(out) == 0
    shutil.copytree(out, tmp_path / "copy")
    assert plan(tmp_path / "copy", FARM, "--costs", "paper") == 0
    assert main(["simulate", str(tmp_path / "copy")]) == 0


def test_a_manifest_without_identities_neither_replaces_nor_removes_a_file(tmp_path, capsys):
    """A manifest listing names without their identities (an earlier version's, or one whose ``written`` was
    edited away) cannot tell a user's file from the tool's: a re-plan is refused in one line naming the first file
    it would replace (once it overwrote a user's own ``.waypoints`` without a word), and nothing in the folder
    changes; with the folder emptied of them the plan is written again."""
    out = tmp_path / "out"
    assert plan(out) == 0
    names = read_manifest(out)
    (out / MANIFEST_NAME).write_text(json.dumps({"tool": "uav-survey", "files": names}))
    mine = next(out / n for n in names if n.endswith(".waypoints"))
    mine.write_text("QGC WPL 110\nmy own mission\n")
    before = snapshot(out)
    capsys.readouterr()
    assert plan(out, FARM, "--costs", "paper") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists and was not written by this tool" in err[0], err
    assert snapshot(out) == before
    for name in names:
        (out / name).unlink()
    assert plan(out, FARM, "--costs", "paper") == 0
    assert "plan.json" in read_manifest(out)
