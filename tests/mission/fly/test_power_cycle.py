"""A battery swap with a power cycle (issue 31): a vehicle that loses power when its battery comes out, its link
reset or silent, is kept swapping, reconnected on its endpoint (a new connection, the same system id), checked
and given its next sortie again, and flies on as after a powered swap; one that does not come back within the
swap timeout is out with that reason."""

from __future__ import annotations

import pytest
from fake_copter import FakeCopter, PowerCycledCopter, fly_fakes


def _fleet(missions, **power_cycled):
    """The UAV of several sorties a PowerCycledCopter built with ``power_cycled``, the others FakeCopters."""
    victim = next(m for m in missions if len(m.sorties) > 1)
    return victim, {m.uav.id: PowerCycledCopter(k + 1, **power_cycled) if m is victim else FakeCopter(k + 1)
                    for k, m in enumerate(missions)}


def _swapped_copters(fake):
    """The copter and every one reborn from it, in turn."""
    while fake is not None:
        yield fake
        fake = fake.reborn


@pytest.mark.parametrize("power_off", [
    {"off": "reset"},  # 2 s after it disarms: a TCP link reset, perhaps while its next sortie goes up
    {"off": "silent", "powers_off": lambda c: c.landed_t is not None and c.t - c.landed_t >= 20.0},  # UDP, later
], ids=["reset-at-landing", "silent-mid-swap"])
def test_a_vehicle_powered_off_in_its_swap_comes_back_and_flies_all_its_sorties(planned_in_sorties, power_off):
    """The vehicle powers off after each landing and answers again on a new connection 1.5 s of wall time later
    (after failed attempts): every next sortie is uploaded and verified on the rebooted autopilot (whose clock
    starts again), it flies all its sorties and ends landed with its regions done; its times go on over the
    reboots (each take-off at least its 30 s swap after the landing before), and every region is >= 99 %
    covered."""
    _, _, missions = planned_in_sorties
    victim, fakes = _fleet(missions, back_after_s=1.5, **power_off)
    result, said = fly_fakes(planned_in_sorties, fakes)
    entry = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    copters = list(_swapped_copters(fakes[victim.uav.id]))
    assert entry["status"] == "landed", said
    assert len(copters) == len(victim.sorties)  # a new connection after each swap (none after the last landing)
    assert fakes[victim.uav.id].connects > 2, said  # tried while it was off
    for k, copter in enumerate(copters[1:], start=1):
        assert [len(u.rows) - 1 for u in copter.uploads] == [len(victim.sorties[k].mission.items)], said
        assert copter.armings == 1 and copter.sysid == fakes[victim.uav.id].sysid
    assert said.count(f"{victim.uav.id}: link lost in its battery swap") == len(victim.sorties) - 1, said
    assert said.count(f"{victim.uav.id}: reconnected") == len(victim.sorties) - 1, said
    flown = entry["sorties"]
    assert len(flown) == len(victim.sorties)
    for before, after in zip(flown, flown[1:]):
        assert before["landed_s"] > before["takeoff_s"] and after["takeoff_s"] - before["landed_s"] >= 30.0 - 0.5
    assert sorted(entry["regions_done"]) == sorted({p.region for p in victim.passes})
    assert all(u["status"] == "landed" for u in result.document["uavs"]), said
    assert result.document["complete"], (result.coverage, said)


def test_after_a_power_cycle_the_operator_is_asked_as_after_a_powered_swap(planned_in_sorties):
    """Without --yes the operator is asked before the first take-off and before each next sortie, also when the
    vehicle was powered off and reconnected in between; a no after the reconnection marks it out naming the
    sortie, the rebooted autopilot holding its next sortie's mission but never armed."""
    _, _, missions = planned_in_sorties
    victim, fakes = _fleet(missions, back_after_s=0.5)
    asked = []

    def ask(question):
        asked.append(question)
        return "n" if question.startswith(f"{victim.uav.id}: ") else "y"

    result, said = fly_fakes(planned_in_sorties, fakes, ask=ask, yes=False)
    entry = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    mine = [q for q in asked if q.startswith(f"{victim.uav.id}: ")]
    assert asked[0].startswith("arm and fly") and len(mine) == 1, asked
    assert f"battery swapped? arm and fly sortie 2 of {len(victim.sorties)}" in mine[0], asked
    assert entry["status"] == "out" and "sortie 2" in entry["reason"] and "not confirmed" in entry["reason"], said
    reborn = fakes[victim.uav.id].reborn
    assert reborn is not None and len(reborn.uploads) == 1 and reborn.armings == 0, said


def test_a_vehicle_that_does_not_come_back_from_its_swap_is_out_with_that_reason(planned_in_sorties):
    """A vehicle whose link falls silent in its battery swap and never answers again is tried again until the
    swap timeout (its 30 s swap and 300 s margin, scaled by the speed-up, at least 5 s of wall time), then out
    as not back, after its first sortie; the others land and ``fly`` returns its flight.json (its unflown
    sortie's work flown by a vehicle landed, re-launched)."""
    _, _, missions = planned_in_sorties
    victim, fakes = _fleet(missions, back_after_s=None, off="silent",
                           powers_off=lambda c: c.landed_t is not None and c.t - c.landed_t >= 20.0)
    result, said = fly_fakes(planned_in_sorties, fakes)
    gone = next(v for v in result.vehicles if v.id == victim.uav.id)
    assert gone.status == "out", said
    assert gone.reason == ("not back within 330 s after its link was lost in its battery swap (nothing heard for "
                           "10 s)"), said
    assert len(gone.flown) == 1 and gone.link.conn is None and fakes[victim.uav.id].connects > 2
    assert all(u["status"] == "landed" for u in result.document["uavs"] if u["id"] != victim.uav.id), said
    assert any(r["from"] == victim.uav.id and r.get("relaunched") for r in result.document["recovered"]), said


class _Impostor(PowerCycledCopter):
    """A PowerCycledCopter whose endpoint, once it is off, is answered by another autopilot (system id 9)."""

    def connection(self):
        conn = super().connection()
        if conn is not self:
            conn.sysid = 9
        return conn


def test_a_new_connection_answered_by_another_system_is_not_taken_for_the_vehicle(planned_in_sorties):
    """When the endpoint of a vehicle powered off in its swap is answered by another system id, that connection is
    closed and never commanded: the vehicle is out naming both ids, its next sortie never uploaded to the other
    autopilot nor armed there."""
    _, _, missions = planned_in_sorties
    victim = next(m for m in missions if len(m.sorties) > 1)
    fakes = {m.uav.id: _Impostor(k + 1, back_after_s=0.3) if m is victim else FakeCopter(k + 1)
             for k, m in enumerate(missions)}
    result, said = fly_fakes(planned_in_sorties, fakes)
    gone = next(v for v in result.vehicles if v.id == victim.uav.id)
    mine = fakes[victim.uav.id]
    assert gone.status == "out", said
    assert gone.reason == f"fake:{victim.uav.id} answered as system 9, not {mine.sysid}, after its battery swap"
    assert mine.reborn is not None and mine.reborn.uploads == [] and mine.reborn.armings == 0, said
