"""``limits``: every planner's wall time against its ``--time-limit`` (target: within 5 % + 0.5 s).

Each planner runs on generated instances (``--sizes``, drawn as in ``peers``) under every limit of
``--time-limits``; the table gives per planner, size and limit the mean and largest wall time of
:func:`planner.solve` and whether the largest stays within ``1.05 limit + 0.5`` s. ``exact`` runs only where it
accepts the size. Wall times include whatever else runs on the machine.

With ``--plan``, the same for the whole of ``plan`` (:func:`mission.pipeline.plan_mission`, flight-time costs, on
field scenarios as ``generate --shapes`` draws them, ``--planners`` default ``best``): the planning time (the costs'
build, the searches and the exact timing of their plans, which the limit covers) against the limit, where it went,
and the whole run with the missions built and simulated. Where the costs and the exact timing alone take longer than
the limit (a thousand fields on two cores), the limit cannot be kept: the search still gets a fifth of it.
"""

from __future__ import annotations

import numpy as np

from bench.experiment import Experiment
from mission.errors import OptionError
from mission.model.limits import random_seed
from planner.registry import TIME_LIMIT_TOLERANCE as TOLERANCE
from planner.registry import kept_limit


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="12x3,50x8,200x20", help="REGIONSxUAVS sizes (default %(default)s)")
    parser.add_argument("--time-limits", default="0.5,2", help="comma-separated limits, s (default %(default)s)")
    parser.add_argument("--planners", default="", help="comma-separated planners (default: all registered)")
    parser.add_argument("--instances", type=int, default=1, help="instances per size (default 1)")
    parser.add_argument("--seed", type=random_seed, default=0, help="grid seed (default 0)")
    parser.add_argument("--plan", action="store_true",
                        help="time the whole plan (flight-time costs, field scenarios, missions and simulation), "
                             "not planner.solve alone")


def run(args) -> int:
    from bench.peers import parse_sizes
    from planner import PLANNERS, solve
    from planner.instances import InstanceSpec, random_instance

    sizes = parse_sizes(args.sizes, tables=None if args.plan else max(args.instances, 1))
    try:
        limits = [float(t) for t in args.time_limits.split(",") if t.strip()]
    except ValueError:
        raise OptionError("--time-limits", f"expected comma-separated seconds, got {args.time_limits!r}") from None
    if not limits or min(limits) <= 0:
        raise OptionError("--time-limits", "expected positive seconds, e.g. 0.5,2")
    names = [p.strip() for p in args.planners.split(",") if p.strip()] or (["best"] if args.plan else sorted(PLANNERS))
    unknown = [p for p in names if p not in PLANNERS]
    if unknown:
        raise OptionError("--planners", f"unknown planner {unknown[0]!r}; choose from {', '.join(sorted(PLANNERS))}")
    if args.plan:
        return _plan_limits(sizes, limits, names, args)
    scale, extra = TOLERANCE
    print(f"limits: wall time of planner.solve against --time-limit (kept when <= {scale:g} x limit + {extra:g} s), "
          f"{args.instances} instance(s) per size")
    print(f"{'planner':>8} {'size':>8} {'limit':>6} {'mean s':>7} {'max s':>7} {'kept':>5}")
    worst = 0.0
    for m, n in sizes:
        spec = InstanceSpec(regions=m, uavs=n)
        problems = [random_instance(spec, np.random.default_rng([args.seed, m, n, k])).problem()
                    for k in range(args.instances)]
        for name in names:
            if not _accepts(name, m):
                continue
            for limit in limits:
                times = [solve(p, name, seed=k, time_limit=limit).runtime for k, p in enumerate(problems)]
                kept = kept_limit(max(times), limit)
                worst = max(worst, max(times) - limit)
                print(f"{name:>8} {f'{m}x{n}':>8} {limit:>6g} {np.mean(times):>7.2f} {max(times):>7.2f} "
                      f"{'yes' if kept else 'NO':>5}", flush=True)
    print(f"largest overrun {worst:.2f} s")
    return 0


def _accepts(name: str, regions: int) -> bool:
    """Whether the planner ``name`` takes ``regions`` regions (``exact`` has a limit)."""
    from planner.registry import PLANNER_INFO

    most = PLANNER_INFO[name].max_regions if name in PLANNER_INFO else None
    return most is None or regions <= most


def _plan_limits(sizes, limits, names, args) -> int:
    """The ``--plan`` table: per planner, size and limit, the planning time against the limit and its parts."""
    import time

    from bench.experiment import markdown
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.pipeline import plan_mission
    from mission.stages.missions import forget_sweeps
    from planner.instances import InstanceSpec

    scale, extra = TOLERANCE
    rows, worst = [], 0.0
    for m, n in sizes:
        for k in range(args.instances):
            scenario = field_scenario(InstanceSpec(regions=m, uavs=n), FieldSpec(), args.seed + k)
            for name in names:
                if not _accepts(name, m):
                    continue
                for limit in limits:
                    forget_sweeps()  # each plan from nothing, not from the sweeps the one before searched
                    started = time.perf_counter()
                    result = plan_mission(scenario, planner=name, time_limit=limit)
                    whole = time.perf_counter() - started
                    r, planning = result.rounds, result.plan.runtime
                    worst = max(worst, planning - limit)
                    rows.append([name, f"{m}x{n}", f"{limit:g}", f"{planning:.1f}", f"{r.costs_s:.1f}",
                                 f"{r.search_s:.1f}", f"{r.timing_s:.1f}", f"{whole:.1f}",
                                 f"{result.plan.makespan / 60:.1f}",
                                 "yes" if kept_limit(planning, limit) else "NO"])
                    print(" ".join(rows[-1]), flush=True)
    print(markdown(["planner", "size", "limit s", "planning s", "costs s", "search s", "exact timing s",
                    "plan with missions and simulation s", "makespan min", "kept"], rows))
    print(f"planning kept when <= {scale:g} x limit + {extra:g} s; largest overrun {worst:.1f} s")
    return 0


EXPERIMENT = Experiment(summary="every planner's wall time against its --time-limit (within 5 % + 0.5 s)",
                        add_arguments=add_arguments, run=run)
