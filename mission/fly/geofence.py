"""A vehicle's geofence before it may arm: its fence items (:func:`mission.formats.fence.fence_rows`) uploaded
with the mission protocol as mission type FENCE, verified by downloading them back, and the fence enabled
(docs/flying.md, "No-fly zones and geofences")."""

from __future__ import annotations

import math
from collections.abc import Sequence

from mission.fly import link as ml
from mission.fly.params import read_params, set_param
from mission.fly.vehicle import Vehicle

#: the fence parameters ``fly`` sets where a plan has no-fly zones: the fence on, polygons (and circles) and the
#: altitude ceiling (``FENCE_TYPE`` bits 4 and 1; ArduPilot's circle around home, bit 2, is not the plan's), RTL on a
#: breach; ``FENCE_ALT_MAX`` is the airspace's ``max_altitude``
FENCE_PARAMS = {"FENCE_ENABLE": 1.0, "FENCE_TYPE": 5.0, "FENCE_ACTION": 1.0}


def upload_verified(conn, rows: Sequence[tuple]) -> None:
    """Upload the fence items ``rows`` (:func:`mission.formats.fence.fence_rows`, mission type FENCE) and download
    them back; raises :class:`~mission.fly.link.LinkError` on a difference (command, radius or vertex count,
    position), :class:`~mission.fly.link.LinkLost` when the link fails."""
    ml.upload_mission(conn, rows, clear=True, mission_type=ml.MISSION_TYPE_FENCE)
    got = ml.download_mission(conn, mission_type=ml.MISSION_TYPE_FENCE)
    problems = [] if len(got) == len(rows) else [f"{len(got)} fence items on the vehicle, {len(rows)} sent"]
    for a, b in zip(rows, got):
        if a[3] != b[3] or not math.isclose(a[4][0], b[4][0], rel_tol=1e-4, abs_tol=1e-3) \
                or abs(a[5] - b[5]) > 1.5e-7 or abs(a[6] - b[6]) > 1.5e-7:
            problems.append(f"fence item {a[0]}: command {b[3]}, param1 {b[4][0]:g} at {b[5]:.7f}, {b[6]:.7f}; "
                            f"sent {a[3]}, {a[4][0]:g} at {a[5]:.7f}, {a[6]:.7f}")
    if problems:
        raise ml.LinkError(f"fence verification failed: {'; '.join(problems[:3])}")


def fence_up(run, v: Vehicle) -> bool:
    """Upload and verify ``v``'s geofence, then enable it (:data:`FENCE_PARAMS`, the changes kept in
    ``v.fence_params``; ``run``: the executor's flight, its scenario and output); whether it did (marked out
    otherwise: it does not fly without the fence it was planned with)."""
    conn = v.link.conn
    try:
        upload_verified(conn, v.fence)
    except ml.LinkLost:
        raise
    except ml.LinkError as exc:
        v.mark_out(f"fence upload failed: {exc}", run.out)
        return False
    wanted = {**FENCE_PARAMS, "FENCE_ALT_MAX": float(run.scenario.airspace.max_altitude)}
    before = read_params(conn, list(wanted))
    for name in [*sorted(set(wanted) - {"FENCE_ENABLE"}), "FENCE_ENABLE"]:  # enabled once it is set up
        if set_param(conn, name, wanted[name]) is None:
            v.mark_out(f"fence not enabled: {name} could not be set to {wanted[name]:g}", run.out)
            return False
        if before.get(name) != wanted[name]:
            v.fence_params[name] = [before.get(name), wanted[name]]
    changed = ", ".join(f"{k} {b if b is None else f'{b:g}'} -> {a:g}" for k, (b, a) in v.fence_params.items())
    print(f"{v.id}: fence of {len(v.fence)} items uploaded and verified, enabled ({changed or 'already so'})",
          file=run.out)
    return True
