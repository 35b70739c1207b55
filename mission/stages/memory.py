"""What a plan's cost tables need in memory, checked before they are built against what this process may still use.

A plan holds tables of ``n x (m + 1) x (m + 1)`` times (``n`` UAVs, ``m`` regions, 8 bytes each): the problem's
flight table and, with flight-time costs, each UAV's arc matrix. At 1000 regions x 50 UAVs a table is 400 MB, at
5000 x 100 it is 20 GB; a survey whose tables cannot fit is refused before any of them is allocated, instead of
failing with a ``MemoryError`` (or being killed) minutes later.
"""

from __future__ import annotations

import resource
from pathlib import Path

from mission.errors import MissionError

#: bytes per time in a table (float64)
TIME_BYTES = 8
#: the share of what this process may still allocate that the tables may take (the search, the sweeps, the
#: missions and the simulation need the rest: at 1000 x 50 about 0.3 GB beside 0.8 GB of tables)
TABLES_SHARE = 0.8


def table_bytes(uavs: int, regions: int) -> int:
    """Bytes of one ``[uavs, regions + 1, regions + 1]`` table of times."""
    return uavs * (regions + 1) ** 2 * TIME_BYTES


def available_bytes() -> tuple[float, str]:
    """The bytes this process may still allocate (inf if nothing says) and what bounds them: the machine's
    available memory (``MemAvailable``), a cgroup's ``memory.max`` less its use, or an address-space limit (``ulimit
    -v``) less this process's size."""
    bounds = [(_meminfo("MemAvailable"), "the machine's available memory")]
    limit = _read_int("/sys/fs/cgroup/memory.max")
    used = _read_int("/sys/fs/cgroup/memory.current")
    if limit is not None and used is not None:
        bounds.append((limit - used, "the container's memory limit"))
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    size = _status("VmSize")
    if soft != resource.RLIM_INFINITY and size is not None:
        bounds.append((soft - size, "the address-space limit (ulimit -v)"))
    known = [(value, why) for value, why in bounds if value is not None]
    return min(known) if known else (float("inf"), "")


def check_tables(uavs: int, regions: int, tables: int, what: str) -> None:
    """Refuse (:class:`MissionError`) ``tables`` tables of ``uavs x (regions + 1)^2`` times (``what`` they are, for
    the message) where they would take more than :data:`TABLES_SHARE` of :func:`available_bytes`."""
    needed = tables * table_bytes(uavs, regions)
    available, bound = available_bytes()
    if needed > TABLES_SHARE * available:
        raise MissionError(f"{regions} regions x {uavs} UAVs: {what} need about {needed / 1e9:.1f} GB ({tables} "
                           f"table{'s' if tables > 1 else ''} of {uavs} x {regions + 1} x {regions + 1} times), more "
                           f"than this plan may use of the {max(available, 0) / 1e9:.1f} GB left under {bound}: "
                           "plan fewer regions or UAVs at a time; nothing was planned")


def _meminfo(key: str) -> int | None:
    """A ``/proc/meminfo`` value, bytes (None where there is none)."""
    return _field(Path("/proc/meminfo"), key)


def _status(key: str) -> int | None:
    """A ``/proc/self/status`` value, bytes (None where there is none)."""
    return _field(Path("/proc/self/status"), key)


def _field(path: Path, key: str) -> int | None:
    try:
        for line in path.read_text().splitlines():
            name, _, value = line.partition(":")
            if name == key:
                number, *unit = value.split()
                return int(number) * (1024 if unit == ["kB"] else 1)
    except (OSError, ValueError):  # not Linux, or a format not known: nothing said
        return None
    return None


def _read_int(path: str) -> int | None:
    """An integer file's value (None if missing, unreadable or ``max``)."""
    try:
        return int(Path(path).read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None
