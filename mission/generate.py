"""Generated scenarios: a random instance (``planner.instances``) as a scenario document."""

from __future__ import annotations

import yaml

from planner.instances import Instance


def scenario_document(instance: Instance, name: str) -> dict:
    """A scenario mapping (the YAML schema) of centre-and-area regions with drag factors."""
    uav_ids = [f"U{i + 1}" for i in range(len(instance.max_speed))]
    return {
        "name": name,
        "base": [round(float(v), 3) for v in instance.base],
        "uavs": [{"id": uid, "max_speed": round(float(v), 3), "altitude": round(float(h), 1),
                  "scan_width": round(float(w), 3)}
                 for uid, v, h, w in zip(uav_ids, instance.max_speed, instance.altitude, instance.scan_width)],
        "regions": [{"id": f"R{j + 1}", "center": [round(float(x), 3), round(float(y), 3)],
                     "area": round(float(a), 3),
                     "drag": {uid: max(round(float(d), 4), 1e-4)
                              for uid, d in zip(uav_ids, instance.drag[:, j]) if d > 0}}
                    for j, ((x, y), a) in enumerate(zip(instance.centres, instance.areas))],
    }


def scenario_yaml(instance: Instance, name: str) -> str:
    return yaml.safe_dump(scenario_document(instance, name), sort_keys=False, default_flow_style=None)
