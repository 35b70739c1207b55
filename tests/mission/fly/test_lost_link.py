"""A vehicle whose link fails (a TCP reset, a broken pipe, an unplugged serial device: an ``OSError`` on a send or
a receive) is lost as a silent one is: marked out through its state machine, its work recovered by the others,
and ``fly`` goes on (issue 31: the error escaped and ended ``fly`` with exit 2, as if the input were bad)."""

from __future__ import annotations

import errno

import pytest
from fake_copter import DyingLinkCopter, FakeCopter, fleet, fly_fakes, plan_small, victim_of

RESET = ConnectionResetError(errno.ECONNRESET, "Connection reset by peer")
BROKEN = BrokenPipeError(errno.EPIPE, "Broken pipe")
UNPLUGGED = OSError(errno.EIO, "Input/output error")  # a serial device pulled out


@pytest.fixture(scope="module")
def planned():
    return plan_small()


@pytest.fixture(scope="module")
def planned_in_sorties():
    planned = plan_small(endurance=150.0, reserve=10.0, swap_time=30.0)
    assert any(len(m.sorties) > 1 for m in planned[2])
    return planned


@pytest.mark.parametrize("error, dies", [
    (RESET, lambda c, op: op == "mission_count_send"),  # its first upload, on the ground
    (UNPLUGGED, lambda c, op: op == "mission_item_int_send" and len(c.pending) > 3),  # halfway through it
    (BROKEN, lambda c, op: op == "mission_request_int_send"),  # its verification
], ids=["upload-count", "upload-items", "verification"])
def test_a_link_failing_during_the_upload_is_lost_and_its_regions_flown_by_the_others(planned, error, dies):
    """A vehicle whose link fails while its mission goes up is out as ``link lost (<the system's words>)``, never
    armed, and its regions are flown by the others: every region ends >= 99 % covered."""
    _, _, missions = planned
    victim, _ = victim_of(missions)
    fakes = fleet(missions, victim, DyingLinkCopter, error=error, dies=dies)
    result, said = fly_fakes(planned, fakes)
    gone = next(v for v in result.vehicles if v.id == victim.uav.id)
    assert fakes[victim.uav.id].died is not None, said
    assert gone.status == "out" and gone.reason == f"link lost ({error.strerror})", said
    assert gone.link.conn is None and not fakes[victim.uav.id].ever_armed
    taken = sorted(region for r in result.document["recovered"] for region in r["regions"])
    assert taken == sorted(p.region for p in victim.passes), said
    assert result.document["complete"], (result.coverage, said)


@pytest.mark.parametrize("error", [RESET, UNPLUGGED], ids=["reset", "unplugged"])
def test_a_link_failing_in_flight_is_lost_and_the_rest_of_its_work_recovered(planned, error):
    """A vehicle whose link fails on a receive halfway through its first region is out as a lost link at that
    moment; the rest of that region and its second region go to the others, and every region ends >= 99 %
    covered."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, DyingLinkCopter, error=error,
                  dies=lambda c, op: op == "recv_match" and c.running and c.current >= halfway)
    result, said = fly_fakes(planned, fakes)
    entry = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    assert entry["status"] == "out" and entry["reason"] == f"link lost ({error.strerror})", said
    first, second = (p.region for p in victim.passes)
    taken = [region for r in result.document["recovered"] for region in r["regions"]]
    assert second in taken and any(r == first or r.startswith(first + "~") for r in taken), said
    assert all(r["from"] == victim.uav.id for r in result.document["recovered"])
    assert all(u["status"] == "landed" for u in result.document["uavs"] if u["id"] != victim.uav.id), said
    assert result.document["complete"], (result.coverage, said)


def test_a_taker_whose_link_fails_during_its_amendment_is_lost_and_its_work_handed_on(planned):
    """A vehicle switches to RTL; the first taker's link breaks as its amended mission goes up (a broken pipe on
    the send): it is out as a lost link too, and what it held (its own regions and the pieces it was being
    given, among them the recovered ``F1~1``) goes on to the vehicle left, which completes the survey."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    broken = []

    def dies(c, op):
        if op == "mission_count_send" and c.running and not broken:
            broken.append(c.sysid)
        return bool(broken) and broken[0] == c.sysid

    fakes = {m.uav.id: (FakeCopter(k + 1, rtl_after=halfway) if m is victim
                        else DyingLinkCopter(k + 1, error=BROKEN, dies=dies)) for k, m in enumerate(missions)}
    result, said = fly_fakes(planned, fakes)
    assert broken, said
    taker = next(uid for uid, f in fakes.items() if f.sysid == broken[0])
    out = {u["id"]: u for u in result.document["uavs"]}
    assert out[taker]["status"] == "out" and out[taker]["reason"] == "link lost (Broken pipe)", said
    assert "mode RTL" in out[victim.uav.id]["reason"]
    (last,) = (uid for uid in out if uid not in (taker, victim.uav.id))
    assert out[last]["status"] == "landed", said
    handed_on = [r for r in result.document["recovered"] if r["from"] == taker]
    assert handed_on and all(r["to"] == last for r in handed_on), said
    assert result.document["complete"], (result.coverage, said)


def test_a_link_failing_during_the_battery_swap_for_good_is_out_as_not_back_and_fly_ends(planned_in_sorties):
    """A vehicle between two sorties (landed, its next sortie's mission uploaded, its battery being swapped) whose
    serial link is pulled out and never answers again (a power-off is expected, so its endpoint is tried again
    until the swap timeout) is out as not back, naming the failure, never armed again; the others land and
    ``fly`` returns its flight.json (nobody takes the work in the air, where the others keep their planned
    sorties: a vehicle landed from its last sortie is re-launched for it)."""
    _, _, missions = planned_in_sorties
    victim = next(m for m in missions if len(m.sorties) > 1)
    fakes = fleet(missions, victim, DyingLinkCopter, error=UNPLUGGED,
                  dies=lambda c, op: op == "recv_match" and len(c.uploads) == 2 and not c.armed)
    result, said = fly_fakes(planned_in_sorties, fakes)
    gone = next(v for v in result.vehicles if v.id == victim.uav.id)
    assert fakes[victim.uav.id].died is not None and fakes[victim.uav.id].armings == 1, said
    assert gone.status == "out", said
    assert gone.reason == ("not back within 330 s after its link was lost in its battery swap (Input/output "
                           "error)"), said
    assert gone.state.at_ms is not None and len(gone.flown) == 1  # out between its sorties, after the first
    assert all(u["status"] == "landed" for u in result.document["uavs"] if u["id"] != victim.uav.id), said
    assert any(r["from"] == victim.uav.id and r.get("relaunched") for r in result.document["recovered"]), said
