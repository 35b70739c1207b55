"""APPA's runtime and makespan on generated instances of growing size (the paper's Table 1-2 axis)."""

from __future__ import annotations

import time

from bench.experiment import Experiment, instance_specs
from mission.model.limits import random_seed


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="5,10,15,20,25,30,35,40,45,50",
                        help="comma-separated region counts (default %(default)s)")
    parser.add_argument("--uavs", type=int, default=4, help="UAVs per instance (default 4)")
    parser.add_argument("--instances", type=int, default=5, help="instances per size (default 5)")
    parser.add_argument("--area-ratio", type=float, default=0.05, help="system area ratio u (default 0.05)")
    parser.add_argument("--drag", type=float, default=0.9, help="system drag factor d (default 0.9)")
    parser.add_argument("--seed", type=random_seed, default=0, help="seed of the first instance (default 0)")


def run(args) -> int:
    import numpy as np

    from planner import solve
    from planner.instances import random_instance

    specs = instance_specs(args.sizes, uavs=args.uavs, instances=args.instances, area_ratio=args.area_ratio,
                           drag=args.drag)
    print(f"APPA on {args.instances} instances per size, {args.uavs} UAVs, u={args.area_ratio}, d={args.drag}")
    print(f"{'regions':>7}  {'mean s':>8}  {'max s':>8}  {'makespan min':>12}")
    for spec in specs:
        m = spec.regions
        runtimes, spans = [], []
        for k in range(args.instances):
            problem = random_instance(spec, np.random.default_rng([args.seed, m, k])).problem()
            start = time.perf_counter()
            plan = solve(problem, "appa", seed=k)
            runtimes.append(time.perf_counter() - start)
            spans.append(plan.makespan / 60)
        print(f"{m:>7}  {np.mean(runtimes):>8.3f}  {np.max(runtimes):>8.3f}  {np.mean(spans):>12.1f}")
    return 0


EXPERIMENT = Experiment(summary="APPA runtime and makespan at 5..50 regions", add_arguments=add_arguments, run=run)
