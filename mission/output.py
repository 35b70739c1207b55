"""Output folders written atomically, and the ``plan.json`` document."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from mission.errors import MissionError
from mission.scenario import Scenario
from planner import Plan


@contextmanager
def staged_directory(target: Path) -> Iterator[Path]:
    """Yield an empty sibling folder of ``target``; on success it replaces ``target``, on error it vanishes.

    A failure therefore never leaves half a plan, and an earlier ``target`` survives until the new one is
    complete. A ``target`` that is a file, the working folder or one of its parents is refused, and file
    system errors become :class:`MissionError` naming the folder.
    """
    target = Path(target)
    here = Path.cwd().resolve()
    if target.exists() and not target.is_dir():
        raise MissionError(f"{target}: the output folder is an existing file")
    if target.resolve() in (here, *here.parents):
        raise MissionError(f"{target}: the output folder would replace the working folder; name a new one")
    created = [p for p in (target.parent, *target.parent.parents) if not p.exists()]

    def remove_created() -> None:
        for folder in created:
            with contextlib.suppress(OSError):
                folder.rmdir()

    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
        umask = os.umask(0)
        os.umask(umask)
        staging.chmod(0o777 & ~umask)
    except OSError as exc:
        remove_created()
        raise MissionError(f"{target}: cannot create the output folder ({exc.strerror or exc})") from None
    try:
        yield staging
        old = None
        try:
            if target.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
                old.rmdir()
                target.rename(old)
            staging.rename(target)
        except OSError as exc:
            if old is not None and not target.exists():
                old.rename(target)
            raise MissionError(f"{target}: cannot replace the output folder ({exc.strerror or exc})") from None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        remove_created()
        raise


def plan_document(scenario: Scenario, plan: Plan, *, costs: str = "paper", objective: str = "scanned",
                  rounds: dict | None = None) -> dict:
    """The ``plan.json`` fields: scenario, planner, seed, runtime_s, costs, objective, makespan_s, status and
    per-UAV order/finish_s (the planner's predicted times in the sense of ``objective``).

    ``rounds`` (flight-time costs: how plan-and-correct converged) becomes ``cost_rounds``. A planner's
    ``extras`` (for example ``{"milp": {...}}``) become top-level fields.
    """
    regions = [r.id for r in scenario.regions]
    return {
        "scenario": scenario.name,
        "planner": plan.planner,
        "seed": plan.seed,
        "runtime_s": round(plan.runtime, 4),
        "costs": costs,
        "objective": objective,
        **({"cost_rounds": rounds} if rounds else {}),
        "makespan_s": round(plan.makespan, 3),
        "status": plan.status,
        **{key: dict(value) if isinstance(value, dict) else value for key, value in plan.extras.items()},
        "uavs": [{"id": uav.id, "order": [regions[k] for k in route], "finish_s": round(float(finish), 3)}
                 for uav, route, finish in zip(scenario.uavs, plan.routes, plan.finish_times)],
    }


def add_missions(document: dict, scenario: Scenario, missions, *, patterns: dict[str, int] | None = None) -> dict:
    """Augment a ``plan.json`` document with the flown missions (``mission.missions.UAVMission`` per UAV).

    Adds ``scenario_file`` (absolute path, what ``export`` replays) and, per UAV, ``waypoints`` (mission
    item count), ``flight_distance_m`` and ``scan_distance_m``; a top-level ``regions`` list gives per
    region (scenario order) its ``uav``, ``sweep_angle_deg``, ``turns``, ``sweep_length_m``, ``entry`` and
    ``exit`` (local m), and with flight-time costs the ``pattern`` flown (index into
    :func:`mission.costs.pattern_lines`). Returns ``document``.
    """
    if scenario.source is not None:
        document["scenario_file"] = str(Path(scenario.source).resolve())
    for entry, mission in zip(document["uavs"], missions):
        entry.update(waypoints=len(mission.items), flight_distance_m=round(mission.flight_distance_m, 2),
                     scan_distance_m=round(mission.scan_distance_m, 2))
    flown = {p.region: (m.uav.id, p) for m in missions for p in m.passes}
    document["regions"] = []
    for region in scenario.regions:
        row = {"id": region.id}
        if region.id in flown:
            uav, p = flown[region.id]
            row.update(uav=uav, sweep_angle_deg=round(p.angle_deg, 6), turns=p.turns,
                       sweep_length_m=round(p.sweep_length_m, 2), entry=[round(v, 3) for v in p.entry],
                       exit=[round(v, 3) for v in p.exit])
            if patterns is not None and region.id in patterns:
                row["pattern"] = int(patterns[region.id])
        document["regions"].append(row)
    return document


def write_json(path: Path, document: dict) -> None:
    path.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
