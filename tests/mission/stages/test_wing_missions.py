"""Fixed-wing and VTOL missions (mission.stages.wing_missions) and their costs: flyable lines and turns, the
airframe's own take-off and landing, and predicted times that are the simulated ones, in calm air and in wind
(landing into it, lines timed at their ground speeds)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from conftest import ROOT, SCENARIOS

from mission.inputs.scenario_file import load_scenario
from mission.model.wind import Wind
from mission.pipeline import plan_mission
from mission.stages.sweeps import best_sweeps
from mission.stages.wing_missions import (
    WingCoverageTime,
    cell_order,
    landing_heading,
    line_orders,
    turn_length,
)
from sim.items import Command

MIXED = SCENARIOS / "mixed-fleet.yaml"


@pytest.fixture(scope="module")
def planned():
    return plan_mission(load_scenario(MIXED))


@pytest.mark.parametrize("count, skip", [(1, 3), (2, 2), (7, 1), (7, 2), (9, 3), (10, 4)])
def test_line_orders_fly_every_line_once(count, skip):
    """Every order of alternate transects visits each line exactly once."""
    for order in line_orders(count, skip):
        assert sorted(order) == list(range(count))


def test_lines_closer_than_two_radii_are_flown_out_of_order_when_that_turns_shorter():
    """Ten lines 30 m apart for a 60 m radius: the chosen order skips lines and its turns are shorter than the
    serpentine's bulb turns (compared on the same Dubins lengths)."""
    lines = np.array([[[0.0, 30.0 * k], [800.0, 30.0 * k]] for k in range(10)])
    chosen = cell_order(lines, radius=60.0, run=100.0)
    serpentine = lines.copy()
    serpentine[1::2] = serpentine[1::2, ::-1]
    assert turn_length(chosen, 60.0, 100.0) < turn_length(serpentine, 60.0, 100.0)
    gaps = np.abs(np.diff(chosen[:, 0, 1]))
    assert gaps.max() > 30.0 + 1e-6
    assert sorted(chosen[:, 0, 1].round(6)) == sorted(lines[:, 0, 1].round(6))


def test_lines_wider_apart_than_two_radii_keep_the_serpentine():
    """Lines 200 m apart for a 60 m radius are flown in order with U-turns."""
    lines = np.array([[[0.0, 200.0 * k], [800.0, 200.0 * k]] for k in range(6)])
    chosen = cell_order(lines, radius=60.0, run=100.0)
    assert np.allclose(np.diff(chosen[:, 0, 1]), 200.0)


def test_a_fixed_wing_takes_off_on_its_runway_and_lands_along_its_landing_heading(planned):
    """The fixed wing's mission: NAV_TAKEOFF with its climb pitch first; DO_LAND_START, two approach waypoints on
    the line through the base along landing_heading (60 degrees from north), NAV_LAND at the base last."""
    mission = next(m for m in planned.missions if m.uav.id == "Wing")
    items = mission.items
    assert items[0].command == Command.NAV_TAKEOFF and items[0].params[0] > 0
    start = [k for k, i in enumerate(items) if i.command == Command.DO_LAND_START]
    assert len(start) == 1
    tail = items[start[0]:]
    assert [i.command for i in tail] == [Command.DO_LAND_START, Command.NAV_WAYPOINT, Command.NAV_WAYPOINT,
                                         Command.NAV_LAND]
    heading = math.radians(90 - 60)
    for item in tail[1:3]:
        bearing = math.atan2(-item.y, -item.x)   # from the approach point to the base
        assert bearing == pytest.approx(heading, abs=1e-6)
    assert tail[1].z > tail[2].z > 0 and (tail[3].x, tail[3].y) == pytest.approx(mission.home)


def test_a_vtol_takes_off_and_lands_vertically_at_the_base(planned):
    """The VTOL's mission starts with NAV_VTOL_TAKEOFF and ends with NAV_VTOL_LAND at the base."""
    mission = next(m for m in planned.missions if m.uav.id == "VTOL")
    assert mission.items[0].command == Command.NAV_VTOL_TAKEOFF
    assert mission.items[-1].command == Command.NAV_VTOL_LAND
    assert (mission.items[-1].x, mission.items[-1].y) == pytest.approx(mission.home)


def test_turn_waypoints_keep_within_the_aircraft_s_turn_radius(planned):
    """Every waypoint triple of a turn between lines bends no tighter than the turn radius at the scan speed (the
    Dubins arcs are sampled every 30 degrees: a chord of an arc of radius r)."""
    for mission in planned.missions:
        if not mission.uav.fixed_wing:
            continue
        for p in mission.passes:
            r = mission.uav.wing.radius(p.scan_speed)
            turn = np.array([(i.x, i.y) for i in mission.items
                             if i.region == p.region and i.command == Command.NAV_WAYPOINT])
            a, b, c = turn[:-2], turn[1:-1], turn[2:]
            ab, bc, ca = (np.linalg.norm(u - v, axis=1) for u, v in ((a, b), (b, c), (c, a)))
            area = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) / 2
            bent = area > 1e-3
            circumradius = ab[bent] * bc[bent] * ca[bent] / (4 * area[bent])
            assert circumradius.min() >= r * (1 - 1e-6)


def test_the_camera_triggers_on_the_lines_only():
    """With a trigger spacing, DO_SET_CAM_TRIGG_DIST switches on right after each line's start waypoint and off
    right after its end: never during a turn."""
    from dataclasses import replace

    from mission.stages.missions import uav_mission

    scenario = load_scenario(MIXED)
    wing = replace(scenario.uavs[0], trigger_spacing=40.0)
    scenario = replace(scenario, uavs=(wing, *scenario.uavs[1:]))
    items = uav_mission(scenario, wing, [0]).items
    on = False
    for previous, item in zip(items, items[1:]):
        if item.command == Command.DO_SET_CAM_TRIGG_DIST:
            starting = item.params[0] > 0
            assert starting != on
            assert previous.command == Command.NAV_WAYPOINT
            assert previous.kind == ("wing_turn" if starting else "sweep")
            on = starting
        elif item.command == Command.NAV_WAYPOINT and item.kind == "sweep":
            assert on
        elif item.command == Command.NAV_WAYPOINT:
            assert not on


def test_the_predicted_makespan_of_a_mixed_fleet_is_the_simulated(planned):
    """Fixed wing, VTOL and two multirotors: every UAV's predicted finish is the simulator's (to plan.json's
    millisecond; the wings' Dubins sums alone were 0.5-0.8 % short), and every region is seen at least 99 % from the
    simulated tracks."""
    predicted = {u.id: u.finish_s for u in planned.plan_file.uavs}
    for flight in planned.simulation.flights:
        assert flight.finish_s == pytest.approx(predicted[flight.uav], abs=1e-3)
    assert planned.simulation.makespan_s == pytest.approx(planned.plan_file.makespan_s, abs=1e-3)
    assert min(planned.simulation.coverage.values()) >= 0.99


def test_no_sweep_line_is_flown_banked(planned):
    """Over the camera part of every fixed-wing and VTOL sweep line (line start to end, within half a swath of
    it) under 1 % of the track's samples are banked ('turning'): the run-ins leave the turns behind."""
    flights = {f.uav: f for f in planned.simulation.flights}
    for mission in planned.missions:
        if not mission.uav.fixed_wing:
            continue
        t = flights[mission.uav.id].track
        banked = total = 0
        for p in mission.passes:
            for start, end in p.lines:
                length = float(np.linalg.norm(end - start))
                u = (end - start) / length
                rel = np.column_stack([t.x - start[0], t.y - start[1]])
                along, across = rel @ u, rel @ np.array([-u[1], u[0]])
                on = (along >= 0) & (along <= length) & (np.abs(across) < mission.uav.scan_width / 2) & (t.z > 1)
                on &= np.isin(t.state, ("scanning", "turning"))
                total += int(on.sum())
                banked += int((on & (t.state == "turning")).sum())
        assert total > 0 and banked / total < 0.01, (mission.uav.id, banked, total)


def test_a_fixed_wing_and_a_vtol_on_batteries_fly_sorties_each_a_whole_mission_of_their_own(tmp_path):
    """With an endurance, the fixed wing and the VTOL fly their fields in sorties: each sortie takes off
    (NAV_TAKEOFF / NAV_VTOL_TAKEOFF) and ends with its landing sequence along the planned heading, fits
    ``endurance - reserve`` as the simulator flies it, every line is flown exactly once over the sorties, and
    the fields end >= 99 % covered; the sortie times the plan predicts are the simulated ones."""
    import yaml

    document = yaml.safe_load((ROOT / "tests" / "data" / "fly_wing.yaml").read_text())
    document["uavs"][0].update(endurance=480.0, reserve=40.0, swap_time=60.0)
    document["uavs"][1].update(endurance=420.0, reserve=40.0, swap_time=60.0)
    path = tmp_path / "sorties.yaml"
    path.write_text(yaml.safe_dump(document))
    planned = plan_mission(load_scenario(path))
    flights = {f.uav: f for f in planned.simulation.flights}
    for mission in planned.missions:
        assert len(mission.sorties) >= 2, mission.uav.id
        takeoff = Command.NAV_TAKEOFF if mission.uav.airframe == "fixed_wing" else Command.NAV_VTOL_TAKEOFF
        land = Command.NAV_LAND if mission.uav.airframe == "fixed_wing" else Command.NAV_VTOL_LAND
        planned_landing = None
        lines = []
        for sortie in mission.sorties:
            items = sortie.mission.items
            assert items[0].command == takeoff and items[-1].command == land
            landing = [(round(i.x, 6), round(i.y, 6)) for i in items[[i.command for i in items].index(
                Command.DO_LAND_START):]]
            assert planned_landing in (None, landing)  # every sortie lands the same way
            planned_landing = landing
            assert sortie.flight_s <= mission.uav.budget + 1e-6
            lines += [tuple(np.round(line.ravel(), 6)) for p in sortie.mission.passes for line in p.lines]
        assert len(lines) == len(set(lines))
        simulated = [s.flight_s for s in flights[mission.uav.id].sorties]
        assert simulated == pytest.approx([s.flight_s for s in mission.sorties], abs=0.5)
    assert min(planned.simulation.coverage.values()) >= 0.99


# -- in a wind ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module", params=[(8.0, 250.0), (10.0, 315.0)], ids=["8-from-250", "10-from-315"])
def windy(request):
    """The mixed fleet planned and flown in a steady wind (speed m/s, from degrees)."""
    speed, source = request.param
    return plan_mission(dataclasses.replace(load_scenario(MIXED), wind=Wind.steady(speed, source)))


def test_in_wind_every_wing_s_predicted_finish_is_the_simulated(windy):
    """In a 8-10 m/s wind the fixed wing's and the VTOL's predicted finish (their routes flown in the wind) is the
    simulator's flying the same missions in that wind (to plan.json's millisecond), the makespan too, and every
    region is still seen at least 99 %."""
    predicted = {u.id: u.finish_s for u in windy.plan_file.uavs}
    wings = [f for f, m in zip(windy.simulation.flights, windy.missions) if m.uav.fixed_wing]
    assert len(wings) == 2
    for flight in wings:
        assert flight.finish_s == pytest.approx(predicted[flight.uav], abs=1e-3)
    assert windy.simulation.makespan_s == pytest.approx(windy.plan_file.makespan_s, abs=1e-3)
    assert min(windy.simulation.coverage.values()) >= 0.99


def test_a_vtol_without_a_landing_heading_lands_into_the_wind_and_a_given_one_is_kept(windy):
    """The VTOL (no landing_heading) lands heading where the wind blows from: its approach waypoint lies
    downwind of the base. The fixed wing's own landing_heading (60 degrees) is kept, wind or not."""
    source = windy.scenario.wind.layers[0].from_deg
    into = math.radians(90.0 - source)
    vtol = next(u for u in windy.scenario.uavs if u.id == "VTOL")
    assert math.cos(landing_heading(windy.scenario, vtol) - into) == pytest.approx(1.0, abs=1e-12)
    for mission in windy.missions:
        if not mission.uav.fixed_wing:
            continue
        start = next(k for k, i in enumerate(mission.items) if i.command == Command.DO_LAND_START)
        approach = mission.items[start + 1]
        bearing = math.atan2(mission.home[1] - approach.y, mission.home[0] - approach.x)
        expected = into if mission.uav.id == "VTOL" else math.radians(90 - 60)
        assert math.cos(bearing - expected) == pytest.approx(1.0, abs=1e-9)
        assert mission.heading == pytest.approx(landing_heading(windy.scenario, mission.uav))


def test_in_calm_air_the_default_landing_heading_is_still_towards_the_fields():
    """A calm ``wind`` (0 m/s) leaves the default landing heading as without one: from the base towards the
    middle of the fields."""
    scenario = load_scenario(MIXED)
    vtol = next(u for u in scenario.uavs if u.id == "VTOL")
    calm = dataclasses.replace(scenario, wind=Wind.steady(0.0, 250.0))
    assert landing_heading(calm, vtol) == landing_heading(scenario, vtol)
    centre = np.mean([r.center for r in scenario.regions], axis=0)
    assert landing_heading(scenario, vtol) == pytest.approx(math.atan2(centre[1], centre[0]))


def test_a_pair_of_lines_is_timed_at_its_ground_speeds_each_way():
    """WingCoverageTime in an 8 m/s wind at 20 m/s: a pair of 1 km lines along the wind takes 1000 / 12 +
    1000 / 28 s, across it 2 * 1000 / sqrt(20^2 - 8^2) s (no turns: lines far apart, no runs); calm air, the
    metres over the speed."""
    windy_time = WingCoverageTime(20.0, 60.0, 0.0, wind=(8.0, 0.0))
    assert windy_time.seconds(2, 2000.0, math.inf, 0.0) == pytest.approx(1000 / 12 + 1000 / 28)
    assert windy_time.seconds(2, 2000.0, math.inf, math.pi / 2) == pytest.approx(2000 / math.sqrt(20 ** 2 - 8 ** 2))
    calm = WingCoverageTime(20.0, 60.0, 100.0)
    assert calm.seconds(5, 5000.0, 150.0, 0.3) == calm.flown(5, 5000.0, 150.0) / 20.0


def test_the_sweep_direction_of_a_wing_turns_across_a_strong_wind():
    """A 1200 m (east) x 1000 m field: in calm air the fewest turns win (lines east-west); in an 8 m/s wind
    along them the lines cost 9 % more than across it, and the search turns them north-south, two turns more."""
    field = shapely.Polygon([(0, 0), (1200, 0), (1200, 1000), (0, 1000)])
    calm = best_sweeps(field, 100.0, WingCoverageTime(20.0, 60.0, 100.0))
    windy_sweeps = best_sweeps(field, 100.0, WingCoverageTime(20.0, 60.0, 100.0, wind=(8.0, 0.0)))
    assert math.sin(math.radians(calm.angle_deg)) == pytest.approx(0.0, abs=1e-3)
    assert math.cos(math.radians(windy_sweeps.angle_deg)) == pytest.approx(0.0, abs=1e-3)
