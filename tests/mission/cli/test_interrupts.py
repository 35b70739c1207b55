"""Through a real process: a FIFO is never opened, Ctrl-C and SIGTERM end in one line (exit 130 / 143) with
no traceback and no staged files; random corruptions of a shipped scenario end in exit 0 or 2."""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from datetime import timedelta
from pathlib import Path

import pytest
from conftest import FARM, ROOT, SCENARIOS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mission.cli.main import main


def _run(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mission", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_a_fifo_scenario_is_refused_without_blocking(tmp_path):
    """A FIFO as the scenario: exit 2 naming it, at once (nothing ever writes to it, so opening would hang)."""
    os.mkfifo(tmp_path / "s.yaml")
    result = _run("plan", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o"), cwd=tmp_path, timeout=60)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"error: {tmp_path / 's.yaml'}: not a regular file (a device, "
                                                  f"FIFO or socket is not read)"]
    assert not (tmp_path / "o").exists()


def _handles_sigterm(pid: int) -> bool:
    """Whether the process has installed its SIGTERM handler (Linux: bit 15 of SigCgt), i.e. main() runs."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    return False


@pytest.fixture(scope="module")
def long_scenario(tmp_path_factory) -> Path:
    """A generated 40-region, 5-UAV scenario that `best` keeps improving for its whole time limit."""
    folder = tmp_path_factory.mktemp("long")
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(["generate", "--regions", "40", "--uavs", "5", "--seed", "3"]) == 0
    (folder / "g.yaml").write_text(text.getvalue())
    return folder / "g.yaml"


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc to see the handler")
def test_ctrl_c_while_planning_ends_in_one_line(long_scenario, tmp_path):
    """SIGINT (Ctrl-C) during `plan --planner best --time-limit 30`: exit 130 soon after, stderr is the one line
    'interrupted', no traceback, nothing written and no temp files in the parent. (SIGTERM, the same path with
    its own exception, is sent to the MILP and its solver in tests/planner/test_milp.py.)"""
    sig, code, line = signal.SIGINT, 130, "interrupted"
    out = tmp_path / "parent" / "o"
    process = subprocess.Popen([sys.executable, "-m", "mission", "plan", str(long_scenario), "--planner", "best",
                                "--time-limit", "30", "--out", str(out)], cwd=tmp_path, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        deadline = time.monotonic() + 60
        while not _handles_sigterm(process.pid):
            assert process.poll() is None and time.monotonic() < deadline, "the planner never started"
            time.sleep(0.05)
        time.sleep(0.5)
        sent = time.monotonic()
        process.send_signal(sig)
        stdout, stderr = process.communicate(timeout=25)
    finally:
        process.kill()
    assert process.returncode == code, stderr
    assert time.monotonic() - sent < 25
    assert stderr == f"{line}\n"
    assert not out.exists() and not (tmp_path / "parent").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def _children(pid: int) -> list[int]:
    """The child processes of ``pid`` (Linux)."""
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


@pytest.mark.skipif(not Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children").exists(),
                    reason="needs Linux /proc to see the worker processes")
def test_ctrl_c_while_the_worker_pool_times_the_plan_ends_in_one_line_and_no_worker_is_left(tmp_path):
    """SIGINT while the forked workers compute the exact patterns of a 60-field plan: exit 130 soon after, the one
    line 'interrupted', no traceback, nothing written, and every worker gone (they ignore the interrupt and end
    with the pool)."""
    scenario = tmp_path / "fields.yaml"
    assert main(["generate", "--regions", "60", "--uavs", "3", "--shapes", "--seed", "5", "--out",
                 str(scenario)]) == 0
    out = tmp_path / "o"
    process = subprocess.Popen([sys.executable, "-m", "mission", "plan", str(scenario), "--time-limit", "6",
                                "--out", str(out), "--no-recording", "--no-pictures"], cwd=tmp_path,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONPATH": str(ROOT), "MISSION_WORKERS": "2"})
    try:
        deadline = time.monotonic() + 90
        while not (workers := _children(process.pid)):
            assert process.poll() is None and time.monotonic() < deadline, "no worker pool ever started"
            time.sleep(0.02)
        process.send_signal(signal.SIGINT)
        sent = time.monotonic()
        stdout, stderr = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 130, stderr
    assert time.monotonic() - sent < 10
    assert stderr == "interrupted\n"
    assert not out.exists()
    time.sleep(0.5)
    assert not [w for w in workers if Path(f"/proc/{w}").exists()]


SHIPPED = sorted(SCENARIOS.glob("*.yaml"))


@settings(max_examples=30, deadline=timedelta(seconds=30), derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(which=st.sampled_from(SHIPPED), edits=st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255),
                                                                 st.sampled_from(["set", "insert", "delete"])),
                                                       min_size=1, max_size=8))
def test_corrupted_scenarios_end_in_a_plan_or_one_line(which, edits, tmp_path_factory):
    """Random byte-level corruptions of a shipped scenario: exit 0 or 2 (never an exception), within the
    example deadline, and nothing is written outside the output folder."""
    work = tmp_path_factory.mktemp("corrupt")
    data = bytearray(which.read_bytes())
    for where, byte, kind in edits:
        k = min(int(where * len(data)), len(data) - 1)
        if kind == "set":
            data[k] = byte
        elif kind == "insert":
            data.insert(k, byte)
        else:
            del data[k]
    scenario = work / which.name
    scenario.write_bytes(bytes(data))
    for extra in which.parent.glob("*.geojson"):
        (work / extra.name).write_bytes(extra.read_bytes())
    before = {p: p.read_bytes() for p in work.iterdir()}
    code = main(["plan", "--no-pictures", str(scenario), "--planner", "sdf", "--no-recording", "--out",
                 str(work / "o")])
    assert code in (0, 2)
    assert {p: p.read_bytes() for p in work.iterdir() if p.name != "o"} == before
    assert sorted(p.name for p in work.iterdir()) == sorted([*(p.name for p in before), *(["o"] if code == 0 else [])])


def test_an_interrupted_fly_can_be_flown_again_in_the_same_folder(tmp_path, monkeypatch, capsys):
    """Ctrl-C during `fly DIR` after flight.rrd and Quad.tlog were begun: exit 130, both are already in the
    manifest (recorded before they were written into), so the next `fly DIR` is not refused as 'exists and was
    not written by this tool'; a user's file of such a name is still refused."""
    import mission.fly.executor
    from mission.formats.output import read_manifest

    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(FARM), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 0
    flights = []

    def interrupted_flight(scenario, document, missions, endpoints, options, *, recorder=None, tlog_dir=None,
                           **kwargs):
        flights.append(sorted(endpoints))
        with open(tlog_dir / "Quad.tlog", "wb") as tlog:  # as pymavlink opens it, in place
            tlog.write(b"\x00" * 100)
        recorder.position("Quad", 1.0, [0.0, 0.0, 10.0], 5.0, "scanning", "AUTO")
        recorder.flush()
        raise KeyboardInterrupt

    monkeypatch.setattr(mission.fly.executor, "fly", interrupted_flight)
    fly = ["fly", str(out), "--vehicle", "Quad=tcp:127.0.0.1:9", "--yes"]
    capsys.readouterr()
    assert main(fly) == 130
    assert capsys.readouterr().err == "interrupted\n"
    assert {"flight.rrd", "Quad.tlog"} <= set(read_manifest(out))
    assert main(fly) == 130, capsys.readouterr().err
    assert flights == [["Quad"], ["Quad"]]
    (tmp_path / "mine.tlog").write_bytes(b"the user's own log")
    os.replace(tmp_path / "mine.tlog", out / "Quad.tlog")  # another file now, no longer the one the tool began
    assert main(fly) == 2
    assert "Quad.tlog: exists and was not written by this tool" in capsys.readouterr().err
    assert (out / "Quad.tlog").read_bytes() == b"the user's own log"


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the swallowed one, as CPython's
@pytest.mark.parametrize("signum, status, line", [(signal.SIGINT, 130, "interrupted"),
                                                  (signal.SIGTERM, 143, "terminated")])
def test_an_interrupt_raised_where_python_swallows_it_still_ends_the_run(monkeypatch, capsys, signum, status, line):
    """Ctrl-C (or SIGTERM) arriving while Python runs a weakref's or finalizer's callback raises there, where
    CPython prints "Exception ignored" and goes on: the run then finished with exit 0 and its output replaced
    (seen with `plan` at 2.85 s). Here the verb swallows the exception as such a callback does: ``main`` still
    ends as interrupted, with its exit status and one line."""
    import weakref

    import mission.cli.main as cli

    class Held:
        pass

    def verb(argv):
        held = Held()
        weakref.finalize(held, lambda: signal.raise_signal(signum))
        del held  # the finalizer runs now: its exception is printed as ignored, and the verb goes on
        return 0

    monkeypatch.setattr(cli, "_main", verb)
    assert main(["plan", "x.yaml"]) == status
    assert capsys.readouterr().err.strip().splitlines()[-1] == line
