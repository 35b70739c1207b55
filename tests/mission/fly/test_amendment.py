"""An amended mission uploaded in flight (:func:`mission.fly.recovery._upload_amendment`) against an in-memory
autopilot that flies a replaced item as it was loaded until it is restarted, as ArduPilot does
(``AP_Mission::replace_cmd``): where the vehicle is sent afterwards, and where it is left alone."""

from __future__ import annotations

import dataclasses
import io

import pytest
from fake_copter import FakeCopter, plan_small

from mission.fly import link as ml
from mission.fly.recovery import _upload_amendment
from mission.fly.telemetry import message_hook
from mission.fly.vehicle import LinkState, Phase, State, Vehicle


@pytest.fixture(scope="module")
def planned():
    return plan_small()


def _flying(planned, at: int):
    """A vehicle flying its planned mission towards item ``at`` on a fake autopilot whose clock runs at the wall
    clock's rate (it barely moves while the amendment goes up): (vehicle, fake, origin)."""
    scenario, _, missions = planned
    mission = missions[0]
    fake = FakeCopter(1, speedup=1.0)
    fake.target_system, fake.target_component = 1, 1
    vehicle = Vehicle(uav=mission.uav, url="fake", mission=mission, items=list(mission.items),
                      state=State(Phase.FLYING), link=LinkState(mode="AUTO", clock_ms=0), t0_ms=0)
    vehicle.set_items(list(mission.items), scenario.origin)
    vehicle.link.conn = fake
    fake.message_hooks.append(message_hook(vehicle, scenario.origin, None))
    ml.request_streams(fake)
    ml.upload_verified(fake, vehicle.rows)
    fake.armed, fake.mode, fake.running = True, "AUTO", True
    fake._begin(at)
    ml.wait_for(fake, ["MISSION_CURRENT"], 2.0)
    assert vehicle.link.seq == at
    return vehicle, fake, scenario.origin


def _amended(vehicle: Vehicle, kept: int):
    """Its items with every one after the first ``kept`` moved 10 m east (new work in the same rows)."""
    return [*vehicle.items[:kept], *(dataclasses.replace(i, x=i.x + 10.0) for i in vehicle.items[kept:])]


def test_a_vehicle_on_an_item_it_keeps_is_not_restarted_by_its_amendment(planned):
    """Flying item 3 of the 6 it keeps, the vehicle's amended mission goes up and it continues at item 3 with no
    MISSION_SET_CURRENT: ArduPilot would restart that item and track it from where the aircraft is, not along its
    leg (a fixed wing turning onto a sweep line would fly a diagonal)."""
    vehicle, fake, origin = _flying(planned, 3)
    assert _upload_amendment(vehicle, _amended(vehicle, 6), 6, origin, io.StringIO()) == 3
    assert fake.set_currents == []
    assert fake.uploads[-1].flying and len(fake.uploads) == 2


@pytest.mark.parametrize("at", [7, 9])
def test_a_vehicle_past_the_items_it_keeps_is_sent_to_the_first_new_one(planned, at):
    """Flown on during the upload to item 7 or 9 of its old mission (beyond the 6 it keeps), the vehicle flies
    what was loaded there before; it is sent to item 7, the first of its new work, and that item restarted."""
    vehicle, fake, origin = _flying(planned, at)
    assert _upload_amendment(vehicle, _amended(vehicle, 6), 6, origin, io.StringIO()) == 7
    assert [(asked, flying, replaced) for _, asked, flying, replaced in fake.set_currents] == [(7, at, True)]
    assert fake.current == 7 and fake.loaded == fake.stored[7]


def test_a_vehicle_whose_current_item_is_not_heard_after_the_upload_is_sent_to_it(planned):
    """When no MISSION_CURRENT comes after the upload (a slow or lossy link), where the vehicle is counts as
    unknown: it may have flown on to a replaced item, whose old position it would fly before skipping to the next
    new one. It is sent to the item last known (a restart at worst, never a skipped item)."""
    vehicle, fake, origin = _flying(planned, 3)
    fake.intervals.pop(42)  # it stops saying which item it flies
    assert _upload_amendment(vehicle, _amended(vehicle, 6), 6, origin, io.StringIO()) == 3
    assert [(asked, flying) for _, asked, flying, _ in fake.set_currents] == [(3, 3)]
