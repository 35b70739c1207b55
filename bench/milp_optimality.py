"""Time for the MILP to prove optimality at 5..15 regions with 4 UAVs, beside the paper's Table 1 MILP column.

Instances follow the paper's Sect. 5.2 (``u = 0.05``, ``d = 0.9``). The paper's times are CPLEX-era C++ on an
i5-3320M under a 3600 s limit; ours are wall seconds of the whole planner (warm start, model build, solver).
"""

from __future__ import annotations

from bench.experiment import Experiment, instance_specs
from mission.errors import OptionError
from mission.model.limits import random_seed

PAPER_TABLE_1 = {5: 0.18, 10: 12.05, 15: 290.83, 20: 1201.74, 25: 1822.93, 30: 2461.12}
"""The paper's Table 1, MILP column: mean execution time (s) over 100 instances, 4 UAVs."""


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="5,8,10,12,15", help="comma-separated region counts (default %(default)s)")
    parser.add_argument("--uavs", type=int, default=4, help="UAVs per instance (default 4)")
    parser.add_argument("--instances", type=int, default=3, help="instances per size (default 3)")
    parser.add_argument("--solver", choices=("cbc", "highs"), default="cbc", help="MILP solver (default cbc)")
    parser.add_argument("--warm-start", choices=("best", "appa", "none"), default="best",
                        help="the MILP's starting plan (default best)")
    parser.add_argument("--time-limit", type=float, default=300.0, help="per instance, s (default 300)")
    parser.add_argument("--area-ratio", type=float, default=0.05, help="system area ratio u (default 0.05)")
    parser.add_argument("--drag", type=float, default=0.9, help="system drag factor d (default 0.9)")
    parser.add_argument("--seed", type=random_seed, default=0, help="seed of the instances (default 0)")


def run(args) -> int:
    import numpy as np

    from planner import solve
    from planner.instances import random_instance

    specs = instance_specs(args.sizes, uavs=args.uavs, instances=args.instances, area_ratio=args.area_ratio,
                           drag=args.drag)
    if not 0 < args.time_limit < float("inf"):
        raise OptionError("--time-limit", f"expected positive seconds, got {args.time_limit:g}")
    print(f"MILP ({args.solver}, warm start {args.warm_start}) on {args.instances} instances per size, "
          f"{args.uavs} UAVs, u={args.area_ratio}, d={args.drag}, limit {args.time_limit:g} s")
    print(f"{'regions':>7}  {'proved':>6}  {'mean s':>8}  {'max s':>8}  {'mean gap %':>10}  {'vs warm %':>9}  "
          f"{'paper s':>8}")
    for spec in specs:
        m = spec.regions
        runtimes, gaps, gains, proved = [], [], [], 0
        for k in range(args.instances):
            problem = random_instance(spec, np.random.default_rng([args.seed, m, k])).problem()
            warm = solve(problem, args.warm_start, seed=k) if args.warm_start != "none" else None
            plan = solve(problem, "milp", seed=k, time_limit=args.time_limit,
                         params={"solver": args.solver, "warm_start": args.warm_start})
            runtimes.append(plan.runtime)
            proved += plan.status == "optimal"
            gaps.append(100 * plan.extras["milp"]["gap"] if plan.success else np.nan)
            if warm is not None and plan.success:
                gains.append(100 * (warm.makespan - plan.makespan) / warm.makespan)
        paper = PAPER_TABLE_1.get(m)
        print(f"{m:>7}  {proved:>3}/{args.instances:<2}  {np.mean(runtimes):>8.2f}  {np.max(runtimes):>8.2f}  "
              f"{np.nanmean(gaps):>10.3f}  {np.mean(gains) if gains else float('nan'):>9.2f}  "
              f"{paper if paper is not None else '-':>8}", flush=True)
    return 0


EXPERIMENT = Experiment(summary="MILP time to prove optimality at 5..15 regions vs the paper's Table 1",
                        add_arguments=add_arguments, run=run)
