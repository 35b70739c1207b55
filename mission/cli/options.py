"""What the verbs share: argument types, the signals held back during imports, and checks and helpers."""

from __future__ import annotations

import argparse
import contextlib
import math
import signal
import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING

from mission.errors import OptionError, PlanFileError, PlannerLimitError, param_option

if TYPE_CHECKING:
    from mission.formats.plan_file import PlanFile
    from mission.model.scenario import Scenario

#: exit status of ``plan --strict`` / ``simulate --strict`` when a region is under-covered in simulation
EXIT_UNDER_COVERED = 3


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt so every ``finally`` and staged folder cleans up."""


def literal(text: str) -> str:
    """``text`` for argparse's help, which %-formats it: a ``%`` stays a ``%``."""
    return text.replace("%", "%%")


def key_value(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def non_negative(text: str) -> float:
    value = finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def time_limit(text: str) -> float:
    """``--time-limit``: seconds >= 0, or ``none`` (``math.inf``): no clock even where ``plan`` would set one."""
    if text.strip().lower() == "none":
        return math.inf
    return non_negative(text)


def positive(text: str) -> float:
    value = finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def seed(text: str) -> int:
    """A random seed: a whole number in ``[0, MAX_SEED]`` (:func:`mission.model.limits.random_seed`)."""
    from mission.model.limits import MAX_SEED, random_seed

    try:
        return random_seed(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0 to {MAX_SEED}, got {text!r}") from None


def sweep_angle(text: str) -> float:
    """Degrees counter-clockwise from east, within the bounds of a scenario's ``sweep_angle``."""
    from mission.model.limits import MAX_SWEEP_ANGLE

    value = finite(text)
    if not -MAX_SWEEP_ANGLE <= value <= MAX_SWEEP_ANGLE:
        raise argparse.ArgumentTypeError(f"must lie in [{-MAX_SWEEP_ANGLE:g}, {MAX_SWEEP_ANGLE:g}] degrees, got {text}")
    return value


def wind_option(text: str) -> tuple[float, float]:
    """``--wind SPEED,FROM``: m/s and the degrees it blows from, clockwise from north (``0,0``: calm air); an
    :class:`OptionError` of one line for anything else."""
    from mission.model.limits import MAX_SPEED

    parts = text.split(",")
    if len(parts) != 2:
        raise OptionError("--wind", f"expected SPEED,FROM (m/s, degrees it blows from, e.g. 8,250), got "
                                    f"{text[:60]!r}")
    try:
        speed, source = (float(part) for part in parts)
    except ValueError:
        raise OptionError("--wind", f"expected two numbers SPEED,FROM (e.g. 8,250), got {text[:60]!r}") from None
    if not (math.isfinite(speed) and 0 <= speed <= MAX_SPEED):
        raise OptionError("--wind", f"the speed must lie in [0, {MAX_SPEED:g}] m/s, got {parts[0].strip()[:20]}")
    if not (math.isfinite(source) and 0 <= source <= 360):
        raise OptionError("--wind", f"the direction it blows from must lie in [0, 360] degrees clockwise from "
                                    f"north, got {parts[1].strip()[:20]}")
    return speed, source % 360.0


def folder(text: str) -> Path:
    """An output folder: a non-empty path (``''`` would be the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty folder name (give . for the current folder)")
    return Path(text)


def port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must lie in [1, 65535], got {value}")
    return value


def add_pictures_option(p) -> None:
    p.add_argument("--no-pictures", dest="pictures", action="store_false",
                   help="do not write DIR/overview.png, overview.svg (the map of who flies what) and timeline.png "
                        "(the Gantt chart of when)")


@contextlib.contextmanager
def uninterrupted():
    """Hold Ctrl-C and SIGTERM back while the block runs (a verb's imports): they take effect right after it.

    A Ctrl-C landing inside the import of a C extension (scipy's, seen here) made CPython end the process by
    SIGINT at exit (status -2, not 130) although :func:`mission.cli.main.main` had caught it; held back, the
    interrupt comes after the imports and ends in exit 130 and its one line. (Blocking the signal would not do:
    numpy's threads would take it.)
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    previous = {signum: signal.signal(signum, lambda signum, frame: held.append(signum))
                for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if signal.SIGINT in held:
        raise KeyboardInterrupt
    if held:
        raise Terminated


def check_planner(name: str, params: dict, scenario: Scenario | None = None, *, seed: int | None = None,
                  time_limit: float | None = None, costs: str | None = None) -> None:
    """Refuse, before any work, a ``--param`` the planner ``name`` does not take or out of its range, and a
    ``--seed`` or ``--time-limit`` (``seed``, ``time_limit``: None when not given) that would change nothing
    (:func:`planner.registry.unused_inputs`) (:class:`OptionError`); a scenario larger than it solves
    (:class:`PlannerLimitError`)."""
    from planner.errors import ParamError, PlannerLimit
    from planner.registry import check_input, unused_inputs

    try:
        check_input(name, params=params)
    except ParamError as exc:
        raise param_option(exc) from None
    unused = unused_inputs(name, params)
    if seed is not None and "seed" in unused:
        which = f"--planner {name}" + (" with warm_start=none" if name == "milp" else "")
        raise OptionError("--seed", f"{which} draws no random number: every seed gives the same plan")
    # flight-time costs time their plan-and-correct rounds against the limit, whatever the planner
    if time_limit is not None and "time_limit" in unused and costs == "paper":
        raise OptionError("--time-limit", f"--planner {name} keeps no clock (it plans in milliseconds), and with "
                                          "--costs paper nothing else is timed")
    if scenario is not None:
        try:
            check_input(name, num_regions=len(scenario.regions))
        except PlannerLimit as exc:
            raise PlannerLimitError(str(scenario.source or scenario.name), "regions",
                                    f"{exc}: choose another --planner (best, or milp for a proof)") from None


def add_terrain_frame_option(p) -> None:
    p.add_argument("--terrain-frame", action="store_true",
                   help="over the scenario's terrain, write the .waypoints and .plan altitudes in ArduPilot's "
                        "terrain frame (10, MAV_FRAME_GLOBAL_TERRAIN_ALT: above the ground under each waypoint; "
                        "the autopilot needs terrain data) instead of above mean sea level from the elevation "
                        "model (frame 0, QGroundControl's \"calc above terrain\"; the default)")


def check_terrain_frame(args, scenario) -> None:
    """Refuse ``--terrain-frame`` for a scenario without a terrain (every altitude is above home there)."""
    if getattr(args, "terrain_frame", False) and getattr(scenario, "terrain", None) is None:
        raise OptionError("--terrain-frame", "the scenario has no terrain, so its altitudes are above home "
                                             "(frame 3): give it terrain: {dem: FILE}")


def check_dji(dji: bool, scenario) -> str | None:
    """With ``dji`` (``--dji``, or what plan.json records), a ``note:`` naming the UAVs that get no ``.kmz``
    and why (None when every UAV gets one); an :class:`OptionError` of ``--dji`` when none can get one."""
    if not dji:
        return None
    from mission.export import dji_skipped

    skipped = dji_skipped(scenario)
    if not skipped:
        return None
    names = [f"{uav} ({why})" for uav, why in skipped.items()]
    listed = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")
    if len(skipped) == len(scenario.uavs):
        raise OptionError("--dji", f"no UAV can fly a DJI wayline: {listed}")
    return f"note: --dji: no DJI Pilot 2 mission (.kmz) for {listed}"


def saved_plan(args) -> tuple[Path, PlanFile, Scenario]:
    """``DIR/plan.json`` as a :class:`~mission.formats.plan_file.PlanFile`, and its scenario (``--scenario`` or
    the recorded ``scenario_file``), the plan checked against its schema and its scenario
    (:meth:`~mission.formats.plan_file.PlanFile.check_scenario`): a :class:`PlanFileError` naming the file and the
    field if it does not fit."""
    with uninterrupted():
        from mission.formats.plan_file import PlanFile
        from mission.inputs.scenario_file import load_scenario

    path = args.directory / "plan.json"
    plan = PlanFile.read(path)
    scenario_path = args.scenario or plan.scenario_file
    if not scenario_path:
        raise PlanFileError(path, "scenario_file", "missing (give --scenario FILE)")
    scenario = load_scenario(scenario_path)
    plan.check_scenario(scenario, source=path)
    return path, plan, scenario


def coverage_status(result, strict: bool) -> int:
    """Warn of every region under-covered and sortie landing below its reserve in simulation; the exit status."""
    for rid in result.under_covered:
        print(f"warning: region {rid} is only {result.coverage[rid]:.1%} covered in simulation", file=sys.stderr)
    for sortie in result.below_reserve:
        print(f"warning: {sortie} lands below its reserve in simulation", file=sys.stderr)
    return EXIT_UNDER_COVERED if strict and (result.under_covered or result.below_reserve) else 0
