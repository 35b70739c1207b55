"""Benchmarks run by ``python -m mission bench EXPERIMENT``; each prints a table.

An experiment is an object with ``summary`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``;
register one by adding a line to :func:`_experiments`. :mod:`bench.runner` runs grids of generated instances x
planners into a resumable CSV (``--jobs``, ``--dask``), :mod:`bench.report` turns rows into Markdown tables,
Wilcoxon tests and PNG figures, and :mod:`bench.paper` holds the paper's experiments (Sect. 5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Experiment:
    summary: str
    add_arguments: Callable
    run: Callable


def _experiments() -> dict[str, Experiment]:
    from bench import appa_runtime, paper
    from bench import flight_costs
    from bench import peers
    from bench import recording
    from bench import sim_runtime
    from bench import sweeps
    from bench import milp_optimality

    return {"appa": appa_runtime.EXPERIMENT, "flight-costs": flight_costs.EXPERIMENT,
            "milp": milp_optimality.EXPERIMENT, "peers": peers.EXPERIMENT, "recording": recording.EXPERIMENT,
            "sim": sim_runtime.EXPERIMENT, "sweeps": sweeps.EXPERIMENT, **paper.EXPERIMENTS}


EXPERIMENTS: dict[str, Experiment] = _experiments()
