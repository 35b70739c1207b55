"""What a benchmark is (:class:`Experiment`) and how it asks for a library of the ``bench`` extra."""


from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Callable

from mission.errors import MissionError

BENCH_EXTRA = "pip install -e '.[bench]'"
"""How to install what only the benchmarks need (Dask, matplotlib, OR-Tools)."""


@dataclass(frozen=True)
class Experiment:
    """A benchmark: its one-line ``summary``, ``add_arguments(parser)`` and ``run(args) -> int``."""

    summary: str
    add_arguments: Callable
    run: Callable


def markdown(head: list[str], rows: list[list[str]]) -> str:
    """A Markdown table of the column titles ``head`` and the cells of ``rows``."""
    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
                      *("| " + " | ".join(r) + " |" for r in rows)])


def require(module: str, purpose: str) -> ModuleType:
    """Import ``module`` of the ``bench`` extra, or raise a one-line :class:`MissionError` naming the extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.partition(".")[0]
        raise MissionError(f"{purpose} needs {top}, which is not installed: {BENCH_EXTRA}") from None
