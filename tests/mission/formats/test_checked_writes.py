"""Every write of an output folder is checked (issue 32): a write the storage refuses (a file-size limit, a full
disk) leaves the previous output as it was and ends in one line naming the file and the cause, exit 2; an
``OSError`` on a file that is neither the user's nor the output folder's is a bug (exit 1, traceback)."""

from __future__ import annotations

import errno
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import FARM, ROOT

import viz.pictures
from mission.cli.main import main
from mission.errors import MissionError
from mission.formats.output import staged_directory


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> bytes)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _plan(out: Path, *extra: str) -> list[str]:
    return ["plan", str(FARM), "--planner", "sdf", "--no-pictures", "--out", str(out), *extra]


def _limited(limit_bytes: int):
    """A child's set-up: files may grow to ``limit_bytes`` at most, and a write past it fails with EFBIG
    (SIGXFSZ ignored, as ``ulimit -f`` in a shell that ignores it)."""
    def setup() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return setup


def _run_limited(args: list[str], limit_bytes: int, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mission", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300, preexec_fn=_limited(limit_bytes),
                          env={**os.environ, "PYTHONPATH": str(ROOT), "PYTHONDONTWRITEBYTECODE": "1"})


@pytest.mark.parametrize("limit", [195 * 512, 2 * 294_000 // 3], ids=["ulimit-f-195", "two-thirds"])
def test_a_file_size_limit_is_one_line_naming_the_recording_and_keeps_the_previous_output(limit, tmp_path):
    """Under RLIMIT_FSIZE (``ulimit -f 195``, and at two thirds of the recording), re-planning into a folder
    exits 2 in bounded time with one line naming recording.rrd and 'File too large'; the previous files are as
    they were and no staged file is left (Rerun only logged its failed write and plan installed a cut file)."""
    out = tmp_path / "out"
    assert main(_plan(out)) == 0
    before = snapshot(out)
    assert len(before["recording.rrd"]) > limit
    result = _run_limited(_plan(out, "--seed", "1", "--planner", "appa"), limit, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        f"error: {out / 'recording.rrd'}: cannot be written (File too large)"]
    assert "wrote" not in result.stdout.split("recording")[-1]
    assert snapshot(out) == before
    assert not [p for p in out.iterdir() if p.name.endswith(".partial")]


def test_write_checked_refuses_a_short_write(tmp_path, monkeypatch):
    """A write that writes nothing (a device out of space that does not say so) or a file left shorter than
    its data is an OutputError naming the file, never a silent short file."""
    from mission.errors import OutputError
    from mission.formats.output import write_checked

    monkeypatch.setattr(os, "write", lambda fd, data: 0)
    with pytest.raises(OutputError, match=r"x\.bin: cannot be written \(No space left on device\)"):
        write_checked(tmp_path / "x.bin", b"data")


def _failing_writes(monkeypatch, name: str, code: int) -> None:
    """Every ``os.write`` into a file called ``name`` fails with ``code`` (a full disk: ENOSPC, a quota: EDQUOT,
    an I/O error: EIO), as a small tmpfs would."""
    real_write = os.write

    def write(fd, data):
        if os.path.basename(os.readlink(f"/proc/self/fd/{fd}")) == name:
            raise OSError(code, os.strerror(code))
        return real_write(fd, data)

    monkeypatch.setattr(os, "write", write)


@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="needs Linux /proc to see which file is written")
@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT, errno.EIO])
@pytest.mark.parametrize("name", ["recording.rrd", "overview.png", ".uav-mission-manifest.json"])
def test_a_full_disk_is_one_line_naming_the_file(name, code, tmp_path, monkeypatch, capsys):
    """A full disk (or quota, or I/O error) while the recording, a picture or the manifest is written: exit 2,
    one line naming that file in DIR and the cause; the previous output is as it was (Rerun's own RuntimeError
    was exit 1, and a write naming no file was 'error: No space left on device')."""
    out = tmp_path / "out"
    assert main(_plan(out)) == 0
    before = snapshot(out)
    capsys.readouterr()
    _failing_writes(monkeypatch, name, code)
    assert main(["plan", str(FARM), "--planner", "sdf", "--costs", "paper", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [f"error: {out / name}: cannot be written ({os.strerror(code)})"]
    assert snapshot(out) == before
    assert not [p for p in out.iterdir() if p.name.endswith(".partial")]


def test_a_write_naming_no_file_is_the_file_being_written(tmp_path, capsys, monkeypatch):
    """plan.json written by its own module: a full disk there (an OSError naming no file) is one line naming
    DIR/plan.json, not the bare 'No space left on device'."""
    import mission.formats.plan_file

    out = tmp_path / "out"

    def full_disk(path, document):
        Path(path).write_bytes(b"{")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(mission.formats.plan_file, "write_plan_json", full_disk)
    assert main(_plan(out, "--no-recording")) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"error: {out / 'plan.json'}: cannot be written (No space left on device)"]
    assert not out.exists()


def test_an_oserror_on_a_librarys_own_file_is_a_bug(tmp_path, capsys, monkeypatch):
    """An OSError on a file neither the user named nor of the output folder (a library's cache, the tool's own
    temporary file) is a bug: exit 1 with the traceback, never 'bad input'; nothing is written."""
    out = tmp_path / "out"

    def broken(*args, **kwargs):
        raise FileNotFoundError(errno.ENOENT, "No such file or directory", "/usr/share/fonts/cache/DejaVu.ttf")

    monkeypatch.setattr(viz.pictures, "write_pictures", broken)
    assert main(["plan", str(FARM), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "FileNotFoundError" in err and "internal error (FileNotFoundError)" in err
    assert not out.exists()


def test_an_oserror_on_the_users_file_is_bad_input(tmp_path, capsys, monkeypatch):
    """An OSError the readers left raw on a file the user named (here --out's) stays bad input: exit 2, one line
    naming it, no traceback."""
    out = tmp_path / "out"

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(out / "plan.json"))

    import mission.plan_folder

    monkeypatch.setattr(mission.plan_folder, "write_plan_folder", denied)
    assert main(_plan(out, "--no-recording")) == 2
    assert capsys.readouterr().err.splitlines() == [f"error: {out / 'plan.json'}: Permission denied"]


def test_staging_names_the_file_in_the_output_folder_not_the_stage(tmp_path):
    """An OSError naming a staged file is an OutputError (a MissionError) naming the file by its place in DIR;
    one naming another file passes through untouched (a bug for the boundary)."""
    from mission.errors import OutputError

    out = tmp_path / "out"
    with pytest.raises(OutputError) as caught, staged_directory(out) as stage:
        raise OSError(errno.EFBIG, os.strerror(errno.EFBIG), str(stage / "Quad.plan"))
    assert str(caught.value) == f"{out / 'Quad.plan'}: cannot be written (File too large)"
    assert isinstance(caught.value, MissionError)
    with pytest.raises(OSError) as other, staged_directory(out):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), "/var/cache/library/index")
    assert not isinstance(other.value, MissionError)
    assert not out.exists()


def _rrd(path: Path) -> bytes:
    import rerun as rr

    rec = rr.RecordingStream("uav-survey-test")
    rec.save(path)
    for i in range(500):
        rec.log("a", rr.Points3D([[i, 0, 0]]))
    rec.flush(timeout_sec=30)
    rec.disconnect()
    return path.read_bytes()


def test_a_cut_flight_recording_is_a_write_failure_naming_it(tmp_path):
    """flight.rrd is written by Rerun's file sink, which only logs a failed write: read back, a file cut short
    (no footer) is an OutputError naming it; a whole one is none."""
    from mission.errors import OutputError
    from viz.flight import recording_problem

    data = _rrd(tmp_path / "flight.rrd")
    assert recording_problem(tmp_path / "flight.rrd") is None
    (tmp_path / "flight.rrd").write_bytes(data[: 2 * len(data) // 3])
    problem = recording_problem(tmp_path / "flight.rrd")
    assert isinstance(problem, OutputError) and str(problem).startswith(f"{tmp_path / 'flight.rrd'}: was not written")


def test_closing_a_flight_recording_never_hangs(tmp_path, monkeypatch):
    """A flush that never returns (a sink stuck on a full disk) leaves FlightRecorder.close after its bound with
    the problem 'not written within', which check() raises as one line naming the file."""
    import threading

    import viz.flight
    from mission.errors import OutputError

    stuck = threading.Event()

    class StuckStream:
        def flush(self, timeout_sec=None):
            stuck.wait(30)

        def disconnect(self):
            pass

    monkeypatch.setattr(viz.flight, "CLOSE_TIMEOUT_S", 0.2)
    recorder = viz.flight.FlightRecorder.__new__(viz.flight.FlightRecorder)
    recorder.path, recorder.rec, recorder.problem = tmp_path / "flight.rrd", StuckStream(), None
    recorder.close()
    stuck.set()
    with pytest.raises(OutputError, match=r"flight\.rrd: not written within 0 s"):
        recorder.check()


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MiB tmpfs (only where this process may mount one: root on Linux), unmounted afterwards."""
    mount = tmp_path / "disk"
    mount.mkdir()
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True,
                              timeout=30)
    except (OSError, subprocess.SubprocessError):
        pytest.skip("cannot mount a tmpfs here")
    if done.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], capture_output=True, timeout=30)


@pytest.mark.parametrize("free_kib", [30, 130, 230])
def test_a_full_tmpfs_is_one_line_and_keeps_the_previous_output(free_kib, small_disk, capsys):
    """A real full disk: re-planning with 30, 130 or 230 KiB left on a small tmpfs exits 2 with one line naming
    a file of DIR and 'No space left on device' (Rerun's RuntimeError was exit 1; a write naming no file was
    'error: No space left on device'); the previous output is as it was, no staged file remains."""
    out = small_disk / "out"
    assert main(["plan", str(FARM), "--planner", "sdf", "--out", str(out)]) == 0
    before = snapshot(out)
    left = os.statvfs(small_disk)
    filler = left.f_bavail * left.f_frsize - free_kib * 1024
    assert filler > 0
    (small_disk / "filler").write_bytes(b"\x00" * filler)
    capsys.readouterr()
    assert main(["plan", str(FARM), "--planner", "sdf", "--costs", "paper", "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"error: {out}/") and line.endswith(": cannot be written (No space left on device)")
    assert ".partial" not in line
    assert snapshot(out) == before
    assert not [p for p in out.iterdir() if p.name.endswith(".partial")]
