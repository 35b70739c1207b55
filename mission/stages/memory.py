"""What a plan's cost tables need in memory, checked before they are built against what this process may still use.

A plan holds tables of ``n x (m + 1) x (m + 1)`` times (``n`` UAVs, ``m`` regions, 8 bytes each): the problem's
flight table and, with flight-time costs, each UAV's arc matrix; beside them a few ``(m + 1) x (m + 1)`` arrays
(the distances, the near pairs, each search's neighbour lists). At 1000 regions x 50 UAVs a table is 400 MB, at
5000 x 100 it is 20 GB; a survey whose tables cannot fit is refused before any of them is allocated, instead of
failing with a ``MemoryError`` (or being killed) minutes later.
"""

from __future__ import annotations

import resource
from pathlib import Path

from mission.errors import ScenarioError

#: bytes per time in a table (float64)
TIME_BYTES = 8
#: the share of what this process may still allocate that the tables may take (the search, the sweeps, the
#: missions and the simulation need the rest: at 1000 x 50 about 0.3 GB beside 0.8 GB of tables)
TABLES_SHARE = 0.8
#: ``(m + 1) x (m + 1)`` arrays of 8 bytes held or built beside the tables at once: the distances and their
#: scratch, the near pairs, and the neighbour lists of each search (with two searches at once)
SQUARES = 6
#: a cgroup v1 limit at or above this is "no limit" (the kernel's page-rounded ``LLONG_MAX``)
_NO_V1_LIMIT = 1 << 62


def table_bytes(uavs: int, regions: int) -> int:
    """Bytes of one ``[uavs, regions + 1, regions + 1]`` table of times."""
    return uavs * (regions + 1) ** 2 * TIME_BYTES


def needed_bytes(uavs: int, regions: int, tables: int) -> int:
    """Bytes a plan holding ``tables`` tables of ``uavs x (regions + 1)^2`` times needs for them and the
    :data:`SQUARES` arrays beside them."""
    return tables * table_bytes(uavs, regions) + SQUARES * table_bytes(1, regions)


def available_bytes() -> tuple[float, str]:
    """The bytes this process may still allocate (inf if nothing says) and what bounds them: the machine's
    available memory (``MemAvailable``), its cgroup's limit less what it uses beyond reclaimable page cache (v2
    ``memory.max``, v1 ``memory.limit_in_bytes``, the least over its ancestors), or an address-space limit (``ulimit
    -v``) less this process's size."""
    bounds = [(_field(Path("/proc/meminfo"), "MemAvailable"), "the machine's available memory"),
              (_cgroup_left(), "the container's memory limit")]
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    size = _field(Path("/proc/self/status"), "VmSize")
    if soft != resource.RLIM_INFINITY and size is not None:
        bounds.append((soft - size, "the address-space limit (ulimit -v)"))
    known = [(value, why) for value, why in bounds if value is not None]
    return min(known) if known else (float("inf"), "")


def check_tables(scenario, tables: int, what: str) -> None:
    """Refuse (:class:`ScenarioError` naming the scenario's file and its ``regions``) a plan of ``scenario`` holding
    ``tables`` tables of times (``what`` they are, for the message) where they and the arrays beside them
    (:func:`needed_bytes`) would take more than :data:`TABLES_SHARE` of :func:`available_bytes`."""
    why = tables_too_big(len(scenario.uavs), len(scenario.regions), tables, what)
    if why is not None:
        where = str(scenario.source) if scenario.source is not None else scenario.name
        raise ScenarioError(where, "regions", f"{why}: plan fewer regions or UAVs at a time; nothing was planned")


def tables_too_big(uavs: int, regions: int, tables: int, what: str) -> str | None:
    """Why ``tables`` tables of ``uavs x (regions + 1)^2`` times (``what`` they are) and the arrays beside them
    do not fit in :data:`TABLES_SHARE` of :func:`available_bytes`, or None where they do."""
    n, m = uavs, regions
    needed = needed_bytes(n, m, tables)
    available, bound = available_bytes()
    if needed <= TABLES_SHARE * available:
        return None
    return (f"{m} regions x {n} UAVs: {what} need about {_size(needed)} ({tables} table{'s' if tables > 1 else ''} "
            f"of {n} x {m + 1} x {m + 1} times), more than the {TABLES_SHARE:.0%} a plan may use of the "
            f"{_size(max(available, 0))} left under {bound}")


def _size(count: float) -> str:
    return f"{count / 1e9:.1f} GB" if count >= 1e9 else f"{count / 1e6:.0f} MB"


def _cgroup_left(groups: str | None = None, mount: Path = Path("/sys/fs/cgroup")) -> int | None:
    """What this process's cgroup (v2, or v1's memory controller) may still take, bytes: over it and its
    ancestors, the least limit less the use beyond inactive page cache (None where no limit is found).
    ``groups``: the text of ``/proc/self/cgroup`` (read when None); ``mount``: where the hierarchies are."""
    try:
        lines = (Path("/proc/self/cgroup").read_text() if groups is None else groups).splitlines()
    except OSError:
        return None
    lefts = []
    for line in lines:
        _, controllers, path = line.split(":", 2)
        if controllers == "":  # v2: one hierarchy
            root, files = mount, ("memory.max", "memory.current", "inactive_file")
        elif "memory" in controllers.split(","):
            root, files = mount / "memory", ("memory.limit_in_bytes", "memory.usage_in_bytes", "total_inactive_file")
        else:
            continue
        for folder in _ancestors(root, path):
            limit, used = _read_int(folder / files[0]), _read_int(folder / files[1])
            if limit is None or used is None or limit >= _NO_V1_LIMIT:
                continue
            cache = _field(folder / "memory.stat", files[2], unit=1) or 0
            lefts.append(limit - max(used - cache, 0))
    return min(lefts) if lefts else None


def _ancestors(root: Path, path: str) -> list[Path]:
    """``root/path`` and its parents up to ``root``, those that exist (in a container without its own cgroup
    namespace the host's path may not be mounted: then ``root`` alone)."""
    parts = [p for p in path.strip("/").split("/") if p and p != ".."]
    folders = [root.joinpath(*parts[:k]) for k in range(len(parts), -1, -1)]
    return [f for f in folders if f.is_dir()]


def _field(path: Path, key: str, unit: int | None = None) -> int | None:
    """A ``key: value [kB]`` (or ``key value``) line's value in ``path``, bytes (None where there is none)."""
    try:
        for line in path.read_text().splitlines():
            name, _, value = line.replace(":", " ", 1).partition(" ")
            if name == key:
                number, *rest = value.split()
                return int(number) * (unit or (1024 if rest == ["kB"] else 1))
    except (OSError, ValueError):  # not Linux, or a format not known: nothing said
        return None
    return None


def _read_int(path: Path) -> int | None:
    """An integer file's value (None if missing, unreadable or ``max``)."""
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None
