"""``scale``: ``best`` from 50 to 1000 regions, its runtime, memory and plan quality under a time limit.

Per size (``--sizes`` REGIONSxUAVS, default 50x4 to 1000x50) one generated instance (drawn as in ``peers``) is
planned by ``best`` with ``--time-limit``; the table gives the time to build the problem, the planner's wall
time, the makespan of APPA's starting plan and of ``best``, their ratio, the ratio to a lower bound (every region
must be flown by the UAV that scans it fastest from the base: ``max_k min_i TF_i0k + TS_ik``, flights by the
shortest way, as ``best`` stops at; and the fleet's total work shared perfectly: ``sum_k min_i TS_ik / n``)
and the peak resident memory of the process so far. The anytime columns give the best makespan found by 10 % and
by 50 % of the limit over the final one (``best``'s ``anytime`` curve); ``--plot FILE`` draws every size's curve,
its makespan over the lower bound against the share of the limit used.
"""

from __future__ import annotations

import io
import math
import resource
import time
from pathlib import Path

import numpy as np

from bench.experiment import Experiment
from mission.errors import OptionError
from mission.formats.output import TAKEN, taken, write_new
from mission.model.limits import random_seed


def lower_bound(problem) -> float:
    """A makespan no plan beats, s (see the module docstring): the planners' strongest bound
    (:func:`planner.bounds.lower_bound`), and the work shared."""
    from planner.bounds import lower_bound as planner_bound

    work = problem.scan_time.min(axis=0).sum() / problem.num_uavs
    return float(max(planner_bound(problem), work))


#: the pictures ``--plot`` draws (matplotlib's formats by the file's suffix)
PICTURE_SUFFIXES = (".png", ".svg", ".pdf")


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="50x4,100x8,200x20,500x30,1000x50",
                        help="REGIONSxUAVS sizes (default %(default)s)")
    parser.add_argument("--time-limit", type=float, default=60.0, help="per instance, s (default 60)")
    parser.add_argument("--seed", type=random_seed, default=0, help="grid seed (default 0)")
    parser.add_argument("--plot", default=None, metavar="FILE",
                        help="also draw the anytime curves (makespan over the bound against time) into FILE (.png)")


def run(args) -> int:
    from bench.peers import parse_sizes
    from planner import solve
    from planner.instances import InstanceSpec, random_instance

    sizes = parse_sizes(args.sizes)
    if not 0 < args.time_limit < math.inf:
        raise OptionError("--time-limit", f"expected positive seconds, got {args.time_limit:g}")
    if args.plot is not None:  # refused before the run, not after it
        if Path(args.plot).suffix.lower() not in PICTURE_SUFFIXES:
            raise OptionError("--plot", f"expected a file name ending in {', '.join(PICTURE_SUFFIXES)}, got "
                                        f"{args.plot!r}")
        if taken(args.plot):
            raise OptionError("--plot", f"{args.plot}: {TAKEN}")
    print(f"scale: best with --time-limit {args.time_limit:g} s, one instance per size, grid seed {args.seed}")
    print(f"{'size':>8} {'build s':>7} {'best s':>7} {'appa':>9} {'best':>9} {'best/appa':>9} {'best/bound':>10} "
          f"{'@10%':>6} {'@50%':>6} {'iters':>6} {'moves':>6} {'peak MB':>8}")
    curves = {}
    for m, n in sizes:
        started = time.perf_counter()
        spec = InstanceSpec(regions=m, uavs=n)
        problem = random_instance(spec, np.random.default_rng([args.seed, m, n, 0])).problem()
        build = time.perf_counter() - started
        # the local search's scaling (below 15 regions best would otherwise hand the instance to the exact DP)
        plan = solve(problem, "best", seed=0, time_limit=args.time_limit, params={"exact_max": 0})
        info = plan.extras["best"]
        start = info["start_makespan_s"]
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        curve = np.array(info.get("anytime") or [[0.0, start], [plan.runtime, plan.makespan]])
        at = [anytime_at(curve, share * args.time_limit) / plan.makespan for share in (0.1, 0.5)]
        bound = lower_bound(problem)
        curves[f"{m}x{n}"] = (curve[:, 0] / args.time_limit, curve[:, 1] / bound)
        print(f"{f'{m}x{n}':>8} {build:>7.1f} {plan.runtime:>7.1f} {start:>9.0f} {plan.makespan:>9.0f} "
              f"{plan.makespan / start:>9.3f} {plan.makespan / bound:>10.3f} {at[0]:>6.3f} {at[1]:>6.3f} "
              f"{info['iterations']:>6} {info['moves']:>6} {peak:>8.0f}", flush=True)
    if args.plot:
        _plot(curves, args.plot)
        print(f"wrote {args.plot}")
    return 0


def anytime_at(curve: np.ndarray, t: float) -> float:
    """The best makespan of an anytime ``curve`` ``[k, 2]`` (s, makespan) found by ``t`` s (its first point's
    before then)."""
    found = curve[curve[:, 0] <= t]
    return float(found[-1, 1] if len(found) else curve[0, 1])


def _plot(curves: dict, path: str) -> None:
    """Each size's anytime curve, makespan over the bound (a step line) against the share of the limit used."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4), dpi=120, layout="constrained")
    ax = fig.add_subplot()
    for name, (share, ratio) in curves.items():
        ax.step(np.r_[share, 1.0], np.r_[ratio, ratio[-1]], where="post", label=name)
    ax.set_xlabel("share of the time limit")
    ax.set_ylabel("best makespan / lower bound")
    ax.set_title("best: anytime curves")
    ax.legend(title="regions x UAVs")
    picture = io.BytesIO()
    fig.savefig(picture, format=Path(path).suffix.lstrip(".").lower())
    write_new(path, picture.getvalue())


EXPERIMENT = Experiment(summary="best from 50 to 1000 regions: runtime, memory, makespan vs APPA and a bound",
                        add_arguments=add_arguments, run=run)
