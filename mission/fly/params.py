"""Vehicle parameters over MAVLink: read by name (``PARAM_REQUEST_READ``) and set until the vehicle says it holds
the value (``PARAM_SET`` / ``PARAM_VALUE``), each a link operation of :mod:`mission.fly.link` (a lost link is
:class:`mission.fly.link.LinkLost`)."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

from mission.fly.link import link_operation, targets, wait_for

#: MAV_PARAM_TYPE_REAL32: how ArduPilot takes every PARAM_SET
PARAM_REAL32 = 9


@link_operation
def read_params(conn, names: Sequence[str], *, timeout_s: float = 3.0) -> dict[str, float]:
    """The values of the parameters ``names`` the vehicle has (``PARAM_REQUEST_READ`` by name, asked again each
    second), within wall ``timeout_s``; a name the vehicle does not have is missing from the result."""
    wanted, got = set(names), {}
    deadline = time.monotonic() + timeout_s
    while wanted - set(got) and time.monotonic() < deadline:
        for name in sorted(wanted - set(got)):
            conn.mav.param_request_read_send(*targets(conn), name.encode(), -1)
        until = min(deadline, time.monotonic() + 1.0)
        while wanted - set(got) and time.monotonic() < until:
            msg = wait_for(conn, ["PARAM_VALUE"], until - time.monotonic())
            if msg is None:
                break
            name = _param_name(msg)
            if name in wanted:
                got[name] = float(msg.param_value)
    return got


def _param_name(msg) -> str:
    """A ``PARAM_VALUE``'s parameter name (bytes or text, NUL-padded)."""
    name = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode(errors="replace")
    return name.rstrip("\x00")


@link_operation
def set_param(conn, name: str, value: float, *, timeout_s: float = 2.0, retries: int = 3) -> float | None:
    """Set parameter ``name`` (``PARAM_SET``, REAL32) until the vehicle's ``PARAM_VALUE`` says it holds
    ``value``; the value it holds then, or None when it never said so."""
    for _ in range(retries):
        conn.mav.param_set_send(*targets(conn), name.encode(), float(value), PARAM_REAL32)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            msg = wait_for(conn, ["PARAM_VALUE"], deadline - time.monotonic())
            if msg is None:
                break
            if _param_name(msg) == name and math.isclose(msg.param_value, value, rel_tol=1e-6, abs_tol=1e-6):
                return float(msg.param_value)
    return None
