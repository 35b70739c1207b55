"""Re-launch: work that a vehicle out left to nobody in the air, flown by a vehicle that has landed.

Recovery (:func:`mission.fly.recovery.recover`) hands what a vehicle out left to the vehicles still flying that
can take more. When none can (all landed, on their way down, or on batteries whose planned sorties must keep
their reserve), the work waits (``Takeovers.waiting``). Every monitor round :func:`relaunch` plans the waiting
work on the vehicles landed from their missions with their links up, from their bases (the project pipeline:
take-off, sweeps, landing, sorties on batteries); each given work gets its missions loaded as sorties after the
flight it landed from, the first uploaded at once, and stands in its battery swap (its ``swap_time`` on
batteries, none otherwise) until it is armed and started as a battery swap's next sortie is (asked of the
operator unless ``--yes``: once before the re-launch is loaded, and for a battery again once it is swapped; a
vehicle the operator says no for stays landed and is not asked again). ``--no-relaunch`` keeps landed vehicles on
the ground.

``run`` is the executor's flight (its scenario, options, origin, output and take-overs).
"""

from __future__ import annotations

from collections.abc import Sequence

from mission.fly import link as ml
from mission.fly import swap
from mission.fly.recovery import sub_scenario
from mission.fly.vehicle import Phase, Vehicle, simulated_end

#: the reasons a vehicle landed with that leave it free to fly again (landed from its mission, or never given any)
FREE = ("", "nothing to fly")
#: the operator's answers that mean yes
YES = ("y", "yes")


def relaunchable(v: Vehicle) -> bool:
    """Whether ``v`` stands landed from its mission (or had nothing to fly), its link up."""
    return v.status is Phase.LANDED and v.reason in FREE and v.link.conn is not None


def relaunch(run, vehicles: Sequence[Vehicle]) -> None:
    """Plan the work waiting for a re-launch on the vehicles that can fly it again (:func:`relaunchable`) and
    start each one given some on its way: its sorties loaded, the first uploaded, its battery swap under way. Work
    none of them can scan stays unflown, said once."""
    from mission.pipeline import plan_mission

    takeovers, out = run.takeovers, run.out
    free = []
    for v in vehicles:
        if relaunchable(v) and v.id not in takeovers.declined:
            try:
                ml.drain(v.link.conn)  # not read since it landed
            except ml.LinkLost as exc:
                ml.hang_up(v.link)
                print(f"{v.id}: link lost on the ground ({exc}): not re-launched", file=out)
                continue
            free.append(v)
    if not takeovers.waiting or not free:
        return
    waiting, takeovers.waiting = takeovers.waiting, []
    sub = sub_scenario(run.scenario, [v.id for v in free], [w.region for w in waiting])
    scannable = {r.id for r in sub.regions}
    unscannable = [w.region.id for w in waiting if w.region.id not in scannable]
    if unscannable:
        print(f"RECOVERY: nobody landed can scan {', '.join(unscannable)} either: left unflown", file=out)
    if not scannable:
        return
    options = run.options
    objective = "landed" if sub.sorties else options.objective  # sorties are planned to their last landing
    result = plan_mission(sub, planner=options.planner, seed=options.seed, objective=objective)
    flights = {f.uav: f for f in result.simulation.flights}
    predicted = {u.id: u.finish_s for u in result.plan_file.uavs}
    for m in result.missions:
        if not m.items:
            continue
        v = next(v for v in free if v.id == m.uav.id)
        regions = [p.region for p in m.passes]
        sorties = [s.mission for s in m.sorties] if len(m.sorties) > 1 else [m]
        now_s = v.t() or 0.0
        swap_s = v.uav.swap_time if v.uav.endurance is not None else 0.0
        battery = f" after a battery swap of {swap_s:g} s" if swap_s else ""
        left_by = ", ".join(dict.fromkeys(w.from_id for w in waiting if w.region.id in regions))
        if not options.yes and run.ask(f"{v.id}: re-launch it for {', '.join(regions)} (left by {left_by}), "
                                       f"{len(sorties)} sortie(s){battery}? [y/N] ").strip().lower() not in YES:
            takeovers.declined.add(v.id)
            takeovers.waiting += [w for w in waiting if w.region.id in regions]
            print(f"{v.id}: not re-launched (the operator's no); {', '.join(regions)} wait for another", file=out)
            continue
        v.relaunch(sorties, run.origin, regions)
        clock = v.link.clock_ms if v.link.clock_ms is not None else 0
        v.move(Phase.SWAPPING, sortie=v.sortie, until_ms=clock + round(1000 * swap_s))
        v.sim_flight = flights.get(v.id)
        v.predicted_s = now_s + swap_s + predicted[v.id] if predicted.get(v.id) is not None else None
        v.simulated_s = now_s + swap_s + simulated_end(v.sim_flight, options.objective)
        for w in waiting:
            if w.region.id in regions:
                entry = next((e for e in takeovers.recovered if e.get("relaunched") and e["from"] == w.from_id
                              and e["to"] == v.id and e["at_s"] == w.at_s), None)
                if entry is None:
                    entry = {"from": w.from_id, "to": v.id, "regions": [], "at_s": w.at_s, "relaunched": True}
                    takeovers.recovered.append(entry)
                entry["regions"].append(w.region.id)
        print(f"RECOVERY: {v.id} re-launched for {', '.join(regions)} (left by {left_by}): {len(sorties)} sortie(s) "
              f"from its base{battery}", file=out)
        try:
            swap.upload_next(run, v)
        except ml.LinkLost as exc:
            swap.power_off(run, v, exc)
