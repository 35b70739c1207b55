"""Terrain: plans over hills against their simulation, and against the same survey over flat ground.

Generated field scenarios (``generate --shapes``, multirotor fleets) are put on a synthetic hilly elevation model
(:func:`mission.inputs.dem.synthetic_dem`, ``--relief`` m of hills, 25 m spacing) with ``terrain: {follow:
true}``, planned through :func:`mission.pipeline.plan_mission` and flown by the simulator; any scenario files given
(``--scenario``, e.g. ``scenarios/hills.yaml``) are planned as they are. Per
scenario the table gives the predicted and simulated makespans and their difference (the issue's target: within
2 %), the lowest coverage (swath at the camera's height above the ground), the sweeps' heights above the ground
against each UAV's altitude (lowest and highest excess over all UAVs, m: within ``[0, tolerance]`` by
construction), the lowest transit's margin over the clearance (m, >= 0), and, for generated scenarios, what the
ground costs: the simulated makespan over the hills against the same plan request over flat ground.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from bench.experiment import Experiment, markdown
from mission.model.limits import random_seed

#: the origin generated scenarios are placed at (the Emmental, Switzerland), lat, lon degrees, alt m AMSL
ORIGIN = (46.948, 7.746, 812.0)
#: default field and UAV count ranges, and the fields' area range, ha
REGIONS, UAVS = (4, 7), (2, 4)
AREA_RANGE_HA = (5.0, 30.0)
#: the generated fleets' altitude range, m (above the ground when following it)
ALTITUDE_RANGE = (50.0, 120.0)


def add_arguments(parser) -> None:
    parser.add_argument("--scenario", type=Path, nargs="*", default=[], metavar="FILE",
                        help="scenario files with a terrain: to plan as they are (default none)")
    parser.add_argument("--count", type=int, default=4, help="generated hilly scenarios (default 4)")
    parser.add_argument("--relief", type=float, default=90.0, metavar="M",
                        help="height of the generated hills, m (default 90)")
    parser.add_argument("--planner", default="best", help="planner (default best)")
    parser.add_argument("--time-limit", type=float, default=2.0, metavar="S",
                        help="planner wall-clock limit per plan, s (default 2)")
    parser.add_argument("--seed", type=random_seed, default=0, help="first scenario seed (default 0)")


def hilly(seed: int, relief: float):
    """A generated field scenario (its flat twin, and the same on hills following the ground)."""
    from bench.generated import field_scenario
    from mission.inputs.dem import synthetic_dem
    from mission.inputs.generate import FieldSpec, scenario_extent
    from mission.model.geodesy import Origin
    from mission.model.terrain import Terrain
    from planner.instances import InstanceSpec

    rng = np.random.default_rng([seed, 29])
    spec = InstanceSpec(regions=int(rng.integers(REGIONS[0], REGIONS[1] + 1)),
                        uavs=int(rng.integers(UAVS[0], UAVS[1] + 1)))
    fields = FieldSpec(area_range=(AREA_RANGE_HA[0] * 1e4, AREA_RANGE_HA[1] * 1e4))
    flat = field_scenario(spec, fields, seed)
    origin = Origin(*ORIGIN)
    uavs = []
    for uav in flat.uavs:
        uavs.append(dataclasses.replace(uav, altitude=float(np.round(rng.uniform(*ALTITUDE_RANGE)))))
    flat = dataclasses.replace(flat, uavs=tuple(uavs), origin=origin)
    grid = synthetic_dem(origin, scenario_extent(flat), seed=seed, relief=relief, spacing=25.0)
    terrain = Terrain(grid=grid, origin=origin, follow=True)
    terrain = dataclasses.replace(terrain, base_amsl=float(terrain.height(*flat.base)))
    return flat, dataclasses.replace(flat, terrain=terrain)


def run_one(name: str, scenario, flat, planner: str, time_limit: float) -> dict:
    """One scenario planned and simulated (and its flat twin, if any): a row of the table."""
    from mission.pipeline import plan_mission

    started = time.perf_counter()
    result = plan_mission(scenario, planner=planner, time_limit=time_limit)
    document = result.document
    terrain = document["terrain"]
    altitude = {u.id: u.altitude for u in scenario.uavs}
    heights = [h for h in terrain["heights"] if h.get("scan_min_m") is not None]
    row = {"scenario": name, "regions": len(scenario.regions), "uavs": len(scenario.uavs),
           "wings": sum(u.fixed_wing for u in scenario.uavs),
           "predicted_s": document["makespan_s"], "simulated_s": document["sim"]["makespan_s"],
           "coverage": min(document["sim"]["coverage"].values()),
           "scan_low": min(h["scan_min_m"] - altitude[h["uav"]] for h in heights),
           "scan_high": max(h["scan_max_m"] - altitude[h["uav"]] for h in heights),
           "transit": min((h["transit_min_m"] for h in terrain["heights"] if h.get("transit_min_m") is not None),
                          default=math.nan) - terrain["clearance_m"],
           "flat_s": math.nan}
    if flat is not None:
        row["flat_s"] = plan_mission(flat, planner=planner, time_limit=time_limit).document["sim"]["makespan_s"]
    row["seconds"] = time.perf_counter() - started
    return row


def run(args) -> int:
    import warnings

    from mission.errors import MissionError
    from mission.inputs.scenario_file import load_scenario

    rows = []
    for path in args.scenario:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenario = load_scenario(path)
        if scenario.terrain is None:
            raise MissionError(f"{path}: the scenario has no terrain:")
        rows.append(run_one(path.name, scenario, None, args.planner, args.time_limit))
        print(f"{path.name}: {rows[-1]['seconds']:.0f} s", file=sys.stderr)
    for k in range(args.count):
        seed = args.seed + k
        try:
            flat, hills = hilly(seed, args.relief)
            rows.append(run_one(f"hills-{seed}", hills, flat, args.planner, args.time_limit))
        except MissionError as exc:  # a plan the ground refuses: say so and go on
            print(f"hills-{seed}: skipped ({exc})", file=sys.stderr)
            continue
        print(f"hills-{seed}: {rows[-1]['seconds']:.0f} s", file=sys.stderr)
    head = ["scenario", "fields", "UAVs", "wings", "predicted min", "simulated min", "difference", "min coverage",
            "sweeps above altitude m", "transit over clearance m", "flat min", "hills / flat"]
    cells = []
    for r in rows:
        flat = math.isnan(r["flat_s"])
        cells.append([r["scenario"], str(r["regions"]), str(r["uavs"]), str(r["wings"]),
                      f"{r['predicted_s'] / 60:.1f}", f"{r['simulated_s'] / 60:.1f}",
                      f"{r['simulated_s'] / r['predicted_s'] - 1:+.2%}", f"{r['coverage']:.2%}",
                      f"{r['scan_low']:+.1f} .. {r['scan_high']:+.1f}", f"{r['transit']:+.1f}",
                      "-" if flat else f"{r['flat_s'] / 60:.1f}",
                      "-" if flat else f"{r['simulated_s'] / r['flat_s']:.3f}"])
    lines = [markdown(head, cells)]
    within = [abs(r["simulated_s"] / r["predicted_s"] - 1) <= 0.02 and r["coverage"] >= 0.99 for r in rows]
    if rows:
        worst = max(abs(r["simulated_s"] / r["predicted_s"] - 1) for r in rows)
        lines += ["", f"{len(rows)} scenarios, planner {args.planner}, time limit {args.time_limit:g} s: worst "
                      f"prediction {worst:.2%}, {sum(within)} of {len(rows)} within 2 % and >= 99 % covered"]
    print("\n".join(lines))
    return 0 if all(within) else 1


EXPERIMENT = Experiment(summary="terrain: plans over hills against their simulation and against flat ground",
                        add_arguments=add_arguments, run=run)
