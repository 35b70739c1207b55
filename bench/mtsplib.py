"""``mtsplib``: the min-max multiple TSP benchmark (mTSPLib) solved by a planner of this project.

mTSPLib (Necula et al., ICTAI 2015) takes the TSPLIB instances eil51, berlin52, eil76 and rat99 with m = 2, 3,
5 and 7 salesmen: every salesman leaves node 1 (the depot) and returns to it, every other node is visited once,
and the longest tour is minimised, with Euclidean distances not rounded. Here that is a :class:`Problem` with
m identical UAVs of speed 1, the cities as regions of zero area (no scan time) and the ``landed`` objective (the
return leg counted: closed tours), so a makespan in s is a tour length in the file's units.

Per instance and m the table gives the planner's value, the best-known value of ``DIR/best_known.csv`` (with its
status: see ``bench/data/mtsplib/README.md``), the gap in % and the lower bound twice the distance to the
farthest city, which every plan must reach (checked: a value below it is a bug). ``--tours FILE.json`` writes
every row's tours (TSPLIB node numbers, each from node 1 back to it) with its value, so that a value below a
best-known can be checked by anyone. ``--seeds N`` runs every row with the seeds ``--seed`` .. ``--seed + N - 1``:
a row then gives its mean value and gap and its worst seed's gap, and the summary the mean and the worst over
every run.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from bench.experiment import Experiment
from mission.errors import MissionError, OptionError, ScenarioError, param_option
from mission.model.limits import MAX_SEED, MAX_UAVS, random_seed

DATA = Path(__file__).parent / "data" / "mtsplib"
"""The shipped instances and best-known values."""
SALESMEN = (2, 3, 5, 7)
#: at most this many seeds a row (``--seeds``)
MAX_SEEDS = 100


def mtsp_problem(coords: np.ndarray, salesmen: int):
    """The min-max mTSP on ``[N, 2]`` coordinates (node 0 the depot) with ``salesmen`` closed tours."""
    from planner import Problem

    m = coords.shape[0] - 1
    ones = np.ones(salesmen)
    return Problem(positions=coords, area=np.zeros(m), max_speed=ones, scan_width=ones,
                   scan_speed=np.ones((salesmen, m)), objective="landed")


def lower_bound(coords: np.ndarray) -> float:
    """Twice the distance from the depot to the farthest city: some tour goes there and back."""
    return float(2 * np.linalg.norm(coords[1:] - coords[0], axis=1).max())


def read_best_known(path: Path) -> dict[tuple[str, int], tuple[float | None, str]]:
    """``(instance, salesmen) -> (value or None, status)`` from a ``best_known.csv``; empty if there is none."""
    if not path.exists():
        return {}
    from mission.inputs.files import read_text

    out = {}
    rows = csv.DictReader(read_text(path).splitlines())
    for number, row in enumerate(rows, 2):
        try:
            value = float(row["best_known"]) if row.get("best_known") else None
            out[(row["instance"], int(row["salesmen"]))] = (value, row.get("status") or "")
        except (KeyError, TypeError, ValueError):
            raise ScenarioError(str(path), f"line {number}", "expected instance,salesmen,best_known,... columns") \
                from None
    return out


def add_arguments(parser) -> None:
    parser.add_argument("dir", nargs="?", default=str(DATA), metavar="DIR",
                        help="folder of TSPLIB .tsp files and best_known.csv (default: the shipped mTSPLib set)")
    parser.add_argument("--time-limit", type=float, default=10.0, help="per instance and m, s (default 10)")
    parser.add_argument("--salesmen", default="2,3,5,7", help="comma-separated m (default %(default)s)")
    parser.add_argument("--instances", default="", help="comma-separated instance names (default: all in DIR)")
    parser.add_argument("--planner", default="best", help="planner (default best)")
    parser.add_argument("--seed", type=random_seed, default=0, help="planner seed (default 0)")
    parser.add_argument("--seeds", type=int, default=1, metavar="N",
                        help="run every row with N seeds from --seed on: mean and worst gap (default 1)")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="planner parameter, repeatable, as plan --param (e.g. --param population=0)")
    parser.add_argument("--tours", metavar="FILE.json", help="also write every row's tours and value there")


def run(args) -> int:
    from bench.tsplib import read_tsplib
    from planner import solve

    folder = Path(args.dir)
    if not folder.is_dir():
        raise MissionError(f"{folder}: not a folder of TSPLIB files")
    if not 0 < args.time_limit < math.inf:
        raise OptionError("--time-limit", f"expected positive seconds, got {args.time_limit:g}")
    try:
        salesmen = [int(v) for v in args.salesmen.split(",") if v.strip()]
    except ValueError:
        raise OptionError("--salesmen", f"expected comma-separated integers, got {args.salesmen!r}") from None
    if not salesmen or min(salesmen) < 1 or max(salesmen) > MAX_UAVS:
        # (a million salesmen took 22 GB: the problem's table is salesmen x nodes x nodes)
        raise OptionError("--salesmen", f"expected integers from 1 to {MAX_UAVS}, a fleet's most")
    if not 1 <= args.seeds <= MAX_SEEDS:
        raise OptionError("--seeds", f"expected 1 to {MAX_SEEDS} seeds, got {args.seeds}")
    seeds = list(range(args.seed, args.seed + args.seeds))
    if seeds[-1] > MAX_SEED:
        raise OptionError("--seeds", f"the last seed {seeds[-1]} is beyond {MAX_SEED}")
    wanted = {v.strip() for v in args.instances.split(",") if v.strip()}
    files = sorted(p for p in folder.glob("*.tsp") if not wanted or p.stem in wanted)
    if not files:
        raise MissionError(f"{folder}: no .tsp files" + (f" named {', '.join(sorted(wanted))}" if wanted else ""))
    instances = [read_tsplib(p) for p in files]  # every file read (and refused) before any planning
    known = read_best_known(folder / "best_known.csv")
    params = planner_params(args.planner, args.param)
    if args.tours:
        from mission.formats.output import refuse_foreign

        refuse_foreign(Path(args.tours).parent, [Path(args.tours).name])
    several = len(seeds) > 1
    print(f"mtsplib: planner {args.planner}, {args.time_limit:g} s per instance and m, "
          + (f"seeds {seeds[0]}-{seeds[-1]}" if several else f"seed {seeds[0]}")
          + "; closed tours from node 1, Euclidean distances not rounded")
    print(f"{'instance':>10} {'m':>2} {'mean value' if several else 'value':>10} {'best known':>10} {'status':>11} "
          f"{'gap %':>7} " + (f"{'worst %':>7} " if several else "") + f"{'bound':>9} {'s':>6}")
    gaps, tours, worst_run = [], [], None
    for name, coords in instances:
        bound = lower_bound(coords)
        for m in salesmen:
            value, status = known.get((name, m), (None, "missing"))
            values, runtimes = [], []
            for seed in seeds:
                plan = solve(mtsp_problem(coords, m), args.planner, seed=seed, time_limit=args.time_limit,
                             params=params or None)
                if plan.makespan < bound * (1 - 1e-9):
                    raise RuntimeError(f"{name} m={m}: value {plan.makespan} below the lower bound {bound}")
                values.append(plan.makespan)
                runtimes.append(plan.runtime)
                tours.append({"instance": name, "salesmen": m, "seed": seed, "value": plan.makespan,
                              "best_known": value, "status": status,
                              "below_best_known": bool(value and plan.makespan < value - 1e-9),
                              "tours": [[1, *(k + 2 for k in route), 1] for route in plan.routes]})
            row_gaps = [100 * (v - value) / value for v in values] if value else []
            gaps.extend(row_gaps)
            if row_gaps and (worst_run is None or max(row_gaps) > worst_run[0]):
                worst_run = (max(row_gaps), name, m, seeds[int(np.argmax(row_gaps))])
            gap, worst = (f"{np.mean(row_gaps):.2f}", f"{max(row_gaps):.2f}") if row_gaps else ("-", "-")
            print(f"{name:>10} {m:>2} {np.mean(values):>10.2f} {value if value else '-':>10} {status:>11} "
                  f"{gap:>7} " + (f"{worst:>7} " if several else "") + f"{bound:>9.2f} {np.mean(runtimes):>6.1f}",
                  flush=True)
    if gaps:
        runs = f" ({len(gaps)} runs of {len(seeds)} seeds)" if several else ""
        print(f"mean gap {np.mean(gaps):.2f} % over {len(gaps) // len(seeds)} instances with a best-known "
              f"value{runs}")
        if several:
            print(f"worst run {worst_run[0]:+.2f} % ({worst_run[1]} m={worst_run[2]}, seed {worst_run[3]})")
    if args.tours:
        write_tours(Path(args.tours), tours)
        below = sum(t["below_best_known"] for t in tours)
        print(f"wrote {args.tours}: the tours of {len(tours)} rows ({below} below their best-known value)")
    return 0


def planner_params(planner: str, items) -> dict[str, str]:
    """``--param`` items (``KEY=VALUE`` texts) for ``planner``, checked before any work as ``plan --param``'s are."""
    from planner.errors import ParamError
    from planner.registry import check_input

    params = {}
    for item in items:
        key, equals, value = item.partition("=")
        if not equals or not key.strip():
            raise OptionError("--param", f"expected KEY=VALUE, got {item!r}")
        params[key.strip()] = value.strip()
    try:
        check_input(planner, params=params)
    except ParamError as exc:
        raise param_option(exc) from None
    return params


def write_tours(path: Path, rows: list[dict]) -> None:
    """``rows`` (instance, salesmen, value, best-known, tours of TSPLIB node numbers) as JSON at ``path``, staged
    and renamed into place (recorded in its folder's manifest)."""
    import json

    from mission.formats.output import no_file, staged_directory, write_checked

    document = {"distances": "Euclidean, not rounded", "rows": rows}
    with staged_directory(path.parent, replaces=no_file) as staging:
        write_checked(staging / path.name, (json.dumps(document, indent=1) + "\n").encode("utf-8"))


EXPERIMENT = Experiment(summary="min-max mTSP on mTSPLib (TSPLIB files, closed tours): value, best known, gap",
                        add_arguments=add_arguments, run=run)
