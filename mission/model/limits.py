"""Bounds on every input: file sizes, YAML size after aliases, numeric ranges, counts, names.

One place for the limits docs/scenario.md's "Limits" states, with the helpers every layer uses on names:
cutting reprs in messages and turning a user-given name into one safe path component. Reading files within
these bounds is :mod:`mission.inputs.files`.
"""

from __future__ import annotations

import re

#: largest input file read (scenario YAML, regions GeoJSON, plan.json, .waypoints), bytes
MAX_INPUT_BYTES = 5_000_000
#: most YAML nodes a scenario may expand to, aliases counted as often as they are used
MAX_YAML_NODES = 1_000_000
#: most characters of user input quoted in an error message
MESSAGE_QUOTE = 60
#: most characters of a whole error line
MESSAGE_LINE = 1000

#: numeric ranges of the scenario (inclusive upper bounds, lower bounds exclusive unless stated)
MAX_SPEED = 100.0             # m/s: max_speed, scan_speed, sim speeds, wind
MAX_ALTITUDE = 5000.0         # m: altitude, rtl_alt, land_alt_low
MAX_ORIGIN_ALT = 10_000.0     # m: origin.alt (and a .waypoints home) within [-MAX_ALTITUDE, MAX_ORIGIN_ALT]
MAX_SWEEP_ANGLE = 360.0       # degrees: a sweep_angle within [-MAX_SWEEP_ANGLE, MAX_SWEEP_ANGLE]
MIN_SCAN_WIDTH = 0.1          # m
MIN_SPEED = 0.1               # m/s: max_speed, a scan speed above 0, sim speeds (slower means days of flight)
MIN_ACCEL = 0.1               # m/s^2: accel, vertical_accel
MIN_JERK = 0.1                # m/s^3: jerk, vertical_jerk
MAX_SCAN_WIDTH = 10_000.0     # m
MAX_LENGTH = 10_000.0         # m: trigger_spacing, turnaround
MAX_AREA = 1e9                # m^2 per region (1000 km^2)
MAX_COORDINATE = 1e6          # m: |x|, |y| of local coordinates
MAX_SIM_VALUE = 10_000.0      # any other sim: value (s, m/s^2, m/s^3)
#: counts
MAX_UAVS = 200
MAX_REGIONS = 5000
MAX_VERTICES = 2_000          # per region, outline and holes together
MAX_HOLES = 50                # per region, its own and those the no-fly zones cut (each adds cells to sweep:
                              # 29 holes took 3.9 s, 58 10.6 s and 145 over a minute)
MAX_SWEEP_LINES = 20_000      # per region and UAV, estimated as bounding-box diagonal / scan width
MAX_ID_LENGTH = 64            # characters of a UAV or region id or a scenario name
#: longest file or folder name made from a user-given name
MAX_COMPONENT = 64

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
_UNSAFE = re.compile(r"[^\w.-]")


def short(value, limit: int = MESSAGE_QUOTE) -> str:
    """``repr(value)`` cut to about ``limit`` characters (``...`` marks the cut); never expands huge values."""
    if isinstance(value, (str, bytes)):
        text = repr(value[: limit + 1])
    elif isinstance(value, (list, tuple, dict)):
        text = f"{type(value).__name__} of {len(value)} items"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def has_control(text: str) -> bool:
    """Whether ``text`` holds a control character (NUL, newline, escape, ...)."""
    return _CONTROL.search(text) is not None


def safe_component(name: str, default: str = "scenario") -> str:
    """``name`` as one safe file or folder name: no separators, no leading dot (so never ``.`` or ``..``), no
    control characters, at most :data:`MAX_COMPONENT` characters; ``default`` if nothing is left."""
    text = _UNSAFE.sub("_", name).lstrip(".")[:MAX_COMPONENT]
    return text or default


#: largest random seed accepted (numpy takes any non-negative integer; this keeps it one machine word)
MAX_SEED = 2**63 - 1


def random_seed(text: str) -> int:
    """A random seed from a command-line word: a whole number in ``[0, MAX_SEED]`` (a ValueError otherwise, which
    argparse reports as ``invalid seed value``)."""
    value = int(text)
    if not 0 <= value <= MAX_SEED:
        raise ValueError(f"seed {value} outside [0, {MAX_SEED}]")
    return value
