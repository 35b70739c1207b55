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


def instance_specs(sizes: str, *, uavs: int, instances: int, **options) -> list:
    """The :class:`planner.instances.InstanceSpec` of each of ``sizes`` (comma-separated region counts) with
    ``uavs`` and the generator ``options`` (``area_ratio``, ``drag``), refused before any instance is drawn as a
    one-line :class:`~mission.errors.OptionError` naming the option: not whole numbers, a size or a UAV count of
    0 or beyond the scenario limits, ``instances`` under 1, a generator value out of its range."""
    from mission.errors import OptionError
    from mission.model.limits import MAX_REGIONS, MAX_UAVS
    from planner.instances import InstanceSpec

    try:
        counts = [int(s) for s in sizes.split(",") if s.strip()]
    except ValueError:
        raise OptionError("--sizes", f"expected comma-separated region counts, got {sizes[:60]!r}") from None
    if not counts or not all(1 <= m <= MAX_REGIONS for m in counts):
        raise OptionError("--sizes", f"expected region counts from 1 to {MAX_REGIONS}, got {sizes[:60]!r}")
    if not 1 <= uavs <= MAX_UAVS:
        raise OptionError("--uavs", f"expected 1 to {MAX_UAVS} UAVs, got {uavs}")
    if instances < 1:
        raise OptionError("--instances", f"expected at least 1, got {instances}")
    try:
        return [InstanceSpec(regions=m, uavs=uavs, **options) for m in counts]
    except ValueError as exc:  # the generator's own range checks, nothing drawn yet
        raise OptionError("--area-ratio / --drag", str(exc)) from None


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
