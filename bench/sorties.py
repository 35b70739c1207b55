"""Sorties: planning with battery endurance against planning without it and cutting the routes afterwards.

Generated field scenarios (``generate --shapes``) get per UAV an endurance drawn from 15-40 min (default
reserve, 20 %, and swap time, 120 s). Each is planned twice through :func:`mission.pipeline.plan_mission` by
the same planner and time limit, and both plans are flown by the simulator:

- **sorties**: the planner optimises the assignment, the order and the cut points with the endurances
  (:mod:`planner.sorties`);
- **cut after**: the plan made without endurances (objective ``landed``), each route then cut where the
  battery runs out: every sortie flies on along the route's sweep lines while its exact flight time (return
  and landing included) stays within ``endurance - reserve``, then returns; the next sortie resumes at the
  next line.

Per scenario the table gives both simulated makespans (the last landing), their sortie counts, the ratio
sorties / cut-after, and a lower bound (:func:`planner.sorties.lower_bound`: the fleet's total scan work at
each UAV's best rate over its sortie capacity, swaps and every sortie's cheapest take-off and return counted,
transits between fields not) with each makespan's ratio to it.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time

import numpy as np

from bench.experiment import Experiment
from mission.model.limits import random_seed

#: endurance range of the generated UAVs, s (15-40 min: an ArduPilot quad to a DJI M300)
ENDURANCE_RANGE = (900.0, 2400.0)
#: default field and UAV count ranges (kept small so that the default run takes a few minutes)
REGIONS, UAVS = (4, 7), (2, 4)
#: default field area range, ha: fields of 5-40 ha, several of which do not fit one battery
AREA_RANGE_HA = (5.0, 40.0)


def add_arguments(parser) -> None:
    parser.add_argument("--planner", default="best", help="planner of both plans (default best)")
    parser.add_argument("--time-limit", type=float, default=2.0, metavar="S",
                        help="planner wall-clock limit per plan, s (default 2)")
    parser.add_argument("--count", type=int, default=4, help="generated field scenarios (default 4)")
    parser.add_argument("--regions", type=int, nargs=2, default=REGIONS, metavar=("LO", "HI"),
                        help=f"field count range (default {REGIONS[0]} {REGIONS[1]})")
    parser.add_argument("--uavs", type=int, nargs=2, default=UAVS, metavar=("LO", "HI"),
                        help=f"UAV count range (default {UAVS[0]} {UAVS[1]})")
    parser.add_argument("--seed", type=random_seed, default=0, help="first scenario seed (default 0)")


def with_endurances(scenario, rng: np.random.Generator):
    """``scenario`` with every UAV given an endurance from :data:`ENDURANCE_RANGE` (rounded to 10 s), the
    default reserve (20 %) and swap time."""
    from mission.model.scenario import DEFAULT_RESERVE_SHARE

    uavs = []
    for uav in scenario.uavs:
        endurance = float(np.round(rng.uniform(*ENDURANCE_RANGE), -1))
        uavs.append(dataclasses.replace(uav, endurance=endurance, reserve=DEFAULT_RESERVE_SHARE * endurance))
    return dataclasses.replace(scenario, uavs=tuple(uavs))


def cut_after(scenario, plain) -> tuple:
    """The missions of ``plain`` (a plan made without endurances) cut where each UAV's battery runs out."""
    from mission.stages.sorties import sortie_mission
    from planner.sorties import Split

    out = []
    for uav, route, mission in zip(scenario.uavs, plain.plan.routes, plain.missions):
        mission = dataclasses.replace(mission, uav=uav)
        out.append(sortie_mission(scenario, mission, route, Split((), math.nan)) if route else mission)
    return tuple(out)


def run_one(seed: int, spec, fields, planner: str, time_limit: float) -> dict:
    """Both plans of one generated scenario, simulated; a row of the table."""
    from bench.generated import field_scenario
    from mission.pipeline import plan_mission
    from planner.sorties import lower_bound
    from sim.run import simulate_missions

    plain_scenario = field_scenario(spec, fields, seed)
    scenario = with_endurances(plain_scenario, np.random.default_rng([seed, 14]))
    started = time.perf_counter()
    ours = plan_mission(scenario, planner=planner, time_limit=time_limit)
    plain = plan_mission(plain_scenario, planner=planner, time_limit=time_limit, objective="landed", simulate=False)
    after = simulate_missions(scenario, cut_after(scenario, plain), coverage=False)
    problem = ours.problem
    bound = lower_bound(problem.area, problem.scan_time, problem.flight_time, problem.endurance)
    ours_s, after_s = ours.simulation.landed_makespan_s, after.landed_makespan_s
    return {"scenario": scenario.name, "regions": len(scenario.regions), "uavs": len(scenario.uavs),
            "endurance_min": "/".join(f"{u.endurance / 60:.0f}" for u in scenario.uavs),
            "bound_s": bound, "sorties_s": ours_s, "sorties_n": sum(len(f.sorties) for f in ours.simulation.flights),
            "after_s": after_s, "after_n": sum(len(f.sorties) for f in after.flights),
            "ratio": ours_s / after_s, "ours_bound": ours_s / bound, "after_bound": after_s / bound,
            "within": not ours.simulation.below_reserve and not after.below_reserve,
            "coverage": min(ours.simulation.coverage.values()), "seconds": time.perf_counter() - started}


def run(args) -> int:
    from mission.errors import MissionError
    from mission.inputs.generate import FieldSpec
    from planner.instances import InstanceSpec

    rng = np.random.default_rng(args.seed)
    fields = FieldSpec(area_range=(AREA_RANGE_HA[0] * 1e4, AREA_RANGE_HA[1] * 1e4))
    rows = []
    for k in range(args.count):
        seed = args.seed + k
        spec = InstanceSpec(regions=int(rng.integers(args.regions[0], args.regions[1] + 1)),
                            uavs=int(rng.integers(args.uavs[0], args.uavs[1] + 1)))
        try:
            row = run_one(seed, spec, fields, args.planner, args.time_limit)
        except MissionError as exc:  # an endurance too short for a far field: say so and go on
            print(f"fields-{seed}: skipped ({exc})", file=sys.stderr)
            continue
        rows.append(row)
        print(f"fields-{seed}: {row['seconds']:.0f} s", file=sys.stderr)
    head = ["scenario", "fields", "UAVs", "endurance min", "lower bound min", "sorties min", "sorties",
            "cut after min", "sorties", "ratio", "sorties / bound", "cut after / bound", "within reserve",
            "min coverage"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['regions']} | {r['uavs']} | {r['endurance_min']} | "
                     f"{r['bound_s'] / 60:.1f} | {r['sorties_s'] / 60:.1f} | {r['sorties_n']} | "
                     f"{r['after_s'] / 60:.1f} | {r['after_n']} | {r['ratio']:.3f} | {r['ours_bound']:.2f} | "
                     f"{r['after_bound']:.2f} | {'yes' if r['within'] else 'NO'} | {r['coverage']:.1%} |")
    if rows:
        ratio = np.array([r["ratio"] for r in rows])
        lines += ["", f"{len(rows)} scenarios, planner {args.planner}, time limit {args.time_limit:g} s: sorties / "
                      f"cut after mean {ratio.mean():.3f} (min {ratio.min():.3f}, max {ratio.max():.3f}); mean "
                      f"makespan / lower bound {np.mean([r['ours_bound'] for r in rows]):.2f} (sorties) and "
                      f"{np.mean([r['after_bound'] for r in rows]):.2f} (cut after)"]
    print("\n".join(lines))
    return 0 if all(r["within"] for r in rows) else 1


EXPERIMENT = Experiment(summary="battery sorties: planned with endurances against cutting routes afterwards",
                        add_arguments=add_arguments, run=run)
