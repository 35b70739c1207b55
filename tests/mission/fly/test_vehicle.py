"""A vehicle's life as a state machine (:mod:`mission.fly.vehicle`): the legal steps, the refused ones, the data
each phase holds."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from mission.fly.vehicle import TRANSITIONS, IllegalTransition, Phase, State, Vehicle, transition

#: a vehicle's life (README, "Flying real vehicles"), written out here apart from the module's table
LIFE = {"waiting": {"connected", "out"}, "connected": {"checked", "out"},
        "checked": {"uploaded", "landed", "out"},  # landed: nothing to fly
        "uploaded": {"armed", "out"}, "armed": {"flying", "out"}, "flying": {"swapping", "landed", "out"},
        "swapping": {"armed", "swapping", "out"},  # swapping: its link lost in the swap (powered off), back
        "landed": {"swapping"},  # re-launched for work left to nobody
        "out": {"back"}, "back": {"landed", "out"}}  # back: its lost link heard again
#: the data a step to these phases must carry; the others need none
NEEDED = {Phase.SWAPPING: {"sortie": 2, "until_ms": 90_000}, Phase.OUT: {"reason": "link lost"},
          Phase.BACK: {"reason": "link lost"}}
LEGAL = [(a, b) for a in Phase for b in Phase if b in LIFE[a]]
ILLEGAL = [(a, b) for a in Phase for b in Phase if b not in LIFE[a]]


@pytest.mark.parametrize("start, end", LEGAL, ids=[f"{a}->{b}" for a, b in LEGAL])
def test_every_legal_step_is_accepted(start, end):
    """Every step of a vehicle's life is taken, to a state of the new phase holding the data it was given."""
    state = transition(State(start), end, **NEEDED.get(end, {}))
    assert state.phase is end
    for name, value in NEEDED.get(end, {}).items():
        assert getattr(state, name) == value


def test_every_step_outside_the_life_is_refused_and_the_table_is_that_life():
    """Every other step of the 100 pairs of phases (landed -> uploaded, out -> armed, flying -> flying, ...; of
    the steps to itself only swapping -> swapping, its link lost and found again in the battery swap, is one)
    raises IllegalTransition naming both phases; the module's table is exactly the life above."""
    assert {str(a): {str(b) for b in targets} for a, targets in TRANSITIONS.items()} == LIFE
    wrong = []
    for start, end in ILLEGAL:
        try:
            transition(State(start), end, **NEEDED.get(end, {}))
            wrong.append((start, end, "accepted"))
        except IllegalTransition as exc:
            if not str(exc).startswith(f"{start} -> {end} is not a step"):
                wrong.append((start, end, str(exc)))
    assert len(ILLEGAL) == 100 - len(LEGAL) and wrong == []


def test_a_landed_vehicle_only_swaps_for_a_re_launch_and_an_out_one_only_comes_back():
    """Landed leads only to a battery swap, that of a re-launch (landed -> uploaded is refused, the message names
    the one way on); out leads only back (its lost link heard again), and back to landed or out again: neither
    is ever armed or given a mission."""
    with pytest.raises(IllegalTransition, match=r"landed -> uploaded .*\(from landed: swapping\)"):
        transition(State(Phase.LANDED), Phase.UPLOADED)
    with pytest.raises(IllegalTransition, match=r"out -> armed .*\(from out: back\)"):
        transition(State(Phase.OUT), Phase.ARMED)
    for phase in (Phase.UPLOADED, Phase.ARMED, Phase.FLYING, Phase.SWAPPING):
        with pytest.raises(IllegalTransition):
            transition(State(Phase.BACK, reason="link lost"), phase)


def test_a_step_without_the_data_of_its_phase_or_with_foreign_data_is_refused():
    """A battery swap needs when it ends, going out needs a reason, and a phase takes no data it does not hold
    (a flying vehicle has no reason)."""
    with pytest.raises(IllegalTransition, match="swapping needs until_ms"):
        transition(State(Phase.FLYING, sortie=1), Phase.SWAPPING, sortie=2)
    with pytest.raises(IllegalTransition, match="out needs reason"):
        transition(State(Phase.FLYING), Phase.OUT)
    with pytest.raises(IllegalTransition, match="flying holds no reason"):
        transition(State(Phase.ARMED), Phase.FLYING, reason="why")


def test_every_phase_is_reached_from_waiting_and_every_unfinished_one_can_drop_out():
    """The diagram has no dead phase: all are reachable from waiting, and every phase but the final ones can go
    out (a vehicle can be lost at any moment)."""
    seen, todo = {Phase.WAITING}, [Phase.WAITING]
    while todo:
        for b in TRANSITIONS[todo.pop()] - seen:
            seen.add(b)
            todo.append(b)
    assert seen == set(Phase)
    assert all(Phase.OUT in TRANSITIONS[p] for p in Phase if p not in (Phase.LANDED, Phase.OUT))
    assert TRANSITIONS[Phase.OUT] == {Phase.BACK}


def test_a_vehicle_flies_two_sorties_and_refuses_a_step_back_naming_itself():
    """A vehicle walks its life through two sorties with a battery swap between (its status equal to the phase's
    name all along); once landed, a step back to uploaded raises naming the vehicle and leaves it landed."""
    v = Vehicle(uav=SimpleNamespace(id="A"), url="tcp:x", mission=None)
    for phase, data in [(Phase.CONNECTED, {}), (Phase.CHECKED, {}), (Phase.UPLOADED, {}), (Phase.ARMED, {"sortie": 1}),
                        (Phase.FLYING, {"sortie": 1}), (Phase.SWAPPING, {"sortie": 2, "until_ms": 60_000}),
                        (Phase.ARMED, {"sortie": 2}), (Phase.FLYING, {"sortie": 2}), (Phase.LANDED, {})]:
        v.move(phase, **data)
        assert v.status == str(phase) and v.state.sortie == data.get("sortie", 0)
    with pytest.raises(IllegalTransition, match="^A: landed -> uploaded"):
        v.move(Phase.UPLOADED)
    assert v.status == "landed" and v.reason == ""


def test_a_swapping_vehicle_whose_link_is_lost_stays_swapping_until_it_is_back_or_out():
    """A vehicle that powers off in its battery swap steps swapping -> swapping holding why its link is down and
    the wall time it must answer by (the sortie and the swap's end kept); back on a new connection it steps to
    swapping again without them, then arms; one that does not come back steps out. Swapping still needs when
    the swap ends, and holds no ``at_ms``."""
    swapping = transition(State(Phase.FLYING, sortie=1), Phase.SWAPPING, sortie=2, until_ms=60_000)
    down = transition(swapping, Phase.SWAPPING, sortie=2, until_ms=60_000, reason="link lost (reset)",
                      reconnect_by=123.0)
    assert (down.phase, down.sortie, down.until_ms, down.reason, down.reconnect_by) == (
        Phase.SWAPPING, 2, 60_000, "link lost (reset)", 123.0)
    back = transition(down, Phase.SWAPPING, sortie=2, until_ms=60_000)
    assert back.reason == "" and back.reconnect_by is None
    assert transition(back, Phase.ARMED, sortie=2).phase is Phase.ARMED
    assert transition(down, Phase.OUT, reason="not back").phase is Phase.OUT
    with pytest.raises(IllegalTransition, match="swapping -> swapping: swapping needs until_ms"):
        transition(down, Phase.SWAPPING, sortie=2, reason="link lost")
    with pytest.raises(IllegalTransition, match="swapping holds no at_ms"):
        transition(down, Phase.SWAPPING, until_ms=60_000, at_ms=5)
