"""Shared fixtures: tiny problems and scenario files."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import planner.stop
from planner import Problem
from planner.instances import InstanceSpec, random_instance

# the work stays in each test's process (two xdist workers already fill the cores, and the SITL flights need
# their share); the tests of the worker pool ask for it (MISSION_WORKERS=2)
os.environ.setdefault("MISSION_WORKERS", "1")

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
#: small scenarios for tests whose point is not the scenario (files, exports, the command line)
TEST_SCENARIOS = ROOT / "tests" / "data" / "scenarios"
FARM = TEST_SCENARIOS / "small-farm.yaml"


class StepClock:
    """A fake wall clock for :mod:`planner.stop` that advances ``step`` s each time it is read: a time limit is
    then a fixed number of readings, so a run under it does the same work on any machine and under any load."""

    def __init__(self, step: float):
        self.now, self.step = 0.0, step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


@pytest.fixture
def fake_clock(monkeypatch) -> StepClock:
    """Every planner's :class:`planner.stop.Deadline` reads a :class:`StepClock` of 1 ms a reading. (The outside
    solvers keep their own wall clocks: CBC and HiGHS in ``milp``, HiGHS in ``best``'s recombination, OR-Tools.)"""
    fake = StepClock(1e-3)
    monkeypatch.setattr(planner.stop, "clock", fake)
    return fake


def small_problem(seed: int, regions: int = 6, uavs: int = 2, unscannable: float = 0.0) -> Problem:
    """A random paper-style instance (Sect. 5.1) small enough for brute force."""
    spec = InstanceSpec(regions=regions, uavs=uavs, area_ratio=0.02, drag=0.7, unscannable=unscannable)
    return random_instance(spec, np.random.default_rng(seed)).problem()


@pytest.fixture(scope="session")
def example1() -> Problem:
    """The paper's Example 1 (Sect. 3.1), as shipped in scenarios/example1.yaml."""
    from mission.inputs.scenario_file import load_scenario

    return load_scenario(SCENARIOS / "example1.yaml").problem()


@pytest.fixture(scope="session")
def planned_example1(tmp_path_factory) -> Path:
    """``plan scenarios/example1.yaml`` run once with every output (plan.json, recording, pictures): its
    folder. Read it only; a test that changes the folder works on a ``shutil.copytree`` of it."""
    from mission.cli.main import main

    out = tmp_path_factory.mktemp("planned") / "example1"
    assert main(["plan", str(SCENARIOS / "example1.yaml"), "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="session")
def planned_example1_bare(tmp_path_factory) -> Path:
    """``plan scenarios/example1.yaml --no-recording --no-pictures`` run once: its folder (read it only)."""
    from mission.cli.main import main

    out = tmp_path_factory.mktemp("planned") / "example1-bare"
    assert main(["plan", str(SCENARIOS / "example1.yaml"), "--out", str(out), "--no-recording", "--no-pictures"]) == 0
    return out


def copy_plan(planned: Path, folder: Path) -> Path:
    """``folder`` (made) holding a copy of the files of the plan folder ``planned``, so that a flight of it writes
    its own flight.json and logs."""
    folder.mkdir(parents=True)
    for path in planned.iterdir():
        if path.is_file():
            (folder / path.name).write_bytes(path.read_bytes())
    return folder


def peers_args(**changes):
    """``bench peers``' parsed default options with ``changes`` set (an ``argparse.Namespace``)."""
    import argparse

    from bench import peers

    parser = argparse.ArgumentParser()
    peers.add_arguments(parser)
    args = parser.parse_args([])
    for key, value in changes.items():
        setattr(args, key, value)
    return args


def pytest_collection_modifyitems(config, items):
    """Order the run for ``--dist loadfile`` (each test file runs whole on one worker, so its module fixtures
    are built once) with ``--no-loadscope-reorder``: the file of the flights on ArduCopter SITL (the tests using
    the ``fleet`` fixture, the longest by far) first and those flights first in it, so that
    the other files fill the cores around them instead of the run ending on them; then the other files, the
    ones with more tests first (xdist's own order), so that the last ones to start are short."""
    def flight(item) -> bool:
        return "fleet" in getattr(item, "fixturenames", ())

    files: dict[str, list] = {}
    for item in items:
        files.setdefault(item.nodeid.split("::", 1)[0], []).append(item)
    for tests in files.values():
        tests.sort(key=lambda item: not flight(item))
    ordered = sorted(files.values(), key=lambda tests: (not flight(tests[0]), -len(tests)))
    items[:] = [item for tests in ordered for item in tests]
