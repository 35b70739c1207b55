"""Flight-time costs against the paper's: how far each plan's predicted makespan is from its simulated flight,
and how much sooner the flight-time plans fly.

Every scenario (the shipped ones and generated field scenarios) is planned for each objective with
``costs="paper"`` and ``costs="flight"`` by the same planner and time limit through
:func:`mission.pipeline.plan_mission`, which also flies the missions through the simulator. Per scenario and
objective a row reports the predicted and simulated makespans of both cost models, the prediction error
``(predicted - simulated) / simulated`` in %, the worst per-UAV finish error in % and the simulated makespan
ratio flight / paper. The summary gives mean and max absolute errors and the mean ratio per set and objective.
Last, the flight-time cost build (:class:`mission.stages.costs.FlightCosts` plus ``.problem()``) is timed on a
generated scenario of 50 fields and 8 UAVs.
"""

from __future__ import annotations

import csv
import io
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bench.experiment import Experiment, markdown
from mission.errors import MissionError
from mission.model.limits import MAX_REGIONS, MAX_UAVS, random_seed

if TYPE_CHECKING:
    from mission.formats.plan_file import PlanFile
    from mission.model.scenario import Scenario
    from planner.instances import InstanceSpec

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
#: the issue's targets: predicted within 2 % of simulated, every UAV within 3 %, flight plans 5 % faster
TARGET_ERROR_PCT, TARGET_UAV_ERROR_PCT, TARGET_RATIO = 2.0, 3.0, 0.95
#: size of the cost-build timing and its target, s
BUILD_REGIONS, BUILD_UAVS, BUILD_TARGET_S = 50, 8, 2.0
#: default field area range of the generated scenarios, ha (``generate --shapes``'s)
AREA_RANGE_HA = (2.0, 40.0)
#: the objectives (:data:`mission.model.scenario.OBJECTIVES`; the mission layer is imported only to run)
OBJECTIVES = ("scanned", "landed")
#: default field and UAV count ranges of the generated scenarios (fields kept small so a run takes ~10 min)
REGIONS, UAVS = (5, 10), (2, 6)
#: the cost models in table order (the ratio is the second's over the first's)
MODELS = ("paper", "flight")
COLUMNS = ("scenario", "set", "regions", "uavs", "objective", "planner", "time_limit_s",
           *(f"{c}_{m}" for c in MODELS for m in ("predicted_s", "simulated_s", "error_pct", "uav_error_pct",
                                                  "min_coverage_pct", "plan_s")),
           "ratio")


def add_arguments(parser) -> None:
    parser.add_argument("--planner", default="best", help="planner of both cost models (default best)")
    parser.add_argument("--time-limit", type=float, default=1.0, metavar="S",
                        help="planner wall-clock limit per plan, s (covers flight costs' correction rounds; "
                             "default 1)")
    parser.add_argument("--count", type=int, default=20,
                        help="generated field scenarios (default 20), field and UAV counts drawn per scenario")
    parser.add_argument("--regions", type=int, nargs=2, default=REGIONS, metavar=("LO", "HI"),
                        help=f"field count range of the generated scenarios (default {REGIONS[0]} {REGIONS[1]}, "
                             "so that a default run takes about 10 minutes on 2 busy cores: every field costs "
                             "a sweep direction search per plan; the issue's set is --regions 5 30 "
                             "--both-objectives, about an hour)")
    parser.add_argument("--uavs", type=int, nargs=2, default=UAVS, metavar=("LO", "HI"),
                        help=f"UAV count range of the generated scenarios (default {UAVS[0]} {UAVS[1]})")
    parser.add_argument("--area-range", type=float, nargs=2, default=AREA_RANGE_HA, metavar=("LO", "HI"),
                        help=f"field area range of the generated scenarios, ha (default {AREA_RANGE_HA[0]:g} "
                             f"{AREA_RANGE_HA[1]:g})")
    parser.add_argument("--both-objectives", action="store_true",
                        help="plan every generated scenario for every objective (default: generated scenario k "
                             "for the k-th objective in turn; shipped scenarios always for every objective)")
    parser.add_argument("--scenarios", type=Path, nargs="*", default=None, metavar="FILE",
                        help="shipped scenarios to include (default scenarios/*.yaml; none with an empty list)")
    parser.add_argument("--costs", nargs="+", choices=MODELS, default=list(MODELS),
                        help="cost models to compare (default both; the ratio needs both)")
    parser.add_argument("--objectives", nargs="+", choices=OBJECTIVES, default=list(OBJECTIVES),
                        help="objectives (default both)")
    parser.add_argument("--seed", type=random_seed, default=0,
                        help="seed of the first generated scenario and of every plan (default 0)")
    parser.add_argument("--no-build", dest="build", action="store_false",
                        help="skip the timing of the 50-field, 8-UAV cost build")
    parser.add_argument("--csv", type=Path, default=None, metavar="FILE", help="also write the rows to FILE")


def generated_specs(count: int, seed: int, regions=REGIONS, uavs=UAVS) -> list[tuple[int, InstanceSpec]]:
    """``(seed, spec)`` of the generated scenarios: field and UAV counts uniform in the ranges, drawn from
    ``default_rng([seed, k])`` for scenario ``k``, whose own seed is ``seed + k``."""
    from planner.instances import InstanceSpec

    out = []
    for k in range(count):
        rng = np.random.default_rng([seed, k])
        out.append((seed + k, InstanceSpec(regions=int(rng.integers(regions[0], regions[1] + 1)),
                                           uavs=int(rng.integers(uavs[0], uavs[1] + 1)))))
    return out


def scenario_row(scenario: Scenario, kind: str, objective: str, costs, *, planner: str,
                 time_limit: float | None, seed: int) -> dict:
    """One benchmark row: ``scenario`` planned and simulated for ``objective`` with each cost model."""
    from mission.pipeline import plan_mission
    from mission.stages.missions import forget_sweeps

    row = {"scenario": scenario.name, "set": kind, "regions": len(scenario.regions), "uavs": len(scenario.uavs),
           "objective": objective, "planner": planner, "time_limit_s": time_limit}
    for model in costs:
        forget_sweeps()  # each model's time from nothing, not from the sweeps the previous one searched
        start = time.perf_counter()
        result = plan_mission(scenario, planner=planner, costs=model, objective=objective, seed=seed,
                              time_limit=time_limit)
        elapsed = time.perf_counter() - start
        plan = result.plan_file
        predicted, simulated = plan.makespan_s, plan.sim.makespan_s
        row[f"{model}_predicted_s"] = predicted
        row[f"{model}_simulated_s"] = simulated
        row[f"{model}_error_pct"] = _error_pct(predicted, simulated)
        row[f"{model}_uav_error_pct"] = worst_uav_error_pct(plan, objective)
        row[f"{model}_min_coverage_pct"] = 100 * min(plan.sim.coverage.values())
        row[f"{model}_plan_s"] = elapsed
    if all(f"{c}_simulated_s" in row for c in ("paper", "flight")):
        row["ratio"] = row["flight_simulated_s"] / row["paper_simulated_s"]
    return row


def worst_uav_error_pct(plan: PlanFile, objective: str) -> float:
    """The per-UAV finish error ``(predicted - simulated) / simulated`` in % of largest magnitude, over the
    UAVs that fly (the simulated finish: the last sweep, or with ``landed`` the disarm), of a simulated plan."""
    simulated = {u.id: u.landed_s if objective == "landed" else u.finish_s for u in plan.sim.uavs}
    errors = [_error_pct(u.finish_s, simulated[u.id]) for u in plan.uavs if u.order]
    return max(errors, key=abs) if errors else 0.0


def _error_pct(predicted: float, simulated: float) -> float:
    return 100 * (predicted - simulated) / simulated if simulated > 0 else 0.0


def summary_rows(rows: list[dict], costs) -> list[dict]:
    """Per set (shipped, generated, all) and objective (each, and ``both``): mean and max absolute errors and
    the mean ratio."""
    out = []
    objectives = sorted({r["objective"] for r in rows})
    for kind in ("shipped", "generated", "all"):
        for objective in objectives + (["both"] if len(objectives) > 1 else []):
            group = [r for r in rows if objective in ("both", r["objective"]) and kind in ("all", r["set"])]
            if not group:
                continue
            entry = {"set": kind, "objective": objective, "scenarios": len(group)}
            for model in costs:
                errors = [abs(r[f"{model}_error_pct"]) for r in group]
                uav = [abs(r[f"{model}_uav_error_pct"]) for r in group]
                entry[f"{model}_mean_error_pct"] = float(np.mean(errors))
                entry[f"{model}_max_error_pct"] = float(np.max(errors))
                entry[f"{model}_max_uav_error_pct"] = float(np.max(uav))
            ratios = [r["ratio"] for r in group if "ratio" in r]
            if ratios:
                entry["mean_ratio"] = float(np.mean(ratios))
            out.append(entry)
    return out


def time_cost_build(seed: int) -> tuple[float, float, int, int]:
    """Wall seconds of ``FlightCosts(scenario)`` and of ``.problem()`` on a generated scenario of
    :data:`BUILD_REGIONS` fields and :data:`BUILD_UAVS` UAVs (2-40 ha), and how many of its scanning
    (UAV, region) pairs the build timed exactly, of how many."""
    from bench.generated import field_scenario
    from mission.inputs.generate import FieldSpec
    from mission.stages.costs import FlightCosts
    from planner.instances import InstanceSpec

    scenario = field_scenario(InstanceSpec(regions=BUILD_REGIONS, uavs=BUILD_UAVS), FieldSpec(), seed)
    start = time.perf_counter()
    model = FlightCosts(scenario)
    built = time.perf_counter()
    model.problem()
    problem_s = time.perf_counter() - built
    pairs = [(i, k) for i, u in enumerate(scenario.uavs) for k, r in enumerate(scenario.regions)
             if u.id in r.scan_speed]
    exact = sum(model.patterns[i][k].exact for i, k in pairs)
    return built - start, problem_s, exact, len(pairs)


def _pct(value) -> str:
    return "-" if value is None else f"{value:+.1f}"


def _seconds(value) -> str:
    return "-" if value is None else f"{value:.0f}"


def row_table(rows: list[dict], costs) -> str:
    head = ["scenario", "m x n", "objective"]
    for model in costs:
        head += [f"{model} pred s", f"{model} sim s", f"{model} err %", f"{model} UAV err %"]
    head += ["sim flight/paper"]
    body = []
    for r in rows:
        cells = [r["scenario"], f"{r['regions']}x{r['uavs']}", r["objective"]]
        for model in costs:
            cells += [_seconds(r[f"{model}_predicted_s"]), _seconds(r[f"{model}_simulated_s"]),
                      _pct(r[f"{model}_error_pct"]), _pct(r[f"{model}_uav_error_pct"])]
        cells.append(f"{r['ratio']:.3f}" if "ratio" in r else "-")
        body.append(cells)
    return markdown(head, body)


def summary_table(summary: list[dict], costs) -> str:
    head = ["set", "objective", "scenarios"]
    for model in costs:
        head += [f"{model} mean abs err %", f"{model} max abs err %", f"{model} max UAV err %"]
    head += ["mean sim flight/paper"]
    body = []
    for s in summary:
        cells = [s["set"], s["objective"], str(s["scenarios"])]
        for model in costs:
            cells += [f"{s[f'{model}_mean_error_pct']:.1f}", f"{s[f'{model}_max_error_pct']:.1f}",
                      f"{s[f'{model}_max_uav_error_pct']:.1f}"]
        cells.append(f"{s['mean_ratio']:.3f}" if "mean_ratio" in s else "-")
        body.append(cells)
    return markdown(head, body)


def _check(args) -> None:
    from mission.formats.output import TAKEN, taken
    from planner import PLANNERS

    if args.planner not in PLANNERS:
        raise MissionError(f"--planner: expected one of {', '.join(sorted(PLANNERS))}, got {args.planner!r}")
    if args.count < 0:
        raise MissionError(f"--count: must be >= 0, got {args.count}")
    if args.csv is not None and taken(args.csv):
        raise MissionError(f"--csv: {args.csv}: {TAKEN}")
    if not (math.isfinite(args.time_limit) and args.time_limit > 0):
        raise MissionError(f"--time-limit: must be a finite number > 0, got {args.time_limit:g}")
    for option, (low, high), most in (("--regions", args.regions, MAX_REGIONS), ("--uavs", args.uavs, MAX_UAVS)):
        if not 1 <= low <= high <= most:
            raise MissionError(f"{option}: must satisfy 1 <= LO <= HI <= {most}, got {low} {high}")


def run(args) -> int:
    from mission.inputs.generate import FieldSpec
    from mission.inputs.scenario_file import load_scenario

    _check(args)
    costs = [c for c in MODELS if c in args.costs]
    objectives = [o for o in OBJECTIVES if o in args.objectives]
    paths = sorted(SCENARIOS.glob("*.yaml")) if args.scenarios is None else list(args.scenarios)
    try:
        fields = FieldSpec(area_range=tuple(a * 1e4 for a in args.area_range))
    except ValueError as exc:
        raise MissionError(str(exc)) from None
    # a scenario with endurances is planned in sorties, to the landing only: not this comparison (bench sorties)
    scenarios = [(s, "shipped") for s in map(load_scenario, paths) if not s.sorties]
    specs = generated_specs(args.count, args.seed, tuple(args.regions), tuple(args.uavs))
    turns = "each" if args.both_objectives else "in turn"
    print(f"flight-time vs paper costs: {len(scenarios)} shipped and {args.count} generated field scenarios "
          f"({args.regions[0]}-{args.regions[1]} fields of {args.area_range[0]:g}-{args.area_range[1]:g} ha, "
          f"{args.uavs[0]}-{args.uavs[1]} UAVs, objectives {turns}), planner {args.planner}, time limit "
          f"{args.time_limit:g} s, objectives {', '.join(objectives)}; errors are (predicted - simulated) / "
          "simulated", flush=True)
    rows = []
    started = time.perf_counter()
    for k, (scenario, kind) in enumerate([*scenarios, *((s, "generated") for s in _generated(specs, fields))]):
        turn = k - len(scenarios)
        chosen = objectives if kind == "shipped" or args.both_objectives else [objectives[turn % len(objectives)]]
        for objective in chosen:
            rows.append(scenario_row(scenario, kind, objective, costs, planner=args.planner,
                                     time_limit=args.time_limit, seed=args.seed))
            print(f"  {scenario.name} ({len(scenario.regions)}x{len(scenario.uavs)}) {objective}: "
                  + ", ".join(f"{c} {rows[-1][f'{c}_plan_s']:.1f} s" for c in costs), file=sys.stderr, flush=True)
    print()
    print(row_table(rows, costs))
    print()
    print(summary_table(summary_rows(rows, costs), costs))
    print()
    coverage = min(r[f"{c}_min_coverage_pct"] for r in rows for c in costs) if rows else float("nan")
    print(f"{len(rows)} rows in {time.perf_counter() - started:.0f} s; lowest simulated coverage {coverage:.1f}%; "
          f"targets: |error| <= {TARGET_ERROR_PCT:g}% (shipped each, generated on average), UAV <= "
          f"{TARGET_UAV_ERROR_PCT:g}%, mean ratio <= {TARGET_RATIO:g}")
    if args.build:
        build_s, problem_s, exact, pairs = time_cost_build(args.seed)
        total = build_s + problem_s
        print(f"cost build, {BUILD_REGIONS} fields x {BUILD_UAVS} UAVs: FlightCosts {build_s:.2f} s + problem() "
              f"{problem_s:.2f} s = {total:.2f} s: {'meets' if total < BUILD_TARGET_S else 'MISSES'} the "
              f"{BUILD_TARGET_S:g} s target ({exact} of {pairs} UAV-field pairs timed exactly by then; plans "
              "time the pairs they use during planning)")
    if args.csv is not None:
        write_csv(args.csv, rows)
        print(f"wrote {args.csv}")
    return 0


def _generated(specs, fields):
    from bench.generated import field_scenario

    for seed, spec in specs:
        yield field_scenario(spec, fields, seed)


def write_csv(path: Path, rows: list[dict]) -> None:
    """The rows as CSV (:data:`COLUMNS`; cells of cost models not run are empty) in the new file ``path``
    (:func:`mission.formats.output.write_new`: never over a file)."""
    from mission.formats.output import write_new

    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=COLUMNS, extrasaction="raise")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    write_new(path, text.getvalue().encode("utf-8"))


EXPERIMENT = Experiment(summary="flight-time vs paper costs: predicted vs simulated makespans, flight/paper ratio",
                        add_arguments=add_arguments, run=run)
