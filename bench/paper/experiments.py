"""The paper's experiments (Sect. 5) as presets of ``python -m mission bench EXPERIMENT``.

Each preset fixes the generator's parameters (Sect. 5.1) and the axis the paper varies, runs the grid of
instances x methods through :mod:`bench.paper.runner` (CSV, resume, ``--jobs``, ``--dask``) and writes, into
``--out``, ``results.csv``, ``EXPERIMENT.md`` (the tables: this project's numbers with the paper's beside
them, ``ours / paper``) and a PNG like the paper's figure. The paper used 100 instances per point and a
3600 s MILP limit; the defaults here are small so that each preset finishes in minutes on two cores.

=====================  ==================  ================================================================
experiment             paper               grid
=====================  ==================  ================================================================
``time``               Tables 1-2, Figs.   5..50 regions, 4 UAVs, u = 0.05, d = 0.9; runtime of every method,
                       2-3                 and of APPA with 2..10 UAVs (Fig. 3)
``regions``            Table 3, Fig. 4     5..50 regions, 4 UAVs, u = 0.02, d = 0.9; makespan
``drag``               Table 6, Fig. 5     d = 0.1..0.9, 15 regions, 4 UAVs, u = 0.01; makespan
``deviation-regions``  Table 7, Fig. 6     5..50 regions, 4 UAVs, u = 0.02, d = 0.9; deviation from the MILP
``deviation-uavs``     Table 8, Fig. 7     2..10 UAVs, 20 regions, u = 0.01, d = 0.8; deviation from the MILP
``wilcoxon``           Tables 4-5          10 regions, 4 UAVs, u = 0.02, d = 0.9; APPA against each baseline
=====================  ==================  ================================================================

The paper does not say how many UAVs its region and drag experiments use; 4, as in Tables 1-2, is taken.
Nor does it say which instances Tables 4-5 test; the 10-region point of Table 3 is taken (the text motivates
the test by how close the methods are there). The MILP runs through the registry (``"milp"``) under
``--time-limit``; its result is the deviation's reference even when the limit stopped it (docs/paper-reading.md,
erratum 10).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from bench.experiment import Experiment
from bench.paper import report
from mission.errors import MissionError
from mission.formats.output import refuse_foreign, staged_directory, write_checked
from mission.model.limits import random_seed

#: most worker processes ``--jobs`` starts (a grid's instances are seconds each: more only crowd the cores)
MAX_JOBS = 64

if TYPE_CHECKING:
    from planner.instances import InstanceSpec

log = logging.getLogger(__name__)

ALL_METHODS = ("milp", "appa", "ga", "sdf", "stca-na", "stca-ne")
INEXACT = ("appa", "ga", "stca-na", "stca-ne", "sdf")
"""Table 7-8's column order."""


@dataclass(frozen=True)
class Preset:
    """One of the paper's experiments: a generator setting, the axis varied and what is reported."""

    name: str
    summary: str
    kind: str
    """``"runtime"``, ``"makespan"``, ``"deviation"`` or ``"wilcoxon"``."""
    axis: str
    """InstanceSpec field varied: ``"regions"``, ``"uavs"`` or ``"drag"``."""
    values: tuple
    regions: int | None
    uavs: int | None
    area_ratio: float
    drag: float | None
    methods: tuple[str, ...]
    instances: int
    tables: str
    figure: str | None

    def specs(self, values) -> list[InstanceSpec]:
        """One spec per axis value (the preset's own value of the axis field is None)."""
        from planner.instances import InstanceSpec

        fields = {"regions": self.regions, "uavs": self.uavs, "area_ratio": self.area_ratio, "drag": self.drag}
        return [InstanceSpec(**{**fields, self.axis: v}) for v in values]


PRESETS = {p.name: p for p in (
    Preset("time", "Tables 1-2, Figs. 2-3: runtime of the six methods at 5..50 regions (4 UAVs, u=0.05, d=0.9)",
           "runtime", "regions", tuple(range(5, 51, 5)), None, 4, 0.05, 0.9, ALL_METHODS, 3, "Table 1", "fig2_time"),
    Preset("regions", "Table 3, Fig. 4: makespan of the six methods at 5..50 regions (4 UAVs, u=0.02, d=0.9)",
           "makespan", "regions", tuple(range(5, 51, 5)), None, 4, 0.02, 0.9, ALL_METHODS, 3, "Table 3",
           "fig4_regions"),
    Preset("drag", "Table 6, Fig. 5: makespan at drag factors 0.1..0.9 (15 regions, 4 UAVs, u=0.01)",
           "makespan", "drag", tuple(round(0.1 * i, 1) for i in range(1, 10)), 15, 4, 0.01, None, ALL_METHODS, 3,
           "Table 6", "fig5_drag"),
    Preset("deviation-regions", "Table 7, Fig. 6: deviation from the MILP at 5..50 regions (4 UAVs, u=0.02, "
           "d=0.9)", "deviation", "regions", tuple(range(5, 51, 5)), None, 4, 0.02, 0.9, ("milp",) + INEXACT, 3,
           "Table 7", "fig6_deviation_regions"),
    Preset("deviation-uavs", "Table 8, Fig. 7: deviation from the MILP with 2..10 UAVs (20 regions, u=0.01, "
           "d=0.8)", "deviation", "uavs", tuple(range(2, 11)), 20, None, 0.01, 0.8, ("milp",) + INEXACT, 3,
           "Table 8", "fig7_deviation_uavs"),
    Preset("wilcoxon", "Tables 4-5: Wilcoxon signed-rank test of APPA against each baseline (10 regions, "
           "4 UAVs, u=0.02, d=0.9)", "wilcoxon", "regions", (10,), None, 4, 0.02, 0.9,
           ("appa", "ga", "sdf", "stca-na", "stca-ne"), 100, "Tables 4-5", None),
)}

FIG3_UAVS = tuple(range(2, 11))
"""Fig. 3 varies the fleet from 2 to 10 UAVs (APPA only); the time preset adds those runs."""

AXIS_TITLES = {"regions": "Number of regions", "uavs": "Number of UAVs", "drag": "Drag factor"}

TABLE_1 = {
    5: {"milp": 0.18, "appa": 21.52, "ga": 705.96, "sdf": 0.004, "stca-na": 0.0026, "stca-ne": 0.0017},
    10: {"milp": 12.05, "appa": 48.07, "ga": 776.79, "sdf": 0.011, "stca-na": 0.0039, "stca-ne": 0.0027},
    15: {"milp": 290.83, "appa": 82.31, "ga": 814.89, "sdf": 0.023, "stca-na": 0.0049, "stca-ne": 0.0032},
    20: {"milp": 1201.74, "appa": 125.38, "ga": 863.71, "sdf": 0.041, "stca-na": 0.0065, "stca-ne": 0.0035},
    25: {"milp": 1822.93, "appa": 176.54, "ga": 923.04, "sdf": 0.053, "stca-na": 0.0086, "stca-ne": 0.004},
    30: {"milp": 2461.12, "appa": 231.3, "ga": 980.41, "sdf": 0.084, "stca-na": 0.0105, "stca-ne": 0.0048},
    35: {"milp": 2900.35, "appa": 284.79, "ga": 1056.8, "sdf": 0.097, "stca-na": 0.015, "stca-ne": 0.0069},
    40: {"milp": 3213.61, "appa": 370.64, "ga": 1124.72, "sdf": 0.146, "stca-na": 0.0184, "stca-ne": 0.0082},
    45: {"milp": 3401.29, "appa": 449.4, "ga": 1201.08, "sdf": 0.175, "stca-na": 0.0271, "stca-ne": 0.0116},
    50: {"milp": 3599.82, "appa": 557.66, "ga": 1352.36, "sdf": 0.196, "stca-na": 0.0351, "stca-ne": 0.0153},
}
TABLE_3 = {
    5: {"milp": 133.3, "appa": 147.9, "ga": 151.8, "sdf": 161.2, "stca-na": 156.9, "stca-ne": 158.7},
    10: {"milp": 120, "appa": 127.3, "ga": 129.3, "sdf": 137.9, "stca-na": 133.8, "stca-ne": 136.9},
    15: {"milp": 121.6, "appa": 130, "ga": 131, "sdf": 139, "stca-na": 132.3, "stca-ne": 135},
    20: {"milp": 126.5, "appa": 133, "ga": 134.1, "sdf": 141.6, "stca-na": 136.4, "stca-ne": 137.5},
    25: {"milp": 131.6, "appa": 135.7, "ga": 137, "sdf": 145.7, "stca-na": 140.5, "stca-ne": 141.9},
    30: {"milp": 135.5, "appa": 139, "ga": 140.1, "sdf": 148.8, "stca-na": 143.3, "stca-ne": 145.6},
    35: {"milp": 138.1, "appa": 141.1, "ga": 142.5, "sdf": 151.1, "stca-na": 145.2, "stca-ne": 147.3},
    40: {"milp": 140.4, "appa": 142.4, "ga": 145, "sdf": 154.2, "stca-na": 149.2, "stca-ne": 150.6},
    45: {"milp": 142.5, "appa": 144.5, "ga": 148.2, "sdf": 158, "stca-na": 152.6, "stca-ne": 155.1},
    50: {"milp": 143.2, "appa": 145.5, "ga": 150.8, "sdf": 162.6, "stca-na": 156.4, "stca-ne": 159.6},
}
TABLE_6 = {
    0.1: {"milp": 504.7, "appa": 548.3, "ga": 583.1, "sdf": 698.8, "stca-na": 630.2, "stca-ne": 668.3},
    0.2: {"milp": 278.2, "appa": 298.1, "ga": 327.9, "sdf": 438, "stca-na": 370.1, "stca-ne": 391.4},
    0.3: {"milp": 190.9, "appa": 204.3, "ga": 224.8, "sdf": 305.9, "stca-na": 250.4, "stca-ne": 285},
    0.4: {"milp": 147.5, "appa": 159.6, "ga": 175.6, "sdf": 242.2, "stca-na": 205.2, "stca-ne": 220.3},
    0.5: {"milp": 124.9, "appa": 139, "ga": 152.9, "sdf": 207.4, "stca-na": 176.1, "stca-ne": 189.9},
    0.6: {"milp": 99.23, "appa": 107.8, "ga": 118.7, "sdf": 170, "stca-na": 141, "stca-ne": 155.1},
    0.7: {"milp": 84.56, "appa": 95.32, "ga": 102.3, "sdf": 144.9, "stca-na": 125.3, "stca-ne": 134.9},
    0.8: {"milp": 75.67, "appa": 82.81, "ga": 91.07, "sdf": 130.9, "stca-na": 115.5, "stca-ne": 120.2},
    0.9: {"milp": 69.48, "appa": 79.57, "ga": 87.52, "sdf": 126.2, "stca-na": 99.98, "stca-ne": 104.1},
}
TABLE_7 = {
    5: {"appa": 11.96, "ga": 13.96, "stca-na": 17.71, "stca-ne": 19.21, "sdf": 20.45},
    10: {"appa": 6.95, "ga": 8.23, "stca-na": 11.95, "stca-ne": 14.07, "sdf": 16.1},
    15: {"appa": 5.6, "ga": 7.12, "stca-na": 9.81, "stca-ne": 11.02, "sdf": 13.66},
    20: {"appa": 4.32, "ga": 6, "stca-na": 7.79, "stca-ne": 8.66, "sdf": 11.37},
    25: {"appa": 3.17, "ga": 4.13, "stca-na": 6.78, "stca-ne": 7.85, "sdf": 10.26},
    30: {"appa": 2.59, "ga": 3.41, "stca-na": 5.75, "stca-ne": 7.2, "sdf": 9.32},
    35: {"appa": 2.12, "ga": 3.15, "stca-na": 5.2, "stca-ne": 6.64, "sdf": 8.97},
    40: {"appa": 1.73, "ga": 3.26, "stca-na": 6.24, "stca-ne": 7.26, "sdf": 9.34},
    45: {"appa": 1.3, "ga": 3.7, "stca-na": 7.1, "stca-ne": 8.86, "sdf": 10.32},
    50: {"appa": 1.21, "ga": 4.27, "stca-na": 9.87, "stca-ne": 11.44, "sdf": 12.89},
}
TABLE_8 = {
    2: {"appa": 5.32, "ga": 6.06, "stca-na": 7.59, "stca-ne": 8.15, "sdf": 8.72},
    3: {"appa": 6.9, "ga": 7.92, "stca-na": 8.42, "stca-ne": 9.11, "sdf": 10.03},
    4: {"appa": 7.44, "ga": 8.44, "stca-na": 9.25, "stca-ne": 9.84, "sdf": 10.54},
    5: {"appa": 6.63, "ga": 8.02, "stca-na": 9.3, "stca-ne": 9.81, "sdf": 10.02},
    6: {"appa": 6.42, "ga": 7.8, "stca-na": 8.6, "stca-ne": 9.01, "sdf": 9.43},
    7: {"appa": 5.81, "ga": 7.03, "stca-na": 7.43, "stca-ne": 8.06, "sdf": 8.44},
    8: {"appa": 4.3, "ga": 4.96, "stca-na": 5.48, "stca-ne": 5.87, "sdf": 6.34},
    9: {"appa": 2.32, "ga": 2.95, "stca-na": 3.4, "stca-ne": 3.39, "sdf": 3.49},
    10: {"appa": 1.05, "ga": 1.24, "stca-na": 1.39, "stca-ne": 1.4, "sdf": 1.48},
}
TABLE_2 = {"min": (17.6, 33.7, 50.2, 85.1, 118.6, 154.2, 199.7, 262.4, 344.0, 364.6),
           "mean": (19.0, 37.0, 61.3, 91.5, 127.3, 165.8, 253.1, 310.5, 376.4, 391.8),
           "max": (26.7, 46.8, 74.5, 111.4, 141.8, 198.1, 405.4, 356.8, 439.8, 450.9)}
TABLE_5 = {"ga": {"n": 95, "T": 2844, "z": 2.093, "p": 0.0363}, "sdf": {"n": 100, "T": 4132, "z": 5.525, "p": 3.29e-08},
           "stca-na": {"n": 98, "T": 3145, "z": 2.550, "p": 0.0107},
           "stca-ne": {"n": 99, "T": 1803, "z": 2.345, "p": 0.0190}}
PAPER = {"time": TABLE_1, "regions": TABLE_3, "drag": TABLE_6, "deviation-regions": TABLE_7,
         "deviation-uavs": TABLE_8, "wilcoxon": TABLE_5}
"""The paper's published numbers, printed beside this project's (never used as results)."""


def add_arguments(parser, preset: Preset) -> None:
    parser.add_argument("--instances", type=int, default=preset.instances,
                        help="instances per point (the paper: 100; default %(default)s)")
    parser.add_argument("--out", type=Path, default=None,
                        help=f"folder for results.csv, {preset.name}.md (tables) and the figure "
                             f"(default out/bench/{preset.name})")
    parser.add_argument("--sizes", default=None,
                        help=f"comma-separated values of the axis ({preset.axis}); default "
                             f"{','.join(map(str, preset.values))}")
    parser.add_argument("--methods", default=None,
                        help=f"comma-separated planners (default {','.join(preset.methods)}); any registered name")
    parser.add_argument("--time-limit", type=float, default=10.0,
                        help="MILP time limit per instance, s (the paper: 3600; default %(default)s)")
    parser.add_argument("--seed", type=random_seed, default=0, help="grid seed: instance k uses rng([seed, m, n, k])")
    parser.add_argument("--jobs", type=int, default=1, help=f"parallel worker processes (default 1, at most "
                                                            f"{MAX_JOBS})")
    parser.add_argument("--dask", default=None, metavar="ADDRESS",
                        help="run on the Dask scheduler at ADDRESS (e.g. tcp://10.0.0.5:8786) instead of locally")


def _parse_values(text: str | None, preset: Preset) -> tuple:
    if text is None:
        return preset.values
    cast = float if preset.axis == "drag" else int
    try:
        values = tuple(cast(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise MissionError(f"--sizes: expected comma-separated {cast.__name__}s, got {text!r}") from None
    if not values:
        raise MissionError("--sizes: no values given")
    return values


def _methods(text: str | None, preset: Preset) -> tuple[str, ...]:
    from planner import PLANNERS

    if text is None:
        methods = preset.methods
    else:
        methods = tuple(dict.fromkeys(m.strip() for m in text.split(",") if m.strip()))
    unknown = [m for m in methods if m not in PLANNERS]
    if unknown:
        raise MissionError(f"--methods: unknown planner(s) {', '.join(unknown)}; choose from "
                         f"{', '.join(sorted(PLANNERS))}")
    if preset.kind == "deviation" and "milp" not in methods:
        raise MissionError(f"--methods: {preset.name} measures the deviation from the MILP, so it needs 'milp'")
    if preset.kind == "wilcoxon" and ("appa" not in methods or len(methods) < 2):
        raise MissionError("--methods: wilcoxon compares 'appa' with at least one other planner")
    return methods


def run_preset(preset: Preset, args) -> int:
    """Run ``preset`` with the command-line options ``args``; prints and writes the tables and the figure."""
    from bench.experiment import require
    from bench.paper.runner import grid, run_grid
    from planner.instances import InstanceSpec

    values = _parse_values(args.sizes, preset)
    methods = _methods(args.methods, preset)
    if args.instances < 1 or not 1 <= args.jobs <= MAX_JOBS:
        # (100,000 jobs forked thousands of workers, some left running after a SIGTERM)
        raise MissionError(f"--instances must be >= 1 and --jobs from 1 to {MAX_JOBS}")
    if args.time_limit <= 0:
        raise MissionError("--time-limit must be > 0")
    if preset.figure:
        require("matplotlib", f"bench {preset.name} (its figure)")  # before hours of runs, not after
    specs = preset.specs(values)
    out = args.out or Path("out") / "bench" / preset.name
    tasks = grid(specs, args.instances, methods, args.seed, {"milp": args.time_limit})
    if preset.kind == "runtime" and "appa" in methods:
        fleets = [InstanceSpec(**{**vars(spec), "uavs": n}) for spec in specs for n in FIG3_UAVS if n != spec.uavs]
        tasks += grid(fleets, args.instances, ["appa"], args.seed)
    names = [preset.figure] if preset.figure else []
    if preset.kind == "runtime" and "appa" in methods:
        names.append("fig3_appa_time")
    # the tables and figures replace only what an earlier run wrote (the folder's manifest): a user's file of their
    # name is refused now, before hours of runs, and again when they are written
    reported = [f"{preset.name}.md", *(f"{name}.png" for name in names)]
    refuse_foreign(out, reported)
    print(f"{preset.name}: {preset.summary}")
    print(f"{len(specs)} points x {args.instances} instances x {len(methods)} methods = {len(tasks)} runs; "
          f"MILP limit {args.time_limit:g} s; results in {out}/results.csv")
    rows = run_grid(tasks, out / "results.csv", jobs=args.jobs, dask=args.dask)
    with staged_directory(out, replaces=lambda name: name in reported) as staging:
        text = summarise(preset, rows, methods, args, staging)
        write_checked(staging / reported[0], (text + "\n").encode("utf-8"))
    tables = out / reported[0]
    print(text)
    figures = [str(out / name) for name in reported[1:]]
    print(f"\nwrote {', '.join([str(out / 'results.csv'), str(tables)] + figures)}")
    return 0


def summarise(preset: Preset, rows, methods, args, out: Path) -> str:
    """The Markdown of ``preset``'s tables for ``rows``; also writes its figure into ``out``."""
    axis, title = preset.axis, AXIS_TITLES[preset.axis]
    paper = PAPER[preset.name]
    setting = (f"{args.instances} instances per point, seed {args.seed}, MILP limit {args.time_limit:g} s "
               f"(the paper: 100 instances, 3600 s).")
    if preset.kind != "wilcoxon":
        setting += " Cells: this project / the paper."
    parts = []
    if preset.kind == "runtime":
        main = [r for r in rows if int(r["uavs"]) == preset.uavs]
        table = report.values(main, axis, "runtime")
        parts += [f"## {preset.tables}: mean planner runtime (s)", setting,
                  report.mean_table(table, methods, title, ".3g", paper)]
        report.figure(table, methods, out / f"{preset.figure}.png", xlabel=title, ylabel="execution time (s)",
                      title=f"{preset.figure.split('_')[0].replace('fig', 'Fig. ')}: execution time", log=True)
        if "appa" in methods:
            parts += ["## Table 2: APPA runtime statistics at 4 UAVs (s)",
                      report.spread_table(table, "appa", "Region number", "s"), _table_2_paper()]
            by_fleet = {(int(r["regions"]), f"{r['uavs']} UAVs"): [] for r in rows if r["method"] == "appa"}
            for r in rows:
                if r["method"] == "appa":
                    by_fleet[(int(r["regions"]), f"{r['uavs']} UAVs")].append(float(r["runtime_s"]))
            fleets = [f"{n} UAVs" for n in sorted({int(r["uavs"]) for r in rows if r["method"] == "appa"})]
            parts += ["## Fig. 3: APPA mean runtime by regions and UAVs (s)",
                      report.mean_table(by_fleet, fleets, title, ".3g")]
            report.figure(by_fleet, fleets, out / "fig3_appa_time.png", xlabel=title, ylabel="execution time (s)",
                          title="Fig. 3: APPA execution time by fleet size")
    elif preset.kind == "makespan":
        table = report.values(rows, axis, "makespan")
        parts += [f"## {preset.tables}: mean task completion time (min)", setting,
                  report.mean_table(table, methods, title, ".1f", paper)]
        report.figure(table, methods, out / f"{preset.figure}.png", xlabel=title,
                      ylabel="task completion time (min)",
                      title=f"{preset.figure.split('_')[0].replace('fig', 'Fig. ')}: task completion time")
    elif preset.kind == "deviation":
        table = report.deviations(rows, axis)
        inexact = [m for m in methods if m != "milp"]
        percent = {key: [100 * v for v in vals] for key, vals in table.items()}
        parts += [f"## {preset.tables}: mean deviation ratio from the MILP (%)", setting,
                  report.mean_table(percent, inexact, title, ".2f", paper), _milp_status(rows, axis)]
        report.figure(table, inexact, out / f"{preset.figure}.png", xlabel=title, ylabel="deviation ratio (%)",
                      title=f"{preset.figure.split('_')[0].replace('fig', 'Fig. ')}: deviation from the MILP",
                      percent=True)
    else:
        others = [m for m in methods if m != "appa"]
        spans = report.values(rows, axis, "makespan")
        parts += ["## Table 5: Wilcoxon signed-rank test, APPA against each baseline (makespan)", setting,
                  report.wilcoxon_table(rows, "appa", others, paper),
                  "## Mean task completion time of the tested instances (min)",
                  report.mean_table(spans, methods, title, ".1f")]
        if "ga" in others:
            parts += ["## Table 4: the first 20 pairs, APPA and GA (min)", report.pairs_table(rows, "appa", "ga")]
    return "\n\n".join(parts)


def _table_2_paper() -> str:
    cells = " | ".join(f"{a:g} / {b:g} / {c:g}" for a, b, c in zip(*TABLE_2.values()))
    return ("The paper's Table 2 (min / mean / max, s) at 5..50 regions: " + cells.replace(" | ", "; ") + ".")


def _milp_status(rows, axis: str) -> str:
    counts = report.status_counts(rows, axis, "milp")
    cells = "; ".join(f"{report._axis_text(a)}: " + ", ".join(f"{s} {c}" for s, c in sorted(v.items()))
                      for a, v in sorted(counts.items()))
    return f"MILP status per point ({axis}): {cells}."


def _experiment(preset: Preset) -> Experiment:
    return Experiment(summary=preset.summary, add_arguments=lambda parser: add_arguments(parser, preset),
                      run=lambda args: run_preset(preset, args))


EXPERIMENTS = {name: _experiment(preset) for name, preset in PRESETS.items()}
"""The paper's experiments, registered in :data:`bench.registry.EXPERIMENTS`."""
