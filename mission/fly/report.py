"""What a flight tells: the monitor's table, the briefing before arming, the operator's answers, and each vehicle's
``flight.json`` entry (times in s on the vehicle's clock from its first take-off command)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from mission.fly.vehicle import Phase, Vehicle, item_regions


def operator_yes(run, question: str) -> bool:
    """The operator's answer to ``question`` on ``run.ask``: yes for ``y`` or ``yes``; a closed input is a no."""
    try:
        answer = run.ask(question)
    except EOFError:
        return False
    return answer.strip().lower() in ("y", "yes")


def print_table(vehicles: Sequence[Vehicle], out) -> None:
    """One line per vehicle: status, mode, armed, item, region, regions done, time, time ahead (-) or behind
    (+) the simulation at the last item reached, altitude, speed, battery, last text (redrawn on a terminal)."""
    rows = [f"{'UAV':<8} {'status':<8} {'mode':<8} {'arm':<4} {'item':>9} {'region':<10} {'done':>5} {'t s':>7} "
            f"{'vs sim':>7} {'alt m':>6} {'m/s':>5} {'batt':>5}  last message"]
    for v in vehicles:
        link, t = v.link, v.t()
        text = link.texts[-1] if link.texts else ""
        region = v.region_of(link.seq) or ""
        done = len(v.done_regions()) if v.items else 0
        ahead = ""
        flight = v.sim_flight
        if flight is not None and link.reached_ms and len(flight.item_times) == len(v.items):
            seq = max(link.reached_ms)
            if seq - 1 < len(flight.item_times) and math.isfinite(flight.item_times[seq - 1]):
                ahead = f"{v.t(link.reached_ms[seq]) - v.sim_start_s - flight.item_times[seq - 1]:+.0f}"
        rows.append(f"{v.id:<8} {v.status:<8} {link.mode:<8} {'yes' if link.armed else 'no':<4} "
                    f"{f'{link.seq}/{max(len(v.rows) - 1, 0)}':>9} {region:<10} "
                    f"{f'{done}/{len(item_regions(v.items))}':>5} {'' if t is None else f'{t:.0f}':>7} {ahead:>7} "
                    f"{'' if link.local is None else f'{link.local[2]:.0f}':>6} {link.speed:>5.1f} "
                    f"{'' if link.battery is None else f'{link.battery:.0f}%':>5}  {text}")
    table = "\n".join(rows)
    if getattr(out, "isatty", lambda: False)():
        out.write("\x1b[H\x1b[2J" + table + "\n")
    else:
        out.write(table + "\n")
    out.flush()


def briefing(flying: Sequence[Vehicle], document: Mapping) -> str:
    """What is about to fly: vehicle, link, items, regions, altitude and predicted finish (s)."""
    predicted = {u["id"]: u.get("finish_s") for u in document.get("uavs", [])}
    lines = ["about to fly:"]
    for v in flying:
        regions = [p.region for p in v.mission.passes]
        extra = sorted({i.region for i in v.items if i.region} - set(regions))
        flights = (f"sortie 1 of {v.sorties} ({len(v.rows)} items; then a battery swap of {v.uav.swap_time:g} s "
                   "before each next one)" if v.sortie else f"{len(v.rows)} items")
        lines.append(f"  {v.id} at {v.url}: {flights}, regions {', '.join(regions + extra)}, "
                     f"{v.mission.uav.altitude:g} m above home, predicted finish {predicted.get(v.id, 0):.0f} s")
    return "\n".join(lines)


def flight_entry(v: Vehicle) -> dict:
    """``v``'s entry of ``flight.json``'s ``uavs`` (:mod:`mission.formats.flight_file`): status, finish (its last
    region's last waypoint reached: :meth:`Vehicle.last_scan_seq`), landing, regions done, the plan's and the
    simulator's times, its sorties."""
    link = v.link
    finish_seq = v.last_scan_seq() if not v.queue and v.takeoff_ms is not None else None
    finish = None
    if finish_seq is not None and finish_seq in link.reached_ms:
        finish = v.t(link.reached_ms[finish_seq])
    elif finish_seq is not None and v.status is Phase.LANDED:
        later = [ms for seq, ms in link.reached_ms.items() if seq > finish_seq]
        finish = v.t(min(later)) if later else None
    entry = {"id": v.id, "status": "landed" if v.status is Phase.LANDED else "out", "finish_s": finish,
             "landed_s": v.t(v.landed_ms) if v.landed_ms is not None else None,
             "regions_done": v.regions_done, "predicted_s": v.predicted_s, "simulated_s": v.simulated_s}
    if v.reason:
        entry["reason"] = v.reason
    if v.level_bank is not None:
        entry["banked_line_s"] = v.banked_line_s()
    if v.fence:
        entry["fence"] = {"items": len(v.fence), "params": dict(v.fence_params), "breaches": v.link.fence_breaches}
    if v.sortie:
        flown = [(f.takeoff_ms, f.landed_ms) for f in v.flown]
        if v.takeoff_ms is not None:
            flown.append((v.takeoff_ms, v.landed_ms if v.status is Phase.LANDED else None))
        def at(ms):  # v.t(None) would be now
            return None if ms is None else v.t(ms)

        entry["sorties"] = [{"takeoff_s": at(up), "landed_s": at(down),
                             "flight_s": None if down is None or up is None else (down - up) / 1000.0}
                            for up, down in flown]
    return entry
