"""Wind: plans made knowing the forecast wind against plans made for calm air, both flown in that wind.

Generated field scenarios (``generate --shapes``, multirotor fleets; ``--endurance`` gives them batteries of 15-40
min) and any scenario files given (``--scenario``, e.g. ``scenarios/mixed-fleet.yaml``) are given a steady wind of
``--speed`` m/s (default: drawn from 6-10) from a direction drawn per scenario, unless a file has its own. Each is
planned twice through :func:`mission.pipeline.plan_mission`: knowing the wind, and for calm air; both plans' missions
are flown by the simulator in the wind. Per scenario the table gives the wind, the plan's predicted and simulated
makespans and their difference (the issue's target: within 2 %), the calm plan's makespan in the wind, its lowest
coverage and whether its batteries kept their reserves there, the ratio (knowing / calm: the plan for calm air is one
of the candidates the plan that knows the wind is chosen from, timed with what the wind adds: a fixed wing's longer
run-ins onto downwind lines, the sorties the batteries fly in it), the lowest coverage, and whether every battery
landed with its reserve. A calm plan that leaves a field under 99 % covered or lands a battery below its reserve in
the wind is no alternative: the plan that knows the wind is not held against it (it may take longer: more sorties).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from bench.experiment import Experiment, markdown
from mission.model.limits import random_seed

#: the wind drawn for a scenario without one, m/s
SPEED_RANGE = (6.0, 10.0)
#: default field and UAV count ranges, and the fields' area range, ha
REGIONS, UAVS = (4, 8), (2, 4)
AREA_RANGE_HA = (5.0, 30.0)


def add_arguments(parser) -> None:
    parser.add_argument("--scenario", type=Path, nargs="*", default=[], metavar="FILE",
                        help="scenario files to plan in the wind too (their own wind: kept; default none)")
    parser.add_argument("--count", type=int, default=4, help="generated scenarios (default 4)")
    parser.add_argument("--speed", type=float, default=None, metavar="M/S",
                        help=f"the wind's speed (default: drawn from {SPEED_RANGE[0]:g}-{SPEED_RANGE[1]:g})")
    parser.add_argument("--endurance", action="store_true",
                        help="give the generated UAVs batteries (15-40 min, 20 %% reserve)")
    parser.add_argument("--planner", default="best", help="planner (default best)")
    parser.add_argument("--time-limit", type=float, default=None, metavar="S",
                        help="planner wall-clock limit per plan, s (default none: the planner's own budget, with "
                             "which the calm plan is exactly the candidate the plan knowing the wind weighs)")
    parser.add_argument("--seed", type=random_seed, default=0, help="first scenario seed (default 0)")


def windy(scenario, rng: np.random.Generator, speed: float | None):
    """``scenario`` in a steady wind (its own if it has one), the speed ``speed`` or drawn, the direction drawn."""
    from mission.model.wind import Wind

    if scenario.windy:
        return scenario
    speed = float(np.round(rng.uniform(*SPEED_RANGE), 1)) if speed is None else float(speed)
    return dataclasses.replace(scenario, wind=Wind.steady(speed, float(np.round(rng.uniform(0.0, 360.0)))))


def run_one(name: str, scenario, planner: str, time_limit: float) -> dict:
    """Both plans of one windy scenario, flown in its wind: a row of the table."""
    from mission.pipeline import plan_mission
    from sim.run import simulate_missions

    started = time.perf_counter()
    knowing = plan_mission(scenario, planner=planner, time_limit=time_limit)
    calm = plan_mission(scenario.in_calm_air(), planner=planner, time_limit=time_limit,
                        simulate=False)
    calm_flown = simulate_missions(scenario, calm.missions)
    landed = scenario.sorties
    flown = knowing.simulation.landed_makespan_s if landed else knowing.simulation.makespan_s
    calm_s = calm_flown.landed_makespan_s if landed else calm_flown.makespan_s
    top = scenario.wind.layers[-1]
    return {"scenario": name, "regions": len(scenario.regions), "uavs": len(scenario.uavs),
            "wings": sum(u.fixed_wing for u in scenario.uavs), "wind": f"{top.speed:g} from {top.from_deg:g}",
            "predicted_s": knowing.plan.makespan, "simulated_s": flown, "calm_s": calm_s,
            "coverage": min(knowing.simulation.coverage.values()), "calm_coverage": min(calm_flown.coverage.values()),
            "reserve": not knowing.simulation.below_reserve, "calm_reserve": not calm_flown.below_reserve,
            "seconds": time.perf_counter() - started}


def run(args) -> int:
    import warnings

    from bench.generated import field_scenario
    from bench.sorties import with_endurances
    from mission.errors import MissionError
    from mission.inputs.generate import FieldSpec
    from mission.inputs.scenario_file import load_scenario
    from planner.instances import InstanceSpec

    rows = []
    for k, path in enumerate(args.scenario):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenario = windy(load_scenario(path), np.random.default_rng([args.seed, k, 30]), args.speed)
        rows.append(run_one(path.name, scenario, args.planner, args.time_limit))
        print(f"{path.name}: {rows[-1]['seconds']:.0f} s", file=sys.stderr)
    fields = FieldSpec(area_range=(AREA_RANGE_HA[0] * 1e4, AREA_RANGE_HA[1] * 1e4))
    for k in range(args.count):
        seed = args.seed + k
        rng = np.random.default_rng([seed, 30])
        spec = InstanceSpec(regions=int(rng.integers(REGIONS[0], REGIONS[1] + 1)),
                            uavs=int(rng.integers(UAVS[0], UAVS[1] + 1)))
        scenario = field_scenario(spec, fields, seed)
        if args.endurance:
            scenario = with_endurances(scenario, np.random.default_rng([seed, 14]))
        try:
            rows.append(run_one(f"fields-{seed}", windy(scenario, rng, args.speed), args.planner, args.time_limit))
        except MissionError as exc:  # a wind a UAV cannot fly in, a field beyond a battery: say so and go on
            print(f"fields-{seed}: skipped ({exc})", file=sys.stderr)
            continue
        print(f"fields-{seed}: {rows[-1]['seconds']:.0f} s", file=sys.stderr)
    head = ["scenario", "fields", "UAVs", "wings", "wind m/s from deg", "predicted min", "simulated min", "difference",
            "calm plan in the wind min", "its min coverage", "its reserve kept", "knowing / calm", "min coverage",
            "reserve kept"]
    lines = [markdown(head, [[r["scenario"], str(r["regions"]), str(r["uavs"]), str(r["wings"]), r["wind"],
                              f"{r['predicted_s'] / 60:.1f}", f"{r['simulated_s'] / 60:.1f}",
                              f"{r['simulated_s'] / r['predicted_s'] - 1:+.2%}", f"{r['calm_s'] / 60:.1f}",
                              f"{r['calm_coverage']:.2%}", "yes" if r["calm_reserve"] else "NO",
                              f"{r['simulated_s'] / r['calm_s']:.3f}",
                              f"{r['coverage']:.2%}", "yes" if r["reserve"] else "NO"] for r in rows])]
    # never slower than a calm plan that covers its fields and keeps its reserves in the wind (one that does not is
    # no alternative)
    alternative = [r["calm_coverage"] >= 0.99 and r["calm_reserve"] for r in rows]
    good = [abs(r["simulated_s"] / r["predicted_s"] - 1) <= 0.02 and r["coverage"] >= 0.99 and r["reserve"]
            and (r["simulated_s"] <= r["calm_s"] * (1 + 1e-9) or not alt) for r, alt in zip(rows, alternative)]
    if rows:
        ratio = np.array([r["simulated_s"] / r["calm_s"] for r, alt in zip(rows, alternative) if alt])
        limit = "none" if args.time_limit is None else f"{args.time_limit:g} s"
        against = (f"knowing / calm mean {ratio.mean():.3f} (max {ratio.max():.3f}) where the calm plan is an "
                   f"alternative" if len(ratio) else "no calm plan is an alternative")
        lines += ["", f"{len(rows)} scenarios, planner {args.planner}, time limit {limit}: {against} ("
                      f"{len(rows) - len(ratio)} under-covered or below a reserve in the wind); {sum(good)} of "
                      f"{len(rows)} within 2 %, never slower than a calm plan that covers its fields and keeps its "
                      "reserves in the wind, >= 99 % covered and every reserve kept"]
    print("\n".join(lines))
    return 0 if all(good) else 1


EXPERIMENT = Experiment(summary="wind: plans knowing the wind against plans for calm air, flown in the wind",
                        add_arguments=add_arguments, run=run)
