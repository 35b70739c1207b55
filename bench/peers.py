"""``peers``: this project's planners against each other, the exact optimum and OR-Tools, at equal wall time.

On the same generated instances (instance ``k`` of a size is drawn with ``default_rng([seed, regions, uavs,
k])`` and every planner runs with ``seed=k``), side by side in one run:

- ``best`` (planner.search.local_search) at every budget of ``--time-limits``;
- ``appa`` (the paper's planner, its own 200 generations, no limit);
- ``exact`` (subset dynamic programme) up to 14 regions, ``milp`` up to ``--milp-max`` regions (if it is
  registered) under the largest budget times ``--milp-factor``: these give the optimum where it is proved;
- OR-Tools routing at every budget: open routes through a dummy end depot, one transit matrix per vehicle
  (``TF_ijk + TS_ik`` in ms, so the scan time of ``k`` is charged on the arc into it), the same matrices as arc
  costs, a time dimension with a global span cost coefficient of 100 (the standard min-max set-up), regions
  restricted to the vehicles that can scan them, path-cheapest-arc start, guided local search. Its solver
  limit is the budget minus the time spent building the model, so its wall time matches the budget.

``--param PEER.KEY=VALUE`` (repeatable) sets a parameter of a peer for the whole run: for ``best``, ``appa``,
``exact`` and ``milp`` a planner parameter, checked and passed to every ``solve`` of that planner as ``plan
--param`` does (the reference runs of ``best`` too); for ``ortools`` the fields of :class:`OrtoolsParams`. A bad
peer, key or value is refused before any work; the parameters given are printed in the run's first line.

Per size and budget the table gives the mean deviation from the optimum (where known) in %, the mean makespan
ratio to OR-Tools (below 1: shorter than OR-Tools), wins/ties/losses of ``best`` against OR-Tools (ties within
0.01 %) and the mean wall times.

**Headroom.** A ratio to OR-Tools is bounded below by how far OR-Tools is from the optimum, so the table also
gives, per instance averaged over the size, the best-known makespan ``ref`` (the least of the proved optimum,
every plan of this run, the long reference runs of ``--reference-limit`` s: ``best`` with
``--reference-seeds`` seeds and OR-Tools, and the plans stored in ``--references``), ``ref/ort`` (the best ratio
any planner could reach at that budget), ``best/ref`` and ``lb/ref``, where ``lb`` is the strongest lower bound
known (:func:`planner.bounds.lower_bound`, the MILP's dual bound when it ran, the optimum when proved): the
true optimum lies between ``lb`` and ``ref``. ``--update-references`` writes better plans back to the file
(the shipped one, ``bench/data/peers/references.json``, records how each was found); stored plans are
re-evaluated on the regenerated instance and must match their recorded makespan.

OR-Tools is in the optional ``bench`` extra (``pip install -e '.[bench]'``); without it the OR-Tools columns
are left out and the run says so.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bench.experiment import BENCH_EXTRA, Experiment
from bench.ortools_peer import OrtoolsParams, ortools_available, ortools_routes
from mission.errors import MissionError, OptionError, param_option
from mission.model.limits import random_seed
from planner.errors import ParamError
from planner.params import build_params

if TYPE_CHECKING:
    from planner import Problem

#: the longest time a peer is given, s (an hour: OR-Tools holds the interpreter while it solves, so Ctrl-C waits)
MAX_BUDGET_S = 3600.0

TIE = 1e-4
"""Relative makespan difference under which two plans count as a tie."""

REFERENCES = Path(__file__).parent / "data" / "peers" / "references.json"
"""The shipped best-known plans of the benchmark's instances (see the module docstring)."""


PLANNER_PEERS = ("best", "appa", "exact", "milp")
"""The planners of the run that ``--param`` may set."""

PEERS = (*PLANNER_PEERS, "ortools")
"""Every peer ``--param`` names: the planners and OR-Tools."""


@dataclasses.dataclass(frozen=True)
class PeerParams:
    """What ``--param`` sets: per planner the ``KEY: VALUE`` strings given, OR-Tools' options, and the
    ``PEER.KEY=VALUE`` items as the run's header prints them."""

    planners: dict[str, dict[str, str]]
    ortools: OrtoolsParams
    given: tuple[str, ...] = ()

    def of(self, planner: str) -> dict[str, str] | None:
        """``planner``'s parameters for :func:`planner.solve` (None when none were given)."""
        return self.planners.get(planner) or None

    def label(self, peer: str) -> str:
        """`` (KEY=VALUE ...)`` of ``peer``'s given parameters, for a plan's recorded source; '' if none."""
        items = [item.partition(".")[2] for item in self.given if item.startswith(f"{peer}.")]
        return f" ({' '.join(items)})" if items else ""


def parse_peer_params(items, *, idle: dict[str, str] | None = None) -> PeerParams:
    """The ``--param`` items (``"PEER.KEY=VALUE"`` texts, or ``(PEER.KEY, VALUE)`` pairs) checked before any work.

    Planner parameters are checked by :func:`planner.registry.check_input`, as ``plan --param``'s are;
    OR-Tools' by :class:`OrtoolsParams`. ``idle`` gives, per peer this run never runs, why (its parameters would
    do nothing, so they are refused). Raises :class:`OptionError` naming the option.
    """
    from planner.registry import check_input

    planners: dict[str, dict[str, str]] = {}
    ortools: dict[str, str] = {}
    for item in items:
        if isinstance(item, str):
            key, equals, value = item.partition("=")
            if not equals or not key.strip():
                raise OptionError("--param", f"expected PEER.KEY=VALUE, got {item!r}")
            key, value = key.strip(), value.strip()
        else:
            key, value = item
        peer, sep, name = key.partition(".")
        if not sep or not name or peer not in PEERS:
            raise OptionError(f"--param {key}", f"expected PEER.KEY=VALUE with PEER one of {', '.join(PEERS)}")
        if idle and peer in idle:
            raise OptionError(f"--param {key}", f"{peer} does not run ({idle[peer]}), so it would do nothing")
        if peer == "ortools":
            ortools[name] = value.upper() if name in ("first_solution", "metaheuristic") else value
        else:
            planners.setdefault(peer, {})[name] = value
    for peer, params in planners.items():
        try:
            check_input(peer, params=params)
        except ParamError as exc:
            raise param_option(exc, f"--param {peer}.") from None
        except ValueError as exc:  # a planner that is not registered here (milp without its solver)
            raise OptionError(f"--param {peer}.{next(iter(params))}", str(exc)) from None
    if ortools and not ortools_available():
        raise OptionError(f"--param ortools.{next(iter(ortools))}", f"OR-Tools is not installed ({BENCH_EXTRA})")
    try:
        options = build_params(OrtoolsParams, ortools)
    except ParamError as exc:
        raise param_option(exc, "--param ortools.") from None
    given = tuple(f"{peer}.{name}={value}" for peer, params in planners.items() for name, value in params.items())
    given += tuple(f"ortools.{name}={value}" for name, value in ortools.items())
    return PeerParams(planners, options, given)


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="8x3,10x4,12x4,20x4,30x6,40x6,50x8",
                        help="comma-separated REGIONSxUAVS sizes (default %(default)s)")
    parser.add_argument("--instances", type=int, default=5, help="instances per size (default 5)")
    parser.add_argument("--time-limits", default="0.5,1", help="comma-separated budgets, s (default %(default)s)")
    parser.add_argument("--area-ratio", type=float, default=0.02, help="system area ratio u (default 0.02)")
    parser.add_argument("--drag", type=float, default=0.9, help="system drag factor d (default 0.9)")
    parser.add_argument("--unscannable", type=float, default=0.0,
                        help="fraction of (UAV, region) pairs with V_ij = 0 (default 0)")
    parser.add_argument("--milp-max", type=int, default=10,
                        help="run the MILP (if registered) up to this many regions (default 10; 0: never)")
    parser.add_argument("--milp-factor", type=float, default=30.0,
                        help="MILP time limit = largest budget x this (default 30)")
    parser.add_argument("--seed", type=random_seed, default=0, help="grid seed (default 0)")
    parser.add_argument("--ortools-limit", type=float, default=0.0,
                        help="give OR-Tools this many s at every budget instead of the budget itself (default 0: the "
                             "budget), e.g. best at 2 s against OR-Tools at 120 s")
    parser.add_argument("--reference-limit", type=float, default=0.0,
                        help="per instance, also run best (each of --reference-seeds) and OR-Tools this many s "
                             "for the best-known reference (default 0: none)")
    parser.add_argument("--reference-seeds", type=int, default=2,
                        help="seeds of the long best runs (default 2; they are 1000 + i, not the budget runs')")
    parser.add_argument("--references", default=str(REFERENCES),
                        help="JSON file of best-known plans per instance (default: the shipped one)")
    parser.add_argument("--per-instance", action="store_true",
                        help="also print each instance's reference, bound and makespans")
    parser.add_argument("--update-references", action="store_true",
                        help="write better plans found by this run back to --references")
    parser.add_argument("--param", action="append", default=[], metavar="PEER.KEY=VALUE",
                        help="a peer's parameter for the whole run, repeatable; PEER: best, appa, exact, milp (their "
                             "planner parameters, as plan --param) or ortools (first_solution: a "
                             "FirstSolutionStrategy name, default PATH_CHEAPEST_ARC; metaheuristic: a "
                             "LocalSearchMetaheuristic name, default GUIDED_LOCAL_SEARCH; span_coefficient: the "
                             "global span cost coefficient, default 100), e.g. --param best.patience=50 "
                             "--param ortools.metaheuristic=TABU_SEARCH")


def parse_sizes(text: str, tables: int | None = 1) -> list[tuple[int, int]]:
    """``--sizes`` REGIONSxUAVS items as ``(regions, uavs)``; an instance that would hold ``tables`` cost tables
    of its size at once (None: not checked here) that cannot fit in memory is refused before any is built
    (:func:`mission.stages.memory.tables_too_big`)."""
    from mission.stages.memory import tables_too_big

    sizes = []
    for item in text.split(","):
        regions, sep, uavs = item.strip().lower().partition("x")
        if not sep or not regions.isdigit() or not uavs.isdigit():
            raise OptionError("--sizes", f"expected REGIONSxUAVS items like 20x4, got {item!r}")
        if int(regions) < 1 or int(uavs) < 1:
            raise OptionError("--sizes", f"expected at least one region and one UAV, got {item!r}")
        sizes.append((int(regions), int(uavs)))
    for m, n in sizes if tables is not None else ():
        why = tables_too_big(n, m, tables, "the instances' costs")
        if why is not None:
            raise OptionError("--sizes", f"{why}: bench smaller sizes")
    return sizes


def instance_key(m: int, n: int, k: int, args) -> str:
    """The name of instance ``k`` of a size under the generator options of ``args`` in a references file."""
    return (f"{m}x{n}/{k} u={args.area_ratio:g} d={args.drag:g} unscannable={args.unscannable:g} "
            f"seed={args.seed}")


def load_references(path: str) -> dict:
    """The ``instances`` of a references file (``{key: {"makespan_s", "routes", "source"}}``); {} if absent."""
    file = Path(path)
    if not file.exists():
        return {}
    try:
        data = json.loads(file.read_text())
        instances = data["instances"]
        if not isinstance(instances, dict):
            raise TypeError
    except (ValueError, KeyError, TypeError) as exc:
        raise MissionError(f"{path}: instances: not a references file ({exc})") from None
    return instances


def stored_reference(problem: Problem, entry: dict | None, path: str, key: str) -> float | None:
    """The stored plan's makespan, s, checked by the evaluator on ``problem``; None without an entry."""
    from planner import makespan, normalise_routes

    if entry is None:
        return None
    try:
        routes = normalise_routes(problem, entry["routes"])
        recorded = float(entry["makespan_s"])
    except (KeyError, TypeError, ValueError) as exc:
        raise MissionError(f"{path}: {key}: not a valid plan of this instance ({exc})") from None
    value = makespan(problem, routes)
    if abs(value - recorded) > 1e-6 * max(1.0, recorded):
        raise MissionError(f"{path}: {key}: recorded makespan {recorded:.3f} s, its routes take {value:.3f} s")
    return value


def save_references(path: str, instances: dict) -> None:
    """Write ``instances`` to the references file ``path`` (sorted, so diffs stay small)."""
    file = Path(path)
    file.parent.mkdir(parents=True, exist_ok=True)
    entries = ",\n".join(f"  {json.dumps(key)}: {json.dumps(value)}" for key, value in sorted(instances.items()))
    text = ('{"about": "best-known plans of bench peers\' generated instances (bench/peers.py)",\n'
            f' "instances": {{\n{entries}\n }}\n}}')
    temporary = file.with_suffix(".tmp")
    temporary.write_text(text + "\n")
    temporary.replace(file)


def _text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def _mean(values) -> str:
    values = [v for v in values if v is not None and np.isfinite(v)]
    return f"{np.mean(values):.3f}" if values else "-"


def _deviations(rows, key: str) -> list[float | None]:
    """Per row, ``key``'s deviation from the proven optimum, %; None where either is unknown."""
    return [100 * (x[key] - x["optimum"]) / x["optimum"]
            if x["optimum"] is not None and x[key] is not None else None for x in rows]


def _ratios(rows, key: str) -> list[float | None]:
    """Per row, ``key``'s makespan over OR-Tools'; None where OR-Tools has none."""
    return [x[key] / x["ortools"] if x["ortools"] else None for x in rows]


def _ratio_to(rows, key: str, to: str) -> list[float | None]:
    """Per row, ``key`` over ``to``; None where either is unknown."""
    return [x[key] / x[to] if x[key] is not None and x[to] else None for x in rows]


def run(args) -> int:
    from planner import PLANNERS, makespan, solve
    from planner.bounds import lower_bound
    from planner.exact import MAX_REGIONS
    from planner.instances import InstanceSpec, random_instance

    sizes = parse_sizes(args.sizes, tables=2)  # the instance's table and OR-Tools' integer matrices
    try:
        budgets = [float(t) for t in args.time_limits.split(",") if t.strip()]
    except ValueError:
        budgets = []
    # (NaN passed the old min(budgets) <= 0; inf overflowed OR-Tools' milliseconds, and a day ignored Ctrl-C)
    if not budgets or not all(0 < t <= MAX_BUDGET_S for t in budgets):
        raise MissionError(f"--time-limits: expected seconds in (0, {MAX_BUDGET_S:g}], e.g. 0.5,1")
    if not (0 <= args.reference_limit <= MAX_BUDGET_S and args.reference_seeds >= 0
            and 0 <= args.ortools_limit <= MAX_BUDGET_S and 0 < args.milp_factor < math.inf):
        raise MissionError(f"--reference-limit, --ortools-limit: expected seconds in [0, {MAX_BUDGET_S:g}]; "
                           "--reference-seeds a count >= 0; --milp-factor a positive number")
    has_ortools = ortools_available()
    has_milp = "milp" in PLANNERS and args.milp_max > 0
    idle = {}
    if not any(m <= MAX_REGIONS for m, _ in sizes):
        idle["exact"] = f"no size has at most {MAX_REGIONS} regions"
    if not has_milp:
        idle["milp"] = "--milp-max 0" if "milp" in PLANNERS else "planner 'milp' not registered"
    elif not any(m <= args.milp_max for m, _ in sizes):
        idle["milp"] = f"no size has at most --milp-max {args.milp_max} regions"
    params = parse_peer_params(args.param, idle=idle)
    references = load_references(args.references)
    used = f", params {' '.join(params.given)}" if params.given else ""
    print(f"peers: {args.instances} instances per size, u={args.area_ratio}, d={args.drag}, "
          f"unscannable={args.unscannable}, grid seed {args.seed}{used}")
    if not has_ortools:
        print(f"OR-Tools is NOT installed ({BENCH_EXTRA}): its columns are left out")
    if not has_milp:
        print("MILP not run (planner 'milp' not registered or --milp-max 0)")
    against = f"{args.ortools_limit:g} s" if args.ortools_limit else "the same budget"
    print("opt: instances with a proved optimum, hit: of those, where best found it; "
          "dev %: mean deviation from the proved optimum (exact, or MILP at optimal status); "
          f"ratio: mean makespan / OR-Tools' at {against}; W/T/L: best vs OR-Tools; ref: best-known "
          "makespan, lb: lower bound (the optimum lies in [lb, ref])")
    header = (f"{'size':>6} {'budget':>6} {'opt':>4} {'hit':>4} {'dev appa':>8} {'dev best':>8} {'dev ort':>8} "
              f"{'best/ort':>8} {'appa/ort':>8} {'W/T/L':>7} {'s best':>6} {'s ort':>6} {'s exact':>7} {'s milp':>6}"
              f" {'ref/ort':>7} {'best/ref':>8} {'lb/ref':>6}")
    print(header)
    per_size = []
    for m, n in sizes:
        spec = InstanceSpec(regions=m, uavs=n, area_ratio=args.area_ratio, drag=args.drag,
                            unscannable=args.unscannable)
        rows = {b: [] for b in budgets}
        per_size.append(((m, n), rows))
        for k in range(args.instances):
            problem = random_instance(spec, np.random.default_rng([args.seed, m, n, k])).problem()
            key = instance_key(m, n, k, args)
            known = stored_reference(problem, references.get(key), args.references, key)
            found = []  # (makespan s, routes, how it was found) of every plan of this run

            def keep(plan_routes, source, problem=problem, found=found):
                span = makespan(problem, plan_routes)
                found.append((span, [list(map(int, r)) for r in plan_routes], source))
                return span

            optimum, exact_s, milp_s = None, None, None
            bound, bound_source = lower_bound(problem), "planner.bounds.lower_bound"
            if m <= MAX_REGIONS:
                plan = solve(problem, "exact", seed=k, params=params.of("exact"))
                optimum, exact_s = plan.makespan, plan.runtime
                keep(plan.routes, "exact (proved optimal)")
            if has_milp and m <= args.milp_max:
                limit = max(budgets) * args.milp_factor
                plan = solve(problem, "milp", seed=k, time_limit=limit, params=params.of("milp"))
                milp_s = plan.runtime
                keep(plan.routes, f"milp {limit:g} s ({plan.status}){params.label('milp')}")
                milp_bound = float(plan.extras.get("milp", {}).get("bound_s", 0.0))
                if milp_bound > bound:
                    bound, bound_source = milp_bound, f"milp {limit:g} s dual bound"
                if plan.status == "optimal" and optimum is None:
                    optimum = plan.makespan
            appa_span = keep(solve(problem, "appa", seed=k, params=params.of("appa")).routes,
                             f"appa{params.label('appa')}")
            for seed in range(args.reference_seeds if args.reference_limit > 0 else 0):
                plan = solve(problem, "best", seed=1000 + seed, time_limit=args.reference_limit,
                             params=params.of("best"))
                keep(plan.routes, f"best {args.reference_limit:g} s seed {1000 + seed}{params.label('best')}")
            if has_ortools and args.reference_limit > 0:
                routes = ortools_routes(problem, args.reference_limit, params.ortools)
                if routes is not None:
                    keep(routes, f"ortools {args.reference_limit:g} s{params.label('ortools')}")
            ortools_runs = {}  # per OR-Tools budget its makespan and seconds: with --ortools-limit, one run for all
            for budget in budgets:
                plan = solve(problem, "best", seed=k, time_limit=budget, params=params.of("best"))
                keep(plan.routes, f"best {budget:g} s seed {k}{params.label('best')}")
                ort_span, ort_s = None, None
                if has_ortools:
                    ort_budget = args.ortools_limit or budget
                    if ort_budget not in ortools_runs:
                        started = time.perf_counter()
                        routes = ortools_routes(problem, ort_budget, params.ortools)
                        ortools_runs[ort_budget] = (
                            keep(routes, f"ortools {ort_budget:g} s{params.label('ortools')}")
                            if routes is not None else None, time.perf_counter() - started)
                    ort_span, ort_s = ortools_runs[ort_budget]
                rows[budget].append({"optimum": optimum, "appa": appa_span, "best": plan.makespan,
                                     "ortools": ort_span, "s_best": plan.runtime, "s_ort": ort_s,
                                     "s_exact": exact_s, "s_milp": milp_s})
            span, routes, source = min(found, key=lambda item: item[0])
            entry = dict(references.get(key, {}))
            if optimum is not None:
                bound, bound_source = optimum, "proved optimum"
            if known is not None and known <= span:
                span = known
            else:
                entry.update(makespan_s=round(span, 6), routes=routes, source=source)
            if bound > float(entry.get("lower_bound_s", 0.0)):
                entry.update(lower_bound_s=round(bound, 6), bound_source=bound_source)
            bound = min(float(entry["lower_bound_s"]), span)
            if args.update_references and entry != references.get(key):
                references[key] = entry
                save_references(args.references, references)
            for budget in budgets:
                rows[budget][-1].update(reference=span, bound=bound)
        for budget in budgets:
            r = rows[budget]
            dev = {key: _mean(_deviations(r, key)) for key in ("appa", "best", "ortools")}
            ratio = {key: _mean(_ratios(r, key)) for key in ("best", "appa")}
            known = sum(x["optimum"] is not None for x in r)
            if has_ortools:
                diff = [(x["best"] - x["ortools"]) / x["ortools"] for x in r if x["ortools"]]
                wtl = f"{sum(d < -TIE for d in diff)}/{sum(abs(d) <= TIE for d in diff)}/{sum(d > TIE for d in diff)}"
            else:
                wtl = "-"
            hits = sum(x["optimum"] is not None and x["best"] <= x["optimum"] * (1 + 1e-6) for x in r)
            print(f"{f'{m}x{n}':>6} {budget:>6g} {known:>4} {hits:>4} {dev['appa']:>8} {dev['best']:>8} "
                  f"{dev['ortools']:>8} {ratio['best']:>8} {ratio['appa']:>8} {wtl:>7} "
                  f"{_mean(x['s_best'] for x in r):>6} {_mean(x['s_ort'] for x in r):>6} "
                  f"{_mean(x['s_exact'] for x in r):>7} {_mean(x['s_milp'] for x in r):>6} "
                  f"{_mean(_ratio_to(r, 'reference', 'ortools')):>7} {_mean(_ratio_to(r, 'best', 'reference')):>8} "
                  f"{_mean(_ratio_to(r, 'bound', 'reference')):>6}", flush=True)
    if args.per_instance:
        print("per instance, s: reference (best known), lower bound, then best and OR-Tools at each budget")
        for (m, n), size_rows in per_size:
            for k in range(args.instances):
                runs = " ".join(f"{size_rows[b][k]['best']:.1f}/{_text(size_rows[b][k]['ortools'])}" for b in budgets)
                print(f"  {m}x{n}/{k} ref {size_rows[budgets[0]][k]['reference']:.1f} "
                      f"lb {size_rows[budgets[0]][k]['bound']:.1f} best/ort {runs}")
    return 0


EXPERIMENT = Experiment(summary="best, appa, exact, milp and OR-Tools side by side at equal wall time",
                        add_arguments=add_arguments, run=run)
