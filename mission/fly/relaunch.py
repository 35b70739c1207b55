"""Re-launch: work that a vehicle out left to nobody in the air, flown by a vehicle that has landed.

Recovery (:func:`mission.fly.recovery.recover`) hands what a vehicle out left to the vehicles still flying that can
take more. When none can (all landed, on their way down, or on batteries whose planned sorties must keep their
reserve), the work waits (``Takeovers.waiting``). Every monitor round :func:`relaunch` plans the waiting work on the
vehicles landed from their missions with their links up and heard (and batteries left), from their bases (the
project pipeline: take-off, sweeps, landing, sorties on batteries); each given work gets its missions loaded as
sorties after the flight it landed from, the first uploaded at once, and stands in its battery swap (its
``swap_time`` on batteries, none otherwise) until it is armed and started as a battery swap's next sortie is (asked
of the operator unless ``--yes``: once before the re-launch is loaded, and for a battery again once it is swapped; a
vehicle the operator says no for stays landed and is not asked again, nor is one the work could not be planned on).
Among no-fly zones (the UAVs kept apart), one vehicle is re-launched at a time, and only while no other is in the
air: a re-launch is not planned against the others' flights. ``--no-relaunch`` keeps landed vehicles on the ground;
work nobody could be re-launched for is said at the end (:func:`say_unflown`).

``run`` is the executor's flight (its scenario, options, origin, output and take-overs).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from mission.errors import MissionError
from mission.fly import link as ml
from mission.fly import swap
from mission.fly.recovery import plan_again, sub_scenario
from mission.fly.report import operator_yes
from mission.fly.telemetry import silence
from mission.fly.vehicle import Phase, Vehicle, simulated_end

#: the most messages read from a landed vehicle before it is re-launched (all it sent since it landed)
BACKLOG = 100_000


def relaunchable(v: Vehicle) -> bool:
    """Whether ``v`` stands landed from its mission (not one that had nothing to fly: it has no fence up), its
    link open."""
    return v.status is Phase.LANDED and not v.reason and v.link.conn is not None


def batteries_left(v: Vehicle) -> int | None:
    """How many more sorties ``v``'s batteries allow (None: no limit)."""
    return None if v.uav.batteries is None else v.uav.batteries - len(v.flown) - 1


def relaunch(run, vehicles: Sequence[Vehicle]) -> None:
    """Plan the work waiting for a re-launch on the vehicles that can fly it again (:func:`relaunchable`, heard,
    with a battery left) and start each one given some on its way: its sorties loaded, the first uploaded, its
    battery swap under way. Work none of them can scan waits for another; a planning error (a field beyond
    their batteries) leaves it waiting too, said, and those vehicles are not tried again."""

    takeovers, out, options = run.takeovers, run.out, run.options
    apart = run.scenario.airspace is not None  # kept apart: one at a time, nobody else up
    if not takeovers.waiting or apart and any(v.airborne or v.status is Phase.SWAPPING for v in vehicles):
        return
    free = [v for v in vehicles if relaunchable(v) and v.id not in takeovers.declined and _ready(run, v)]
    if not free:
        return
    free = free[:1] if apart else free
    waiting = takeovers.waiting
    sub = sub_scenario(run.scenario, [v.id for v in free], [w.region for w in waiting])
    sub = dataclasses.replace(sub, uavs=tuple(dataclasses.replace(u, batteries=batteries_left(_of(free, u.id)))
                                              for u in sub.uavs))
    scannable = {r.id for r in sub.regions}
    if not scannable:
        return
    objective = "landed" if sub.sorties else options.objective  # sorties are planned to their last landing
    try:
        result = plan_again(sub, options, objective)
    except MissionError as exc:
        takeovers.declined.update(v.id for v in free)
        print(f"RECOVERY: {', '.join(v.id for v in free)} not re-launched for {', '.join(sorted(scannable))}: "
              f"{getattr(exc, 'message', exc)}", file=out)  # the message: its field names the plan's sub-scenario
        return
    takeovers.waiting = [w for w in waiting if w.region.id not in scannable]
    flights = {f.uav: f for f in result.simulation.flights}
    predicted = {u.id: u.finish_s for u in result.plan_file.uavs}
    for m in result.missions:
        if m.items:
            _start(run, _of(free, m.uav.id), m, [w for w in waiting if w.region.id in {p.region for p in m.passes}],
                   flights.get(m.uav.id), predicted.get(m.uav.id))


def _of(vehicles: Sequence[Vehicle], uav_id: str) -> Vehicle:
    return next(v for v in vehicles if v.id == uav_id)


def _ready(run, v: Vehicle) -> bool:
    """Whether landed ``v`` is heard now (all it sent since it landed read, so that its clock is now) and has a
    battery left; one that is not is said once and not tried again."""
    why = None
    try:
        ml.drain(v.link.conn, limit=BACKLOG)
        why = silence(v.link, run.options.link_timeout_s, run.options.speedup)
    except ml.LinkLost as exc:
        ml.hang_up(v.link)
        why = f"link lost ({exc})"
    left = batteries_left(v)
    if why is None and left is not None and left <= 0:
        why = f"all its {v.uav.batteries} batteries flown"
    if why is not None:
        run.takeovers.declined.add(v.id)
        print(f"{v.id}: not re-launched: {why}", file=run.out)
    return why is None


def _start(run, v: Vehicle, m, given: Sequence, flight, predicted_s: float | None) -> None:
    """Re-launch ``v`` with mission ``m`` (its sorties) for the work ``given`` (:class:`Left`), as the operator
    allows: loaded, in its battery swap, the first sortie uploaded, the take-over recorded."""
    takeovers, out = run.takeovers, run.out
    regions = [p.region for p in m.passes]
    sorties = [s.mission for s in m.sorties] if len(m.sorties) > 1 else [m]
    swap_s = v.uav.swap_time if v.uav.endurance is not None else 0.0
    battery = f" after a battery swap of {swap_s:g} s" if swap_s else ""
    left_by = ", ".join(dict.fromkeys(w.from_id for w in given))
    if not run.options.yes and not operator_yes(run, f"{v.id}: re-launch it for {', '.join(regions)} (left by "
                                                     f"{left_by}), {len(sorties)} sortie(s){battery}? [y/N] "):
        takeovers.declined.add(v.id)
        takeovers.waiting += list(given)
        print(f"{v.id}: not re-launched (the operator's no); {', '.join(regions)} wait for another", file=out)
        return
    now_s = v.t() or 0.0
    v.relaunch(sorties, run.origin, regions)
    v.move(Phase.SWAPPING, sortie=v.sortie, until_ms=v.link.clock_ms + round(1000 * swap_s))
    v.sim_flight, v.sim_start_s = flight, now_s + swap_s
    v.predicted_s = None if predicted_s is None else v.sim_start_s + predicted_s
    v.simulated_s = None if flight is None else v.sim_start_s + simulated_end(flight, run.options.objective)
    print(f"RECOVERY: {v.id} re-launched for {', '.join(regions)} (left by {left_by}): {len(sorties)} sortie(s) "
          f"from its base{battery}", file=out)
    try:
        swap.upload_next(run, v)
    except ml.LinkLost as exc:
        swap.power_off(run, v, exc)
    if v.status is Phase.SWAPPING:  # up, or reconnecting: the work is its now (out: recovered from it in turn)
        for w in given:
            entry = next((e for e in takeovers.recovered if e.get("relaunched") and e["from"] == w.from_id
                          and e["to"] == v.id and e["at_s"] == w.at_s), None)
            if entry is None:
                entry = {"from": w.from_id, "to": v.id, "regions": [], "at_s": w.at_s, "relaunched": True}
                takeovers.recovered.append(entry)
            entry["regions"].append(w.region.id)


def say_unflown(run) -> None:
    """At the end of the flight: the work still waiting, which no vehicle could be re-launched for."""
    why = "no vehicle could be re-launched for it" if run.options.relaunch else "landed vehicles kept down"
    for w in run.takeovers.waiting:
        print(f"not flown: {w.region.id} (left by {w.from_id}): {why}", file=run.out)
