"""The executor :func:`mission.fly.executor.fly` against in-memory MAVLink vehicles (no autopilot, no SITL): a vehicle
that leaves its mission, one that refuses to arm, and what recovery does about them."""

from __future__ import annotations

import contextlib
import io
from types import SimpleNamespace

import pytest
from fake_copter import HOME, SPEEDUP, FakeCopter, Message, fleet, fly_fakes, plan_small, victim_of

from mission.fly.executor import Options, fly
from mission.fly.link import Endpoint


@pytest.fixture(scope="module")
def planned():
    """The tiny three-copter scenario planned once by APPA: (scenario, plan document, missions)."""
    return plan_small()


def test_progress_goes_to_the_stdout_of_the_call_not_of_the_import(planned):
    """``fly`` without ``out`` writes its lines to ``sys.stdout`` as it is when called (a caller's redirection,
    pytest's capture), not to the stream there was when ``mission.fly.executor`` was imported."""
    scenario, document, missions = planned
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        fly(scenario, document, missions, {}, Options(speedup=SPEEDUP, yes=True, table=False, planner="appa"))
    assert buffer.getvalue().startswith("not flown: F"), buffer.getvalue()


def test_vehicle_switching_to_rtl_is_marked_out_and_its_regions_flown_by_the_others(planned):
    """A vehicle whose failsafe switches it to RTL halfway through its first region is marked out naming the
    mode; the rest of that region and its other region are given to the vehicles still flying (flight.json's
    ``recovered``), whose amended missions are uploaded in flight and flown: its second region ends >= 99 %
    covered, and so does its first (from two-thirds seen)."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, rtl_after=halfway)
    result, said = fly_fakes(planned, fakes)
    out = {u["id"]: u for u in result.document["uavs"]}
    gone = out[victim.uav.id]
    assert gone["status"] == "out" and "left its mission: mode RTL" in gone["reason"], said
    assert fakes[victim.uav.id].mode == "RTL" and not fakes[victim.uav.id].armed  # it flew home and landed
    first, second = (p.region for p in victim.passes)
    assert first not in gone["regions_done"] and second not in gone["regions_done"]
    recovered = result.document["recovered"]
    assert recovered and all(r["from"] == victim.uav.id and r["to"] != victim.uav.id for r in recovered), recovered
    taken = [region for r in recovered for region in r["regions"]]
    assert second in taken
    assert any(region == first or region.startswith(first + "~") for region in taken), taken
    for r in recovered:
        uploads = fakes[r["to"]].uploads
        assert len(uploads) == 2 and uploads[1].flying, r  # the plan's mission, then the amendment in flight
        assert len(uploads[1].rows) > len(uploads[0].rows)
        assert r["regions"][0] in {u["id"]: u for u in result.document["uavs"]}[r["to"]]["regions_done"]
    assert all(u["status"] == "landed" for uid, u in out.items() if uid != victim.uav.id), out
    # unrecovered, the first region ends two-thirds seen and the second unseen (the test below)
    assert result.coverage[second] >= 0.99 and result.coverage[first] >= 0.99, result.coverage


def test_with_no_recover_the_regions_of_a_vehicle_gone_home_stay_unflown(planned):
    """With recovery off (``--no-recover``) the same RTL only reports: nothing is given to anybody, no mission
    is amended, the victim's second region is flown by nobody and the survey ends incomplete; its track ends
    where it left AUTO (telemetry arriving after the mode change is not taken for its mission's)."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, rtl_after=halfway)
    result, said = fly_fakes(planned, fakes, recover=False)
    gone = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    assert gone["status"] == "out" and "mode RTL" in gone["reason"], said
    assert result.document["recovered"] == [] and "RECOVERY" not in said
    assert all(len(fake.uploads) == 1 for fake in fakes.values())
    first, second = (p.region for p in victim.passes)
    assert not any(second in u["regions_done"] for u in result.document["uavs"])
    assert result.coverage[second] < 0.05 and result.coverage[first] < 0.99
    assert sorted(result.document["under_covered"]) == sorted([first, second])
    assert not result.document["complete"]
    # its flown track is its mission's: it ends where it left AUTO, the flight home is not counted as seen
    v, fake = next(v for v in result.vehicles if v.id == victim.uav.id), fakes[victim.uav.id]
    assert v.link.samples and v.t0_ms / 1000 + v.link.samples[-1][0] <= fake.rtl_t + 1e-6


def test_vehicle_refusing_to_arm_is_out_before_take_off_quoting_the_autopilot(planned):
    """A vehicle whose autopilot refuses every arming command (MAV_RESULT_FAILED with a PreArm text) is out
    before take-off with that text in its reason, is never armed, and its regions go to the others."""
    _, _, missions = planned
    victim, _ = victim_of(missions)
    text = "PreArm: Throttle below failsafe"
    fakes = fleet(missions, victim, refuse_arm=text)
    # its pre-arm bit in SYS_STATUS stays set: only the arming command says no (ArduPilot's arm-time checks)
    fakes[victim.uav.id].prearm_bit = True
    result, said = fly_fakes(planned, fakes)
    gone = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    assert gone["status"] == "out" and gone["reason"].startswith("did not arm") and text in gone["reason"], said
    assert fakes[victim.uav.id].armings >= 2 and not fakes[victim.uav.id].ever_armed
    assert gone["landed_s"] is None and gone["regions_done"] == []
    taken = sorted(region for r in result.document["recovered"] for region in r["regions"])
    assert taken == sorted(p.region for p in victim.passes), said
    assert result.document["complete"], result.coverage


def test_a_large_survey_is_planned_again_before_take_off_under_plans_default_limit(planned, plan_limits):
    """The re-plan before take-off, when a vehicle is out, gives a survey of ``LARGE_SURVEY_FIELDS`` fields or more
    (lowered here to one, the limit to 2 s) the default time limit ``plan`` gives it, and its regions are still
    taken by the others."""
    limits, large = plan_limits
    large(1, 2.0)
    _, _, missions = planned
    victim, _ = victim_of(missions)
    text = "PreArm: Compass not calibrated"
    fakes = fleet(missions, victim, refuse_arm=text)
    fakes[victim.uav.id].boot_text = text  # its pre-flight checks fail: out before anything is armed
    result, said = fly_fakes(planned, fakes, preflight_timeout_s=20.0, planner="best")
    assert limits == [2.0] and "re-planned before take-off on" in said, said
    taken = sorted(region for r in result.document["recovered"] for region in r["regions"])
    assert taken == sorted(p.region for p in victim.passes), said


def test_vehicle_with_failing_prearm_checks_is_refused_quoting_its_message(planned):
    """A vehicle whose pre-arm checks never pass (no SYS_STATUS pre-arm bit, a PreArm text) is refused in the
    pre-flight checks, before anything is uploaded or armed, with the autopilot's message in the reason."""
    _, _, missions = planned
    victim, _ = victim_of(missions)
    text = "PreArm: Compass not calibrated"
    fakes = fleet(missions, victim, refuse_arm=text)
    fakes[victim.uav.id].boot_text = text
    result, said = fly_fakes(planned, fakes, preflight_timeout_s=20.0, recover=False)
    gone = next(u for u in result.document["uavs"] if u["id"] == victim.uav.id)
    assert gone["status"] == "out", said
    assert "refused before arming: pre-arm checks failing" in gone["reason"] and text in gone["reason"]
    assert fakes[victim.uav.id].armings == 0 and fakes[victim.uav.id].uploads == []


def test_a_vehicle_that_lands_while_the_recovery_is_planned_is_not_amended(planned, monkeypatch):
    """The vehicles fly on while a recovery is planned: one that finishes its mission and lands meanwhile (here
    the planner takes 200 s of the vehicles' clocks) does not get an amended mission it could not fly, is
    reported landed (not out), and the re-plan is made again on the vehicles still flying (or, nobody left to
    take it in the air, on a vehicle landed, re-launched: its missions go up on the ground)."""
    import planner

    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, rtl_after=halfway)
    solve, slow = planner.solve, []

    def slow_solve(*args, **kwargs):
        if not slow:  # the first re-plan only
            slow.append(1)
            for fake in fakes.values():
                fake.skip(200.0)
        return solve(*args, **kwargs)

    monkeypatch.setattr(planner, "solve", slow_solve)
    result, said = fly_fakes(planned, fakes)
    assert slow, said
    out = {u["id"]: u for u in result.document["uavs"]}
    assert [uid for uid, u in out.items() if u["status"] == "out"] == [victim.uav.id], said
    relaunched = {r["to"] for r in result.document["recovered"] if r.get("relaunched")}
    for uid, fake in fakes.items():
        if uid != victim.uav.id and not any(r["to"] == uid for r in result.document["recovered"]):
            assert len(fake.uploads) == 1, said
        for upload in fake.uploads[1:]:
            assert upload.flying or uid in relaunched, said  # never an amendment for a vehicle on the ground


def test_a_vehicle_leaving_while_it_flies_a_recovered_piece_is_recovered_in_turn(planned):
    """The vehicle that took over the rest of a region (a piece ``F1~1`` that is not one of the scenario's
    regions) switches to RTL itself while flying that piece: it is marked out too and its unfinished work is
    handed on in turn (the piece is looked up among the recovered pieces; this crashed the monitor)."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = fleet(missions, victim, rtl_after=halfway)
    hit = []

    def rtl_on_a_piece(vehicles):
        for v in vehicles:
            region = v.region_of(fakes[v.id].current) or ""  # where it is now, not at the last telemetry
            if not hit and v.status == "flying" and "~" in region \
                    and sum(v.region_of(seq) == region for seq in v.link.reached) >= 1:
                fakes[v.id].failsafe()
                hit.append((v.id, region))

    result, said = fly_fakes(planned, fakes, on_tick=rtl_on_a_piece)
    assert hit, said
    out = {u["id"]: u for u in result.document["uavs"]}
    second = [v for v in result.vehicles if v.id != victim.uav.id and v.status == "out"]
    assert [v.id for v in second] == [hit[0][0]] and "mode RTL" in second[0].reason, said
    assert out[victim.uav.id]["status"] == "out"
    handed_on = [r for r in result.document["recovered"] if r["from"] == second[0].id]
    assert handed_on or f"{second[0].id}: nobody left to take" in said, said


def test_samples_after_an_item_is_reached_belong_to_the_next_leg_before_mission_current_says_so(planned):
    """The autopilot streams MISSION_CURRENT at a low rate; a position that arrives after MISSION_ITEM_REACHED of
    the transit to a region's first line is filed under that line's sweep (skipping the DO_CHANGE_SPEED row in
    between), not under the transit. Filed under the transit, up to a second of every first line was left out
    of the flown coverage (97.4 % of a field in one SITL flight)."""
    from mission.fly.telemetry import message_hook
    from mission.fly.vehicle import LinkState, Phase, State, Vehicle

    scenario, _, missions = planned
    mission = missions[0]
    transit = next(k + 1 for k, item in enumerate(mission.items) if item.kind == "transit")
    first_line = next(k + 1 for k, item in enumerate(mission.items) if k + 1 > transit and item.kind == "sweep")
    assert first_line > transit + 1, "the mission should hold a DO item between the transit and the line"
    vehicle = Vehicle(uav=mission.uav, url="fake", mission=mission, items=list(mission.items),
                      state=State(Phase.FLYING), link=LinkState(mode="AUTO", clock_ms=0), t0_ms=0)
    hook = message_hook(vehicle, scenario.origin, None)

    def position(ms):
        hook(None, Message(kind="GLOBAL_POSITION_INT", src=1, time_boot_ms=ms, lat=int(HOME[0] * 1e7),
                           lon=int(HOME[1] * 1e7), relative_alt=30_000, vx=800, vy=0, vz=0))

    hook(None, Message(kind="MISSION_CURRENT", src=1, seq=transit))
    position(1000)
    hook(None, Message(kind="MISSION_ITEM_REACHED", src=1, seq=transit))
    position(1500)
    assert [row[5] for row in vehicle.link.samples] == [transit, first_line]
    assert vehicle.next_nav_seq(len(mission.items)) == len(mission.items) + 1


def test_a_plan_in_sorties_is_flown_sortie_by_sortie_with_a_battery_swap_between(planned_in_sorties):
    """Each vehicle flies its sorties in turn: after landing it gets the next sortie's mission (uploaded on the
    ground and verified), waits the swap time, takes off again and ends landed. flight.json lists every
    sortie's flown take-off and landing (on the clock of the first take-off, the swap between them), the UAV's
    regions all done, and every region >= 99 % covered by the tracks of all sorties."""
    scenario, document, missions = planned_in_sorties
    fakes = fleet(missions)
    result, said = fly_fakes(planned_in_sorties, fakes)
    entries = {u["id"]: u for u in result.document["uavs"]}
    assert all(value >= 0.99 for value in result.coverage.values()), (result.coverage, said)
    for m in missions:
        entry, fake = entries[m.uav.id], fakes[m.uav.id]
        assert entry["status"] == "landed", said
        assert sorted(entry["regions_done"]) == sorted({p.region for p in m.passes})
        if len(m.sorties) < 2:
            assert "sorties" not in entry and len(fake.uploads) == 1
            continue
        flown = entry["sorties"]
        assert len(flown) == len(m.sorties) == len(fake.uploads), said
        assert [len(u.rows) - 1 for u in fake.uploads] == [len(s.mission.items) for s in m.sorties]
        assert not any(u.flying for u in fake.uploads)  # every sortie's mission went up on the ground
        assert flown[0]["takeoff_s"] == 0.0
        for before, after in zip(flown, flown[1:]):
            assert 30.0 - 0.5 <= after["takeoff_s"] - before["landed_s"] < 45.0  # the swap, then upload and arm
        assert entry["landed_s"] == flown[-1]["landed_s"] and entry["finish_s"] < entry["landed_s"]
        assert f"{m.uav.id}: sortie 1 of {len(m.sorties)} landed" in said and "battery swap (30 s)" in said


def test_a_sortie_the_operator_does_not_confirm_is_not_flown_and_its_regions_stay_open(planned_in_sorties):
    """Without --yes the operator is asked before each next sortie is armed; answering no marks the vehicle out
    naming the sortie, after its first sortie's regions are done; nobody takes its remaining regions (the others are
    on batteries too, and keep their planned sorties), which stay under-covered."""
    scenario, document, missions = planned_in_sorties
    victim = next(m for m in missions if len(m.sorties) > 1)
    fakes = {victim.uav.id: FakeCopter(1)}
    asked = []

    def ask(question):
        asked.append(question)
        return "y" if len(asked) == 1 else "n"

    out = io.StringIO()
    endpoints = {victim.uav.id: Endpoint(url="fake:1", device="fake:1")}

    def connect(endpoint, timeout_s):
        fake = fakes[victim.uav.id]
        fake.target_system, fake.target_component = fake.sysid, 1
        return fake

    result = fly(scenario, document, [victim], endpoints,
                 Options(speedup=SPEEDUP, yes=False, table=False, max_wall_s=60.0, planner="appa"),
                 out=out, connect=connect, ask=ask)
    said = out.getvalue()
    assert len(asked) == 2 and f"fly sortie 2 of {len(victim.sorties)}" in asked[1], asked
    (entry,) = result.document["uavs"]
    assert entry["status"] == "out" and "sortie 2" in entry["reason"] and "not confirmed" in entry["reason"]
    first = {p.region for p in victim.sorties[0].mission.passes}
    later = {p.region for s in victim.sorties[1:] for p in s.mission.passes}
    assert set(entry["regions_done"]) == first - later
    assert len(entry["sorties"]) == 1 and entry["sorties"][0]["landed_s"] is not None
    assert all(result.coverage[r] < 0.99 for r in later - first), result.coverage
    fake = fakes[victim.uav.id]
    assert len(fake.uploads) == 2 and not fake.uploads[1].flying, said  # sortie 2 went up while it stood
    assert fake.armings == 1 and not fake.armed  # ... but it was not armed again


@pytest.mark.parametrize("rate, nominal, alive_after, lost_after", [
    (5.0, 100.0, 1.6, 2.4),  # a simulation asked for 100x that runs at 5x: 10 s of its clock is 2 s of wall
    (40.0, 100.0, 0.9, 1.1),  # faster than 10 s / 1 s: the wall floor of 1 s still holds
    (1.0, 1.0, 9.5, 10.5),  # a real vehicle: its clock is the wall clock
])
def test_link_loss_is_counted_on_the_vehicles_measured_clock(monkeypatch, rate, nominal, alive_after, lost_after):
    """A silent link is lost after the link timeout (10 s) of the vehicle's own clock, at the rate that clock was
    measured to run before it fell silent, not at the nominal ``--speedup``: a SITL running at 5x though asked for
    100x is lost after 2 s of wall silence (not after 5 s, when the other vehicles may have nothing left to take
    over), and a real vehicle after 10 s."""
    import mission.fly.executor as fly_module
    from mission.fly.telemetry import link_alive, message_hook
    from mission.fly.vehicle import LinkState, Vehicle

    wall = [0.0]
    monkeypatch.setattr(fly_module.time, "monotonic", lambda: wall[0])
    v = Vehicle(uav=SimpleNamespace(id="A"), url="tcp:x", mission=None,
                link=LinkState(conn=SimpleNamespace(close=lambda: None)))
    hook = message_hook(v, origin=None, recorder=None)
    for k in range(31):  # 3 s of ATTITUDE messages at 10 Hz of wall
        wall[0] = k * 0.1
        hook(SimpleNamespace(target_system=0),
             Message(kind="ATTITUDE", src=1, time_boot_ms=int(1000 * rate * wall[0]), roll=0.0))
    assert v.link.clock_rate == pytest.approx(rate)
    options, out = Options(speedup=nominal), io.StringIO()
    wall[0] = 3.0 + alive_after
    assert link_alive(v, options.link_timeout_s, options.speedup, out) and v.status != "out"
    wall[0] = 3.0 + lost_after
    assert not link_alive(v, options.link_timeout_s, options.speedup, out)
    assert v.status == "out" and "link lost" in v.reason


def test_a_connection_the_vehicle_closed_is_a_lost_link_at_once(monkeypatch):
    """A vehicle whose TCP connection was closed by its end is out at once (no waiting for the link timeout),
    its reason saying so, and its connection is closed."""
    import mission.fly.executor as fly_module
    from mission.fly.telemetry import link_alive
    from mission.fly.vehicle import LinkState, Vehicle

    monkeypatch.setattr(fly_module.time, "monotonic", lambda: 0.0)
    closed = []
    conn = SimpleNamespace(peer_closed=True, close=lambda: closed.append(True))
    v = Vehicle(uav=SimpleNamespace(id="A"), url="tcp:x", mission=None, link=LinkState(last_wall=0.0, conn=conn))
    assert not link_alive(v, Options().link_timeout_s, Options().speedup, io.StringIO())
    assert v.status == "out" and v.reason == "link lost (the vehicle closed the connection)"
    assert closed and v.link.conn is None


class SlowLinkCopter(FakeCopter):
    """A FakeCopter on a slow link: an upload while it flies lets ``upload_s`` of its clock pass first (it
    flies on with the mission it has)."""

    upload_s = 30.0

    def mission_count_send(self, ts, tc, count, mission_type=0):
        if self.running:
            self.skip(self.upload_s)
        super().mission_count_send(ts, tc, count, mission_type)


def test_a_vehicle_that_flies_on_during_its_amendment_upload_flies_all_it_was_given(planned):
    """The survivors' links are slow: each amended mission's upload lets 30 s of their clocks pass, so a
    survivor flies on past the items it keeps (the end of its current region) on its old mission. It then
    resumes at the first new item, not at its old mission's index (which numbers other rows in the new one,
    and skipped the start of the work it was given: F1 ended 92 % covered), and every region ends >= 99 %
    covered."""
    _, _, missions = planned
    victim, halfway = victim_of(missions)
    fakes = {m.uav.id: (FakeCopter(k + 1, rtl_after=halfway) if m is victim else SlowLinkCopter(k + 1))
             for k, m in enumerate(missions)}
    result, said = fly_fakes(planned, fakes)
    assert result.document["recovered"], said
    assert any(len(fakes[r["to"]].uploads) > 1 and fakes[r["to"]].uploads[-1].flying
               for r in result.document["recovered"]), said
    # sent on to the first new item, past its old mission's index
    assert any(asked < flying for r in result.document["recovered"]
               for _, asked, flying, _ in fakes[r["to"]].set_currents), said
    assert result.document["complete"], (result.coverage, said)


def test_a_fence_breach_is_counted_and_said_once_per_new_breach(planned, caplog):
    """FENCE_STATUS with a higher ``breach_count`` is a new breach: the vehicle's count (flight.json's
    ``fence.breaches``) follows the most it said, and each new one is one warning naming the vehicle; the same
    count again says nothing."""
    import logging

    from mission.fly.telemetry import message_hook
    from mission.fly.vehicle import LinkState, Phase, State, Vehicle

    scenario, _, missions = planned
    mission = missions[0]
    vehicle = Vehicle(uav=mission.uav, url="fake", mission=mission, items=list(mission.items),
                      state=State(Phase.FLYING), link=LinkState(mode="AUTO", clock_ms=0), t0_ms=0)
    hook = message_hook(vehicle, scenario.origin, None)
    with caplog.at_level(logging.WARNING, logger="mission.fly.telemetry"):
        for count in (0, 1, 1, 2):
            hook(None, Message(kind="FENCE_STATUS", src=1, breach_count=count, breach_type=1, breach_status=1))
    assert vehicle.link.fence_breaches == 2
    breaches = [r.getMessage() for r in caplog.records if "FENCE BREACH" in r.getMessage()]
    assert breaches == [f"{mission.uav.id}: FENCE BREACH 1 (FENCE_STATUS type 1)",
                        f"{mission.uav.id}: FENCE BREACH 2 (FENCE_STATUS type 1)"]


def test_a_take_over_among_no_fly_zones_is_routed_round_them_and_the_fences_go_up_first(tmp_path):
    """On the airspace scenario (in-memory copters): each vehicle's fence (the zones at its altitude) is uploaded
    and enabled before it arms (its FENCE_ENABLE 1, FENCE_TYPE 5, FENCE_ALT_MAX 120); when A leaves its mission
    halfway through its field, B's amended mission, uploaded in flight, takes the rest of it, and no leg of it
    (from where B is free to home) crosses a zone grown by its margin."""
    import numpy as np
    import shapely
    from conftest import SCENARIOS

    from mission.inputs.scenario_file import load_scenario
    from mission.pipeline import plan_mission

    scenario = load_scenario(SCENARIOS / "airspace.yaml")
    result = plan_mission(scenario, planner="appa")
    planned = (result.scenario, result.document, result.missions)
    victim = next(m for m in result.missions if m.uav.id == "A")
    sweeps = [k + 1 for k, item in enumerate(victim.items) if item.kind == "sweep"]
    fakes = fleet(result.missions, victim, rtl_after=sweeps[len(sweeps) // 2])
    flown, said = fly_fakes(planned, fakes)
    for uav, fake in fakes.items():
        assert fake.fence and fake.params["FENCE_ENABLE"] == 1.0 and fake.params["FENCE_TYPE"] == 5.0, uav
        assert fake.params["FENCE_ALT_MAX"] == 120.0
    assert flown.document["recovered"] and flown.document["recovered"][0]["to"] == "B", said
    uploads = fakes["B"].uploads
    assert len(uploads) == 2 and uploads[1].flying
    rows = uploads[1].rows[1:]
    points = [scenario.origin.to_local(r[5], r[6])[:2] for r in rows if r[3] in (16, 21) and (r[5] or r[6])]
    grown = shapely.union_all(scenario.airspace.keep_out(scenario.uavs[1].altitude)).buffer(-1.0)
    path = shapely.LineString([scenario.base, *points, scenario.base])
    assert path.intersection(grown).length == pytest.approx(0.0, abs=1e-6), np.round(points, 1)


def test_a_uav_held_back_for_separation_takes_off_its_delay_after_the_others(planned):
    """A plan's ``start_delay_s`` (separation) holds that vehicle on the ground, uploaded, while the others fly;
    it is armed and started once the delay has passed on the fleet's clock (its take-off command at least that
    many of its own seconds after the first vehicle's), and it flies its mission to the end."""
    import copy

    scenario, document, missions = planned
    document = copy.deepcopy(document)
    held = document["uavs"][1]["id"]
    document["uavs"][1]["start_delay_s"] = 30.0
    fakes = fleet(missions)
    result, said = fly_fakes((scenario, document, missions), fakes)
    assert f"{held}: held back 30 s for separation" in said
    starts = {v.id: v.t0_ms for v in result.vehicles}
    others = [ms for uid, ms in starts.items() if uid != held and ms is not None]
    # each fake's clock starts at the same 12 s and runs at the same rate: their take-off commands compare
    assert starts[held] - min(others) >= 30_000 * 0.9, (starts, said)
    assert {u["id"]: u["status"] for u in result.document["uavs"]}[held] == "landed", said
